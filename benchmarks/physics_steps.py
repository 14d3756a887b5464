"""Physics steps per second on high_clutter.yaml: the hand pushing two objects at once, and free space.

    .venv/bin/python benchmarks/physics_steps.py [--repeats 7]

One core (BLAS threads pinned to 1), median of the repeats. The arm paths are computed first
(IK, not timed); each timed call is one ``PushingModel.step``. The floor beside each figure is
issue #12's, measured in the same run: one ``pin.computeCollisions`` call per step, forward
kinematics included, over every pair the step's query must cover (arm against objects, table and
itself, objects against objects), each with the step's contact margin as coal's security margin:
what C++ alone takes to say which pairs are in contact. The ratio step/floor is what everything
else adds (target: at most 3). The python-fcl back end (``CollisionBackend.FCL``, that of plans
made before issue #12) is timed on the same steps.

* pushing: the paddle pushes a red can and the green box side by side, 4 mm per step, for
  12 steps (both objects move in every step after the first);
* free space: the arm moves 4 mm per step near its start pose, touching nothing.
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
from _machine import describe, median_seconds  # noqa: E402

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
    model = PushingModel(scene)
    legacy = PushingModel(scene, settings=PhysicsSettings(collision_backend=CollisionBackend.FCL, engine=Engine.REFERENCE))
    floor_episode = floor_function(model)
    q0 = hand_at(model, (0.5 - 0.033 - 0.02 - 0.001, y, scene.push_plane_z), poses)
    push_path = line_path(model, q0, (1, 0, 0), 12, 0.004)

    free_q0 = np.asarray(scene.robot.start)
    free_path = [free_q0 + np.array([0.0, -0.004, 0.0, 0.004, 0.0, 0.0, 0.0]) * k for k in range(13)]

    results = {}
    for label, path in [("pushing two objects", push_path), ("free space", free_path)]:
        steps, moved_two = run_episode(model, path, poses)
        t_step = median_seconds(lambda: [run_episode(model, path, poses) for _ in range(args.episodes)], args.repeats)
        t_floor = median_seconds(lambda: [floor_episode(path) for _ in range(args.episodes)], args.repeats)
        t_legacy = median_seconds(lambda: [run_episode(legacy, path, poses) for _ in range(args.episodes)], args.repeats)
        n = steps * args.episodes
        results[label] = (n / t_step, n / t_floor, moved_two, steps, n / t_legacy)

    print(f"machine: {describe()}")
    print(f"scene: high_clutter.yaml, 4 objects; 12 steps of 4 mm per episode, {args.episodes} episodes, median of {args.repeats}")
    print(f"{'case':22s} {'steps/s':>9s} {'us/step':>8s} {'floor steps/s':>14s} {'step/floor':>11s} "
          f"{'python-fcl steps/s':>19s}  notes")
    for label, (r, f, two, steps, legacy_rate) in results.items():
        note = f"{two}/{steps} steps move two objects" if label.startswith("pushing") else "no contact"
        print(f"{label:22s} {r:9.0f} {1e6 / r:8.1f} {f:14.0f} {f / r:11.2f} {legacy_rate:19.0f}  {note}")


if __name__ == "__main__":
    main()
