"""Plan with an arm from an installed robot package: the Franka Panda of example-robot-data, with no edited files.

Shows:

* a scene (``examples/data/panda_push.yaml``) whose ``robot.urdf`` is a ``package://`` URI, found in the
  installed ``example-robot-data`` package, as are the URDF's meshes;
* the robot options that make a URDF usable as it is: ``locked_joints`` (the gripper's fingers),
  ``srdf`` (its disabled collision pairs) and ``push_frame`` (the frame held on the push plane, on the
  hand, with the tool axis down);
* a start found by inverse kinematics, since the scene gives none; planning and an exact replay.

Needs the extra ``arms``: ``pip install 'whole-arm-rearrangement[arms]'`` (or ``pip install example-robot-data``).

Run it: ``python examples/06_an_arm_from_a_package.py [--budget 30]``
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

import planner

SCENE = Path(__file__).resolve().parent / "data" / "panda_push.yaml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=float, default=30.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    try:
        scene = planner.load_scene(SCENE)
    except planner.SceneError as exc:   # example-robot-data not installed: one line naming the extra
        print(exc, file=sys.stderr)
        return 2
    robot = planner.build_robot(scene)
    print(f"{robot.name}: {robot.nq} joints, end effector {robot.end_effector_name!r} "
          f"(up axis {robot.push_up_axis}), {len(robot.disable_collisions)} pairs never checked")
    print("start found by IK:", [round(v, 3) for v in scene.robot.start])
    result = planner.plan(scene, time_budget=args.budget, seed=args.seed, workers=1)
    print(f"{'solved' if result.success else 'not solved: ' + result.why()} in {result.plan_time:.1f} s "
          f"({result.stats.iterations} iterations)")
    if not result.success:
        return 1
    with tempfile.TemporaryDirectory() as folder:   # the plan file loads anywhere: its URDF is a package URI
        loaded = planner.load_plan(planner.save_plan(result, Path(folder) / "panda.plan.json"))
    states = planner.replay(loaded.scene, loaded)
    worst = max(float(np.abs(a.poses - b.poses).max()) for a, b in zip(states, loaded.states))
    print(f"replayed {len(states)} of {len(loaded.states)} states: largest object difference {worst:.1e} m")
    return 0 if len(states) == len(loaded.states) and worst < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
