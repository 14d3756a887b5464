"""Every core for one plan: independent searches raced in worker processes, the winner chosen deterministically.

Worker ``w`` runs the planner with its own seed (worker 0 the plan's seed itself, so one worker is
the plain search; worker ``w > 0`` a seed drawn from ``SeedSequence([seed, w])``), in a spawned
process of its own, with the time left of the plan's budget. The parent collects their results:

* with an iteration budget, the solved search with the fewest iterations wins (ties: the lowest
  worker). A worker is stopped as soon as it has passed the iterations of the best solution so far,
  since it can no longer beat it; so the same seed and worker count give the same plan on any
  machine, however loaded;
* with a time budget alone, the first search that solves wins and the others are stopped (as with
  one worker, a time budget does not make a run reproducible).

Progress reports are those of worker 0 (its tree is the one drawn), with the iterations and
propagations of all workers summed. Cancelling stops every worker. Each worker is a
:class:`planner.util.ChildProcess`: it ends with its parent (SIGTERM, Ctrl-C or SIGKILL of the parent).

Workers are spawned (not forked: Pinocchio and coal hold native state), so a script that plans with
``workers > 1`` keeps its top-level code under ``if __name__ == "__main__":``, as with any
multiprocessing in Python (without it, the plan raises :class:`RearrangementError` with :data:`UNGUARDED`). A planner registered at run time travels to the workers with its
function, which must then be a module-level function (picklable by reference); one that is not runs
in the calling process alone.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import RearrangementError
from ..util import ChildProcess, ParentLink, stop_all, wait_any
from .registry import planner_info, planner_runner
from .types import Cancel, PlanResult, Progress

__all__ = ["UNGUARDED", "SearchMessage", "plan_in_parallel", "worker_seed"]

_POLL = 0.05  # s between the parent's looks at its workers and at cancel
_UNGUARDED_EXIT = 3  # a worker's exit code when the caller's script planned again while the worker imported it
UNGUARDED = ("planning with workers > 1 ran the script's top-level code again in each worker process: put it "
             "under `if __name__ == \"__main__\":`, or plan with workers=1")
"""The one-line error of a script that plans with several workers from its top level, unguarded."""

SearchMessage = tuple[str, Any]
"""What a worker sends: ("progress", Progress) now and then, then ("done", PlanResult) or ("error", text)."""


def worker_seed(seed: int | None, worker: int) -> int | None:
    """The seed of worker ``worker``: the plan's own for worker 0, else one drawn from (seed, worker)."""
    if worker == 0 or seed is None:
        return seed
    return int(np.random.SeedSequence([seed, worker]).generate_state(1, dtype=np.uint64)[0] >> 1)


def _search(link: ParentLink, w: int, job: dict) -> None:
    """Worker ``w``'s search in its child process; sends :data:`SearchMessage` s to the parent."""
    from .registry import planner_names, register
    from .run import plan

    info, run = job["registration"]
    if info.name not in planner_names():  # a planner registered at run time in the parent
        register(info, run)
    try:
        left = job["time_budget"] - (time.monotonic() - job["started"])
        result = plan(job["scene"], job["algorithm"], time_budget=max(left, 1e-3), max_iterations=job["max_iterations"],
                      seed=worker_seed(job["seed"], w), settings=job["settings"],
                      progress=lambda p: link.send(("progress", replace(p, new_q=None, new_goal_xy=None, new_parents=None)
                                                    if w else p)),
                      cancel=link.cancel)
        link.send(("done", result))
    except RearrangementError as exc:
        link.send(("error", str(exc)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        link.send(("error", f"worker {w} failed: {type(exc).__name__}: {exc}"))


class _Race:
    """The parent's view of the race: each worker's counts and result, the best solution so far, the first error."""

    def __init__(self, workers: int, max_iterations: int | None, progress: Callable[[Progress], None] | None,
                 started: float) -> None:
        self.workers, self.max_iterations, self.progress, self.started = workers, max_iterations, progress, started
        self.results: dict[int, PlanResult] = {}
        self.iterations = [0] * workers
        self.propagations = [0] * workers
        self.best: tuple[int, int] | None = None  # (iterations, worker) of the best solution so far
        self.error: str | None = None

    @property
    def over(self) -> bool:
        return len(self.results) == self.workers or self.error is not None

    def take(self, w: int, kind: str, value: Any) -> None:
        """Worker ``w``'s message."""
        if kind == "error":
            self.error = value
        elif kind == "progress":
            self.iterations[w], self.propagations[w] = value.iterations, value.propagations
            if w == 0 and self.progress is not None:
                elapsed = time.monotonic() - self.started
                total = sum(self.propagations)
                self.progress(replace(value, elapsed=elapsed, iterations=sum(self.iterations), propagations=total,
                                      propagations_per_second=total / max(elapsed, 1e-9)))
        else:
            self.results[w] = value
            self.iterations[w] = value.stats.iterations
            if value.success and (self.best is None or (value.stats.iterations, w) < self.best):
                self.best = (value.stats.iterations, w)

    def beaten(self) -> list[int]:
        """The running workers that can no longer win (all of them, once a search solved with a time budget alone)."""
        if self.best is None:
            return []
        return [i for i in range(self.workers) if i not in self.results
                and (self.max_iterations is None or self.iterations[i] > self.best[0])]


def plan_in_parallel(scene: Any, algorithm: str, workers: int, *, time_budget: float, max_iterations: int | None,
                     seed: int | None, settings: Any, progress: Callable[[Progress], None] | None = None,
                     cancel: Cancel | None = None) -> PlanResult:
    """Race ``workers`` searches of ``algorithm`` on ``scene`` (see the module docstring); return the winner's plan.

    Its statistics' planner entries gain ``workers`` and ``winner`` (the winning worker's index).
    """
    if getattr(mp.current_process(), "_inheriting", False):
        # This is a worker importing the caller's script as its ``__main__`` (spawn does), and the
        # script's top level planned again: end quietly, and the parent says why in one line.
        os._exit(_UNGUARDED_EXIT)
    started = time.monotonic()
    job = {"registration": (planner_info(algorithm), planner_runner(algorithm)), "scene": scene,
           "algorithm": algorithm, "time_budget": float(time_budget), "max_iterations": max_iterations,
           "seed": seed, "settings": settings, "started": started}
    children: list[ChildProcess[SearchMessage]] = [ChildProcess(_search, w, job) for w in range(workers)]
    race = _Race(workers, max_iterations, progress, started)
    try:
        for child in children:
            child.start()
        while not race.over:
            if cancel is not None and cancel.is_set():
                for child in children:
                    child.cancel()
            for child in wait_any([c for w, c in enumerate(children) if w not in race.results], _POLL):
                w = children.index(child)
                try:
                    race.take(w, *child.recv())
                except EOFError:
                    race.error = (UNGUARDED if child.exitcode == _UNGUARDED_EXIT else
                                  f"worker {w} ended without a result (exit code {child.exitcode})")
                if race.over:
                    break
                for i in race.beaten():
                    children[i].cancel()  # it cannot win any more
    finally:
        stop_all(children, grace=5.0)
    if race.error is not None:
        raise RearrangementError(race.error)
    winner = race.best[1] if race.best is not None else 0
    chosen = race.results[winner]
    stats = replace(chosen.stats, planner={**chosen.stats.planner, "workers": workers, "winner": winner})
    return replace(chosen, stats=stats, plan_time=time.monotonic() - started)
