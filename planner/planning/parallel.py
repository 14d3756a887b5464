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
stops every worker's search. Each worker is a :class:`planner.util.ChildProcess`: it ends with its
parent (SIGTERM, Ctrl-C or SIGKILL of the parent).

A worker serves many races: one that ended its search cleanly goes back to this process's pool of
ready workers (:data:`_POOL`), and the next race takes it, with no imports to repeat (the next plan of
``rearrange plan --candidates C``, of a script, or of the workbench's job process, reports at once). A
worker that failed, or did not end its search within :data:`RECYCLE_GRACE` seconds, is stopped; the
pool's workers are told to end when this process exits. Whether a worker is fresh or reused changes
nothing of its search: each race builds its own problem, from the parent's scene and settings.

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

import atexit
import multiprocessing as mp
import os
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import RearrangementError
from ..util import ChildProcess, ParentLink, stop_all, wait_any
from .registry import PlannerInfo, planner_info, planner_runner
from .types import Cancel, PlanResult, Progress

__all__ = ["RECYCLE_GRACE", "UNGUARDED", "SearchMessage", "ensure_registered", "plan_in_parallel", "pooled_workers",
           "prepare_workers", "release_workers", "warm_up", "worker_seed", "workers_warm"]

_POLL = 0.05  # s between the parent's looks at its workers and at cancel
RECYCLE_GRACE = 2.0
"""Seconds a race's end waits for a worker still searching (cancelled) to send its last message, to keep it for the
next race; a cancelled search returns within one extension. One that does not is stopped."""
_UNGUARDED_EXIT = 3  # a worker's exit code when the caller's script planned again while the worker imported it
UNGUARDED = ("planning with workers > 1 ran the script's top-level code again in each worker process: put it "
             "under `if __name__ == \"__main__\":`, or plan with workers=1")
"""The one-line error of a script that plans with several workers from its top level, unguarded."""

SearchMessage = tuple[str, Any]
"""What a worker sends: ("warm", None) once started; then for each race ("ready", None) once its problem is built,
("progress", Progress) now and then and, last, ("done", PlanResult) or ("error", text). The parent sends it ``(w,
job)`` for each race, then "go" (anything else ends the worker), and None to end it while it waits for a race."""

_POOL: list[ChildProcess[SearchMessage]] = []
"""Workers waiting for the next race's job (this process's own): started ahead by :func:`prepare_workers`, or back
from a race they ended cleanly."""
_WARM: set[int] = set()
"""The process ids of those of :data:`_POOL` that have said they are warm."""
_LOCK = threading.RLock()   # the pool's: races may run in several threads of one process
_AT_EXIT: list[bool] = []   # whether the exit hook is registered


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


def ensure_registered(info: PlannerInfo, run: Callable) -> None:
    """Register the planner ``(info, run)`` of another process (a planner registered there at run time) in this one,
    unless it is registered here already as it is; one of its name registered otherwise (by an earlier task of this
    process) is replaced."""
    from .registry import planner_names, register, unregister

    if info.name in planner_names():
        if planner_info(info.name) == info and planner_runner(info.name) is run:
            return
        unregister(info.name)
    register(info, run)


def _search(link: ParentLink) -> None:
    """A worker's life in its child process: warm up, then run each race the parent sends, until told to end."""
    warm_up()
    link.send(("warm", None))
    while True:
        try:
            task = link.recv()
        except EOFError:
            return
        if task is None or not _race(link, *task):   # None: started ahead and not needed, or no longer needed
            return


def _race(link: ParentLink, w: int, job: dict) -> bool:
    """Worker ``w``'s part in one race: build the problem, search once told to go, send the result (or the error);
    return whether to wait for another race."""
    from .run import _problem, plan

    try:
        ensure_registered(*job["registration"])
        problem = _problem(job["scene"], job["algorithm"], job["settings"])
        link.send(("ready", None))
        if link.recv() != "go":
            return False
        result = plan(problem, job["algorithm"], time_budget=job["time_budget"], max_iterations=job["max_iterations"],
                      seed=worker_seed(job["seed"], w),
                      progress=lambda p: link.send(("progress", replace(p, new_q=None, new_goal_xy=None, new_parents=None)
                                                    if w else p)),
                      cancel=link.cancel, workers=1)
        link.send(("done", result))
    except EOFError:   # the parent is gone or gave up on the race
        return False
    except RearrangementError as exc:
        link.send(("error", str(exc)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it (and ends this worker)
        link.send(("error", f"worker {w} failed: {type(exc).__name__}: {exc}"))
    return True


def prepare_workers(count: int) -> None:
    """Start ``count`` workers now (beside any in the pool), to warm up while this process waits: the next
    race takes them instead of starting its own. Those a race does not need are told to end."""
    started = [ChildProcess(_search).start() for _ in range(count)]
    with _LOCK:
        _POOL.extend(started)
    _end_at_exit()


def pooled_workers() -> int:
    """How many workers wait in the pool for the next race (started ahead, or back from a race), alive."""
    with _LOCK:
        return sum(1 for child in _POOL if child.alive)


def release_workers() -> None:
    """Tell the workers in the pool to end: this process will not race (its cores are wanted elsewhere)."""
    with _LOCK:
        released = _POOL[:]
        _POOL.clear()
    for child in released:
        _WARM.discard(child.pid)  # type: ignore[arg-type]
        _post(child, None)


def _end_at_exit() -> None:
    """Once: at this process's exit, tell the pool's workers to end and give them a moment (they are daemons, so
    multiprocessing terminates those left; a spawned process's own exit ends them the same way)."""
    with _LOCK:
        if _AT_EXIT:
            return
        _AT_EXIT.append(True)

    def end() -> None:
        with _LOCK:
            pooled = _POOL[:]
        release_workers()
        deadline = time.monotonic() + 0.5
        for child in pooled:
            child.join(max(0.0, deadline - time.monotonic()))

    atexit.register(end)   # after multiprocessing's own hook, so it runs first


def workers_warm(timeout: float) -> bool:
    """Wait up to ``timeout`` seconds until every worker in the pool is warm; return whether all are (one that
    ended meanwhile is dropped). Not while a race runs in another thread of this process."""
    deadline = time.monotonic() + timeout
    with _LOCK:
        waiting = [c for c in _POOL if c.pid not in _WARM]
    while waiting and (left := deadline - time.monotonic()) > 0:
        for child in wait_any(waiting, left):
            try:
                child.recv()   # its first message: ("warm", None)
                _WARM.add(child.pid)  # type: ignore[arg-type]
            except EOFError:
                with _LOCK:
                    if child in _POOL:
                        _POOL.remove(child)
            waiting.remove(child)
    return not waiting


def _workers(count: int) -> list[ChildProcess[SearchMessage]]:
    """``count`` workers for a race: those in the pool first (the rest of them told to end), then new ones."""
    taken: list[ChildProcess[SearchMessage]] = []
    with _LOCK:
        pooled = _POOL[:]
        _POOL.clear()
    for child in pooled:
        if len(taken) < count and child.alive:
            taken.append(child)
        else:
            _WARM.discard(child.pid)  # type: ignore[arg-type]
            _post(child, None)
    return taken + [ChildProcess(_search).start() for _ in range(count - len(taken))]


def _recycle(children: list[ChildProcess[SearchMessage]], race: _Race) -> None:
    """After a race: put back into the pool each worker that ended its search cleanly, once its last message of
    the race is read (a worker still searching is cancelled and given :data:`RECYCLE_GRACE` seconds for it); tell
    the others to end, and stop them."""
    searching = [c for w, c in enumerate(children) if race.went and w not in race.ended_search]
    for child in searching:
        child.cancel()
    deadline = time.monotonic() + RECYCLE_GRACE
    while searching and (left := deadline - time.monotonic()) > 0:
        for child in wait_any(searching, left):
            w = children.index(child)
            try:
                kind = child.recv()[0]
            except EOFError:
                kind = "error"
            if kind in ("done", "error"):
                race.ended_search.add(w)
                if kind == "error":
                    race.failed.add(w)
                searching.remove(child)
    clean = [c for w, c in enumerate(children) if w in race.ended_search and w not in race.failed and c.alive]
    ending = [c for c in children if c not in clean]
    for child in ending:
        _WARM.discard(child.pid)  # type: ignore[arg-type]
        _post(child, None)   # one waiting for a race, or for "go", ends at once; one still searching, once cancelled
    stop_all(ending, grace=3.0)
    for child in clean:
        _WARM.add(child.pid)  # type: ignore[arg-type]
    with _LOCK:
        _POOL.extend(clean)
    if clean:
        _end_at_exit()


def _post(child: ChildProcess, message: object) -> bool:
    """Send ``message`` to a worker; False if it has ended."""
    try:
        child.send(message)
        return True
    except OSError:
        return False


class _Race:
    """The parent's view of the race: each worker's counts and result, the best solution so far, the first error,
    and which workers have ended their part of it (for :func:`_recycle`)."""

    def __init__(self, workers: int, max_iterations: int | None, progress: Callable[[Progress], None] | None) -> None:
        self.workers, self.max_iterations, self.progress = workers, max_iterations, progress
        self.started = 0.0   # when the workers were told to go: the budget's clock
        self.ended = 0.0
        self.results: dict[int, PlanResult] = {}
        self.iterations = [0] * workers
        self.propagations = [0] * workers
        self.best: tuple[int, int] | None = None  # (iterations, worker) of the best solution so far
        self.error: str | None = None
        self.went = False                  # every worker was told to go
        self.ended_search: set[int] = set()   # the workers whose last message of the race was read
        self.failed: set[int] = set()      # the workers that sent an error or ended

    @property
    def over(self) -> bool:
        return len(self.results) == self.workers or self.error is not None

    def fail(self, w: int, error: str) -> None:
        """Worker ``w`` failed (``error``: why); the race is over."""
        self.error = self.error or error
        self.ended_search.add(w)
        self.failed.add(w)

    def take(self, w: int, kind: str, value: Any) -> None:
        """Worker ``w``'s message."""
        if kind == "error":
            self.fail(w, value)
        elif kind == "progress":
            self.iterations[w], self.propagations[w] = value.iterations, value.propagations
            if w == 0 and self.progress is not None:
                elapsed = time.monotonic() - self.started
                total = sum(self.propagations)
                self.progress(replace(value, elapsed=elapsed, iterations=sum(self.iterations), propagations=total,
                                      propagations_per_second=total / max(elapsed, 1e-9)))
        elif kind == "done":
            self.ended_search.add(w)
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
    try:
        _prepare(race, children, job, cancel)
        if race.error is None:
            _run(race, children, cancel)
    except BaseException:   # an interrupt, or a progress callback that failed: no worker is kept
        for child in children:
            _post(child, None)   # one waiting for "go" ends at once, one searching once cancelled
        stop_all(children, grace=5.0)
        raise
    _recycle(children, race)
    if race.error is not None:
        raise RearrangementError(race.error)
    winner = race.best[1] if race.best is not None else 0
    chosen = race.results[winner]
    stats = replace(chosen.stats, planner={**chosen.stats.planner, "workers": workers, "winner": winner})
    return replace(chosen, stats=stats, plan_time=race.ended - race.started)


def _prepare(race: _Race, children: list[ChildProcess[SearchMessage]], job: dict, cancel: Cancel | None) -> None:
    """Give each worker the race's job and wait until every one has built its problem (not the budget's time)."""
    for w, child in enumerate(children):
        child.clear_cancel()   # a worker's cancel of its last race; cleared before the job, so a cancel now holds
        if not _post(child, (w, job)):
            race.fail(w, _ended(w, child))
            return
    ready: set[int] = set()
    while race.error is None and len(ready) < race.workers:
        if cancel is not None and cancel.is_set():
            for child in children:
                child.cancel()
        for child in wait_any([c for w, c in enumerate(children) if w not in ready], _POLL):
            w = children.index(child)
            try:
                kind, value = child.recv()
            except EOFError:
                race.fail(w, _ended(w, child))
                return
            if kind == "ready":
                ready.add(w)
            elif kind == "error":
                race.fail(w, value)
                return


def _run(race: _Race, children: list[ChildProcess[SearchMessage]], cancel: Cancel | None) -> None:
    """Tell every worker to go, and collect their messages until the race is over."""
    race.started = time.monotonic()
    for w, child in enumerate(children):
        if not _post(child, "go"):
            race.fail(w, _ended(w, child))
    race.went = race.error is None
    while not race.over:
        if cancel is not None and cancel.is_set():
            for child in children:
                child.cancel()
        for child in wait_any([c for w, c in enumerate(children) if w not in race.ended_search], _POLL):
            w = children.index(child)
            try:
                race.take(w, *child.recv())
            except EOFError:
                race.fail(w, _ended(w, child))
            if race.over:
                break
            for i in race.beaten():
                children[i].cancel()  # it cannot win any more
    race.ended = time.monotonic()


def _ended(w: int, child: ChildProcess) -> str:
    """Why worker ``w`` ended before its result."""
    code = child.join(5.0)
    return UNGUARDED if code == _UNGUARDED_EXIT else f"worker {w} ended without a result (exit code {code})"
