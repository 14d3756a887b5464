"""A plan pressed again reports as soon as the first: the job process and its raced search workers serve many plans.

* in the workbench, the next job runs in the process of the job before (if that one ended cleanly), on the same
  search workers, and its first progress line comes at once; after a crashed job the next one gets a fresh process;
* at the planning layer, a race's workers go back to the process's pool and the next race takes them: the plan is
  the same as fresh workers (or a fresh process) make, and a cancelled race leaves nothing cancelled for the next;
* the pool's workers end with the process that planned, which exits promptly.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from conftest import WORKBENCH_FAR as FAR
from conftest import WORKBENCH_NEAR as NEAR
from conftest import WORKBENCH_PLAN_TIMEOUT, WORKBENCH_UI_TIMEOUT, easy_scene, workbench_plan_status
from conftest import workbench_endless, workbench_pc_rrt_on_two_workers
from process_tree import alive, cmdline, descendants, wait

import planner
from planner.planning import parallel

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="walks /proc for the process tree")

WARM_TIMEOUT = 120.0
"""Seconds the job process started with the workbench gets to warm up (typically 3-5 s on two busy cores)."""
REPLAN_PROGRESS_TIMEOUT = 5.0
"""Seconds from pressing Plan again to the plan's first progress line (typically 0.5-0.7 s, as the first plan's;
about 3 s when each plan started a new job process and new search workers)."""


# ---------------------------------------------------------------------- the workbench
def _search_workers(pid: int) -> set[int]:
    """The spawned processes under the job process ``pid``: its raced search workers."""
    return {p for p in descendants(pid) if "spawn_main" in cmdline(p)}


def _press_plan(app, client) -> tuple[object, float]:
    """Press Plan; wait for the new job's first progress line; return the job and the seconds that took."""
    before = app.state.job
    pressed = time.monotonic()
    client.click("Plan")
    client.wait_for(lambda: app.state.job is not before and app.state.job is not None
                    and app.plan_tab.progress.content.startswith("elapsed"), WORKBENCH_PLAN_TIMEOUT,
                    "the new plan's first progress line")
    return app.state.job, time.monotonic() - pressed


def _ended(app, count: int) -> tuple[str, object]:
    """Wait for the ``count``-th job's final event; return it."""
    wait(lambda: len(app.events) >= count, WORKBENCH_PLAN_TIMEOUT, f"job {count}'s end")
    return app.events[count - 1]


def _solve_near(app, client, status: str, what: str) -> None:
    """Plan for the target at :data:`NEAR` (no endless settings, 30 s) and wait until it is solved."""
    app.editor.move_object("target", *NEAR, 0.0)
    workbench_endless(app, client, False)
    client.set_value("Time budget (s)", 30.0)
    client.wait_for(lambda: app.plan_tab.budget.value == 30.0, WORKBENCH_UI_TIMEOUT, "a budget of 30 s")
    client.click("Plan")
    client.wait_for(lambda: client.markdown(status).startswith("**Solved**"), WORKBENCH_PLAN_TIMEOUT, what)


def test_a_plan_pressed_again_runs_in_the_same_process_on_the_same_workers_and_reports_at_once(app, client):
    status = workbench_plan_status(client)
    assert app.wait_warm(WARM_TIMEOUT)
    workbench_pc_rrt_on_two_workers(app, client, FAR, 30.0, endless=True)
    first, _ = _press_plan(app, client)
    workers = wait(lambda: len(ws := _search_workers(first.pid)) >= 2 and ws, WORKBENCH_UI_TIMEOUT, "two search workers")
    client.click("Cancel")
    client.wait_for(lambda: "cancelled" in client.markdown(status), WORKBENCH_PLAN_TIMEOUT, "the first plan cancelled")
    assert _ended(app, 1) == ("plan:done", False)

    # Pressed again at once: the same process and workers, the first progress line at once, and the cancel of the
    # plan before does not stop this one: it searches for its whole budget.
    client.set_value("Time budget (s)", 2.0)
    client.wait_for(lambda: app.plan_tab.budget.value == 2.0, WORKBENCH_UI_TIMEOUT, "a budget of 2 s")
    assert app.jobs.ready is not None and app.jobs.ready.pid == first.pid   # kept as the next job's process
    second, took = _press_plan(app, client)
    assert second is not first and second.pid == first.pid
    assert took < REPLAN_PROGRESS_TIMEOUT, f"the second plan's first progress line came {took:.2f} s after Plan"
    assert _search_workers(second.pid) == workers                            # the same search workers
    text = client.wait_for(lambda: client.markdown(status).startswith(("**Not solved**", "**Solved**"))
                           and client.markdown(status), WORKBENCH_PLAN_TIMEOUT, "the second plan's end")
    assert text.startswith("**Not solved**") and "cancelled" not in text, text
    result = second.final[1]
    assert result.reason == planner.StopReason.TIME_BUDGET and result.plan_time >= 2.0 and result.stats.iterations > 20

    # A third, solved, in the same process still.
    _solve_near(app, client, status, "a third plan solved")
    assert app.state.job.pid == first.pid and app.events[-1] == ("plan:done", True)


def test_after_a_crashed_job_the_next_job_gets_a_fresh_process_and_plans(app, client):
    status = workbench_plan_status(client)
    assert app.wait_warm(WARM_TIMEOUT)
    workbench_pc_rrt_on_two_workers(app, client, FAR, 300.0, endless=True)
    job, _ = _press_plan(app, client)
    tree = descendants(job.pid)
    os.kill(job.pid, signal.SIGKILL)
    client.wait_for(lambda: "failed" in client.markdown(status), WORKBENCH_UI_TIMEOUT, "the failure in the plan status")
    assert _ended(app, 1)[0] == "plan:crashed"
    wait(lambda: not any(alive(p, s) for p, s in tree.items()), 10.0, "the killed job's search workers to end")
    standby = wait(lambda: app.jobs.ready, WORKBENCH_UI_TIMEOUT, "a new process for the next job")
    assert standby.pid != job.pid and app.wait_warm(WARM_TIMEOUT)
    assert not _search_workers(standby.pid) & set(tree)
    _solve_near(app, client, status, "a plan solved")
    assert app.state.job.pid == standby.pid


def test_the_job_processes_keep_a_cleanly_ended_jobs_process_for_the_next_and_close_ends_it():
    """Without the app: a refused job's process becomes the next standby; the old job no longer cancels or kills it."""
    from workbench.jobs import JobProcesses, Report
    from workbench.state import JobKind

    jobs = JobProcesses(lambda: 1)
    jobs.prepare()
    try:
        assert jobs.wait_warm(WARM_TIMEOUT)
        pid = jobs.ready.pid
        for n in range(2):
            job = jobs.take()
            assert job.pid == pid
            reports: list = []

            def on_message(report, value, job=job, reports=reports) -> None:
                reports.append(report)
                if report.final:
                    jobs.prepare_next(job)

            job.run(JobKind.PLAN, {"scene": {"format": "no-such-format"}, "base_dir": ".", "algorithm": "pc_rrt",
                                   "time_budget": 1.0}, on_message)
            assert job.wait(WORKBENCH_PLAN_TIMEOUT) and reports == [Report.REFUSED], (n, reports)
            assert jobs.wait_warm(WARM_TIMEOUT) and jobs.ready.pid == pid and jobs.ready is not job
            job.cancel()    # the job is over: its process, the next job's now, is not cancelled, nor killed
            job.kill()
            assert not jobs.ready._child.cancelled and jobs.ready._child.alive and jobs.ready.usable
        process = jobs.ready._child
    finally:
        jobs.close()
    assert process.join(10) is not None, "the kept process did not end with close()"


# ---------------------------------------------------------------------- the planning layer
def _plan(workers: int = 2, cancel=None, progress=None) -> planner.PlanResult:
    return planner.plan(easy_scene(), "push_rrt", seed=0, time_budget=300, max_iterations=400, workers=workers,
                        cancel=cancel, progress=progress)


def _same_plan(a: planner.PlanResult, b: planner.PlanResult) -> bool:
    return (len(a.states) == len(b.states) and a.stats.planner["winner"] == b.stats.planner["winner"]
            and all(np.array_equal(x.q, y.q) and np.array_equal(x.poses, y.poses) for x, y in zip(a.states, b.states))
            and [x.action for x in a.actions] == [y.action for y in b.actions])


def _pooled() -> list[int]:
    return sorted(c.pid for c in parallel._POOL)


def _plan_in_a_fresh_process() -> planner.PlanResult:
    return _plan()


def test_reused_search_workers_plan_exactly_as_fresh_ones_and_as_a_fresh_process():
    parallel.release_workers()   # none left by an earlier test: the first race starts its own
    fresh = _plan()
    workers = _pooled()
    assert len(workers) == 2, "a race's workers go back to the pool"
    again = _plan()
    assert _pooled() == workers, "the second race ran on the first one's workers"
    assert fresh.success and _same_plan(fresh, again)
    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"), max_tasks_per_child=1) as pool:
        elsewhere = pool.submit(_plan_in_a_fresh_process).result(300)
    assert _same_plan(fresh, elsewhere)


def test_a_cancelled_race_leaves_its_workers_ready_and_nothing_cancelled_for_the_next_race():
    reference = _plan()
    workers = _pooled()
    before = threading.Event()
    before.set()   # cancelled before the race starts
    assert _plan(cancel=before).reason == planner.StopReason.CANCELLED
    during = threading.Event()
    cancelled = planner.plan(planner.load_scene(planner.scenes_dir() / "seven_objects.yaml"), "pc_rrt", seed=0,
                             time_budget=300, workers=2, cancel=during, progress=lambda p: during.set())
    assert cancelled.reason == planner.StopReason.CANCELLED and cancelled.plan_time < 30
    assert _pooled() == workers, "cancelled races keep their workers"
    after = _plan()
    assert after.success and _same_plan(reference, after)
    assert _pooled() == workers


def fails_but_in_worker_zero(problem: planner.PlanningProblem, search: planner.Search) -> planner.PlanResult:
    """A planner (module-level: it travels to the workers) that fails at once in every worker but worker 0 (the
    plan's own seed, 0), which searches until cancelled."""
    if search.seed != 0:
        raise ValueError("a bug in the planner")
    while search.interrupted() is None:
        time.sleep(0.01)
    start = problem.start
    return search.finish(reason=planner.StopReason.CANCELLED, states=[planner.PlanState(0.0, start.q, start.poses)])


def test_a_race_a_worker_fails_in_keeps_the_others_and_the_next_race_plans_as_ever():
    reference = _plan()
    workers = _pooled()
    info = planner.PlannerInfo("fails_but_in_worker_zero", "Fails but in worker 0", "a test's", replays=False,
                               shortcuts=False)
    planner.register(info, fails_but_in_worker_zero)
    try:
        with pytest.raises(planner.RearrangementError, match=r"^worker 1 failed: ValueError: a bug in the planner$"):
            planner.plan(easy_scene(), info.name, seed=0, time_budget=300, workers=2)
    finally:
        planner.unregister(info.name)
    kept = _pooled()
    assert len(kept) == 1 and set(kept) < set(workers), "worker 0, cancelled, is kept; worker 1, failed, is not"
    gone = (set(workers) - set(kept)).pop()
    wait(lambda: not Path(f"/proc/{gone}").exists() or "spawn_main" not in cmdline(gone), 10, "the failed worker to end")
    after = _plan()
    assert _same_plan(reference, after) and set(kept) < set(_pooled())


SCRIPT = """
import os, sys, time
sys.path.insert(0, {tests!r})
import planner
from planner.planning import parallel
from conftest import easy_scene

if __name__ == "__main__":
    for _ in range(2):
        planner.plan(easy_scene(), "push_rrt", seed=0, time_budget=300, max_iterations=400, workers=2)
    print(" ".join(str(c.pid) for c in parallel._POOL), flush=True)
"""


def test_a_script_that_plans_on_workers_exits_promptly_and_its_workers_end(tmp_path: Path):
    script = tmp_path / "plans.py"
    script.write_text(SCRIPT.format(tests=str(Path(__file__).resolve().parent)))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    try:
        line = proc.stdout.readline()
        pids = [int(p) for p in line.split()]
        assert len(pids) == 2, (line, proc.stderr.read())
        printed = time.monotonic()
        assert proc.wait(30) == 0, proc.stderr.read()
        assert time.monotonic() - printed < 10, "the script took long to exit after its plans"
        assert proc.stderr.read().strip() == ""
        wait(lambda: not any(Path(f"/proc/{p}").exists() and "spawn_main" in cmdline(p) for p in pids), 10,
             "the pool's workers to end with the script")
    finally:
        proc.kill()
        proc.wait(10)
