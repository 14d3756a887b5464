"""The ``rearrange`` command line.

Subcommands:

* ``rearrange check SCENE``: validate a scene file and summarise it (robot, joints, objects,
  goal, and whether the start state is valid and, if not, which pair collides).

Exit codes: 0 success, 1 a negative answer (later subcommands: not solved), 2 bad input.
A user's mistake prints one line, ``error: FILE: FIELD: what is wrong``, and no traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import RearrangementError
from .scene import ObjectGoal, Scene, load_scene

__all__ = ["main"]

EXIT_OK, EXIT_NO, EXIT_BAD_INPUT = 0, 1, 2


def _fmt(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"


def summarise(scene: Scene) -> tuple[list[str], str | None]:
    """Return the summary lines of a scene and, if its start state is invalid, the reason."""
    from .collision import CollisionWorld  # imported here: building FCL geometry is the slow part

    world = CollisionWorld(scene)
    robot = world.robot
    q0 = np.asarray(scene.robot.start)
    poses = scene.start_poses()
    name = scene.robot.model or str(scene.robot.urdf)
    joints = ", ".join(robot.joint_names)
    lines = [
        f"scene      {scene.source or scene.name} ({scene.name})",
        f"robot      {name}: {robot.nq} joints ({joints}), end effector {scene.robot.end_effector!r}, "
        f"base {_fmt(scene.robot.base)}",
        f"table      {scene.table.size[0]:g} x {scene.table.size[1]:g} m centred at {_fmt(scene.table.position)}, "
        f"top at z = {scene.table.height:g} m; push plane at z = {scene.push_plane_z:g} m",
    ]
    if scene.objects:
        lines.append(f"objects    {len(scene.objects)}: " + ", ".join(f"{o.name} ({o.shape})" for o in scene.objects))
    else:
        lines.append("objects    none")
    lines.append("obstacles  " + (", ".join(f"{o.name} ({o.shape})" for o in scene.obstacles) or "none"))
    if isinstance(scene.goal, ObjectGoal):
        g = scene.goal
        lines.append(f"goal       {g.object!r} within {g.radius:g} m of {_fmt(g.position)}")
    else:
        lines.append(f"goal       arm within {scene.goal.tolerance:g} of {_fmt(scene.goal.configuration)}")
    ee = robot.frame_pose(robot.end_effector, q0)[:3, 3]
    lines.append(f"hand       {scene.robot.end_effector!r} at {_fmt(ee)}, "
                 f"{(ee[2] - scene.push_plane_z) * 1000:+.1f} mm from the push plane")
    violations = world.violations(q0, poses)
    touching = sorted({(c.a, c.b) for c in world.contacts(q0, poses) if c.kind != "link-table" or c.depth > 0})
    if violations:
        tol = world.settings.penetration_tolerance
        lines.append("start      INVALID: " + "; ".join(v.describe(tol) for v in violations))
        return lines, violations[0].describe(tol)
    lines.append("start      valid" + (f" (touching: {', '.join(f'{a}-{b}' for a, b in touching)})" if touching else ""))
    return lines, None


def _cmd_check(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene)
    lines, problem = summarise(scene)
    print("\n".join(lines))
    if problem is not None:
        print(f"error: {args.scene}: robot.start: the start state is invalid: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``rearrange`` command."""
    parser = argparse.ArgumentParser(
        prog="rearrange",
        description="Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    check = sub.add_parser("check", help="validate a scene file and summarise it",
                           description="Validate a scene file and print a short summary. "
                                       "Exit 0 when the scene and its start state are valid, 2 otherwise.")
    check.add_argument("scene", type=Path, metavar="SCENE", help="a scene file (YAML, rearrangement-scene/1)")
    check.set_defaults(run=_cmd_check)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except RearrangementError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
