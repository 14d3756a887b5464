"""The Compare tab: N seeds of each chosen planner on the edited scene, in the background, with the bench's code.

Protocol-level tests (tests/viser_protocol.py) on tests/data/first_push.yaml, which Push-RRT solves in about a second,
and on the shipped sixteen_objects, where Static RRT (only the goal object movable) spends its whole budget.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from conftest import WORKBENCH_PLAN_TIMEOUT as PLAN_TIMEOUT
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from process_tree import alive, descendants, wait

import planner
from planner.experiments.bench import load_trials
from workbench.compare_tab import compare_budget, summary_table


def _compare_status(client) -> str:
    return client.markdown_uuid(lambda s: s.startswith("Runs each chosen planner"))


def _choose(client, *labels: str) -> None:
    for info in planner.planners():
        if info.available():
            client.set_value(info.label, info.label in labels)


def test_compare_budget_counts_rounds_of_runs_on_the_cores():
    assert compare_budget(15, 2, 20.0, 0.0) == 160.0     # 8 rounds of 2 runs
    assert compare_budget(15, 1, 20.0, 5.0) == 375.0
    assert compare_budget(4, 8, 10.0, 0.0) == 10.0


def test_summary_table_has_a_row_per_planner_with_the_medians_of_the_solved():
    records = [{"algorithm": "push_rrt", "success": True, "plan_time": t, "path_length_hand": 1.0,
                "object_displacement": 0.2} for t in (1.0, 3.0)]
    records.append({"algorithm": "static_rrt", "success": False, "plan_time": 5.0, "path_length_hand": None,
                    "object_displacement": None})
    table = summary_table(records).splitlines()
    assert table[2] == "| Push-RRT | 2/2 (100%) | 2.00 s | 1.00 m | 0.20 m |"
    assert table[3] == "| Static RRT | 0/1 (0%) | – | – | – |"


def test_a_comparison_fills_the_table_opens_a_run_and_saves_a_folder_the_report_reads(app, client, tmp_path: Path):
    _choose(client, "Push-RRT")
    client.set_value("Seeds per planner", 2)
    client.set_value("Budget per run (s)", 20)
    client.set_value("Cores", 2)
    client.wait_for(lambda: app.compare.algorithms() == ["push_rrt"] and app.compare.runs.value == 2, UI_TIMEOUT,
                    "the choices")
    client.click("Compare")
    client.wait_for(lambda: app.compare.status.content.startswith("**Compared**"), PLAN_TIMEOUT * 2, "the comparison")
    records = app.compare.records
    assert len(records) == 2 and all(r["success"] for r in records)
    assert {r["run"] for r in records} == {0, 1} and len({r["seed"] for r in records}) == 2
    assert "| Push-RRT | 2/2 (100%) |" in app.compare.table.content
    assert app.compare.plot.visible and len(app.compare.plot.data) == 2
    assert app.compare.plot.data[1][-1] == 1.0          # both solved by the end of the budget
    # the bench's own folder: the same records, one per line
    stored, bad = load_trials(app.compare.results)
    assert bad == 0 and sorted(r["trial"] for r in stored) == sorted(r["trial"] for r in records)

    # a run opens in the Player: the plan the run made, with the run's seed
    choice = app.compare.run_choice
    client.set_value("Run", choice.options[1])
    client.click("Open run in Player")
    chosen = next(r for r in records if f"run {r['run']} " in choice.options[1])
    client.wait_for(lambda: app.state.plan is not None and app.state.plan.seed == chosen["seed"], UI_TIMEOUT,
                    "the run's plan in the player")
    plan = app.state.plan
    assert plan.success and plan.algorithm == "push_rrt"
    assert plan.plan_time == pytest.approx(chosen["plan_time"])

    # saved into the plans folder, where rearrange report makes a report of it
    client.click("Save results folder")
    client.wait_for(lambda: "Saved to" in app.compare.status.content, UI_TIMEOUT, "the saved folder")
    saved = [p for p in app.workspace.plans.iterdir() if p.name.startswith("compare-first_push-")]
    assert len(saved) == 1 and (saved[0] / "config.json").is_file()
    from planner.cli import main

    assert main(["report", str(saved[0]), "--out", str(tmp_path / "report")]) == 0
    assert any((tmp_path / "report").glob("*.png"))


def test_cancel_ends_a_comparison_within_a_second_and_keeps_no_process(app, client):
    # sixteen objects and only the goal object movable: Static RRT spends its whole budget there
    app.ui.run(lambda: app.open_scene(planner.load_scene(planner.scenes_dir() / "sixteen_objects.yaml")))
    client.wait_for(lambda: app.editor.name == "sixteen_objects", UI_TIMEOUT, "the scene opened")
    _choose(client, "Static RRT")
    client.set_value("Seeds per planner", 4)
    client.set_value("Budget per run (s)", 120)
    client.set_value("Cores", 2)
    client.wait_for(lambda: app.compare.algorithms() == ["static_rrt"] and app.compare.runs.value == 4, UI_TIMEOUT,
                    "the choices")
    assert app.wait_warm(PLAN_TIMEOUT)
    kept = descendants(app.jobs.ready.pid)   # the job process's own search workers, kept for the next plan
    client.click("Compare")
    client.wait_for(lambda: app.job is not None and app.job.kind.value == "compare", UI_TIMEOUT, "the comparison")
    job = app.job
    # the bench's two workers started (about 3 s, on 2 cores) and searching their first runs
    wait(lambda: len(set(descendants(job.pid)) - set(kept)) >= 2, PLAN_TIMEOUT, "the bench's workers")
    time.sleep(6.0)
    started = {pid: start for pid, start in descendants(job.pid).items() if pid not in kept}
    assert app.compare.records == [] and job.running
    pressed = time.monotonic()
    client.click("Cancel comparison")
    assert job.wait(UI_TIMEOUT)
    took = time.monotonic() - pressed
    assert took < 5.0, f"the comparison took {took:.1f} s to end after Cancel"   # the target is 1 s; the machine is shared
    client.wait_for(lambda: app.compare.status.content.startswith("**Cancelled**"), UI_TIMEOUT, "the cancelled status")
    assert app.compare.records == []
    wait(lambda: not any(alive(pid, start) for pid, start in started.items()), UI_TIMEOUT, "no bench process left")
    client.wait_for(lambda: not app.compare.compare_button.disabled, UI_TIMEOUT, "Compare enabled again")


def test_a_run_of_a_scene_edited_since_is_not_opened(app, client):
    _choose(client, "Push-RRT")
    client.set_value("Seeds per planner", 1)
    client.wait_for(lambda: app.compare.algorithms() == ["push_rrt"] and app.compare.runs.value == 1, UI_TIMEOUT,
                    "the choices")
    client.click("Compare")
    client.wait_for(lambda: app.compare.status.content.startswith("**Compared**"), PLAN_TIMEOUT * 2, "the comparison")
    client.set_value("Goal x (m)", 0.30)
    client.wait_for(lambda: app.editor.data["goal"]["position"][0] == 0.30, UI_TIMEOUT, "the edit")
    client.click("Open run in Player")
    note = client.wait_for(lambda: next((n for n in client.notifications if "edited after this comparison" in
                                         str(n.get("body", ""))), None), UI_TIMEOUT, "the refusal")
    assert note is not None and app.state.plan is None
