"""Every core for one plan: independent searches raced in worker processes, the winner chosen deterministically.

Worker ``w`` runs the planner with its own seed (worker 0 the plan's seed itself, so one worker is
the plain search; worker ``w > 0`` a seed drawn from ``SeedSequence([seed, w])``), in a spawned
process of its own. Each worker builds its own planning problem first; once every worker has, the
parent tells them all to go, and the plan's budget starts then, for all of them alike: starting
processes and building problems spend none of it, and ``plan_time`` is the race's search time. The
parent collects their results:

* with an iteration budget, the solved search with the fewest iterations wins (ties: the lowest
  worker). A worker is stopped as soon as it has passed the iterations of the best solution so far,
  since it can no longer beat it; so the same seed and worker count give the same plan on any
  machine, however loaded;
* with a time budget alone, the first search that solves wins and the others are stopped (as with
  one worker, a time budget does not make a run reproducible).

Progress reports are those of worker 0 (its tree is the one streamed), with the iterations and
propagations of all workers summed; the plan returned carries the winner's own tree. Cancelling
stops every worker. Each worker is a :class:`planner.util.ChildProcess`: it ends with its parent
(SIGTERM, Ctrl-C or SIGKILL of the parent).

A process that will plan later can start its workers ahead (:func:`prepare_workers`, as the
workbench's job process does while it waits for its job): they import the planner and load the
compiled engine (:func:`warm_up`) meanwhile, and the next race takes them.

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

__all__ = ["UNGUARDED", "SearchMessage", "plan_in_parallel", "prepare_workers", "warm_up", "worker_seed",
           "workers_warm"]

_POLL = 0.05  # s between the parent's looks at its workers and at cancel
_UNGUARDED_EXIT = 3  # a worker's exit code when the caller's script planned again while the worker imported it
UNGUARDED = ("planning with workers > 1 ran the script's top-level code again in each worker process: put it "
             "under `if __name__ == \"__main__\":`, or plan with workers=1")
"""The one-line error of a script that plans with several workers from its top level, unguarded."""

SearchMessage = tuple[str, Any]
"""What a worker sends: ("warm", None) once started, ("ready", None) once its problem is built, then ("progress",
Progress) now and then and ("done", PlanResult) or ("error", text). The parent sends it ``(w, job)`` (or None: not
needed), then "go"."""

_POOL: list[ChildProcess[SearchMessage]] = []
"""Workers started ahead by :func:`prepare_workers`, waiting for the next race's job (this process's own)."""
_WARM: set[int] = set()
"""The process ids of those of :data:`_POOL` that have said they are warm."""


def worker_seed(seed: int | None, worker: int) -> int | None:
    """The seed of worker ``worker``: the plan's own for worker 0, else one drawn from (seed, worker)."""
    if worker == 0 or seed is None:
        return seed
    return int(np.random.SeedSequence([seed, worker]).generate_state(1, dtype=np.uint64)[0] >> 1)


def warm_up(reference: bool = False) -> None:
    """Load the compiled engine's library now (building it on a machine's first use, about 10 s), so that no
    plan's first step pays for it; with ``reference``, also compile (or load from numba's cache) the reference
    physics' kernels, which a plan on the reference engine alone uses. A library that cannot be built is left
    for the plan that needs it to report."""
    from ..engine.native import NativeUnavailable, library

    try:
        library()
    except NativeUnavailable:
        pass
    if reference:
        from ..physics.compiled import warm_up as compile_kernels

        compile_kernels()


def _search(link: ParentLink) -> None:
    """A worker's life in its child process: warm up, take one race's job, build the problem, search once told to go."""
    warm_up()
    link.send(("warm", None))
    try:
        task = link.recv()
    except EOFError:
        return
    if task is None:   # started ahead, and not needed
        return
    w, job = task
    from .registry import planner_names, register
    from .run import _problem, plan

    info, run = job["registration"]
    if info.name not in planner_names():  # a planner registered at run time in the parent
        register(info, run)
    try:
        problem = _problem(job["scene"], job["algorithm"], job["settings"])
        link.send(("ready", None))
        if link.recv() != "go":
            return
        result = plan(problem, job["algorithm"], time_budget=job["time_budget"], max_iterations=job["max_iterations"],
                      seed=worker_seed(job["seed"], w),
                      progress=lambda p: link.send(("progress", replace(p, new_q=None, new_goal_xy=None, new_parents=None)
                                                    if w else p)),
                      cancel=link.cancel)
        link.send(("done", result))
    except EOFError:   # the parent is gone or gave up on the race
        return
    except RearrangementError as exc:
        link.send(("error", str(exc)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        link.send(("error", f"worker {w} failed: {type(exc).__name__}: {exc}"))


def prepare_workers(count: int) -> None:
    """Start ``count`` workers now (beside any started before), to warm up while this process waits: the next
    race takes them instead of starting its own. Those a race does not need are told to end."""
    _POOL.extend(ChildProcess(_search).start() for _ in range(count))


def workers_warm(timeout: float) -> bool:
    """Wait up to ``timeout`` seconds until every worker :func:`prepare_workers` started is warm; return whether
    all are (one that ended meanwhile is dropped)."""
    deadline = time.monotonic() + timeout
    waiting = [c for c in _POOL if c.pid not in _WARM]
    while waiting and (left := deadline - time.monotonic()) > 0:
        for child in wait_any(waiting, left):
            try:
                child.recv()   # its first message: ("warm", None)
                _WARM.add(child.pid)  # type: ignore[arg-type]
            except EOFError:
                _POOL.remove(child)
            waiting.remove(child)
    return not waiting


def _workers(count: int) -> list[ChildProcess[SearchMessage]]:
    """``count`` workers for a race: those started ahead first (the rest of them told to end), then new ones."""
    taken: list[ChildProcess[SearchMessage]] = []
    while _POOL:
        child = _POOL.pop(0)
        if len(taken) < count and child.alive:
            taken.append(child)
        else:
            _post(child, None)
    return taken + [ChildProcess(_search).start() for _ in range(count - len(taken))]


def _post(child: ChildProcess, message: object) -> bool:
    """Send ``message`` to a worker; False if it has ended."""
    try:
        child.send(message)
        return True
    except OSError:
        return False


class _Race:
    """The parent's view of the race: each worker's counts and result, the best solution so far, the first error."""

    def __init__(self, workers: int, max_iterations: int | None, progress: Callable[[Progress], None] | None) -> None:
        self.workers, self.max_iterations, self.progress = workers, max_iterations, progress
        self.started = 0.0   # when the workers were told to go: the budget's clock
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
    job = {"registration": (planner_info(algorithm), planner_runner(algorithm)), "scene": scene,
           "algorithm": algorithm, "time_budget": float(time_budget), "max_iterations": max_iterations,
           "seed": seed, "settings": settings}
    children = _workers(workers)
    race = _Race(workers, max_iterations, progress)
    ended = 0.0
    try:
        for w, child in enumerate(children):
            if not _post(child, (w, job)):
                race.error = _ended(w, child)
                break
        ready: set[int] = set()
        while race.error is None and len(ready) < workers:   # each worker builds its problem: not the budget's time
            if cancel is not None and cancel.is_set():
                for child in children:
                    child.cancel()
            for child in wait_any([c for w, c in enumerate(children) if w not in ready], _POLL):
                w = children.index(child)
                try:
                    kind, value = child.recv()
                except EOFError:
                    race.error = _ended(w, child)
                    break
                if kind == "ready":
                    ready.add(w)
                elif kind == "error":
                    race.error = value
                    break
        if race.error is None:
            race.started = time.monotonic()
            for w, child in enumerate(children):
                if not _post(child, "go"):
                    race.error = _ended(w, child)
        while not race.over:
            if cancel is not None and cancel.is_set():
                for child in children:
                    child.cancel()
            for child in wait_any([c for w, c in enumerate(children) if w not in race.results], _POLL):
                w = children.index(child)
                try:
                    race.take(w, *child.recv())
                except EOFError:
                    race.error = _ended(w, child)
                if race.over:
                    break
                for i in race.beaten():
                    children[i].cancel()  # it cannot win any more
        ended = time.monotonic()
    finally:
        stop_all(children, grace=5.0)
    if race.error is not None:
        raise RearrangementError(race.error)
    winner = race.best[1] if race.best is not None else 0
    chosen = race.results[winner]
    stats = replace(chosen.stats, planner={**chosen.stats.planner, "workers": workers, "winner": winner})
    return replace(chosen, stats=stats, plan_time=ended - race.started)


def _ended(w: int, child: ChildProcess) -> str:
    """Why worker ``w`` ended before its result."""
    code = child.join(5.0)
    return UNGUARDED if code == _UNGUARDED_EXIT else f"worker {w} ended without a result (exit code {code})"
