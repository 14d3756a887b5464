"""Physics steps per second on high_clutter.yaml, both engines side by side: the hand pushing two objects, and free space.

    .venv/bin/python benchmarks/physics_steps.py [--repeats 7] [--episodes 40]

One core (BLAS threads pinned to 1), median of the repeats, all rows in one process so that their ratios
hold on a noisy machine. The arm paths are computed first (IK, not timed). Rows:

* ``reference``: one :meth:`PushingModel.step` per step on the reference engine (coal and Python);
* ``compiled, step``: one :meth:`CompiledEngine.step` per step (a call from Python each);
* ``compiled, path``: the whole path in one :meth:`CompiledEngine.follow` call (``paths`` of them back to
  back in each episode, 12 steps each), the engine's rate when nothing returns to Python;
* ``floor``: issue #12's floor, one ``pin.computeCollisions`` per step (forward kinematics included) over
  every pair the step must cover, each at the step's contact margin: what coal alone takes to say which
  pairs are in contact;
* ``python-fcl``: the reference engine on python-fcl (plans made before issue #12).

Cases: pushing (the paddle pushes a red can and the green box side by side, 4 mm per step, 12 steps, both
objects moving in every step after the first); free space (the arm moves 4 mm per step near its start
pose, touching nothing).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import commit, describe, median_seconds  # noqa: E402

import pinocchio as pin  # noqa: E402

from planner import CollisionBackend, PhysicsSettings, load_scene, scenes_dir  # noqa: E402
from planner.physics import Engine, PushingModel  # noqa: E402

FACE_PLUS_X = [((1, 0, 0), (0, 0, 1)), ((0, 1, 0), (1, 0, 0))]


def line_path(model: PushingModel, q0: np.ndarray, direction, steps: int, step: float) -> list[np.ndarray]:
    robot = model.robot
    start = robot.frame_pose("hand", q0)[:3, 3]
    path, q = [q0], q0
    for k in range(1, steps + 1):
        q, ok = robot.inverse_kinematics("hand", start + np.asarray(direction) * step * k, q, axes=FACE_PLUS_X, tolerance=1e-10)
        if not ok:
            raise SystemExit(f"IK failed at step {k}")
        path.append(q)
    return path


def hand_at(model: PushingModel, position, poses) -> np.ndarray:
    robot = model.robot
    rng = np.random.default_rng(0)
    for seed in [np.asarray(model.scene.robot.start)] + [robot.random_configuration(rng) for _ in range(100)]:
        q, ok = robot.inverse_kinematics("hand", position, seed, axes=FACE_PLUS_X, tolerance=1e-10, max_iterations=400)
        if ok and model.world.is_valid(q, poses):
            return q
    raise SystemExit(f"no configuration reaches {position}")


def run_episode(model: PushingModel, path, poses0) -> tuple[int, int]:
    poses, moved_two = poses0, 0
    for q, q_new in zip(path[:-1], path[1:]):
        r = model.step(q, q_new, poses)
        if not r.valid:
            raise SystemExit(f"invalid step: {r.reason}")
        moved_two += len(r.moved) >= 2
        poses = r.poses
    return len(path) - 1, moved_two


def floor_function(model: PushingModel):
    """One pin.computeCollisions per step over every pair, at the step's margin (objects placed once)."""
    world = model.world
    pairs = world._pairs
    gm, gd = pairs.gm, pairs._geometry_data(model.settings.margin)
    m, data = world.robot.model, world.robot.model.createData()

    def floor_episode(path) -> None:
        for q_new in path[1:]:
            pin.computeCollisions(m, data, gm, gd, q_new, False)

    return floor_episode




def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--paths", type=int, default=100, help="paths per compiled-path episode")
    args = parser.parse_args()

    scene = load_scene(scenes_dir() / "high_clutter.yaml")
    names = scene.object_names
    poses = scene.start_poses()
    y = 0.0
    poses[names.index("red_can")] = [0.5, y - 0.036, 0.0]
    poses[names.index("target")] = [0.5 + 0.007, y + 0.045, 0.0]
    poses[names.index("blue_box")] = [0.72, -0.25, 0.3]
    poses[names.index("bowl")] = [0.7, 0.28, 0.0]
    scene = scene.with_object_poses(poses)
    reference = PushingModel(scene, settings=PhysicsSettings(engine=Engine.REFERENCE))
    compiled = PushingModel(scene)
    engine = compiled.engine
    legacy = PushingModel(scene, settings=PhysicsSettings(collision_backend=CollisionBackend.FCL, engine=Engine.REFERENCE))
    floor_episode = floor_function(reference)
    q0 = hand_at(reference, (0.5 - 0.033 - 0.02 - 0.001, y, scene.push_plane_z), poses)
    push_path = line_path(reference, q0, (1, 0, 0), 12, 0.004)

    free_q0 = np.asarray(scene.robot.start)
    free_path = [free_q0 + np.array([0.0, -0.004, 0.0, 0.004, 0.0, 0.0, 0.0]) * k for k in range(13)]

    rows = {}
    for label, path in [("pushing two objects", push_path), ("free space", free_path)]:
        steps, moved_two = run_episode(reference, path, poses)
        run_episode(compiled, path, poses)
        arr = np.array(path)
        roll = engine.follow(arr, poses)
        if roll.end != 0 or len(roll.q) != steps:
            raise SystemExit(f"the compiled path stopped: {roll.reason}")
        n = steps * args.episodes
        t_ref = median_seconds(lambda: [run_episode(reference, path, poses) for _ in range(args.episodes)], args.repeats)
        t_step = median_seconds(lambda: [run_episode(compiled, path, poses) for _ in range(args.episodes)], args.repeats)
        t_path = median_seconds(lambda: [engine.follow(arr, poses) for _ in range(args.paths)], args.repeats)
        t_floor = median_seconds(lambda: [floor_episode(path) for _ in range(args.episodes)], args.repeats)
        t_fcl = median_seconds(lambda: [run_episode(legacy, path, poses) for _ in range(args.episodes)], args.repeats)
        rows[label] = dict(reference=n / t_ref, step=n / t_step, path=steps * args.paths / t_path, floor=n / t_floor,
                           fcl=n / t_fcl, moved_two=moved_two, steps=steps)

    print(f"machine: {describe()}; commit {commit()}")
    print(f"scene: high_clutter.yaml, 4 objects; 12 steps of 4 mm per episode, median of {args.repeats}")
    print(f"{'case':22s} {'reference':>10s} {'compiled,':>10s} {'compiled,':>10s} {'path/ref':>9s} {'floor':>9s} "
          f"{'path/floor':>10s} {'python-fcl':>10s}  notes")
    print(f"{'':22s} {'steps/s':>10s} {'step':>10s} {'path':>10s}")
    for label, r in rows.items():
        note = f"{r['moved_two']}/{r['steps']} steps move two objects" if label.startswith("pushing") else "no contact"
        print(f"{label:22s} {r['reference']:10.0f} {r['step']:10.0f} {r['path']:10.0f} {r['path'] / r['reference']:8.1f}x "
              f"{r['floor']:9.0f} {r['path'] / r['floor']:9.2f}x {r['fcl']:10.0f}  {note}")


if __name__ == "__main__":
    main()
