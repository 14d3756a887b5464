"""Scrubbing a plan, as plain Python (no viser): frames, contact highlights, timeline, statistics.

:class:`Playback` turns a :class:`planner.PlanResult` into what the player shows at each time:
the arm configuration, the object poses, the links in contact and the objects they touch; and
the contact timeline (the paper's Fig. 2, top) as uPlot series.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner import ContactInterval, PlanResult, Robot, contact_intervals, plan_summary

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
        self.intervals: list[ContactInterval] = contact_intervals(plan.states)
        self.summary = plan_summary(robot, plan.states)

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

    def timeline_rows(self) -> list[str]:
        """The links that touch something during the plan, in the arm's order (timeline rows 1, 2, …)."""
        return [n for n in self.link_names if any(c.a == n for c in self.intervals)]

    def timeline(self, current: float, colors: dict[str, str]) -> tuple[tuple[np.ndarray, ...], list[dict]]:
        """uPlot data and series: one row per link that ever touches something, coloured by the object.

        Row ``k`` (y = k + 1) is drawn where link ``k`` touches the object of the series; the
        last series is the "now" line along the top up to ``current``.
        """
        rows = self.timeline_rows()
        pairs = sorted({(c.a, c.b) for c in self.intervals if c.a in rows}, key=lambda p: (rows.index(p[0]), p[1]))
        data: list[np.ndarray] = [self.times]
        series: list[dict] = [{"label": "t (s)"}]
        for link, obj in pairs:
            y = np.full(len(self.times), np.nan)
            for c in self.intervals:
                if c.a == link and c.b == obj:
                    y[c.start:c.end + 1] = rows.index(link) + 1
            data.append(y)
            series.append({"label": f"{link}–{obj}", "stroke": colors.get(obj, "#444444"), "width": 6,
                           "points": {"show": False}, "spanGaps": False})
        now = np.where(self.times <= current, len(rows) + 1, np.nan)
        data.append(now)
        series.append({"label": "now", "stroke": "#000000", "width": 2, "points": {"show": False}})
        return tuple(data), series
