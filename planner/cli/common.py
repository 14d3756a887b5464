"""What the ``rearrange`` subcommands share: exit codes, argument types, the progress line, scene summaries."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..collision import ContactKind
from ..scene import PRESSURES, ObjectGoal, Scene

__all__ = ["EXIT_BAD_INPUT", "EXIT_NO", "EXIT_OK", "OWN_PRESSURE", "ProgressLine", "count", "default_out",
           "describe_scene", "positive_seconds", "pressures_of"]

EXIT_OK, EXIT_NO, EXIT_BAD_INPUT = 0, 1, 2
"""Exit codes: success, a negative answer (not solved, not confirmed, a trial missed), bad input."""


def _fmt(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"


def describe_scene(scene: Scene) -> tuple[list[str], str | None]:
    """Return the summary lines of a scene and, if the planner would refuse its start, the reason.

    The start is judged by the very checks :func:`planner.plan` runs
    (:meth:`~planner.planning.problem.PlanningProblem.check_start`): collisions, the hand on the
    push plane, the goal within reach.
    """
    from ..errors import InvalidStateError
    from ..planning.problem import PlanningProblem  # imported here: building FCL geometry is the slow part

    problem = PlanningProblem(scene)
    world, robot = problem.world, problem.robot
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
    touching = sorted({(c.a, c.b) for c in world.contacts(q0, poses) if c.kind != ContactKind.LINK_TABLE or c.depth > 0})
    if violations:
        tol = world.settings.penetration_tolerance
        lines.append("start      INVALID: " + "; ".join(v.describe(tol) for v in violations))
    try:
        problem.check_start()
    except InvalidStateError as exc:
        if not violations:
            lines.append(f"start      INVALID: {exc}")
        return lines, str(exc)
    lines.append("start      valid" + (f" (touching: {', '.join(f'{a}-{b}' for a, b in touching)})" if touching else ""))
    return lines, None


class ProgressLine:
    """A live one-line progress report on a terminal (stderr); silent when not a terminal."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.width = 0

    def __call__(self, report: object) -> None:
        if not self.enabled:
            return
        text = str(report)  # Progress and ShortcutProgress say themselves in one short line
        sys.stderr.write("\r" + text.ljust(self.width))
        sys.stderr.flush()
        self.width = len(text)

    def done(self) -> None:
        if self.enabled and self.width:
            sys.stderr.write("\r" + " " * self.width + "\r")
            sys.stderr.flush()


def count(text: str) -> int:
    """An argument type: a positive whole number."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"needs a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"needs a positive whole number, got {text!r}")
    return value


def positive_seconds(text: str) -> float:
    """An argument type: a positive number of seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"needs a number of seconds, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"needs a positive number of seconds, got {text!r}")
    return value


def default_out(path: Path, suffix: str) -> Path:
    """``path`` with its suffix replaced by ``suffix`` (``scene.yaml`` → ``scene.plan.json``)."""
    return path.with_name(path.stem + suffix)


OWN_PRESSURE = ("robustness replays keep each object's own support pressure (default: each replay draws every "
                 "object's from uniform, rim and corners, the model uncertainty that best predicted MuJoCo)")


def pressures_of(args: argparse.Namespace) -> tuple[str, ...]:
    """The support pressure models robustness replays draw from: none (each object's own) with ``--own-pressure``."""
    return () if args.own_pressure else PRESSURES
