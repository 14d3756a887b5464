"""Plan with an arm of your own: a URDF file instead of a shipped robot.

Shows:

* a scene whose ``robot`` names a URDF (here ``examples/data/gantry.urdf``, a 4-DOF gantry carrying
  a paddle) with its end-effector frame, base pose and start configuration;
* what the planner needs of such an arm: revolute or prismatic joints, collision geometry, and an
  end-effector frame whose local x axis points up when the paddle is upright;
* checking the start and planning with it, exactly as with the shipped WAM.

Run it: ``python examples/03_bring_your_own_urdf.py [--budget 30]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import planner

HERE = Path(__file__).resolve().parent

SCENE = {
    "format": "rearrangement-scene/1",
    "name": "gantry_push",
    # Paths in a scene are relative to the scene file's folder (here: base_dir below).
    "robot": {"urdf": "data/gantry.urdf", "end_effector": "paddle", "base": [0.2, 0.0, 1.5, 0.0],
              "start": [0.1, -0.1, -0.68, 0.0]},  # x, y, z (m), yaw (rad): the paddle on the push plane
    "table": {"position": [0.5, 0.0], "size": [0.6, 0.8], "height": 0.74},
    "push_height": 0.08,
    "objects": [{"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.45, 0.0, 0.0]}],
    "goal": {"object": "target", "position": [0.6, 0.2], "radius": 0.08},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=float, default=30.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    scene = planner.scene_from_dict(SCENE, base_dir=HERE)
    robot = planner.build_robot(scene)
    print(f"{robot.name}: {robot.nq} joints {robot.joint_names}, end effector {scene.robot.end_effector!r}, "
          f"links {robot.link_names}")
    planner.check_start(scene)
    result = planner.plan(scene, "pc_rrt", time_budget=args.budget, seed=args.seed)
    target = result.states[-1].poses[scene.object_index("target")] if result.states else None
    print(f"{'solved' if result.success else 'not solved: ' + result.why()} in {result.plan_time:.1f} s "
          f"({result.stats.iterations} iterations)" + (f"; the target ends at {target[:2].round(3)}" if result.success else ""))


if __name__ == "__main__":
    main()
