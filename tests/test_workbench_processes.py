"""A real ``rearrange workbench`` process ends every process it started when it is told to stop.

The workbench plans in a spawned child process (and multiprocessing starts a resource tracker).
SIGTERM (what service managers and containers send) and SIGINT must end them all, and a
planner child must not outlive a workbench killed outright (SIGKILL). Each test starts the
console script, presses Plan through viser's protocol, waits for the planner child, records the
whole process tree from /proc, signals the server and waits for every recorded process to end.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from conftest import ROOT, rearrange_command
from process_tree import alive as _alive
from process_tree import cmdline as _cmdline
from process_tree import descendants as _descendants
from process_tree import wait as _wait
from viser_protocol import ViserClient

from workbench.app import free_port as _free_port

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists() or sys.platform != "linux",
                                reason="walks /proc for the process tree")

GONE_TIMEOUT = 60.0
"""Seconds each process of the tree gets to end after the signal (typically well under 1 s)."""
SCENE = ROOT / "scenes" / "seven_objects.yaml"


class _Workbench:
    """``rearrange workbench SCENE`` as a subprocess, its output drained by threads."""

    def __init__(self, tmp_path: Path) -> None:
        self.port = _free_port()
        self.lines: list[str] = []
        self.proc = subprocess.Popen(
            rearrange_command() + ["workbench", str(SCENE), "--port", str(self.port), "--plans", str(tmp_path / "plans")],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path)
        threading.Thread(target=self._drain, daemon=True).start()
        _wait(lambda: any("workbench ready" in line for line in self.lines) or self.proc.poll() is not None, 120,
              "the workbench to start")
        assert self.proc.poll() is None, "".join(self.lines)

    def _drain(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line)

    def planner_children(self) -> dict[int, int]:
        return {p: s for p, s in _descendants(self.proc.pid).items() if "spawn_main" in _cmdline(p)}

    def cleanup(self, pids: dict[int, int]) -> None:
        """Kill whatever this test started that is still alive (after a failure)."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)
        for pid, start in pids.items():
            if _alive(pid, start):
                os.kill(pid, signal.SIGKILL)


def _plan_and_signal(tmp_path: Path, sig: int) -> tuple[_Workbench, dict[int, int]]:
    """Start the workbench, press Plan, wait for the planner child, record the tree, send ``sig``."""
    wb = _Workbench(tmp_path)
    tree: dict[int, int] = {}
    try:
        with ViserClient(wb.port, connect_timeout=30) as client:
            client.set_value("Time budget (s)", 600.0)
            client.click("Plan")
            planners = _wait(wb.planner_children, 60, "the planner child process")
            client.wait_for(lambda: "elapsed" in " ".join(str(e["props"].get("_markdown", ""))
                                                          for e in list(client.gui.values())), 60,
                            "the planner reporting progress")
            tree = _descendants(wb.proc.pid)
            assert set(planners) <= set(tree)
            assert all(_alive(p, s) for p, s in planners.items()), "the planner ended before the signal"
            assert not any("Solved" in str(e["props"].get("_markdown", "")) for e in list(client.gui.values()))
            os.kill(wb.proc.pid, sig)
            return wb, tree
    except BaseException:
        wb.cleanup(tree or _descendants(wb.proc.pid))
        raise


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_stop_signal_ends_the_workbench_and_every_process_it_started(tmp_path: Path, sig: int) -> None:
    wb, tree = _plan_and_signal(tmp_path, sig)
    try:
        assert wb.proc.wait(GONE_TIMEOUT) is not None
        for pid, start in tree.items():
            _wait(lambda: not _alive(pid, start), GONE_TIMEOUT, f"process {pid} ({_cmdline(pid)[:80]}) to end")
    finally:
        wb.cleanup(tree)


def test_a_planner_child_does_not_outlive_a_killed_workbench(tmp_path: Path) -> None:
    wb, tree = _plan_and_signal(tmp_path, signal.SIGKILL)
    try:
        wb.proc.wait(GONE_TIMEOUT)
        for pid, start in tree.items():
            _wait(lambda: not _alive(pid, start), GONE_TIMEOUT, f"process {pid} ({_cmdline(pid)[:80]}) to end")
    finally:
        wb.cleanup(tree)
