"""Issue #29's smaller defects: a non-number typed into a number field, overlapping path labels, objects among the
"links that push", a MuJoCo run's flickering timeline, and a plan left playing over the scene edited after it.

Protocol-level tests use the ``app`` and ``client`` fixtures (tests/conftest.py, tests/viser_protocol.py); the
Chromium ones (tests/chromium.py) what the user sees.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from chromium import labelled, needs_chromium, one_browser_at_a_time, still_screenshot, workbench_page
from chromium import wait as _wait
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_solve as _solve

from planner import PlanResult, PlanState, PlanStats, build_robot, contact_intervals, load_scene
from planner.planning.types import RunRecord
from workbench.playback import Playback
from workbench.player_tab import STALE, TIMELINE_CAPTION
from workbench.timeline import MERGE_GAP_STEPS, MERGED_NOTE, merge_gaps

DATA = Path(__file__).resolve().parent / "data"


# ---------------------------------------------------------------------- a non-number in a number field
def test_viser_passes_no_non_number_of_a_number_field_to_the_app(app, client):
    """What viser does with a non-number for a number field: its browser client sends nothing for text that is no
    finite number (``finiteNumberOrNull``), and its server drops a value it cannot make a float of before any
    callback runs. So the app never sees one, and keeps the value it had; the browser's field is the Chromium
    test's business."""
    pose, goal = list(app.editor.object("target")["pose"]), list(app.editor.data["goal"]["position"])
    for label, bad in (("Goal x (m)", "abc"), ("Goal x (m)", None), ("Pose x, y, θ", ["abc", -0.13, 0.0]),
                       ("Pose x, y, θ", None), ("Mass (kg)", "abc")):
        client.set_value(label, bad)
    client.set_value("Goal y (m)", -0.25)   # a number after them: applied, so the messages before it were handled
    client.wait_for(lambda: app.editor.data["goal"]["position"] == [goal[0], -0.25], UI_TIMEOUT, "the goal's y")
    assert app.editor.object("target")["pose"] == pose and app.editor.object("target")["mass"] == 0.3
    assert app.scene_tab.goal_x.value == goal[0] and tuple(app.scene_tab.object_pose.value) == tuple(pose)
    assert not [n for n in client.notifications if n.get("title") == "Internal error"]


@needs_chromium
@one_browser_at_a_time
def test_abc_in_a_number_field_keeps_the_number_and_says_it_needs_one(app, tmp_path: Path):
    notes = "() => Array.from(document.querySelectorAll('.wb-needs-number')).map(e => e.textContent)"
    with workbench_page(app, tmp_path) as page:
        pose = labelled(page, "Pose x, y, θ")
        pose.nth(0).fill("abc")
        assert pose.nth(0).input_value() == ""          # what viser's field shows while typing: nothing
        pose.nth(0).press("Tab")
        # What the page shows the moment the line appears, read in one go (the line goes after a few seconds).
        seen = page.wait_for_function(f"""() => {{
            const n = Array.from(document.querySelectorAll('.wb-needs-number'));
            if (n.length === 0) return null;
            const r = n[0].getBoundingClientRect();
            return {{texts: ({notes})(), shown: r.width > 0 && r.bottom > 0 && r.top < window.innerHeight}};
        }}""", timeout=UI_TIMEOUT * 1000).json_value()
        assert seen["texts"] == ["Pose x needs a number: kept 0.42."] and seen["shown"]
        assert pose.nth(0).input_value() == "0.42"
        assert app.editor.object("target")["pose"] == [0.42, -0.13, 0.0]
        page.screenshot(path=str(tmp_path / "needs_a_number.png"))

        radius = labelled(page, "Goal radius (m)")
        radius.fill("")
        radius.press("Enter")
        page.wait_for_function(f"() => ({notes})()[0] === 'Goal radius (m) needs a number: kept 0.1.'", timeout=UI_TIMEOUT * 1000)
        assert radius.input_value() == "0.1"

        pose.nth(1).fill("-0.1")                          # a number still goes through, and the line goes
        pose.nth(1).press("Enter")
        _wait(lambda: app.editor.object("target")["pose"] == [0.42, -0.1, 0.0], UI_TIMEOUT, "the typed y")
        assert pose.nth(0).input_value() == "0.42"


# ---------------------------------------------------------------------- a run, without MuJoCo
def _fake_run(plan: PlanResult, shift: float = 0.03) -> PlanResult:
    """A recorded run of ``plan`` as :func:`planner.execution.executed_plan` makes one: its objects ``shift`` m off
    along x at the end (enough for the two paths to part), no actions, ``stats.run`` set."""
    n = len(plan.states)
    states = [replace(s, poses=np.asarray(s.poses) + np.array([shift * i / (n - 1), 0.0, 0.0])) for i, s in
              enumerate(plan.states)]
    record = RunRecord(plan_states=n, plan_actions=len(plan.actions))
    return replace(plan, states=states, actions=[], stats=PlanStats(run=record), tree=None)


def _show_run(app, run: PlanResult, of: PlanResult) -> None:
    def show() -> None:
        app.state.set_run(run, of)
        app.player.show(run=True)

    app.ui.run(show)


# ---------------------------------------------------------------------- path labels
def test_the_planned_and_executed_labels_stack_on_screen_one_above_the_other(app, client):
    _solve(app, client)
    plan = app.history[-1]
    _show_run(app, _fake_run(plan), plan)
    executed = client.wait_for(lambda: client.node("/paths/target/label"), UI_TIMEOUT, "the executed path's label")
    planned = client.wait_for(lambda: client.node("/paths_before/target/label"), UI_TIMEOUT, "the planned one's")
    assert executed["props"]["text"].startswith("executed in MuJoCo") and planned["props"]["text"].startswith("planned")
    # One point for both, the executed label above it and the planned below: a label height apart on screen, from
    # every camera (3D offsets collapse in some views: the old 3 cm in height did from above).
    assert executed["position"] == pytest.approx(planned["position"], abs=1e-9)
    assert executed["props"]["anchor"].startswith("bottom-") and planned["props"]["anchor"].startswith("top-")
    end = app.playback.object_paths()[0][-1]
    assert executed["position"][:2] == pytest.approx(tuple(end), abs=1e-6)   # where the executed path ends


def _label_box(shown: np.ndarray, hidden: np.ndarray) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) px of a label's text: where the two screenshots differ by a dark stroke on a light
    ground (the rest of a frame varies a little from one to the next, and so do neighbouring labels' backgrounds)."""
    changed = np.abs(shown - hidden).sum(axis=2) > 300
    rows, cols = np.nonzero(changed.sum(axis=1) >= 2)[0], np.nonzero(changed.sum(axis=0) >= 2)[0]
    assert len(rows) > 5 and len(cols) > 20, "the label was not drawn"
    return int(cols.min()), int(rows.min()), int(cols.max()), int(rows.max())


@needs_chromium
@one_browser_at_a_time
@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="the mujoco extra is not installed")
def test_the_planned_and_executed_labels_do_not_overlap_in_chromium(app, tmp_path: Path):
    from PIL import Image
    from playwright.sync_api import expect

    with workbench_page(app, tmp_path, width=1280, height=800) as page:
        page.get_by_role("tab", name="Plan", exact=True).click()
        page.get_by_role("button", name="Plan", exact=True).click()
        expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=60_000)
        page.get_by_role("tab", name="Player", exact=True).click()
        page.get_by_role("button", name="Execute in MuJoCo", exact=True).click()
        expect(page.get_by_text("The run is in the player", exact=False)).to_be_visible(timeout=120_000)
        page.wait_for_function("() => window.__viserSceneTree.getState()['/paths_before/target/label'] !== undefined"
                               " && window.__viserSceneTree.getState()['/paths/target/label'] !== undefined",
                               timeout=10_000)
        app.render_time(app.playback.duration)   # the end: the goal object (and its label) where the paths end
        (browser,) = app.server.get_clients().values()
        scene = app.server.scene
        names = {"executed": "/paths/target/label", "planned": "/paths_before/target/label",
                 "goal object": "/scene/objects/target/label"}
        handles = {k: scene.get_handle_by_name(n) for k, n in names.items()}
        end = np.array([*handles["executed"].position[:2], app.editor.data["table"]["height"]])
        # From above (where the old 3 cm between them in height vanished), and from the side, the labels over the
        # table and the floor (each label's text is told from what it alone adds: dark strokes on a light ground).
        # From above, the goal object's label, above the object at the paths' end, must miss them too.
        pairs = [("executed", "planned"), ("executed", "goal object"), ("planned", "goal object")]
        for view, offset, check in (("above", (0.0, -0.01, 1.2), pairs), ("oblique", (1.0, 0.0, 0.7), pairs[:1])):
            browser.camera.position, browser.camera.look_at = tuple(end + np.array(offset)), tuple(end)
            Image.fromarray(still_screenshot(page).astype(np.uint8)).save(tmp_path / f"labels_{view}.png")
            shown = sorted({k for pair in check for k in pair})
            for k in shown:
                handles[k].visible = False
            none = still_screenshot(page)
            boxes = {}
            for k in shown:   # each label's text: what it alone adds to the view
                handles[k].visible = True
                boxes[k] = _label_box(still_screenshot(page), none)
                handles[k].visible = False
            for k in shown:
                handles[k].visible = True
            for a, b in check:
                assert not _overlap(boxes[a], boxes[b]), f"{view}: the {a} and {b} labels overlap: {boxes}"
            assert boxes["executed"][3] <= boxes["planned"][1] + 1, f"{view}: executed should be above planned: {boxes}"


def _overlap(a: tuple[int, int, int, int], b: tuple[int, int, int, int], slack: int = 1) -> bool:
    """Whether two (left, top, right, bottom) boxes share more than ``slack`` px each way (anti-aliased edges)."""
    return min(a[2], b[2]) - max(a[0], b[0]) > slack and min(a[3], b[3]) - max(a[1], b[1]) > slack


# ---------------------------------------------------------------------- links that push
def _plan_with_contacts(contacts: list[tuple[tuple[str, str], ...]], run: bool = False) -> tuple[PlanResult, object]:
    scene = load_scene(DATA / "first_push.yaml")
    robot = build_robot(scene)
    q, poses = np.asarray(scene.robot.start, float), scene.start_poses()
    states = [PlanState(0.025 * i, q, poses, c) for i, c in enumerate(contacts)]
    stats = PlanStats(run=RunRecord(plan_states=len(states))) if run else PlanStats()
    from planner import StopReason

    return PlanResult(True, StopReason.SOLVED, 0.0, "test", 0, scene, states, [], stats, None, "", None), robot


def test_links_that_push_are_the_arms_links_only():
    # An object pushing another is a contact of two objects: not a link of the arm.
    plan, robot = _plan_with_contacts([(), (("hand", "target"),), (("hand", "target"), ("target", "can")),
                                       (("link6", "can"), ("can", "target")), ()])
    rows = dict(Playback(plan, robot).stat_rows())
    assert rows["links that push"] == "link6, hand"      # the arm's order, objects left out


# ---------------------------------------------------------------------- a MuJoCo run's timeline
FLICKER = [1] * 10 + [0] + [1] * 10 + [0] * (MERGE_GAP_STEPS - 1) + [1] * 8 + [0] * MERGE_GAP_STEPS + [1] * 6 + [0] * 3
"""The hand on the target, flickering: gaps of 1 and MERGE_GAP_STEPS - 1 states (merged), then one of
MERGE_GAP_STEPS (kept)."""


def test_a_runs_flickering_contacts_are_merged_on_its_timeline_and_a_plans_are_not():
    contacts = [(("hand", "target"),) if on else () for on in FLICKER]
    n = MERGE_GAP_STEPS
    end = 10 + 1 + 10 + (n - 1) + 8 - 1          # the last state of the merged first bar
    kept = (end + 1 + n, end + n + 6)            # the bar after the gap of n states
    run, robot = _plan_with_contacts(contacts, run=True)
    merged = Playback(run, robot)
    assert merged.is_run
    assert [(c.start, c.end) for c in merged.intervals] == [(0, end), kept]
    assert merged.intervals[0].t_end == pytest.approx(run.states[end].t)
    plan, _ = _plan_with_contacts(contacts)
    raw = Playback(plan, robot)
    assert not raw.is_run and [(c.start, c.end) for c in raw.intervals] == [(0, 9), (11, 20), (20 + n, end), kept]
    # Pairs are merged on their own: another pair's contact in a gap does not bridge it, nor join it.
    other = [(c + (("link7", "can"),)) if i == 10 else c for i, c in enumerate(contacts)]
    assert [(c.a, c.start, c.end) for c in merge_gaps(contact_intervals(_plan_with_contacts(other)[0].states))] == \
        [("hand", 0, end), ("link7", 10, 10), ("hand", *kept)]


def test_the_legend_says_a_runs_contacts_are_merged(app, client):
    _solve(app, client)
    caption = client.markdown_uuid(lambda s: s.startswith("**Contacts per link**"))
    assert client.markdown(caption) == TIMELINE_CAPTION
    plan = app.history[-1]
    _show_run(app, _fake_run(plan), plan)
    client.wait_for(lambda: MERGED_NOTE in client.markdown(caption), UI_TIMEOUT, "the merge said in the legend")
    assert f"less than {MERGE_GAP_STEPS} recorded steps" in MERGED_NOTE
    client.set_value("Show", "Current")
    client.wait_for(lambda: client.markdown(caption) == TIMELINE_CAPTION, UI_TIMEOUT, "a plan's legend without it")


# ---------------------------------------------------------------------- a stale plan
def test_a_plan_is_marked_stale_after_an_edit_and_plays_in_its_own_scene(app, client):
    note = client.markdown_uuid(lambda s: s == STALE)

    def visible() -> bool:
        return client.element(note)["props"].get("visible", True)

    assert not visible()
    _solve(app, client)
    assert not visible(), "a plan just made of the edited scene is not stale"

    # An edit: the plan is marked stale.
    client.set_value("Pose x, y, θ", [0.42, 0.05, 0.0])
    client.wait_for(visible, UI_TIMEOUT, "the stale-plan note")
    assert not app.state.in_player
    client.set_value("Pose x, y, θ", [0.42, -0.13, 0.0])   # back as it was planned: not stale
    client.wait_for(lambda: not visible(), UI_TIMEOUT, "the note gone")

    # A deleted object: the stale plan plays in the scene it was made in, with the can, not over the edited one.
    client.click("Delete object")
    client.wait_for(lambda: client.node("/scene/objects/target") is None, UI_TIMEOUT, "the target deleted")
    client.wait_for(visible, UI_TIMEOUT, "the stale-plan note")
    client.set_value("Time", 0.5)
    client.wait_for(lambda: client.node("/scene/objects/target") is not None, UI_TIMEOUT, "the plan's own scene")
    pb = app.playback
    x, y, _ = pb.frame(pb.index_at(0.5)).poses[0]
    client.wait_for(lambda: math.dist(client.node("/scene/objects/target")["position"][:2], (x, y)) < 1e-6,
                    UI_TIMEOUT, "the target where the plan has it")
    assert visible()
    client.click("Back to editing")
    client.wait_for(lambda: client.node("/scene/objects/target") is None, UI_TIMEOUT, "the edited scene again")
    client.wait_for(lambda: client.node("/scene/objects/can") is not None, UI_TIMEOUT, "the edited scene's can")
    assert visible()


# ---------------------------------------------------------------------- a workbench others can reach
def test_serving_beyond_loopback_says_so_in_one_line_and_loopback_does_not(tmp_path: Path, capfd):
    from workbench.app import free_port, serve

    scene = DATA / "first_push.yaml"
    for host, warned in (("0.0.0.0", True), ("127.0.0.1", False)):
        app = serve(scene, host=host, port=free_port(), scenes=DATA, plans=tmp_path / "plans", block=False)
        try:
            err = capfd.readouterr().err
        finally:
            app.close()
            app.server.stop()
        lines = [line for line in err.splitlines() if line.startswith("warning:")]
        assert lines == ([f"warning: listening on {host}: anyone who can reach port {app.server.get_port()} can edit "
                          "scenes and start plans on this machine"] if warned else [])
