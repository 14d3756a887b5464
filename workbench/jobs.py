"""Long work off the UI: one plan, shortcut or MuJoCo execution in a spawned process.

CPU-heavy Python in a thread would hold the GIL and freeze the workbench, so each job runs in
its own process ("spawn": viser runs threads, and fork would copy them). Progress and the
result come back through a queue, read by a monitor thread that calls ``on_message``; cancel
is an Event the child polls. A child that dies (killed, out of memory, a crash in compiled
code) is reported as :attr:`Report.CRASHED`: the app keeps working. The child ends by itself
if the workbench's process dies (:mod:`workbench.worker`).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue as queue_module
import threading
import time
from collections.abc import Callable
from typing import Any

from .state import JobKind
from .worker import Report, child_main

__all__ = ["BackgroundJob", "Report"]

OnMessage = Callable[[Report, Any], None]
_CONTEXT = mp.get_context("spawn")


class BackgroundJob:
    """Run the task of ``kind`` with ``payload`` in a child process.

    ``on_message(report, value)`` is called from a monitor thread for each
    :attr:`Report.PROGRESS` and once with a final report: ``DONE`` (the result; a cancelled
    plan is a result that says so), ``REFUSED`` (a user error, one line) or ``CRASHED`` (the
    child died or failed).
    """

    def __init__(self, kind: JobKind, payload: dict, on_message: OnMessage) -> None:
        self.kind = kind
        self._queue = _CONTEXT.Queue()
        self._cancel = _CONTEXT.Event()
        self._on_message = on_message
        # not a daemon: a plan on several cores starts worker processes of its own (daemons may not). It ends
        # with the workbench all the same: close() kills it, and it watches its parent (exit_with_parent)
        self._process = _CONTEXT.Process(target=child_main, args=(kind, payload, self._queue, self._cancel, os.getpid()),
                                         daemon=False, name=f"workbench-{kind.value}")
        self._monitor = threading.Thread(target=self._watch, daemon=True, name=f"workbench-{kind.value}-monitor")
        self.started = 0.0
        self.finished = threading.Event()
        self.final: tuple[Report, Any] | None = None

    def start(self) -> BackgroundJob:
        self.started = time.perf_counter()
        self._process.start()
        self._monitor.start()
        return self

    @property
    def running(self) -> bool:
        return not self.finished.is_set()

    @property
    def pid(self) -> int | None:
        return self._process.pid

    def cancel(self) -> None:
        """Ask the child to stop; it returns its (unsuccessful) result within one extension."""
        self._cancel.set()

    def kill(self, timeout: float = 5.0) -> None:
        """End the child at once and wait (up to ``timeout``) until it is gone (shutdown)."""
        if self._process.is_alive():
            self._process.kill()
        self._process.join(timeout)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the final message; return whether it came."""
        return self.finished.wait(timeout)

    def _deliver(self, report: Report, value: Any) -> None:
        try:
            self._on_message(report, value)
        except Exception:  # a bug in a view must not kill the monitor; the app shows the job as ended
            import traceback

            traceback.print_exc()

    def _watch(self) -> None:
        final: tuple[Report, Any] | None = None
        while final is None:
            try:
                report, value = self._queue.get(timeout=0.1)
            except queue_module.Empty:
                if self._process.is_alive():
                    continue
                # Drain what the child flushed before it ended, then judge.
                try:
                    report, value = self._queue.get(timeout=0.5)
                except queue_module.Empty:
                    final = (Report.CRASHED, f"the background process stopped unexpectedly (exit code {self._process.exitcode})")
                    break
            if report.final:
                final = (report, value)
            else:
                self._deliver(report, value)
        self._process.join(timeout=5)
        self._queue.close()
        self.final = final
        self._deliver(*final)
        self.finished.set()
