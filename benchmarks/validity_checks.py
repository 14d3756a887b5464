"""State validity checks per second on seven_objects.yaml, against the floor of the same work.

    .venv/bin/python benchmarks/validity_checks.py [--checks 5000] [--repeats 7]

Measured on one core (BLAS threads pinned to 1), median of the repeats:

* ``is_valid``: random arm configurations (uniform in the joint limits, seeded), objects at
  their start poses: the planner's rejection sampling of arm states (issue #2's target:
  at least 15,000 per second).
* ``violations``: the same states, every reason collected (no early exit).
* ``is_valid, objects moving``: each check also moves every object a little, so nothing
  about the objects can be reused from the previous check.
* floor: Pinocchio forward kinematics plus one raw ``fcl.collide`` (boolean request, objects
  already placed) per pair the check must cover: every arm geometry against the table,
  obstacles and objects, every non-adjacent pair of arm geometries, every pair of objects.
  The ratio check/floor is the overhead of our check over that floor (target: at most 1.5;
  the broad phase skips most pairs, so it can be below 1).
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

from planner import CollisionWorld, load_scene, scenes_dir  # noqa: E402


def rate(fn, items, repeats: int) -> float:
    """Median calls per second of ``fn`` over ``items``, ``repeats`` times."""
    return len(items) / median_seconds(lambda: [fn(item) for item in items], repeats)


def floor_function(world: CollisionWorld):
    """FK plus one raw collide per covered pair, objects placed once."""
    robot, scene = world.robot, world.scene
    model, data = robot.model, robot.data
    poses = scene.start_poses()
    world.is_valid(scene.robot.start, poses)  # places the object geometries for these poses
    links = world._link_objs
    others = world._static_objs + world._object_objs
    pairs = [(a, b) for a in links for b in others]
    pairs += [(links[i], links[j]) for i, j in world._self_pairs]
    objs = world._object_objs
    pairs += [(objs[i], objs[j]) for i in range(len(objs)) for j in range(i + 1, len(objs))]
    pairs += [(o, s) for o in objs for s in world._static_objs[1:]]
    request, result = fcl.CollisionRequest(), fcl.CollisionResult()
    collide, fk = fcl.collide, pin.forwardKinematics

    def floor(q):
        fk(model, data, q)
        for a, b in pairs:
            collide(a, b, request, result)

    return floor, len(pairs)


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

    floor, n_pairs = floor_function(world)
    r_floor = rate(floor, qs, args.repeats)
    r_valid = rate(lambda q: world.is_valid(q, poses), qs, args.repeats)
    r_all = rate(lambda q: world.violations(q, poses), qs, args.repeats)
    r_moving = rate(lambda s: world.is_valid(*s), moving, args.repeats)

    print(f"machine: {describe()}")
    print(f"scene: seven_objects.yaml, {len(world.link_geometry_names)} arm geometries, {len(scene.objects)} objects, "
          f"{args.checks} random arm configurations (seed {args.seed}), {valid_fraction:.1%} valid; median of {args.repeats}")
    print(f"{'query':34s} {'checks/s':>10s} {'us/check':>9s} {'vs floor':>9s}")
    for name, r in [("is_valid", r_valid), ("violations (all reasons)", r_all),
                    ("is_valid, objects moving", r_moving), (f"floor: FK + {n_pairs} raw fcl.collide", r_floor)]:
        print(f"{name:34s} {r:10.0f} {1e6 / r:9.1f} {r_floor / r:9.2f}")


if __name__ == "__main__":
    main()
