"""The Plan tab's budget and tree (issue #29), driven through viser's protocol as a browser drives it.

* a budget counts search time only: the job process and a raced plan's search workers are started and
  warmed when the workbench starts, before any plan, and a plan pressed before that warm-up is over
  still gets its whole budget for the search;
* a budget under the minimum, or a negative one, is refused with one line, and no job starts;
* a search that fails leaves no tree over the plan the player still shows;
* after a raced plan, the tree drawn is the winning search's.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from conftest import WORKBENCH_FAR as FAR
from conftest import WORKBENCH_PLAN_TIMEOUT, WORKBENCH_UI_TIMEOUT, workbench_pc_rrt_on_two_workers
from conftest import workbench_plan_status, workbench_solve
from process_tree import descendants

import planner
from workbench.geometry import mix
from workbench.plan_tab import MIN_TIME_BUDGET
from workbench.view import TREE_HAND_RGB, WHITE

WARM_TIMEOUT = 120.0
"""Seconds the job process started with the workbench gets to warm up (typically 3-5 s on two busy cores)."""
FIRST_PROGRESS_TIMEOUT = 5.0
"""Seconds from pressing Plan, once warm, to the first progress line (typically 0.6-0.9 s; about 5 s before the
warm-up, when the job process and its two workers were started on the click)."""


def _progress_lines(client) -> list[str]:
    """Every progress line ("elapsed … · iterations …") the client was sent, in order (even once cleared)."""
    with client.lock:
        return [s for seen in client.history.values() for s in seen if s.startswith("elapsed")]


def _elapsed(line: str) -> float:
    return float(re.match(r"elapsed \*\*([0-9.]+) s\*\*", line).group(1))


def _tree_nodes(client) -> list[dict]:
    with client.lock:
        return [node for name, node in client.scene.items() if name.startswith("/tree/")]


def _drawn_hand_nodes(client) -> int:
    """How many hand positions of tree nodes the client holds (the points of /tree/hand/*)."""
    with client.lock:
        return sum(len(node["props"]["points"]) // 3 for name, node in client.scene.items()
                   if name.startswith("/tree/hand/") and node["props"].get("points") is not None)


# ---------------------------------------------------------------------- the budget's minimum
@pytest.mark.parametrize(("budget", "line"), [
    (0.0, f"**Not solved** — a time budget of 0 s is too small: give at least {MIN_TIME_BUDGET:g} s"),
    (0.5, f"**Not solved** — a time budget of 0.5 s is too small: give at least {MIN_TIME_BUDGET:g} s"),
    (-3.0, f"**Not solved** — the time budget cannot be negative (-3 s): give at least {MIN_TIME_BUDGET:g} s"),
], ids=["zero", "under-the-minimum", "negative"])
def test_a_budget_under_the_minimum_is_refused_in_one_line_and_starts_no_job(app, client, budget: float, line: str):
    status = workbench_plan_status(client)
    # The field has no minimum: the browser would clamp a typed -3 to it silently (it showed 0.5).
    assert client.element(client.uuid("Time budget (s)"))["props"].get("min") is None
    client.set_value("Time budget (s)", budget)
    client.wait_for(lambda: app.plan_tab.budget.value == budget, WORKBENCH_UI_TIMEOUT, f"the budget set to {budget}")
    client.click("Plan")
    client.wait_for(lambda: client.markdown(status) == line, WORKBENCH_UI_TIMEOUT, f"the refusal {line!r}")
    assert "\n" not in client.markdown(status)
    assert app.wait_idle(WORKBENCH_UI_TIMEOUT)
    assert app.job is None and app.events == []                       # no job was started
    assert not any("Planning" in s for s in client.markdown_history(status))
    assert _progress_lines(client) == []


# ---------------------------------------------------------------------- the warm-up
def test_the_job_process_is_warm_before_the_first_plan_and_the_plan_reports_at_once(app, client):
    status = workbench_plan_status(client)
    assert app.wait_warm(WARM_TIMEOUT), "the job process started with the workbench did not warm up"
    standby = app.jobs.ready
    workers = int(app.plan_tab.workers.value)
    assert app.job is None and standby.running and standby.pid is not None    # warm, before any plan
    if workers > 1:   # the searches a raced plan needs are running already, under the job process
        assert len(descendants(standby.pid)) >= workers
    workbench_pc_rrt_on_two_workers(app, client, FAR, 30.0, endless=True)
    pressed = time.monotonic()
    client.click("Plan")
    first = client.wait_for(lambda: _progress_lines(client), WORKBENCH_PLAN_TIMEOUT, "the first progress line")[0]
    took = time.monotonic() - pressed
    assert app.job is standby                                        # the plan ran in the process started ahead
    assert took < FIRST_PROGRESS_TIMEOUT, f"the first progress line came {took:.2f} s after Plan"
    assert _elapsed(first) < 1.5, first                               # the search's clock, not the start-up's
    client.click("Cancel")
    client.wait_for(lambda: "cancelled" in client.markdown(status), WORKBENCH_PLAN_TIMEOUT, "the plan cancelled")


def test_a_plan_pressed_right_after_the_start_spends_its_budget_on_the_search(app, client):
    status = workbench_plan_status(client)
    budget = 2.0
    with app.lock:   # set on the server at once (no round trips): Plan is pressed well before the warm-up ends
        app.editor.move_object("target", *FAR, 0.0)
        tab = app.plan_tab
        tab.algorithm.value, tab.workers.value, tab.budget.value = "PC-RRT", 2, budget
        tab.k.value = tab.choices["PC-RRT"].default_settings().k
    assert not app.jobs.ready.warm.is_set(), "the test needs Plan pressed before the warm-up is over"
    pressed = time.monotonic()
    client.click("Plan")
    text = client.wait_for(lambda: "Not solved" in client.markdown(status) and client.markdown(status),
                           WORKBENCH_PLAN_TIMEOUT, "the plan's end")
    wall = time.monotonic() - pressed
    assert "budget" in text, text
    plan_time = float(re.search(r"after ([0-9.]+) s", text).group(1))
    iterations = int(re.search(r"\((\d+) iterations", text).group(1))
    lines = _progress_lines(client)
    # The whole budget went to the search: it searched for it (not for what the warm-up left of it), from its first
    # progress report on; the warm-up it waited for is the wall-clock time beyond the plan time.
    assert budget <= plan_time < budget + 1.0, text
    assert iterations > 20, text
    assert lines and _elapsed(lines[0]) < 1.5, lines[:1]
    assert wall > plan_time, (wall, plan_time)


def test_a_raced_plan_spends_its_budget_on_the_search_not_on_starting_workers():
    """At the planning layer: workers started for the race (none ahead) do not spend the budget."""
    scene = planner.load_scene(planner.scenes_dir() / "seven_objects.yaml")
    started = time.monotonic()
    result = planner.plan(scene, "pc_rrt", time_budget=1.0, seed=0, workers=2)
    wall = time.monotonic() - started
    assert result.reason == planner.StopReason.TIME_BUDGET
    assert 1.0 <= result.plan_time < 1.5 and wall > result.plan_time
    assert result.stats.iterations > 20      # the winner searched for the second it was given


# ---------------------------------------------------------------------- the tree
def test_a_failed_search_leaves_no_tree_and_the_player_keeps_the_previous_plan(app, client):
    status = workbench_solve(app, client)
    solved = app.current_plan()
    workbench_pc_rrt_on_two_workers(app, client, FAR, 2.0, endless=True)
    client.click("Plan")
    client.wait_for(lambda: _tree_nodes(client) and _progress_lines(client), WORKBENCH_PLAN_TIMEOUT,
                    "the failing search's tree and progress drawn")
    progress = client.markdown_uuid(lambda s: s.startswith("elapsed"))
    client.wait_for(lambda: client.markdown(status).startswith("**Not solved**"), WORKBENCH_PLAN_TIMEOUT, "Not solved")
    assert "budget" in client.markdown(status)
    client.wait_for(lambda: not _tree_nodes(client), WORKBENCH_UI_TIMEOUT, "the failed search's tree removed")
    assert app.view.tree_size() == 0
    client.wait_for(lambda: client.markdown(progress) == "", WORKBENCH_UI_TIMEOUT, "the failed search's progress cleared")
    # The player still holds the plan solved before, and shows it with no tree over it.
    assert app.current_plan() is solved and app.history == [solved]
    app.render_time(float(app.playback.times[len(app.playback) // 2]))
    assert app.playback.plan is solved and not _tree_nodes(client)


def test_the_tree_shown_after_a_raced_plan_is_the_winners(app, client):
    # Seed 10 on this placement: the second search solves in about 470 iterations, the first needs about 2,900.
    app.editor.move_object("target", 0.55, -0.3, 0.0)
    client.set_value("Workers (cores)", 2)
    client.set_value("Seed", 10)
    client.set_value("Time budget (s)", 60.0)
    client.wait_for(lambda: app.plan_tab.settings["workers"] == 2 and app.plan_tab.settings["seed"] == 10,
                    WORKBENCH_UI_TIMEOUT, "two workers, seed 10")
    workbench_solve(app, client)
    result = app.history[-1]
    assert result.stats.planner["workers"] == 2
    assert result.stats.planner["winner"] == 1, "the second search should win this race by far"
    size = result.stats.tree_size
    client.wait_for(lambda: _drawn_hand_nodes(client) == size, WORKBENCH_UI_TIMEOUT,
                    f"the winner's {size} nodes drawn (drawn: {_drawn_hand_nodes(client)})")
    assert app.view.tree_size() == size
    dim = mix(TREE_HAND_RGB, WHITE, 0.7)
    with client.lock:
        hands = [n for name, n in client.scene.items() if name.startswith("/tree/hand/")]
    client.wait_for(lambda: all(tuple(np.frombuffer(n["props"]["colors"], np.uint8)[:3]) == dim for n in hands),
                    WORKBENCH_UI_TIMEOUT, "the winner's tree dimmed under the solved plan")
