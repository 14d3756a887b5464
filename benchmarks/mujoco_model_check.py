"""Single straight pushes: the planner's quasistatic physics against MuJoCo (issues #7 and #12, model check).

Each case is one straight push along +x by the paddle at the planner's push speed, ``--length``
metres long, planned by ``planner.physics`` and then executed open-loop in MuJoCo
(``planner.execution``) with the same joint trajectory. For every object the final
displacement and rotation are compared; the worst object of a case is reported. Targets
(issue #12): displacement error within 10% of the push length, rotation within 5°.

Cases: central pushes (the paddle's face covers the object's face), pushes with only the paddle's
edge on the object (2 cm off its centre line), the paddle turned by 30° so that its corner leads,
a box pushing a second box (object–object contact), the wrist (links 6 and 7, not the paddle)
pushing a can and a box, and both contact-normal models of the
planner (``--normals footprint`` is the default physics; ``collision`` takes the collision library's
normals), and both collision libraries (``--backend coal``, the default; ``fcl`` with ``--normals
collision`` is the model before issue #12).

Usage: ``.venv/bin/python benchmarks/mujoco_model_check.py [--length 0.08] [--slowdown 2] [--normals footprint] [--backend coal]``
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

import planner  # noqa: E402
from planner import CollisionBackend, ContactNormals, MovableObject, ObjectGoal, PhysicsSettings, PlanResult, PlanState  # noqa: E402
from planner.execution import ExecutionSettings, Simulator, execute_plan  # noqa: E402
from planner.physics import Engine  # noqa: E402
from planner.planning.settings import settings_with  # noqa: E402
from planner.util import atomic_write_text  # noqa: E402

BOX, CAN = ("box", (0.08, 0.08, 0.15)), ("cylinder", (0.04, 0.15))


@dataclass(frozen=True)
class Case:
    """A push: objects ``(shape, size, (x, y))`` in a row, the paddle's centre ``offset`` m off the
    first object's centre line (+y), its face turned ``yaw`` rad from facing +x; ``reach``: how far
    the pushing link reaches ahead of the paddle's centre (m), when it is not the paddle."""

    label: str
    objects: tuple
    offset: float = 0.0
    yaw: float = 0.0
    reach: float | None = None


# The paddle's face is 14 cm wide: centred on an 8 cm box it covers the whole face (a stable push,
# no turning). Offsets of 9 cm leave only the paddle's edge on the object, 2 cm off its centre line.
CASES = [
    Case("box, central", ((*BOX, (0.50, 0.0)),)),
    Case("box, paddle edge 2 cm off", ((*BOX, (0.50, 0.0)),), offset=0.09),
    Case("box, paddle turned 30°", ((*BOX, (0.50, 0.0)),), offset=0.03, yaw=math.radians(30)),
    Case("cylinder, central", ((*CAN, (0.50, 0.0)),)),
    Case("cylinder, paddle edge 2 cm off", ((*CAN, (0.50, 0.0)),), offset=0.09),
    Case("box pushing a box", ((*BOX, (0.50, 0.0)), (*BOX, (0.585, 0.01)))),
    # The paddle 8.5 cm to the side: the wrist pushes (link 7's cylinder, r 4 cm, and link 6's
    # sphere, r 5 cm, beside the hand at the push height).
    Case("cylinder, pushed by the wrist", ((*CAN, (0.50, 0.0)),), offset=-0.085, reach=0.05),
    Case("box, pushed by the wrist", ((*BOX, (0.50, 0.0)),), offset=-0.085, reach=0.05),
]


def push_plan(case: Case, length: float, settings: PhysicsSettings) -> PlanResult:
    """A one-action plan: the paddle starts 1 cm behind the first object and pushes along +x."""
    base = planner.load_scene(ROOT / "tests" / "data" / "first_push.yaml")
    objects = tuple(MovableObject(name=f"pushed{i}", shape=shape, size=size, pose=(x, y, 0.0), mass=0.4, color="#2ca02c")
                    for i, (shape, size, (x, y)) in enumerate(case.objects))
    goal = ObjectGoal("pushed0", (0.75, 0.3), 0.02)
    scene = planner.Scene(name="push", robot=base.robot, table=base.table, objects=objects, goal=goal)
    first_shape, first_size, first_xy = case.objects[0]
    half = first_size[0] / 2 if first_shape == "box" else first_size[0]
    # The paddle's half thickness is 2 cm; turned, its leading corner reaches further forward.
    reach = 0.02 * math.cos(case.yaw) + 0.07 * math.sin(abs(case.yaw)) if case.reach is None else case.reach
    problem = planner.PlanningProblem(scene, planner.PlannerSettings(physics=settings))
    # The paddle starts 1 cm behind the object, farther back while any link overlaps an object there (turned, the
    # wrist reaches ahead of the paddle): a start in penetration is ejected by a simulator, not pushed.
    for gap in np.arange(0.01, 0.1, 0.005):
        start = np.array([first_xy[0] - half - reach - gap, first_xy[1] + case.offset])
        q0, ok = problem.propagator.place_paddle(np.asarray(base.robot.start), start,
                                                 (math.cos(case.yaw), math.sin(case.yaw)))
        if ok and problem.world.is_valid(q0, problem.start.poses, edge_margin=0.0):
            break
    else:
        raise RuntimeError(f"{case.label}: could not place the paddle behind the object with no link in it")
    robot = planner.RobotSpec(base.robot.model, None, base.robot.end_effector, base.robot.base, tuple(map(float, q0)))
    problem = planner.PlanningProblem(planner.Scene(name="push", robot=robot, table=base.table, objects=objects, goal=goal),
                                      planner.PlannerSettings(physics=settings))
    speed = 0.1
    action = planner.Action((speed, 0.0), 0.0, (length + gap) / speed, (0.0,) * len(q0))
    prop = problem.propagator.propagate(q0, problem.start.poses, action)
    states = [PlanState(0.0, q0, problem.start.poses, ())]
    for s in prop.steps:
        states.append(PlanState(states[-1].t + problem.propagator.dt, s.q, s.poses, s.contacts))
    return PlanResult(True, planner.StopReason.SOLVED, 0.0, "pc_rrt", 0, problem.scene, states,
                      settings=problem.settings)


ENGINES = ("mujoco", "drake_point", "drake_hydroelastic")


def _errors(a: np.ndarray, b: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Per object: the distance between the final positions of ``a`` and ``b`` (M, 3) over the push length, and
    the difference of their headings (degrees)."""
    disp = np.linalg.norm(a[:, :2] - b[:, :2], axis=1) / length
    rot = np.degrees(np.abs([planner.wrap_angle(float(x - y)) for x, y in zip(a[:, 2], b[:, 2])]))
    return disp, rot


def run_case(case: Case, length: float, settings: PhysicsSettings, slowdown: float,
             engines: tuple[str, ...]) -> dict:
    """The planner's and each engine's final object poses (M, 3) for one case, as lists."""
    plan = push_plan(case, length, settings)
    out = {"case": case.label, "start": plan.states[0].poses.tolist(), "planner": plan.states[-1].poses.tolist()}
    for engine in engines:
        run = execute_plan(plan, settings=ExecutionSettings(slowdown=slowdown, simulator=Simulator(engine)))
        out[engine] = run.final_poses.tolist()
    return out


def _motion(row: dict, key: str, i: int) -> str:
    s, p = np.asarray(row["start"]), np.asarray(row[key])
    return f"{100 * (p[i, 0] - s[i, 0]):6.2f} {100 * (p[i, 1] - s[i, 1]):6.2f} {math.degrees(p[i, 2]):7.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=0.08)
    parser.add_argument("--slowdown", type=float, default=2.0)
    parser.add_argument("--normals", choices=[c.value for c in ContactNormals], default=ContactNormals.FOOTPRINT.value)
    parser.add_argument("--backend", choices=[c.value for c in CollisionBackend], default=CollisionBackend.COAL.value)
    parser.add_argument("--engines", default="mujoco", help=f"comma-separated, of {', '.join(ENGINES)} (drake_*: the "
                        "extra 'drake')")
    parser.add_argument("--set", default="", help="physics settings of the planner, e.g. 'physics.edge_contact=line'")
    parser.add_argument("--cases", default="", help="only the cases whose label contains one of these (comma-separated)")
    parser.add_argument("--out", type=Path, help="write every case's final poses here (JSON)")
    args = parser.parse_args()
    engines = tuple(e.strip() for e in args.engines.split(",") if e.strip())
    unknown = [e for e in engines if e not in ENGINES]
    if unknown:
        parser.error(f"--engines: {unknown[0]!r} is not one of {', '.join(ENGINES)}")
    base = PhysicsSettings(contact_normals=ContactNormals(args.normals), collision_backend=CollisionBackend(args.backend),
                           engine=Engine.REFERENCE)
    settings = settings_with(planner.PlannerSettings(physics=base), args.set).physics if args.set else base
    print(describe())
    print(f"push length {args.length * 100:.0f} cm at {0.1 / args.slowdown * 100:.0f} cm/s in the simulators "
          f"(planner: 10 cm/s quasistatic, contact normals: {args.normals}, collision: {args.backend}"
          f"{', ' + args.set if args.set else ''}); objects 0.4 kg, mu table 0.4, mu paddle 0.3")
    print("final motion of the case's worse object: dx, dy (cm), heading (deg); errors: distance / push length, "
          "heading difference (deg)")
    rows, worst = [], {e: (0.0, 0.0) for e in engines}
    chosen = [c for c in CASES if not args.cases or any(k.strip() in c.label for k in args.cases.split(","))]
    for case in chosen:
        row = run_case(case, args.length, settings, args.slowdown, engines)
        rows.append(row)
        pred = np.asarray(row["planner"])
        errs = {e: _errors(np.asarray(row[e]), pred, args.length) for e in engines}
        first = errs[engines[0]] if engines else (np.zeros(len(pred)), np.zeros(len(pred)))
        i = int(np.argmax(first[0] + first[1] / 50.0))  # the worse object of the case
        print(f"{case.label:32s} planner {_motion(row, 'planner', i)}")
        for e in engines:
            d, r = errs[e]
            worst[e] = (max(worst[e][0], float(d.max())), max(worst[e][1], float(r.max())))
            print(f"{'':32s} {e:18s} {_motion(row, e, i)}   planner off by {100 * d[i]:5.1f}% {r[i]:6.2f}°")
        for a, b in zip(engines, engines[1:]):
            d, r = _errors(np.asarray(row[a]), np.asarray(row[b]), args.length)
            print(f"{'':32s} {a} against {b}: {100 * d[i]:5.1f}% {r[i]:6.2f}°")
    for e in engines:
        print(f"worst against {e}: displacement error {100 * worst[e][0]:.1f}% of the push (target 10%), "
              f"rotation {worst[e][1]:.1f}° (target 5°)")
    if args.out:
        atomic_write_text(args.out, json.dumps({"machine": describe(), "length": args.length, "set": args.set,
                                                       "slowdown": args.slowdown, "cases": rows}, indent=1))


if __name__ == "__main__":
    main()
