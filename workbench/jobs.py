"""Long work off the UI: one plan, shortcut or MuJoCo execution in a spawned process.

CPU-heavy Python in a thread would hold the GIL and freeze the workbench, so each job runs in
its own process, a :class:`planner.util.ChildProcess` ("spawn": viser runs threads, and fork
would copy them). Progress and the result come back as :class:`JobMessage` s on its channel,
read by a monitor thread that calls ``on_message``; cancel is the Event the child polls. A
child that dies (killed, out of memory, a crash in compiled code) is reported as
:attr:`Report.CRASHED`: the app keeps working. The child ends by itself if the workbench's
process dies.

A job's process may be started before its job (:meth:`BackgroundJob.standby`, kept by
:class:`JobProcesses`): it imports the planner, loads the compiled engine and starts a raced plan's
search workers while nobody waits (:func:`workbench.worker.job_process_main`), and takes its job when
it is given one. The workbench keeps one such process ready from its start and after each job: the
process of the job that just ended, if it ended cleanly (:meth:`BackgroundJob.succeed`: a new
:class:`BackgroundJob` for the next job, on the same process, warm again at once), else a new one.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from planner.planning.settings import default_workers
from planner.util import ChildProcess

from .state import JobKind
from .worker import STANDBY, JobMessage, Report, job_process_main

__all__ = ["PARENT_POLL", "STANDBY_NAME", "WORKERS_AFTER", "BackgroundJob", "JobProcesses", "Report"]

OnMessage = Callable[[Report, Any], None]

PARENT_POLL = 0.5
"""Seconds between the child's looks at whether the workbench's process is still alive."""
STANDBY_NAME = "standby-job"
"""The process name of a job process waiting for its job; it is named ``workbench-<kind>`` once given one."""
WORKERS_AFTER = 0.5
"""Seconds a job process started right after a job waits for its own job before it starts a raced plan's search
workers: a job that follows at once (a shortcut after a plan) does not pay for workers it does not use."""


class BackgroundJob:
    """Run the task of ``kind`` with ``payload`` in a child process.

    ``on_message(report, value)`` is called from a monitor thread for each
    :attr:`Report.PROGRESS` and once with a final report: ``DONE`` (the result; a cancelled
    plan is a result that says so), ``REFUSED`` (a user error, one line) or ``CRASHED`` (the
    child died or failed).

    :meth:`standby` starts the process before the job (``kind`` and the rest are given later, to
    :meth:`run`); ``warm`` is set once it is ready for it, ``warm_seconds`` how long that took. One job per
    :class:`BackgroundJob`; its process may serve the next one (:meth:`succeed`).
    """

    def __init__(self, kind: JobKind | None, payload: dict | None, on_message: OnMessage | None, *, workers: int = 0,
                 workers_after: float = 0.0, child: ChildProcess[JobMessage] | None = None) -> None:
        self.kind = kind
        self._payload = payload
        self._on_message = on_message
        # not a daemon: a plan on several cores starts worker processes of its own (daemons may not). It ends
        # with the workbench all the same: close() kills it, and it watches its parent
        self._child: ChildProcess[JobMessage] = child or ChildProcess(
            job_process_main, workers, workers_after, name=STANDBY_NAME if kind is None else f"workbench-{kind.value}",
            daemon=False, parent_poll=PARENT_POLL)
        self._monitor = threading.Thread(target=self._watch, daemon=True, name="workbench-job-monitor")
        self._lock = threading.Lock()
        self._given = threading.Event()   # the job was given (or the process dismissed): the monitor may deliver
        self._gone = False                # the process ended before it was given its job
        self._handing_over = False        # the final report is being delivered: the process may pass to a successor
        self._handed_over = False         # it has: this job no longer cancels, stops or kills it
        self.spawned = 0.0
        self.started = 0.0
        self.warm = threading.Event()
        self.warm_seconds: float | None = None
        self.finished = threading.Event()
        self.final: tuple[Report, Any] | None = None

    @classmethod
    def standby(cls, workers: int = 0, workers_after: float = 0.0) -> BackgroundJob:
        """A job process started now, to warm up (and start ``workers`` search workers if > 1, after
        ``workers_after`` seconds without a job) before it is given its job with :meth:`run`."""
        return cls(None, None, None, workers=workers, workers_after=workers_after)._spawn()

    def _spawn(self) -> BackgroundJob:
        self.spawned = time.perf_counter()
        if self._child.pid is None:
            self._child.start()
        self._monitor.start()
        return self

    def succeed(self, workers: int = 0, workers_after: float = 0.0) -> BackgroundJob | None:
        """The next job's :class:`BackgroundJob` on this job's process, as :meth:`standby` would start one (told to
        have ``workers`` search workers, ``workers_after`` seconds on): only while this job's final report is being
        delivered (the monitor calls ``on_message`` with it), and only if the job ended cleanly (``DONE`` or
        ``REFUSED``) and its process is alive; else None, and the process ends as the job's monitor ends it."""
        with self._lock:
            if not (self._handing_over and self._child.alive):
                return None
            self._handing_over, self._handed_over = False, True
        self._child.name = STANDBY_NAME
        successor = BackgroundJob(None, None, None, child=self._child)._spawn()
        successor._send((STANDBY, workers, workers_after))   # it says WARM to the successor's monitor
        return successor

    def start(self) -> BackgroundJob:
        """Start the job given to the constructor."""
        assert self.kind is not None and self._payload is not None and self._on_message is not None
        return self.run(self.kind, self._payload, self._on_message)

    @property
    def usable(self) -> bool:
        """Whether this process can still be given a job (started, not given one, not ended)."""
        with self._lock:
            return self._child.pid is not None and not self._given.is_set() and not self._gone and self._child.alive

    def run(self, kind: JobKind, payload: dict, on_message: OnMessage) -> BackgroundJob:
        """Give the process its job (starting the process if it was not started ahead); return self."""
        with self._lock:
            if self._given.is_set():
                raise RuntimeError("a BackgroundJob runs one job (the next one on its process: succeed())")
            self.kind, self._payload, self._on_message = kind, payload, on_message
            self._child.name = f"workbench-{kind.value}"  # a job now, no longer a standby
            self._child.clear_cancel()   # a cancel of the process's last job; a cancel of this one from now on holds
            self.started = time.perf_counter()
            self._given.set()
        if self._child.pid is None:
            self._spawn()
        # sent from a thread: a large payload (a plan to shortcut) waits until the child reads it, after its warm-up
        threading.Thread(target=self._send, args=((kind, payload),), daemon=True, name="workbench-job-send").start()
        return self

    def _send(self, task: object) -> None:
        try:
            self._child.send(task)
        except OSError:   # the child has ended: the monitor reports it
            pass

    def dismiss(self, timeout: float = 5.0) -> None:
        """End a process that was never given a job: tell it to if it is warm (killing it if it has not ended within
        ``timeout``), else kill it at once."""
        with self._lock:
            given = self._given.is_set()
            self._given.set()
        if given:
            self.kill(timeout)
            return
        if self.warm.is_set():   # waiting for its job: it ends when told to
            self._send(None)
            if self._child.join(timeout) is not None:
                return
        self._child.kill(timeout)   # still warming up (its search workers end with it)

    @property
    def running(self) -> bool:
        return not self.finished.is_set()

    @property
    def pid(self) -> int | None:
        return self._child.pid

    def cancel(self) -> None:
        """Ask the child to stop; it returns its (unsuccessful) result within one extension. Nothing once the
        process serves the next job (:meth:`succeed`)."""
        with self._lock:
            if not self._handed_over:
                self._child.cancel()

    def kill(self, timeout: float = 5.0) -> None:
        """End the child at once and wait (up to ``timeout``) until it is gone (shutdown); nothing once the process
        serves the next job (its own :class:`BackgroundJob` ends it)."""
        if not self._handed_over:
            self._child.kill(timeout)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the final message; return whether it came."""
        return self.finished.wait(timeout)

    def _deliver(self, report: Report, value: Any) -> None:
        if self._on_message is None:   # dismissed unused
            return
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
            if message.report is Report.WARM:
                self.warm_seconds = float(message.value)
                self.warm.set()
                continue
            if message.report.final:
                final = (message.report, message.value)
                break
            self._deliver(message.report, message.value)
        with self._lock:
            self._gone = not self._given.is_set()
        self._given.wait()   # a standby that ended unused reports to the job it is given, if any
        self.final = final
        with self._lock:
            self._handing_over = final[0] in (Report.DONE, Report.REFUSED) and self._on_message is not None
        self._deliver(*final)   # the user sees the result at once; meanwhile the process passes on, or ends
        with self._lock:
            self._handing_over = False
            kept = self._handed_over
        if not kept:
            self._send(None)   # it waits for another job: it ends when told to
            self._child.stop(grace=5.0)
        self.finished.set()


class JobProcesses:
    """The workbench's job processes: one started ahead (:meth:`BackgroundJob.standby`) for the next job.

    ``workers()`` says how many searches the next plan will race (the Plan tab's *Workers*; by
    default, :func:`planner.planning.settings.default_workers`, the tab's default): the process started ahead starts that
    many search workers, at once at the workbench's start (:meth:`prepare`) and
    :data:`WORKERS_AFTER` seconds after a job (:meth:`prepare_next`).
    """

    def __init__(self, workers: Callable[[], int] | None = None) -> None:
        self.workers: Callable[[], int] = workers or default_workers
        self._lock = threading.Lock()
        self._ready: BackgroundJob | None = None
        self._closed = False

    def prepare(self, workers_after: float = 0.0) -> None:
        """Start a job process ahead, unless one is ready."""
        with self._lock:
            if self._closed or (self._ready is not None and self._ready.usable):
                return
            self._ready = BackgroundJob.standby(max(1, int(self.workers())), workers_after)

    def prepare_next(self, previous: BackgroundJob | None = None) -> None:
        """After a job (called with its final report, ``previous``): keep its process for the next job if it ended
        cleanly (:meth:`BackgroundJob.succeed`), else start a new one ahead (its search workers a little later)."""
        with self._lock:
            if self._closed or (self._ready is not None and self._ready.usable):
                return
            workers = max(1, int(self.workers()))
            kept = previous.succeed(workers, WORKERS_AFTER) if previous is not None else None
            self._ready = kept or BackgroundJob.standby(workers, WORKERS_AFTER)

    def take(self) -> BackgroundJob:
        """The process for the next job: the one started ahead if it is still usable, else a new one (started when
        it is given its job, :meth:`BackgroundJob.run`)."""
        with self._lock:
            job, self._ready = self._ready, None
        if job is not None and job.usable:
            return job
        if job is not None:
            job.dismiss(0.0)
        return BackgroundJob(None, None, None)

    @property
    def ready(self) -> BackgroundJob | None:
        """The process started ahead for the next job (None while there is none)."""
        return self._ready

    def wait_warm(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds until the process started ahead is warm; False if there is none."""
        job = self._ready
        return job is not None and job.warm.wait(timeout)

    def close(self, timeout: float = 5.0) -> None:
        """End the process started ahead (a running job is the app's to end)."""
        with self._lock:
            self._closed = True
            job, self._ready = self._ready, None
        if job is not None:
            job.dismiss(timeout)
