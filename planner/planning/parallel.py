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
propagations of all workers summed. Cancelling stops every worker. Worker processes end with their
parent (SIGTERM, Ctrl-C or SIGKILL of the parent).

Workers are spawned (not forked: Pinocchio and coal hold native state), so a script that plans with
``workers > 1`` keeps its top-level code under ``if __name__ == "__main__":``, as with any
multiprocessing in Python (without it, the plan raises :class:`RearrangementError` with :data:`UNGUARDED`). A planner registered at run time travels to the workers with its
function, which must then be a module-level function (picklable by reference); one that is not runs
in the calling process alone.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue as queue_module
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import RearrangementError
from .registry import planner_info, planner_runner
from .types import Cancel, PlanResult, Progress

__all__ = ["UNGUARDED", "plan_in_parallel", "worker_seed"]

_POLL = 0.05  # s between the parent's looks at its queue and at cancel
_UNGUARDED_EXIT = 3  # a worker's exit code when the caller's script planned again while the worker imported it
UNGUARDED = ("planning with workers > 1 ran the script's top-level code again in each worker process: put it "
             "under `if __name__ == \"__main__\":`, or plan with workers=1")
"""The one-line error of a script that plans with several workers from its top level, unguarded."""


def worker_seed(seed: int | None, worker: int) -> int | None:
    """The seed of worker ``worker``: the plan's own for worker 0, else one drawn from (seed, worker)."""
    if worker == 0 or seed is None:
        return seed
    return int(np.random.SeedSequence([seed, worker]).generate_state(1, dtype=np.uint64)[0] >> 1)


def _worker(w: int, job: dict, messages: Any, stop: Any, parent: int) -> None:
    """One worker's search; puts ("progress", w, Progress) now and then and ("done", w, PlanResult) last."""
    from .run import plan
    from ..util import exit_with_parent
    from .registry import planner_names, register

    exit_with_parent(0.2, parent)
    info, run = job["registration"]
    if info.name not in planner_names():  # a planner registered at run time in the parent
        register(info, run)
    try:
        left = job["time_budget"] - (time.monotonic() - job["started"])
        result = plan(job["scene"], job["algorithm"], time_budget=max(left, 1e-3), max_iterations=job["max_iterations"],
                      seed=worker_seed(job["seed"], w), settings=job["settings"],
                      progress=lambda p: messages.put(("progress", w, replace(p, new_q=None, new_goal_xy=None, new_parents=None)
                                                       if w else p)),
                      cancel=stop)
        messages.put(("done", w, result))
    except RearrangementError as exc:
        messages.put(("error", w, str(exc)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        messages.put(("error", w, f"worker {w} failed: {type(exc).__name__}: {exc}"))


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
    ctx = mp.get_context("spawn")
    messages = ctx.Queue()
    stops = [ctx.Event() for _ in range(workers)]
    job = {"registration": (planner_info(algorithm), planner_runner(algorithm)), "scene": scene,
           "algorithm": algorithm, "time_budget": float(time_budget), "max_iterations": max_iterations,
           "seed": seed, "settings": settings, "started": started}
    procs = [ctx.Process(target=_worker, args=(w, job, messages, stops[w], os.getpid()), daemon=True)
             for w in range(workers)]
    results: dict[int, PlanResult] = {}
    iterations = [0] * workers
    propagations = [0] * workers
    best: tuple[int, int] | None = None  # (iterations, worker) of the best solution so far
    error: str | None = None
    try:
        for p in procs:
            p.start()
        while len(results) < workers and error is None:
            if cancel is not None and cancel.is_set():
                for s in stops:
                    s.set()
            try:
                kind, w, value = messages.get(timeout=_POLL)
            except queue_module.Empty:
                if any(not p.is_alive() and i not in results for i, p in enumerate(procs)) and messages.empty():
                    dead = next(i for i, p in enumerate(procs) if not p.is_alive() and i not in results)
                    error = (UNGUARDED if procs[dead].exitcode == _UNGUARDED_EXIT else
                             f"worker {dead} ended without a result (exit code {procs[dead].exitcode})")
                continue
            if kind == "error":
                error = value
                break
            if kind == "progress":
                iterations[w], propagations[w] = value.iterations, value.propagations
                if w == 0 and progress is not None:
                    elapsed = time.monotonic() - started
                    progress(replace(value, elapsed=elapsed, iterations=sum(iterations), propagations=sum(propagations),
                                     propagations_per_second=sum(propagations) / max(elapsed, 1e-9)))
            else:
                results[w] = value
                iterations[w] = value.stats.iterations
                if value.success and (best is None or (value.stats.iterations, w) < best):
                    best = (value.stats.iterations, w)
            if best is not None:
                for i in range(workers):
                    if i in results:
                        continue
                    if max_iterations is None or iterations[i] > best[0]:
                        stops[i].set()  # it cannot win any more
    finally:
        for s in stops:
            s.set()
        deadline = time.monotonic() + 5.0
        for p in procs:
            if p.pid is None:
                continue  # never started
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.terminate()
                p.join()
    if error is not None:
        raise RearrangementError(error)
    winner = best[1] if best is not None else 0
    chosen = results[winner]
    stats = replace(chosen.stats, planner={**chosen.stats.planner, "workers": workers, "winner": winner})
    return replace(chosen, stats=stats, plan_time=time.monotonic() - started)
