"""What happens along a plan: path lengths, contact intervals per link (the paper's Fig. 2, top),
transit and transfer segments, and a summary.

All functions take the plan's states (one per physics step) as :class:`~.types.PlanState`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..scene import Robot
from ..util import StrEnum
from .types import PlanState

__all__ = ["PathMetrics", "path_metrics", "ContactInterval", "Segment", "SegmentKind", "contact_intervals",
           "plan_summary", "segments"]


@dataclass(frozen=True)
class PathMetrics:
    """The paper's path measures (Fig. 8): the manipulator's path in joint space (rad) and at the
    end effector (m), and the total distance the objects' positions travelled (m)."""

    path_length_joint: float = 0.0
    path_length_hand: float = 0.0
    object_displacement: float = 0.0


def path_metrics(robot: Robot, states: Sequence[PlanState]) -> PathMetrics:
    """Return the path measures of ``states``; ``robot`` gives the end effector's positions (forward kinematics)."""
    if len(states) < 2:
        return PathMetrics()
    Q = np.array([s.q for s in states])
    P = np.array([s.poses for s in states])
    hand = np.array([robot.frame_pose(robot.end_effector, q)[:3, 3] for q in Q])
    return PathMetrics(
        path_length_joint=float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum()),
        path_length_hand=float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum()),
        object_displacement=float(np.linalg.norm(np.diff(P[:, :, :2], axis=0), axis=2).sum()) if P.size else 0.0,
    )


class SegmentKind(StrEnum):
    """A segment in which no object moves (``transit``) or some object moves (``transfer``)."""

    TRANSIT = "transit"
    TRANSFER = "transfer"


@dataclass(frozen=True)
class ContactInterval:
    """``a`` touches ``b`` (a link and an object, or two objects) over states ``start..end`` (inclusive)."""

    a: str
    b: str
    start: int
    end: int
    t_start: float
    t_end: float


@dataclass(frozen=True)
class Segment:
    """A maximal run of steps in which objects move (``transfer``) or all stay still (``transit``)."""

    kind: SegmentKind
    start: int
    end: int
    t_start: float
    t_end: float


def contact_intervals(states: Sequence[PlanState]) -> list[ContactInterval]:
    """Return the maximal runs of consecutive states in which each contact pair persists, by start."""
    open_: dict[tuple[str, str], int] = {}
    out: list[ContactInterval] = []
    for i, s in enumerate(states):
        now = {tuple(c) for c in s.contacts}
        for pair in [p for p in open_ if p not in now]:
            begin = open_.pop(pair)
            out.append(ContactInterval(pair[0], pair[1], begin, i - 1, states[begin].t, states[i - 1].t))
        for pair in now:
            open_.setdefault(pair, i)  # type: ignore[arg-type]
    last = len(states) - 1
    for pair, begin in open_.items():
        out.append(ContactInterval(pair[0], pair[1], begin, last, states[begin].t, states[last].t))
    return sorted(out, key=lambda c: (c.start, c.a, c.b))


def _moving(states: Sequence[PlanState], tolerance: float) -> np.ndarray:
    """(N-1,) whether any object moves during step i → i+1."""
    if len(states) < 2 or np.asarray(states[0].poses).size == 0:
        return np.zeros(max(len(states) - 1, 0), dtype=bool)
    P = np.array([s.poses for s in states])
    return np.abs(np.diff(P, axis=0)).max(axis=(1, 2)) > tolerance


def segments(states: Sequence[PlanState], tolerance: float = 1e-9) -> list[Segment]:
    """Return the plan split into transit (no object moves) and transfer (some object moves) segments."""
    moving = _moving(states, tolerance)
    out: list[Segment] = []
    begin = 0
    for i in range(1, len(moving) + 1):
        if i == len(moving) or moving[i] != moving[begin]:
            kind = SegmentKind.TRANSFER if moving[begin] else SegmentKind.TRANSIT
            out.append(Segment(kind, begin, i, states[begin].t, states[i].t))
            begin = i
    return out


def plan_summary(robot: Robot, states: Sequence[PlanState]) -> dict:
    """Duration (s), steps, manipulator path lengths, object displacement, the transit/transfer split, the links that push."""
    segs = segments(states)
    summary = {"duration": float(states[-1].t - states[0].t) if states else 0.0, "steps": max(len(states) - 1, 0)}
    summary.update(vars(path_metrics(robot, states)))
    summary["transit_segments"] = sum(s.kind == SegmentKind.TRANSIT for s in segs)
    summary["transfer_segments"] = sum(s.kind == SegmentKind.TRANSFER for s in segs)
    summary["transfer_time"] = float(sum(s.t_end - s.t_start for s in segs if s.kind == SegmentKind.TRANSFER))
    summary["contact_links"] = sorted({c.a for c in contact_intervals(states)})
    return summary
