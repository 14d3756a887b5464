"""Long work off the UI: one plan, shortcut or MuJoCo execution in a spawned process.

CPU-heavy Python in a thread would hold the GIL and freeze the workbench, so each job runs in
its own process, a :class:`planner.util.ChildProcess` ("spawn": viser runs threads, and fork
would copy them). Progress and the result come back as :class:`JobMessage` s on its channel,
read by a monitor thread that calls ``on_message``; cancel is the Event the child polls. A
child that dies (killed, out of memory, a crash in compiled code) is reported as
:attr:`Report.CRASHED`: the app keeps working. The child ends by itself if the workbench's
process dies.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from planner.util import ChildProcess

from .state import JobKind
from .worker import JobMessage, Report, child_main

__all__ = ["PARENT_POLL", "BackgroundJob", "Report"]

OnMessage = Callable[[Report, Any], None]

PARENT_POLL = 0.5
"""Seconds between the child's looks at whether the workbench's process is still alive."""


class BackgroundJob:
    """Run the task of ``kind`` with ``payload`` in a child process.

    ``on_message(report, value)`` is called from a monitor thread for each
    :attr:`Report.PROGRESS` and once with a final report: ``DONE`` (the result; a cancelled
    plan is a result that says so), ``REFUSED`` (a user error, one line) or ``CRASHED`` (the
    child died or failed).
    """

    def __init__(self, kind: JobKind, payload: dict, on_message: OnMessage) -> None:
        self.kind = kind
        self._on_message = on_message
        # not a daemon: a plan on several cores starts worker processes of its own (daemons may not). It ends
        # with the workbench all the same: close() kills it, and it watches its parent
        self._child: ChildProcess[JobMessage] = ChildProcess(child_main, kind, payload, name=f"workbench-{kind.value}",
                                                             daemon=False, parent_poll=PARENT_POLL)
        self._monitor = threading.Thread(target=self._watch, daemon=True, name=f"workbench-{kind.value}-monitor")
        self.started = 0.0
        self.finished = threading.Event()
        self.final: tuple[Report, Any] | None = None

    def start(self) -> BackgroundJob:
        self.started = time.perf_counter()
        self._child.start()
        self._monitor.start()
        return self

    @property
    def running(self) -> bool:
        return not self.finished.is_set()

    @property
    def pid(self) -> int | None:
        return self._child.pid

    def cancel(self) -> None:
        """Ask the child to stop; it returns its (unsuccessful) result within one extension."""
        self._child.cancel()

    def kill(self, timeout: float = 5.0) -> None:
        """End the child at once and wait (up to ``timeout``) until it is gone (shutdown)."""
        self._child.kill(timeout)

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
        while True:
            try:
                message = self._child.recv()
            except EOFError:   # the child ended before its final message
                final = (Report.CRASHED, f"the background process stopped unexpectedly (exit code {self._child.exitcode})")
                break
            if message.report.final:
                final = (message.report, message.value)
                break
            self._deliver(message.report, message.value)
        self._child.stop(grace=5.0)
        self.final = final
        self._deliver(*final)
        self.finished.set()
