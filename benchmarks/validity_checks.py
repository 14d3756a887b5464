"""State validity checks per second on seven_objects.yaml, against the floor of the same work.

    .venv/bin/python benchmarks/validity_checks.py [--checks 5000] [--repeats 7]

Measured on one core (BLAS threads pinned to 1), median of the repeats:

* ``is_valid``: random arm configurations (uniform in the joint limits, seeded), objects at
  their start poses: the planner's rejection sampling of arm states (issue #2's target:
  at least 15,000 per second).
* ``violations``: the same states, every reason collected (no early exit).
* ``is_valid, objects moving``: each check also moves every object a little, so nothing
  about the objects can be reused from the previous check.
* ``is_valid, python-fcl back end``: the same checks through the back end of plans made before
  issue #12 (``CollisionBackend.FCL``), for the speed-up.
* floor (issue #12): one ``pin.computeCollisions(model, data, geometry_model, geometry_data, q,
  False)`` call, forward kinematics and every pair the check must cover in C++ (every arm
  geometry against the table, obstacles and objects, every non-adjacent pair of arm geometries,
  every pair of objects and object-obstacle pair), objects placed once. The ratio floor/check is
  how far our check is above it (target: at most 3).
* the floor of before: forward kinematics plus one raw python-fcl ``collide`` per covered pair.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import sys
from pathlib import Path

import fcl
import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe, median_seconds  # noqa: E402

from planner import CollisionBackend, CollisionSettings, CollisionWorld, load_scene, scenes_dir  # noqa: E402


def rate(fn, items, repeats: int) -> float:
    """Median calls per second of ``fn`` over ``items``, ``repeats`` times."""
    return len(items) / median_seconds(lambda: [fn(item) for item in items], repeats)


def floor_function(world: CollisionWorld):
    """One pin.computeCollisions over every covered pair (FK included), objects placed once."""
    robot, scene = world.robot, world.scene
    world.is_valid(scene.robot.start, scene.start_poses())  # places the object geometries for these poses
    coal_pairs = world._pairs
    gm = coal_pairs.gm
    gd = pin.GeometryData(gm)  # every pair active, boolean requests
    model, data = robot.model, robot.model.createData()

    def floor(q):
        pin.computeCollisions(model, data, gm, gd, q, False)

    return floor, len(gm.collisionPairs)


def fcl_floor_function(world: CollisionWorld):
    """The floor of before: FK plus one raw python-fcl collide per covered pair, objects placed once."""
    robot, scene = world.robot, world.scene
    model, data = robot.model, robot.model.createData()
    world.is_valid(scene.robot.start, scene.start_poses())
    legacy = world._pairs
    links, statics, objs = legacy._links, legacy._statics, legacy._objects
    pairs = [(a, b) for a in links for b in statics + objs]
    pairs += [(links[i], links[j]) for i, j in world._self_pairs]
    pairs += [(objs[i], objs[j]) for i in range(len(objs)) for j in range(i + 1, len(objs))]
    pairs += [(o, s) for o in objs for s in statics[1:]]
    request, result = fcl.CollisionRequest(), fcl.CollisionResult()
    collide, fk = fcl.collide, pin.forwardKinematics

    def floor(q):
        fk(model, data, q)
        for a, b in pairs:
            collide(a, b, request, result)

    return floor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checks", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    scene = load_scene(scenes_dir() / "seven_objects.yaml")
    world = CollisionWorld(scene)
    rng = np.random.default_rng(args.seed)
    qs = [world.robot.random_configuration(rng) for _ in range(args.checks)]
    poses = scene.start_poses()
    moving = [(q, poses + rng.normal(0.0, 0.002, poses.shape)) for q in qs]
    valid_fraction = sum(world.is_valid(q, poses) for q in qs) / len(qs)

    legacy = CollisionWorld(scene, settings=CollisionSettings(backend=CollisionBackend.FCL))
    agree = sum(world.is_valid(q, poses) == legacy.is_valid(q, poses) for q in qs)
    floor, n_pairs = floor_function(world)
    r_floor = rate(floor, qs, args.repeats)
    r_valid = rate(lambda q: world.is_valid(q, poses), qs, args.repeats)
    r_all = rate(lambda q: world.violations(q, poses), qs, args.repeats)
    r_moving = rate(lambda s: world.is_valid(*s), moving, args.repeats)
    r_legacy = rate(lambda q: legacy.is_valid(q, poses), qs, args.repeats)
    r_fcl_floor = rate(fcl_floor_function(legacy), qs, args.repeats)

    print(f"machine: {describe()}")
    print(f"scene: seven_objects.yaml, {len(world.link_geometry_names)} arm geometries, {len(scene.objects)} objects, "
          f"{args.checks} random arm configurations (seed {args.seed}), {valid_fraction:.1%} valid; median of {args.repeats}; "
          f"coal and python-fcl back ends agree on {agree} of {len(qs)}")
    print(f"{'query':38s} {'checks/s':>10s} {'us/check':>9s} {'floor/it':>9s}")
    for name, r in [("is_valid", r_valid), ("violations (all reasons)", r_all),
                    ("is_valid, objects moving", r_moving), ("is_valid, python-fcl back end", r_legacy),
                    (f"floor: pin.computeCollisions, {n_pairs} pairs", r_floor),
                    (f"floor of before: FK + {n_pairs} fcl.collide", r_fcl_floor)]:
        print(f"{name:38s} {r:10.0f} {1e6 / r:9.1f} {r_floor / r:9.2f}")


if __name__ == "__main__":
    main()
