"""Long work off the UI: one planner or shortcut run in a spawned process.

CPU-heavy Python in a thread would hold the GIL and freeze the workbench, so each job runs in
its own process ("spawn": viser runs threads, and fork would copy them). Progress and the
result come back through a queue, read by a monitor thread that calls ``on_message``; cancel
is an Event the child polls. A child that dies (killed, out of memory, a crash in compiled
code) is reported as ``("crashed", reason)``: the app keeps working.
"""

from __future__ import annotations

import multiprocessing as mp
import queue as queue_module
import threading
import time
from collections.abc import Callable
from typing import Any

from .worker import child_main

__all__ = ["BackgroundJob", "JobBusy"]

OnMessage = Callable[[str, Any], None]
_CONTEXT = mp.get_context("spawn")
_FINAL = ("done", "refused", "crashed")


class JobBusy(RuntimeError):
    """A job is already running."""


class BackgroundJob:
    """Run ``task`` (``plan`` or ``shortcut``) with ``payload`` in a child process.

    ``on_message(kind, value)`` is called from a monitor thread for each ``progress`` and once
    with a final kind: ``done`` (the result), ``refused`` (a user error, one line),
    ``cancelled``-with-result is ``done`` whose result says so, or ``crashed`` (the child died).
    """

    def __init__(self, task: str, payload: dict, on_message: OnMessage) -> None:
        self.task = task
        self._queue = _CONTEXT.Queue()
        self._cancel = _CONTEXT.Event()
        self._on_message = on_message
        self._process = _CONTEXT.Process(target=child_main, args=(task, payload, self._queue, self._cancel), daemon=True,
                                         name=f"workbench-{task}")
        self._monitor = threading.Thread(target=self._watch, daemon=True, name=f"workbench-{task}-monitor")
        self.started = 0.0
        self.finished = threading.Event()
        self.final: tuple[str, Any] | None = None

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

    def kill(self) -> None:
        """Stop the child at once (used on shutdown, or when cancel is ignored)."""
        if self._process.is_alive():
            self._process.kill()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the final message; return whether it came."""
        return self.finished.wait(timeout)

    def _deliver(self, kind: str, value: Any) -> None:
        try:
            self._on_message(kind, value)
        except Exception:  # a bug in a view must not kill the monitor; the app shows the job as ended
            import traceback

            traceback.print_exc()

    def _watch(self) -> None:
        final: tuple[str, Any] | None = None
        while final is None:
            try:
                kind, value = self._queue.get(timeout=0.1)
            except queue_module.Empty:
                if not self._process.is_alive():
                    # Drain what the child flushed before it ended, then judge.
                    try:
                        kind, value = self._queue.get(timeout=0.5)
                    except queue_module.Empty:
                        code = self._process.exitcode
                        final = ("crashed", f"the background process stopped unexpectedly (exit code {code})")
                        break
                else:
                    continue
            if kind in _FINAL:
                final = (kind, value)
            else:
                self._deliver(kind, value)
        self._process.join(timeout=5)
        self._queue.close()
        self.final = final
        self._deliver(*final)
        self.finished.set()
