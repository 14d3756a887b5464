"""The workbench's state, held in one object and never read back from widgets.

:class:`WorkbenchState` says what the 3D view shows (:class:`Mode`), which plans there are and
which one the player shows at what time, and which background job runs (:class:`JobKind`). The
tab controllers change it through its methods, which keep it consistent; widgets only mirror it.
No viser here: the state can be tested on its own.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from planner import PlanResult

if TYPE_CHECKING:
    from .jobs import BackgroundJob

__all__ = ["JobKind", "Mode", "WorkbenchState"]


class Mode(enum.Enum):
    """What the 3D view shows."""

    EDITING = "editing"
    """The edited scene at its start state, with the gizmos to move things."""
    PAUSED = "paused"
    """A plan of the history at the player's time, standing still."""
    PLAYING = "playing"
    """A plan of the history, its time advancing."""


class JobKind(enum.Enum):
    """What a background job does; the value is the task the child process runs (:mod:`workbench.worker`)."""

    PLAN = "plan"
    SHORTCUT = "shortcut"
    EXECUTE = "execute"
    COMPARE = "compare"

    @property
    def label(self) -> str:
        """How the job is named to people ("a … is already running")."""
        return {JobKind.PLAN: "plan", JobKind.SHORTCUT: "shortcut", JobKind.EXECUTE: "MuJoCo execution",
                JobKind.COMPARE: "comparison"}[self]


@dataclass
class WorkbenchState:
    """Everything the workbench's behaviour depends on, apart from the edited scene (:class:`SceneEditor`).

    Attributes:
        mode: what the 3D view shows.
        history: the plans of the edited scene, oldest first; with two, the last is the shortcut
            of the one before it.
        showing: the index into ``history`` of the plan in the player (-1: none).
        time: the player's time in that plan (s); kept while editing, so coming back to the
            player resumes where it was.
        job: the last background job started (None before the first).
        job_kind: what ``job`` does.
        busy: whether ``job`` runs, until its final message has been handled.
        run: the last MuJoCo run, as a plan to scrub (``planner.execution.executed_plan``), or None.
        run_of: the plan of the history that ``run`` executed.
        showing_run: whether the player shows ``run`` rather than ``history[showing]``.
    """

    mode: Mode = Mode.EDITING
    history: list[PlanResult] = field(default_factory=list)
    showing: int = -1
    time: float = 0.0
    job: BackgroundJob | None = None
    job_kind: JobKind | None = None
    busy: bool = False
    run: PlanResult | None = None
    run_of: PlanResult | None = None
    showing_run: bool = False

    # ------------------------------------------------------------------ jobs
    def start_job(self, kind: JobKind, job: BackgroundJob) -> None:
        """Record a job about to start; refuse if one runs."""
        if self.busy:
            raise RuntimeError(f"a {self.job_kind.label if self.job_kind else 'job'} is already running")
        self.job, self.job_kind, self.busy = job, kind, True

    def finish_job(self) -> None:
        """The running job's final message has arrived."""
        self.busy = False

    # ------------------------------------------------------------------ plans
    @property
    def plan(self) -> PlanResult | None:
        """The plan the player shows (or would show, while editing): a plan of the history or the run; or None."""
        if self.showing_run and self.run is not None:
            return self.run
        return self.history[self.showing] if 0 <= self.showing < len(self.history) else None

    @property
    def planned(self) -> PlanResult | None:
        """The plan of the history the player shows, or the one the shown run executed."""
        if self.showing_run and self.run is not None:
            return self.run_of
        return self.history[self.showing] if 0 <= self.showing < len(self.history) else None

    def set_run(self, run: PlanResult, of: PlanResult) -> None:
        """A MuJoCo run of ``of`` (a plan of the history) is done: keep it and show it from time 0, paused."""
        if not any(p is of for p in self.history):
            raise ValueError("the executed plan is not in the history")
        self.run, self.run_of = run, of
        self.show_run(0.0)

    def show_run(self, time: float | None = None) -> None:
        """Show the last MuJoCo run in the player at ``time`` (default: the time it is at), paused if editing."""
        if self.run is None:
            raise IndexError("there is no MuJoCo run to show")
        self.showing_run = True
        if time is not None:
            self.time = float(time)
        if self.mode is Mode.EDITING:
            self.mode = Mode.PAUSED

    def _drop_stale_run(self) -> None:
        if self.run_of is not None and not any(p is self.run_of for p in self.history):
            self.run = self.run_of = None
            self.showing_run = False

    @property
    def in_player(self) -> bool:
        return self.mode is not Mode.EDITING

    def set_plans(self, plans: list[PlanResult]) -> None:
        """Replace the history (a new plan, an opened plan file); show its last plan from time 0, paused."""
        self.history = list(plans)
        self.showing = len(self.history) - 1
        self.time = 0.0
        self.mode = Mode.PAUSED if self.history else Mode.EDITING
        self.showing_run = False
        self._drop_stale_run()

    def add_shortcut(self, plan: PlanResult) -> None:
        """Add the shortcut of the last plan and show it from time 0."""
        self.history.append(plan)
        self.showing = len(self.history) - 1
        self.time = 0.0
        self.mode = Mode.PAUSED
        self.showing_run = False

    def undo_shortcut(self) -> bool:
        """Drop the last shortcut and show the plan before it (at the same time, clamped). Returns whether one was dropped."""
        if len(self.history) < 2:
            return False
        self.history.pop()
        self.showing = len(self.history) - 1
        self.mode = Mode.PAUSED
        self.showing_run = False
        self._drop_stale_run()
        return True

    def forget_plans(self) -> None:
        """No plans (a new scene): back to editing."""
        self.history = []
        self.showing = -1
        self.time = 0.0
        self.mode = Mode.EDITING
        self.run = self.run_of = None
        self.showing_run = False

    # ------------------------------------------------------------------ the player
    def show(self, index: int, time: float | None = None) -> None:
        """Show plan ``history[index]`` in the player at ``time`` (default: the time it is at), paused."""
        if not 0 <= index < len(self.history):
            raise IndexError(f"no plan {index} in a history of {len(self.history)}")
        self.showing = index
        self.showing_run = False
        if time is not None:
            self.time = float(time)
        if self.mode is Mode.EDITING:
            self.mode = Mode.PAUSED

    def edit(self) -> None:
        """Back to editing; the plans and the player's time are kept."""
        self.mode = Mode.EDITING

    def play(self, on: bool) -> None:
        """Start or stop advancing time (only with a plan to show)."""
        if self.plan is None:
            return
        self.mode = Mode.PLAYING if on else (Mode.PAUSED if self.in_player else Mode.EDITING)
