"""Scrubbing a plan, as plain Python (no viser): frames, contact highlights, timeline, statistics.

:class:`Playback` turns a :class:`planner.PlanResult` into what the player shows at each time:
the arm configuration, the object poses, the links in contact and the objects they touch, and the
contact intervals the timeline (:mod:`.timeline`) draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner import ContactInterval, ObjectGoal, PlanResult, Robot, contact_intervals, plan_summary

from .timeline import merge_gaps

__all__ = ["Frame", "Playback"]


@dataclass(frozen=True)
class Frame:
    """What the scene shows at one plan state."""

    index: int
    t: float
    q: np.ndarray
    poses: np.ndarray
    links: frozenset[str]
    objects: frozenset[str]


class Playback:
    """The states of one plan, indexed by time; ``robot`` is the plan's arm (its links, its path lengths)."""

    def __init__(self, plan: PlanResult, robot: Robot) -> None:
        if not plan.states:
            raise ValueError("a plan with no states cannot be played")
        self.plan = plan
        self.link_names = tuple(robot.link_names)
        self.times = np.array([s.t for s in plan.states], dtype=float)
        self.Q = np.array([s.q for s in plan.states], dtype=float)
        self.P = np.array([s.poses for s in plan.states], dtype=float).reshape(len(plan.states), -1, 3)
        objects = set(plan.scene.object_names)
        links = set(self.link_names)
        self._links = [frozenset(n for c in s.contacts for n in c if n in links) for s in plan.states]
        self._objects = [frozenset(n for c in s.contacts for n in c if n in objects) for s in plan.states]
        self.is_run = plan.stats.run is not None
        """Whether the plan is a MuJoCo run (``planner.execution.executed_plan``): its flickering contacts are merged
        on the timeline (:func:`~workbench.timeline.merge_gaps`)."""
        raw = contact_intervals(plan.states)
        self.intervals: list[ContactInterval] = merge_gaps(raw) if self.is_run else raw
        self.summary = plan_summary(robot, plan.states)
        goal = plan.scene.goal
        self.goal_object: str | None = goal.object if isinstance(goal, ObjectGoal) else None
        self.colors: dict[str, str] = {o.name: o.color for o in plan.scene.objects}   # object name -> "#rrggbb"

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def __len__(self) -> int:
        return len(self.times)

    def index_at(self, t: float) -> int:
        """The index of the last state at or before time ``t`` (clamped to the plan)."""
        return int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 1))

    def frame(self, index: int) -> Frame:
        i = int(np.clip(index, 0, len(self.times) - 1))
        return Frame(i, float(self.times[i]), self.Q[i], self.P[i], self._links[i], self._objects[i])

    def object_paths(self) -> np.ndarray:
        """(M, N, 2) the objects' positions on the table over the plan."""
        return np.transpose(self.P[:, :, :2], (1, 0, 2)).copy()

    def pushing_links(self) -> list[str]:
        """The arm's links that touch an object in the plan, in the arm's order (an object pushing another is no link)."""
        touching = set(self.summary["contact_links"])
        return [n for n in self.link_names if n in touching]

    def stat_rows(self) -> list[tuple[str, str]]:
        """The plan's statistics as (name, value) rows: the Player's table and the HTML recording's."""
        s = self.summary
        rows = [("duration", f"{s['duration']:.1f} s"), ("steps", str(s["steps"])),
                ("manipulator path (joints)", f"{s['path_length_joint']:.2f} rad"),
                ("manipulator path (hand)", f"{s['path_length_hand']:.2f} m"),
                ("object displacement", f"{s['object_displacement']:.3f} m"),
                ("segments", f"{s['transit_segments']} transit · {s['transfer_segments']} transfer"),
                ("links that push", ", ".join(self.pushing_links()) or "none")]
        rb = self.plan.stats.robustness
        if rb is not None:  # estimated when it was planned (rearrange plan --robustness N)
            rows.append(("robustness", f"{rb.estimate:.0%} [95% {rb.low:.0%}–{rb.high:.0%}] of {rb.samples} perturbed "
                                       f"replays ({rb.perturbation})"))
        return rows
