"""Where the benchmark's trials run: worker processes on this machine, or an existing Dask cluster.

Both pools have one interface: :meth:`start`, :meth:`submit` ``(fn, arg)`` for a handle,
:meth:`wait_one` (the handles that have finished, waiting at most ``timeout`` seconds for one),
:meth:`result` and :meth:`close`; ``parallel`` is how many trials they run at once.
"""

from __future__ import annotations

import hashlib
import os
import time
from collections.abc import Callable, Iterable
from typing import Any

from ..errors import RearrangementError
from ..util import ChildProcess, ParentLink, stop_all, wait_any

__all__ = ["DaskPool", "LocalPool", "make_pool"]

TrialReply = tuple[str, Any]
"""What a local worker sends back for each trial: ("ok", result) or ("error", traceback text)."""


def _serve(link: ParentLink) -> None:
    """A local worker's loop: run each ``(fn, arg)`` it is sent and send back ``("ok", result)`` or ``("error", text)``."""
    import traceback

    while True:
        try:
            job = link.recv()
        except EOFError:
            return
        if job is None:
            return
        fn, arg = job
        try:
            link.send(("ok", fn(arg)))
        except BaseException:  # noqa: BLE001 - reported to the runner
            link.send(("error", traceback.format_exc(limit=6)))


class LocalPool:
    """Trials in spawned worker processes on this machine (:class:`planner.util.ChildProcess`);
    ``close(interrupted=True)`` kills them.

    Each worker has a channel of its own to the runner and nothing shared with the others, so a
    worker can be killed at any moment without leaving a lock held (``multiprocessing.Pool.terminate()``
    waits for its shared task queue's lock, which an idle worker holds while it waits for work: a
    Ctrl-C while a worker was idle hung the run). The processes start in :meth:`start`, after the
    results folder holds its ``config.json``: a run stopped at any moment after its workers exist
    leaves a folder that says what it was. Each worker also exits by itself if the runner dies
    without closing it (SIGKILL, a crash).
    """

    def __init__(self, workers: int | None) -> None:
        self.parallel = workers or os.cpu_count() or 1
        self._workers: list[ChildProcess[TrialReply]] = []
        self._idle: list[int] = []
        self._busy: dict[int, int] = {}             # handle -> worker index
        self._next = 0

    def start(self) -> None:
        for _ in range(self.parallel):
            self._workers.append(ChildProcess(_serve))
            self._workers[-1].start()
            self._idle.append(len(self._workers) - 1)

    def submit(self, fn: Callable, arg: Any) -> int:
        w = self._idle.pop(0)
        self._workers[w].send((fn, arg))
        handle = self._next
        self._next += 1
        self._busy[handle] = w
        return handle

    def wait_one(self, pending: Iterable[int], timeout: float | None = None) -> list[int]:
        """The handles of ``pending`` whose trial has finished (or whose worker has ended), waiting up to
        ``timeout`` seconds for one (None: until one has); [] if none has by then."""
        owner = {id(self._workers[self._busy[h]]): h for h in pending}
        busy = [self._workers[self._busy[h]] for h in pending]
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            step = 0.5 if deadline is None else min(0.5, max(0.0, deadline - time.monotonic()))
            ready = wait_any(busy, step)
            if ready:
                return [owner[id(worker)] for worker in ready]
            if deadline is not None and time.monotonic() >= deadline:
                return []

    def result(self, handle: int) -> dict:
        w = self._busy.pop(handle)
        try:
            kind, value = self._workers[w].recv()
        except EOFError:
            raise RearrangementError("a benchmark worker ended without a result "
                                     f"(exit code {self._workers[w].exitcode})") from None
        self._idle.append(w)
        if kind == "error":
            raise RearrangementError(f"a benchmark trial failed in its worker:\n{value}")
        return value

    def close(self, interrupted: bool) -> None:
        if not interrupted:
            for worker in self._workers:
                try:
                    worker.send(None)
                except OSError:
                    pass
        stop_all(self._workers, grace=0.0 if interrupted else 10.0, timeout=10.0)
        self._workers = []


class DaskPool:
    """Trials on an existing Dask cluster; ``close(interrupted=True)`` cancels the unfinished ones there.

    A cancelled trial that a worker has begun is dropped, not stopped: Dask cannot interrupt the thread
    that runs it, which computes on until the trial's budget ends (its result is discarded).
    """

    def __init__(self, scheduler: str | None) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise RearrangementError("--executor dask needs Dask: pip install 'whole-arm-rearrangement[experiments]'") from None
        if not scheduler:
            raise RearrangementError("--executor dask needs --scheduler tcp://HOST:PORT (an existing Dask scheduler)")
        try:
            self._client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise RearrangementError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({exc})") from None
        workers = self._client.scheduler_info().get("workers", {}).values()
        self.parallel = max(1, sum(w.get("nthreads", 1) for w in workers))
        self._futures: list[Any] = []

    def start(self) -> None:
        """Nothing to start: the cluster's workers exist already."""

    def submit(self, fn: Callable, arg: Any) -> Any:
        key = f"trial-{hashlib.sha1(arg.trial.encode()).hexdigest()[:12]}-{time.time_ns()}"
        future = self._client.submit(fn, arg, pure=False, key=key)
        self._futures.append(future)
        return future

    def wait_one(self, pending: Iterable[Any], timeout: float | None = None) -> list[Any]:
        """The futures of ``pending`` that are done, waiting up to ``timeout`` seconds for one (None: until one
        is); [] if none is by then."""
        from distributed import TimeoutError as DaskTimeoutError
        from distributed import wait as dask_wait

        try:
            return list(dask_wait(list(pending), timeout=timeout, return_when="FIRST_COMPLETED").done)
        except (TimeoutError, DaskTimeoutError):   # the same class since Python 3.11; dask's own before
            return []

    @staticmethod
    def result(handle: Any) -> dict:
        return handle.result()

    def close(self, interrupted: bool) -> None:
        if interrupted:
            self._client.cancel([f for f in self._futures if not f.done()])
        self._client.close()


def make_pool(kind: str, scheduler: str | None, workers: int | None) -> LocalPool | DaskPool:
    """The pool that runs the trials: ``local`` processes or a ``dask`` cluster."""
    if kind == "local":
        return LocalPool(workers)
    if kind == "dask":
        return DaskPool(scheduler)
    raise RearrangementError(f"--executor: needs local or dask, got {kind!r}")
