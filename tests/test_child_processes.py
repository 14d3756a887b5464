"""planner.util.ChildProcess, with real processes: messages in order, cancel, stop, and ending with the parent.

A child must not outlive its parent however the parent ends: SIGKILL (nothing of the parent runs), SIGTERM with
the default disposition (the parent just dies) and SIGTERM that a parent turns into Ctrl-C (as the command line
does), after which it stops its children itself.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from process_tree import alive, descendants, wait

from planner.util import ChildProcess, ParentLink, stop_all, wait_any

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="walks /proc for the process tree")

TESTS = Path(__file__).resolve().parent


# ---------------------------------------------------------------------- what the children run
def count(link: ParentLink, n: int) -> None:
    for i in range(n):
        link.send(i)


def echo(link: ParentLink) -> None:
    while (message := link.recv()) is not None:
        link.send(("echo", message))


def until_cancelled(link: ParentLink) -> None:
    link.send("started")
    while not link.cancel.is_set():
        time.sleep(0.01)
    link.send("cancelled")


def deaf(link: ParentLink) -> None:
    """Sends one message, then sleeps ten minutes, heeding no cancel."""
    link.send("started")
    time.sleep(600)


# ---------------------------------------------------------------------- in this process
def _next(child: ChildProcess, timeout: float = 30.0):
    """The child's next message, failing (not hanging) if none comes within ``timeout`` seconds."""
    assert wait_any([child], timeout), f"no message from the child within {timeout} s"
    return child.recv()


def test_a_child_sends_its_messages_in_order_and_its_end_is_seen() -> None:
    child: ChildProcess[int] = ChildProcess(count, 2000).start()
    got = []
    with pytest.raises(EOFError, match=r"exit code 0"):
        while True:
            got.append(_next(child))
    assert got == list(range(2000)) and child.exitcode == 0


def test_the_channel_goes_both_ways() -> None:
    child = ChildProcess(echo).start()
    try:
        for word in ("a", "b", "c"):
            child.send(word)
        assert [_next(child) for _ in range(3)] == [("echo", "a"), ("echo", "b"), ("echo", "c")]
        child.send(None)
        assert child.join(30) == 0
    finally:
        child.kill()


def test_cancel_stops_a_running_child_and_stop_ends_one_that_does_not_listen() -> None:
    listens, deafened = ChildProcess(until_cancelled).start(), ChildProcess(deaf).start()
    try:
        assert _next(listens) == "started" and _next(deafened) == "started"
        listens.cancel()
        assert _next(listens, 10) == "cancelled" and listens.join(10) == 0
        assert not deafened.cancelled
        began = time.monotonic()
        assert deafened.stop(grace=0.5, timeout=10) == -signal.SIGTERM   # cancelled, then terminated
        assert deafened.cancelled and time.monotonic() - began < 5
    finally:
        stop_all([listens, deafened], grace=0)


def test_wait_any_names_the_children_with_something_to_read() -> None:
    quiet, talks = ChildProcess(deaf).start(), ChildProcess(count, 1).start()
    try:
        assert _next(quiet) == "started"
        deadline = time.monotonic() + 60
        while not (ready := wait_any([quiet, talks], 0.5)) and time.monotonic() < deadline:
            pass
        assert ready == [talks] and talks.recv() == 0
    finally:
        stop_all([quiet, talks], grace=0)


def test_a_child_ignores_a_terminal_ctrl_c_its_parent_decides() -> None:
    child = ChildProcess(until_cancelled).start()
    try:
        assert _next(child) == "started"
        os.kill(child.pid, signal.SIGINT)
        time.sleep(0.5)
        assert child.alive
        child.cancel()
        assert _next(child, 10) == "cancelled"
    finally:
        child.stop(grace=5)


# ---------------------------------------------------------------------- a parent of its own, signalled
PARENT = """
import signal, sys, time
sys.path.insert(0, {tests!r})
from planner.util import ChildProcess, stop_all, wait_any
import test_child_processes as t

if {handled!r}:
    def interrupt(*_):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, interrupt)
children = [ChildProcess(t.deaf).start() for _ in range(2)]
try:
    for c in children:
        assert wait_any([c], 60) and c.recv() == "started"
    print(" ".join(str(c.pid) for c in children), flush=True)
    time.sleep(600)
except KeyboardInterrupt:
    sys.exit(130)
finally:
    stop_all(children, grace=1.0)
"""


def _parent_with_children(handled: bool) -> tuple[subprocess.Popen, dict[int, int]]:
    proc = subprocess.Popen([sys.executable, "-c", PARENT.format(tests=str(TESTS), handled=handled)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    assert line.strip(), proc.stderr.read() if proc.stderr else ""
    pids = [int(p) for p in line.split()]
    tree = descendants(proc.pid)
    assert set(pids) <= set(tree) and all(alive(p, tree[p]) for p in pids)
    return proc, {p: tree[p] for p in pids}


@pytest.mark.parametrize("sig, handled, code", [(signal.SIGKILL, False, -signal.SIGKILL),
                                                 (signal.SIGTERM, False, -signal.SIGTERM),
                                                 (signal.SIGTERM, True, 130)],
                         ids=["SIGKILL", "SIGTERM", "SIGTERM-as-Ctrl-C"])
def test_children_end_with_their_parent(sig: int, handled: bool, code: int) -> None:
    proc, children = _parent_with_children(handled)
    try:
        proc.send_signal(sig)
        assert proc.wait(30) == code
        for pid, start in children.items():   # each child sleeps ten minutes unless it ends with its parent
            wait(lambda pid=pid, start=start: not alive(pid, start), 10, f"child {pid} to end after its parent's {sig.name}")
    finally:
        proc.kill()   # nothing once it has ended and been waited for
        proc.wait(10)
        for pid in [p for p, start in children.items() if alive(p, start)]:
            os.kill(pid, signal.SIGKILL)


# ---------------------------------------------------------------------- the workbench's job messages
class _Link:
    """A ParentLink's stand-in that keeps what is sent."""

    def __init__(self) -> None:
        import threading

        self.sent: list = []
        self.cancel = threading.Event()

    def send(self, message: object) -> None:
        self.sent.append(message)


def test_a_workbench_job_sends_typed_messages_a_final_one_last() -> None:
    from workbench.state import JobKind
    from workbench.worker import JobMessage, Report, child_main

    link = _Link()
    child_main(link, JobKind.PLAN, {"scene": {"format": "no-such-format"}, "base_dir": str(TESTS), "algorithm": "pc_rrt",
                                    "time_budget": 1.0})
    assert link.sent == [JobMessage(Report.REFUSED, link.sent[0].value)] and link.sent[0].report.final
    assert link.sent[0].value.startswith("format: needs 'rearrangement-scene/1'")
    assert f"plan:{link.sent[0].report}" == "plan:refused" == f"plan:{link.sent[0].report.value}"  # the app's events


def test_threads_waiting_for_one_child_all_see_its_end():
    """Several threads join one child at once (the workbench's monitor and its close() do): each sees the exit code.
    ``multiprocessing`` alone gives the thread whose ``waitpid`` comes second None for a child that has ended."""
    import threading

    for _ in range(6):
        child = ChildProcess(count, 0).start()
        codes: list = []
        threads = [threading.Thread(target=lambda: codes.append((child.join(30), child.alive))) for _ in range(8)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(60)
        assert codes == [(0, False)] * 8
