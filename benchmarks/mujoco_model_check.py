"""Single straight pushes: the planner's quasistatic physics against MuJoCo (issue #7, model check).

For a box and a cylinder, pushed centrally and off-centre by the paddle for ``--length`` metres
at the planner's push speed, compare the object's final displacement and rotation predicted by
``planner.physics`` with what MuJoCo does when the same joint trajectory is executed open-loop
(``planner.execution.mujoco``). Target: displacement error under 10% of the push length.

Usage: ``.venv/bin/python benchmarks/mujoco_model_check.py [--length 0.08] [--slowdown 2]``
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

import planner  # noqa: E402
from planner import PlanResult, PlanState  # noqa: E402
from planner.execution.mujoco import ExecutionSettings, execute_plan  # noqa: E402
from planner.planning.propagation import Action, Propagator  # noqa: E402
from planner.scene import MovableObject, ObjectGoal  # noqa: E402

# The paddle's face is 14 cm wide: centred on an 8 cm box it covers the whole face (a stable push,
# no turning). Offsets of 9 cm leave only the paddle's edge on the object, 2 cm off its centre line:
# the box turns, the cylinder slides sideways.
CASES = [
    ("box, central", "box", (0.08, 0.08, 0.15), 0.0),
    ("box, paddle edge 2 cm off", "box", (0.08, 0.08, 0.15), 0.09),
    ("cylinder, central", "cylinder", (0.04, 0.15), 0.0),
    ("cylinder, paddle edge 2 cm off", "cylinder", (0.04, 0.15), 0.09),
]


def push_plan(shape: str, size: tuple, offset: float, length: float) -> tuple[PlanResult, np.ndarray]:
    """A one-action plan: the paddle starts 1 cm behind the object and pushes along +x."""
    base = planner.load_scene(ROOT / "tests" / "data" / "first_push.yaml")
    obj_xy = np.array([0.50, 0.0])
    obj = MovableObject(name="pushed", shape=shape, size=size, pose=(obj_xy[0], obj_xy[1], 0.0), mass=0.4, color="#2ca02c")
    scene = planner.Scene(name="push", robot=base.robot, table=base.table, objects=(obj,),
                          goal=ObjectGoal("pushed", (0.75, 0.3), 0.02))
    propagator = Propagator(scene)
    half = size[0] / 2 if shape == "box" else size[0]
    start_xy = np.array([obj_xy[0] - half - 0.02 - 0.01, obj_xy[1] + offset])
    q0, ok = propagator.place_hand(np.asarray(base.robot.start), start_xy)
    # Turn the paddle to face +x: find the yaw by IK with the face normal along x.
    robot = propagator.robot
    for face in ((1, 0, 0), (-1, 0, 0)):  # the paddle is symmetric: either face may push
        q_try, ok2 = robot.inverse_kinematics(robot.end_effector, (*start_xy, scene.push_plane_z), q0,
                                              axes=[((1, 0, 0), (0, 0, 1)), ((0, 1, 0), face)], max_iterations=300,
                                              tolerance=1e-6)
        if ok2:
            q0 = q_try
            break
    if not (ok and ok2):
        raise RuntimeError("could not place the paddle behind the object")
    scene = planner.Scene(name="push", robot=planner.RobotSpec(base.robot.model, None, base.robot.end_effector,
                                                               base.robot.base, tuple(float(v) for v in q0)),
                          table=base.table, objects=(obj,), goal=scene.goal)
    propagator = Propagator(scene)
    speed = 0.1
    action = Action((speed, 0.0), 0.0, (length + 0.01) / speed, tuple([0.0] * robot.nq))
    prop = propagator.propagate(q0, scene.start_poses(), action)
    states = [PlanState(0.0, q0, scene.start_poses(), ())]
    for s in prop.steps:
        states.append(PlanState(states[-1].t + propagator.dt, s.q, s.poses, s.contacts))
    return PlanResult(True, planner.StopReason.SOLVED, 0.0, "pc_rrt", 0, scene, states), obj_xy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=0.08)
    parser.add_argument("--slowdown", type=float, default=2.0)
    args = parser.parse_args()
    print(describe())
    print(f"push length {args.length * 100:.0f} cm at {0.1 / args.slowdown * 100:.0f} cm/s in MuJoCo "
          f"(planner: 10 cm/s quasistatic); object 0.4 kg, mu table 0.4, mu paddle 0.3")
    print(f"{'case':28s} {'planner dx, dy (cm)':>20s} {'rot (deg)':>9s} {'MuJoCo dx, dy (cm)':>20s} {'rot (deg)':>9s} "
          f"{'disp. err / length':>18s} {'rot err (deg)':>13s}")
    for label, shape, size, offset in CASES:
        plan, xy0 = push_plan(shape, size, offset, args.length)
        predicted = plan.states[-1].poses[0]
        r = execute_plan(plan, settings=ExecutionSettings(slowdown=args.slowdown))
        got = r.final_poses[0]
        err = np.linalg.norm(got[:2] - predicted[:2]) / args.length
        rot_err = math.degrees(abs(math.atan2(math.sin(got[2] - predicted[2]), math.cos(got[2] - predicted[2]))))
        print(f"{label:28s} {100 * (predicted[0] - xy0[0]):9.2f} {100 * (predicted[1] - xy0[1]):9.2f} "
              f"{math.degrees(predicted[2]):9.2f} {100 * (got[0] - xy0[0]):9.2f} {100 * (got[1] - xy0[1]):9.2f} "
              f"{math.degrees(got[2]):9.2f} {100 * err:17.1f}% {rot_err:13.2f}")


if __name__ == "__main__":
    main()
