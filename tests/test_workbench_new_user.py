"""A new user's session in Chromium, as issue #29's trial went, step by step: every defect that trial met is gone.

One page at 1280×800 on tests/data/first_push.yaml, driven as a person would (tabs, fields, buttons,
downloads), each step checking what the user sees. The defects have their own, finer tests too
(test_workbench_downloads, _budget, _goal, _small_defects, _scene_list, _settings, _compare); this is the
trial itself, in the order a newcomer meets them:

1. a scene file added on disk is listed after a page reload;
2. a budget under the minimum is refused in one line; the first plan reports within seconds and solves;
3. *Download plan* saves the plan, which replays from another folder; *Download run* saves the MuJoCo run,
   which ``rearrange replay`` refuses in one line;
4. the goal has x and y fields; typing ``abc`` keeps a number and says so; an edit marks the plan stale;
5. the links that push are links; the settings for MuJoCo are there; a failed search leaves no tree;
6. a comparison of the scene fills its table and plot, and opens a run in the Player.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

from chromium import GUI_THROTTLE_PAUSE_MS, labelled, needs_chromium, one_browser_at_a_time, wait, workbench_page

import planner
from planner import scenes_dir
from planner.cli import main as rearrange

STEP_MS = 90_000
"""Milliseconds a step waits for what it expects (a plan, a MuJoCo run): generous, for a loaded machine."""


def _tab(page, name: str) -> None:
    page.get_by_role("tab", name=name, exact=True).click()


def _button(page, name: str) -> None:
    page.get_by_role("button", name=name, exact=True).click()


def _type(page, label: str, text: str) -> None:
    box = labelled(page, label).first
    box.fill(text)
    box.press("Tab")
    page.wait_for_timeout(GUI_THROTTLE_PAUSE_MS)


def _download(page, button: str, folder: Path) -> Path:
    with page.expect_download() as info:
        _button(page, button)
    path = folder / info.value.suggested_filename
    info.value.save_as(path)
    return path


def _scene_list(page, app) -> None:
    from playwright.sync_api import expect

    shutil.copy(scenes_dir() / "low_clutter.yaml", app.workspace.scenes / "low_clutter.yaml")
    page.reload()
    page.wait_for_function("() => window.__viserSceneTree !== undefined"
                           " && !document.body.innerText.includes('Connecting...')", timeout=30_000)
    labelled(page, "Scene").first.click()
    expect(page.get_by_role("option", name="low_clutter.yaml", exact=True)).to_be_visible(timeout=15_000)
    page.keyboard.press("Escape")


def _plan(page, app) -> float:
    """Refuse a zero budget, then plan with 20 s; return the seconds from the click to the first progress line."""
    from playwright.sync_api import expect

    _tab(page, "Plan")
    _type(page, "Time budget (s)", "0")
    _button(page, "Plan")
    expect(page.get_by_text("a time budget of 0 s is too small: give at least 1 s")).to_be_visible()
    _type(page, "Time budget (s)", "20")
    wait(lambda: app.plan_tab.budget.value == 20, 30, "the budget typed")
    pressed = time.monotonic()
    _button(page, "Plan")
    page.get_by_text("elapsed", exact=False).first.wait_for(timeout=STEP_MS)
    first = time.monotonic() - pressed
    expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=STEP_MS)
    return first


def _downloads(page, app, tmp_path: Path) -> None:
    from playwright.sync_api import expect

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    _tab(page, "Files")
    plan_file = _download(page, "Download plan", elsewhere)
    plan = planner.load_plan(plan_file)
    assert plan.success and plan.actions and plan.stats.run is None
    assert rearrange(["replay", str(plan_file)]) == 0
    if not app.player.can_execute():
        return   # no mujoco extra: nothing to run
    _tab(page, "Player")
    _button(page, "Execute in MuJoCo")
    expect(page.get_by_text("MuJoCo (open-loop):", exact=False)).to_be_visible(timeout=STEP_MS)
    _tab(page, "Files")
    run_file = _download(page, "Download run", elsewhere)
    assert json.loads(run_file.read_text())["stats"]["mujoco_run"] is not None
    assert rearrange(["replay", str(run_file)]) == 2


def _edits(page, app) -> None:
    from playwright.sync_api import expect

    _tab(page, "Scene")
    _type(page, "Goal x (m)", "0.30")
    wait(lambda: app.editor.data["goal"]["position"][0] == 0.30, 30, "the goal's x typed")
    pose = labelled(page, "Pose x, y, θ")
    pose.nth(0).fill("abc")
    pose.nth(0).press("Tab")
    expect(page.get_by_text("Pose x needs a number: kept 0.42.")).to_be_visible()
    assert pose.nth(0).input_value() == "0.42"
    _tab(page, "Player")
    expect(page.get_by_text("Stale plan", exact=False)).to_be_visible()


def _pushing_links_and_a_failed_tree(page, app) -> None:
    from playwright.sync_api import expect

    row = page.get_by_role("row").filter(has_text="links that push")
    expect(row).to_be_visible()
    pushing = row.inner_text().split("links that push", 1)[1]
    assert pushing.strip() and not {name for name in app.editor.object_names if name in pushing}
    # PC-RRT with the hand slowed to 2 mm/s cannot solve in 2 s: a search that fails, as the first trial's did
    _tab(page, "Plan")
    labelled(page, "Algorithm").first.click()
    page.get_by_role("option", name="PC-RRT", exact=True).click()
    page.get_by_text("For MuJoCo or a robot").click()
    expect(page.get_by_text("Refuse pushes that tip objects")).to_be_visible()
    _type(page, "More settings", "actions.max_speed=0.002")
    _type(page, "Time budget (s)", "2")
    wait(lambda: app.plan_tab.budget.value == 2 and app.plan_tab.changes.value, 30, "the budget and settings typed")
    _button(page, "Plan")
    expect(page.get_by_text("Not solved", exact=True)).to_be_visible(timeout=STEP_MS)
    page.wait_for_function("() => window.__viserSceneTree.getState()['/tree'] === undefined", timeout=30_000)
    _type(page, "More settings", "")


def _compare(page, app) -> None:
    from playwright.sync_api import expect

    _tab(page, "Compare")
    for info in planner.planners():
        if info.available():
            box = labelled(page, info.label, "input[@type='checkbox']").first
            box.set_checked(info.name == "push_rrt")
            page.wait_for_timeout(GUI_THROTTLE_PAUSE_MS)
    _type(page, "Seeds per planner", "2")
    _type(page, "Budget per run (s)", "10")
    try:
        wait(lambda: app.compare.algorithms() == ["push_rrt"] and app.compare.runs.value == 2, 30, "the choices")
    except AssertionError as exc:
        raise AssertionError(f"{exc}: the server has {app.compare.algorithms()} ticked and "
                             f"{app.compare.runs.value!r} seeds") from None
    _button(page, "Compare")
    expect(page.get_by_text("Compared", exact=True)).to_be_visible(timeout=STEP_MS)
    expect(page.get_by_role("cell", name="2/2 (100%)")).to_be_visible()
    expect(page.locator(".uplot canvas").first).to_be_visible()
    _button(page, "Open run in Player")
    seeds = {r["seed"] for r in app.compare.records}
    wait(lambda: app.state.plan is not None and app.state.plan.seed in seeds and app.state.plan.algorithm == "push_rrt",
         30, "the run in the player")


@needs_chromium
@one_browser_at_a_time
def test_a_new_user_s_session_meets_none_of_the_first_trial_s_defects(app, tmp_path: Path):
    with workbench_page(app, tmp_path, width=1280, height=800, accept_downloads=True) as page:
        _scene_list(page, app)
        first_progress = _plan(page, app)
        assert first_progress < 10.0, f"the first progress line came {first_progress:.1f} s after Plan"
        _downloads(page, app, tmp_path)
        _edits(page, app)
        _pushing_links_and_a_failed_tree(page, app)
        _compare(page, app)
    assert not [kind for kind, value in app.events if kind.endswith(":crashed")]

