"""One run of a planner: its budget, clock, cancel and progress reports, and the result it returns.

Every planner (and the shortcutter) runs inside a :class:`Run`; the planners' :class:`Search`
adds the counters every planner reports and assembles the :class:`~.types.PlanResult`. So the
budget check, cancelling, progress reports and result assembly are written once:

.. code-block:: python

    def my_planner(problem: PlanningProblem, search: Search) -> PlanResult:
        while (reason := search.interrupted() or search.exhausted()) is None:
            search.iterations += 1
            ...                                   # grow a tree with search.rng
        return search.finish(reason=reason)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import RearrangementError
from .problem import PlanningProblem
from .settings import DEFAULT_TIME_BUDGET
from .types import Cancel, PlanAction, PlanResult, PlanState, PlanStats, Progress, SearchTree, StopReason

__all__ = ["Budget", "Run", "Search"]


@dataclass(frozen=True)
class Budget:
    """How long a run may take: ``seconds`` of wall-clock time, and at most ``iterations`` (None: no limit).

    An iteration budget makes a run reproducible: the same seed gives the same result on the
    same machine, however loaded it is.
    """

    seconds: float = DEFAULT_TIME_BUDGET
    iterations: int | None = None

    def __post_init__(self) -> None:
        from .arguments import seconds_argument, whole_number_argument

        seconds_argument(self.seconds, "Budget.seconds")      # TypeError for a string, a bool, None
        if not self.seconds > 0:
            raise RearrangementError(f"Budget.seconds: the time budget must be positive, got {self.seconds!r}")
        whole_number_argument(self.iterations, "Budget.iterations", optional=True)
        if self.iterations is not None and self.iterations <= 0:
            raise RearrangementError(f"Budget.iterations: the iteration budget must be positive, got {self.iterations!r}")


class Run:
    """A budgeted, cancellable piece of work that reports progress every ``interval`` seconds.

    ``iterations`` is the work's own count (extensions, shortcut attempts); the caller raises it.
    """

    def __init__(self, budget: Budget, *, progress: Callable[[object], None] | None = None, cancel: Cancel | None = None,
                 interval: float = 0.4, started: float | None = None) -> None:
        self.budget = budget
        self.progress, self.cancel, self.interval = progress, cancel, float(interval)
        self.started = time.perf_counter() if started is None else started
        self.iterations = 0
        self._last_report = self.started

    def elapsed(self) -> float:
        """Seconds since the run started."""
        return time.perf_counter() - self.started

    def interrupted(self, report: Callable[[float], object] | None = None) -> StopReason | None:
        """Report progress if one is due (``report(elapsed)`` makes the record), then check cancel and the clock."""
        now = time.perf_counter()
        if self.progress is not None and report is not None and now - self._last_report >= self.interval:
            self.progress(report(now - self.started))
            self._last_report = now
        if self.cancel is not None and self.cancel.is_set():
            return StopReason.CANCELLED
        if now - self.started >= self.budget.seconds:
            return StopReason.TIME_BUDGET
        return None

    def exhausted(self) -> StopReason | None:
        """:attr:`StopReason.ITERATION_BUDGET` once ``iterations`` reached the iteration budget."""
        if self.budget.iterations is not None and self.iterations >= self.budget.iterations:
            return StopReason.ITERATION_BUDGET
        return None


class Search(Run):
    """A planner's run on a problem: the random generator, the counters, and the result.

    Attributes:
        rng: the run's random generator (seeded from ``seed``); planners draw from it alone.
        iterations, propagations, physics_steps, tree_size: the counters every planner reports.
        best_goal_distance: the closest any tree node came to the goal region (m).
        new_nodes: set by a planner that streams its tree: returns the nodes added since it was
            last called, ``(Q (N, nq), P (N, M, 3), parents (N,) or None)`` in the search scene
            (parents: tree indices, counted from the first node streamed; -1 for the root).
    """

    def __init__(self, problem: PlanningProblem, algorithm: str, seed: int | None, budget: Budget, *,
                 progress: Callable[[Progress], None] | None = None, cancel: Cancel | None = None,
                 started: float | None = None) -> None:
        super().__init__(budget, progress=progress, cancel=cancel, interval=problem.settings.progress_interval,
                         started=started)
        self.problem, self.algorithm, self.seed = problem, algorithm, seed
        self.rng = np.random.default_rng(seed)
        self.propagations = self.physics_steps = self.tree_size = 0
        self.sample_failures = 0
        start = problem.start
        self.best_goal_distance = problem.goal_distance(start.q, start.poses)
        self.new_nodes: Callable[[], tuple[np.ndarray, np.ndarray, np.ndarray | None]] | None = None

    def _record(self, elapsed: float) -> Progress:
        new_q = new_goal_xy = new_parents = None
        if self.new_nodes is not None:
            Q, P, new_parents = self.new_nodes()
            new_q, new_goal_xy = Q, self.problem.goal_xy(P)
        return Progress(elapsed, self.iterations, self.tree_size, self.propagations,
                        self.propagations / max(elapsed, 1e-9), self.best_goal_distance, new_q, new_goal_xy,
                        new_parents)

    def interrupted(self, report: Callable[[float], object] | None = None) -> StopReason | None:
        """Report this search's :class:`~.types.Progress` when due, then check cancel and the clock."""
        return super().interrupted(self._record if report is None else report)

    def finish(self, *, reason: StopReason, states: list[PlanState] | None = None, actions: list[PlanAction] | None = None,
               tree: SearchTree | None = None, detail: str = "", **planner_stats: object) -> PlanResult:
        """The result: success when ``reason`` is SOLVED; states in the search scene are given the scene's objects.

        ``planner_stats`` are the planner's own statistics (``PlanStats.planner``). A planner that streams its
        tree reports once more here, so that the nodes grown since the last report reach its listener too.
        """
        problem = self.problem
        plan_time = time.perf_counter() - self.started
        if self.progress is not None and self.new_nodes is not None:
            self.progress(self._record(plan_time))
        states = [] if states is None else states
        if problem.search_scene is not problem.scene:
            states = [PlanState(s.t, s.q, problem.to_scene(s.poses), s.contacts) for s in states]
        metrics = problem.path_metrics(states)
        stats = PlanStats(self.iterations, self.tree_size, self.propagations,
                          self.physics_steps, metrics.path_length_joint, metrics.path_length_hand,
                          metrics.object_displacement, self.sample_failures, dict(planner_stats))
        return PlanResult(reason == StopReason.SOLVED, reason, plan_time, self.algorithm, self.seed, problem.scene,
                          states, list(actions or []), stats, tree, detail, problem.settings)
