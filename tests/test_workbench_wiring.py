"""The workbench's GUI wiring, driven through viser's websocket protocol as a browser would drive it.

Each test starts the app in-process on a free port (scene ``tests/data/first_push.yaml``, scenes
and plans folders in tmp_path), connects one protocol-level client (``tests/viser_protocol.py``)
and checks what the server does with the client's clicks, slider moves and gizmo drags.
"""

from __future__ import annotations

import contextlib
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import WORKBENCH_PLAN_TIMEOUT as PLAN_TIMEOUT
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_endless
from conftest import workbench_has_label as _has_label
from conftest import workbench_plan_status as _plan_status
from conftest import workbench_scene_status as _scene_status
from conftest import workbench_solve as _solve
from viser_protocol import ViserClient, yaw_wxyz

from workbench.view import CONTACT_RGB


def _markdown_starting(client: ViserClient, prefix: str) -> str:
    """The text of the markdown element that starts with ``prefix``, or "" while there is none."""
    try:
        return client.markdown(client.markdown_uuid(lambda s: s.startswith(prefix)))
    except LookupError:
        return ""


def _plan_done(app) -> bool:
    return any(kind == "plan:done" for kind, _ in app.events)


def _gizmo_at(client: ViserClient, name: str, position: tuple[float, float, float]) -> bool:
    node = client.node(name)
    return node is not None and node["position"] is not None and math.dist(node["position"], position) < 1e-9


def _choose_then_discard_the_edit(client: ViserClient, dropdown: str, filename: str, button: str) -> None:
    """Pick ``filename`` in ``dropdown`` once it is listed, press ``button``, and discard the unsaved edit when asked."""
    client.wait_for(lambda: filename in client.element(client.uuid(dropdown))["props"]["options"], UI_TIMEOUT,
                    f"{filename} in the list")
    client.set_value(dropdown, filename)
    client.click(button)
    client.wait_for(lambda: _has_label(client, "Discard edits"), UI_TIMEOUT, "the question about the unsaved edit")
    client.click("Discard edits")


def test_dragging_an_object_moves_it_and_off_the_table_is_clamped(app, client):
    status = _scene_status(client)
    assert client.markdown(status) == "Scene **valid**."
    table = app.editor.data["table"]
    (cx, cy), (sx, sy) = table["position"], table["size"]
    z = table["height"] + 0.02
    gizmo = "/gizmos/objects/target"

    # A plain drag: the server's pose follows the gizmo (x, y and the yaw). The gizmo is sent 5 cm above
    # its plane (the browser's axis locks are no guarantee); at the end of the drag the server puts it back.
    # Waiting for that also tells that the drag's end has been handled, so the editor's pose and validity
    # can be read (drags sent back to back are applied in order: tests/test_workbench_drags.py).
    client.drag(gizmo, (0.6, -0.25, z + 0.05), yaw_wxyz(0.3))
    client.wait_for(lambda: _gizmo_at(client, gizmo, (0.6, -0.25, z)), UI_TIMEOUT, "the gizmo put back on its plane")
    assert app.editor.object("target")["pose"] == pytest.approx([0.6, -0.25, 0.3], abs=1e-9)
    assert app.editor.validity.ok, app.editor.validity.reason
    assert client.markdown(status) == "Scene **valid**."

    # Far off the table: the centre is clamped onto the table, and the overhang makes the scene invalid.
    corner = (cx + sx / 2, cy + sy / 2)
    client.drag(gizmo, (2.0, 1.5, z), yaw_wxyz(0.0))
    client.wait_for(lambda: _gizmo_at(client, gizmo, (*corner, z)), UI_TIMEOUT, "the gizmo back on the clamped pose")
    text = client.wait_for(lambda: "Invalid" in client.markdown(status) and client.markdown(status),
                           UI_TIMEOUT, "'Invalid' in the scene status")
    x, y, theta = app.editor.object("target")["pose"]
    assert cx - sx / 2 <= x <= cx + sx / 2 and cy - sy / 2 <= y <= cy + sy / 2, (x, y)
    assert (x, y) == pytest.approx(corner), "clamped to the nearest table corner"
    assert theta == pytest.approx(0.0, abs=1e-9)
    assert not app.editor.validity.ok
    reason = re.sub(r"<[^>]+>", "", text).split("Invalid scene**", 1)[-1].strip(" —")
    assert "target" in reason and len(reason) > len("target"), f"the status gives no reason: {text!r}"


def test_plan_button_solves(app, client):
    status = _solve(app, client)
    assert client.markdown(status).startswith("**Solved**")
    assert app.events == [("plan:done", True)]
    assert app.history and app.history[-1].success
    assert app.current_plan() is app.history[-1]
    doc = json.loads(app.plan_bytes())                       # what Download plan sends
    assert doc["format"] == "rearrangement-plan/1" and len(doc["states"]) == len(app.history[-1].states)


def test_time_slider_highlights_links_in_contact(app, client):
    _solve(app, client)
    pb = app.playback
    touching = [i for i in range(len(pb)) if "hand" in pb.frame(i).links]
    assert touching, "the test scene's plan should have the hand touching the target"
    assert "hand" not in pb.frame(pb.index_at(0.0)).links, "the test needs no contact at time 0"
    hand_mesh = app.view.links["hand"][0][0].name
    base = app.view.links["hand"][0][1]

    t = float(pb.times[touching[0]])
    client.set_value("Time", t)
    client.wait_for(lambda: app.view.link_color("hand") == CONTACT_RGB, UI_TIMEOUT,
                    f"the hand in contact colour at t={t}")
    client.wait_for(lambda: tuple(client.node(hand_mesh)["props"]["color"]) == CONTACT_RGB, UI_TIMEOUT,
                    "the contact colour sent to the client")

    client.set_value("Time", 0.0)
    client.wait_for(lambda: app.view.link_color("hand") != CONTACT_RGB, UI_TIMEOUT, "the hand back to normal at t=0")
    assert app.view.link_color("hand") == tuple(base)
    client.wait_for(lambda: tuple(client.node(hand_mesh)["props"]["color"]) == tuple(base), UI_TIMEOUT,
                    "the normal colour sent to the client")


def test_two_quick_plan_clicks_start_one_job(app, client):
    status = _plan_status(client)
    client.click("Plan")
    client.click("Plan")
    client.wait_for(lambda: _plan_done(app) and app.job is not None and not app.job.running, PLAN_TIMEOUT,
                    "the plan job to finish")
    assert [kind for kind, _ in app.events] == ["plan:done"]
    assert any("already running" in s for s in client.markdown_history(status)), client.markdown_history(status)
    client.wait_for(lambda: "Solved" in client.markdown(status), UI_TIMEOUT, "'Solved' in the plan status")


def test_two_tabs_see_the_same_scene_and_state(app, client):
    with ViserClient(app.server.get_port()) as other:
        gizmo = "/gizmos/objects/target"
        z = app.editor.data["table"]["height"] + 0.02
        client.drag(gizmo, (0.58, -0.2, z), yaw_wxyz(0.0))
        # The other tab sees the object itself move (the mesh node, not only the gizmo it did not touch).
        other.wait_for(lambda: (other.node("/scene/objects/target") or {}).get("position") is not None
                       and math.dist(other.node("/scene/objects/target")["position"][:2], (0.58, -0.2)) < 1e-9,
                       UI_TIMEOUT, "the other tab's object at the dragged pose")
        status = _solve(app, client)

        def solved_in_other() -> bool:
            try:
                return other.markdown(other.markdown_uuid(lambda s: s.startswith("**Solved**"))) == client.markdown(status)
            except LookupError:
                return False

        other.wait_for(solved_in_other, UI_TIMEOUT, "the same 'Solved' status in the other tab")


def test_a_killed_planner_process_is_reported_and_the_app_keeps_working(app, client):
    import os
    import signal

    status = _plan_status(client)
    app.plan_tab.budget.value = 300.0
    # A goal 10 µm across (the margin just under the region's 0.1 m radius): the search runs until it is killed.
    workbench_endless(app, client)
    client.click("Plan")
    client.wait_for(lambda: app.job is not None and app.job.running and "elapsed" in app.plan_tab.progress.content,
                    PLAN_TIMEOUT, "the plan running and reporting progress")
    os.kill(app.job.pid, signal.SIGKILL)
    client.wait_for(lambda: "failed" in client.markdown(status), UI_TIMEOUT, "the failure in the plan status")
    assert client.markdown(status).startswith("**Not solved**")
    assert app.events[-1][0] == "plan:crashed"
    # The app still plans.
    workbench_endless(app, client, False)
    app.plan_tab.budget.value = 30.0
    client.click("Plan")
    client.wait_for(lambda: "Solved" in client.markdown(status) and not client.markdown(status).startswith("**Not"),
                    PLAN_TIMEOUT, "a second plan solved")


def test_a_plan_races_searches_on_several_cores_and_a_killed_one_leaves_no_worker(app, client):
    import os
    import signal

    from process_tree import alive, descendants, wait

    status = _plan_status(client)
    from planner.planning.settings import default_workers

    assert app.plan_tab.workers.value == default_workers(), "the default: as rearrange plan's"
    app.plan_tab.workers.value = 2
    app.plan_tab.budget.value = 300.0
    # A goal 10 µm across (the margin just under the region's 0.1 m radius): the search runs until it is killed.
    workbench_endless(app, client)
    client.click("Plan")
    client.wait_for(lambda: "2 searches raced" in client.markdown(status), UI_TIMEOUT, "the status naming two searches")
    client.wait_for(lambda: app.job is not None and app.job.running and "elapsed" in app.plan_tab.progress.content
                    and app.view._tree_chunks > 0 and len(descendants(app.job.pid)) >= 2, PLAN_TIMEOUT,
                    "progress, tree nodes drawn, and the job's two workers")
    workers = descendants(app.job.pid)
    os.kill(app.job.pid, signal.SIGKILL)
    client.wait_for(lambda: "failed" in client.markdown(status), UI_TIMEOUT, "the failure in the plan status")
    wait(lambda: not any(alive(pid, start) for pid, start in workers.items()), 10.0, "the killed job's workers to end")

    # Two searches solve, and the plan says which one won.
    workbench_endless(app, client, False)
    app.plan_tab.budget.value = 30.0
    client.click("Plan")
    client.wait_for(lambda: "Solved" in client.markdown(status) and not client.markdown(status).startswith("**Not"),
                    PLAN_TIMEOUT, "a plan solved on two cores")
    planner_stats = app.state.history[-1].stats.planner
    assert planner_stats["workers"] == 2 and planner_stats["winner"] in (0, 1)


def test_saving_a_scene_asks_before_overwriting_and_refuses_paths(app, client, tmp_path: Path):
    scenes = app.workspace.scenes
    original = (scenes / "first_push.yaml").read_bytes()
    app.editor.move_object("target", 0.42, -0.2, 0.0)

    client.set_value("Save as", "../escaped")
    client.click("Save scene")
    client.wait_for(lambda: any("no folders" in str(n.get("body", "")) for n in client.notifications), UI_TIMEOUT,
                    "a notification refusing the name")
    assert not (scenes.parent / "escaped.yaml").exists() and not list(tmp_path.rglob("escaped*"))

    client.set_value("Save as", "first_push")
    client.click("Save scene")
    client.wait_for(lambda: _has_label(client, "Overwrite"), UI_TIMEOUT, "the overwrite question")
    assert (scenes / "first_push.yaml").read_bytes() == original      # nothing written before the answer
    client.click("Overwrite")
    client.wait_for(lambda: (scenes / "first_push.yaml").read_bytes() != original, UI_TIMEOUT, "the file rewritten")
    saved = app.workspace.load_scene("first_push")
    assert saved.objects[saved.object_index("target")].pose == pytest.approx((0.42, -0.2, 0.0))

    client.set_value("Save as", "second")
    client.click("Save scene")
    client.wait_for(lambda: (scenes / "second.yaml").exists(), UI_TIMEOUT, "a new scene file")
    # ... and loading it back through the dropdown.
    app.editor.move_object("target", 0.5, 0.0, 0.0)
    _choose_then_discard_the_edit(client, "Scene", "second.yaml", "Load scene")
    client.wait_for(lambda: app.editor.object("target")["pose"] == pytest.approx([0.42, -0.2, 0.0]), UI_TIMEOUT,
                    "the saved scene loaded")


def test_a_plan_saved_to_the_plans_folder_opens_again(app, client):
    _solve(app, client)
    states = len(app.history[-1].states)
    client.set_value("Plan name", "mine")
    client.click("Save plan")
    plans = app.workspace.plans
    client.wait_for(lambda: (plans / "mine.json").exists(), UI_TIMEOUT, "the plan file")
    app.editor.move_object("target", 0.5, 0.0, 0.0)    # edit: the player is left
    _choose_then_discard_the_edit(client, "Saved plan", "mine.json", "Open plan")
    client.wait_for(lambda: app.history and len(app.history[-1].states) == states
                    and app.editor.object("target")["pose"] == pytest.approx([0.42, -0.13, 0.0]), UI_TIMEOUT,
                    "the plan and its scene opened")


def test_planning_from_an_invalid_placement_is_refused_with_the_reason(app, client):
    status = _plan_status(client)
    gizmo = "/gizmos/objects/target"
    z = app.editor.data["table"]["height"] + 0.02
    cx, cy, _ = app.editor.object("can")["pose"]
    client.drag(gizmo, (cx + 0.02, cy, z), yaw_wxyz(0.0))     # onto the can
    client.wait_for(lambda: not app.editor.validity.ok, UI_TIMEOUT, "the placement judged invalid")
    client.click("Plan")
    text = client.wait_for(lambda: "Not solved" in client.markdown(status) and client.markdown(status), UI_TIMEOUT,
                           "the refusal")
    assert "invalid start" in text and "penetrates" in text and "can" in text
    assert text.count("invalid start") == 1
    assert app.job is None and app.events == []               # no planner process was started


def test_a_new_random_scene_opens_valid_with_the_chosen_object_count(app, client):
    client.set_value("Random: objects", 5)
    client.set_value("Random: seed", 11)
    client.click("New random scene")
    client.wait_for(lambda: len(app.editor.object_names) == 5, UI_TIMEOUT, "a five-object scene")
    assert app.editor.validity.ok, app.editor.validity.reason
    assert app.editor.name == "random_5obj_seed11"


def test_a_darrt_plan_plays_but_cannot_be_shortcut(app, client):
    client.set_value("Algorithm", "DARRT")
    status = _solve(app, client)
    assert app.history[-1].algorithm == "darrt" and "Solved" in client.markdown(status)
    assert client.element(client.uuid("Shortcut"))["props"]["disabled"] is True


def test_execute_in_mujoco_shows_the_verdict_and_the_executed_paths(app, client):
    pytest.importorskip("mujoco")
    _solve(app, client)
    client.click("Execute in MuJoCo")

    text = client.wait_for(lambda: _markdown_starting(client, "MuJoCo (open-loop):"), PLAN_TIMEOUT, "the MuJoCo verdict")
    assert "the goal" in text and "tracking error" in text
    assert app.events[-1][0] == "execute:done"
    # The run opens in the player like a plan: executed paths solid, the planned ones dashed beside them.
    # (the server sets Show before it draws the paths: wait for both)
    client.wait_for(lambda: client.value("Show") == "Executed in MuJoCo" and client.node("/paths/target") is not None
                    and client.node("/paths_before/target") is not None, UI_TIMEOUT, "the run shown, with both paths")
    st = app.state
    assert st.showing_run and st.plan is st.run and st.run_of is st.history[-1]
    assert "executed in MuJoCo (solid)" in client.node("/paths/target/label")["props"]["text"]
    # It scrubs: the arm follows the run's recorded configurations, the timeline its MuJoCo contacts.
    run = st.run
    i = next(k for k, s in enumerate(run.states) if s.contacts)
    app.render_time(run.states[i].t)
    hand = app.view.placements(run.states[i].q)["hand_0"][1]
    client.wait_for(lambda: np.allclose(client.node("/robot/hand_0")["position"], hand, atol=1e-4), UI_TIMEOUT,
                    "the arm at the run's recorded configuration")
    assert f'data-link="{run.states[i].contacts[0][0]}"' in app.player.timeline.content
    assert client.value("Time") == pytest.approx(run.states[i].t)
    # Back to the plan: the run's paths are drawn dark beside it.
    client.set_value("Show", "Current")
    client.wait_for(lambda: client.node("/paths_executed/target") is not None and not app.state.showing_run,
                    UI_TIMEOUT, "the plan shown again with the executed path beside it")


def test_execute_closed_loop_reports_its_corrections_and_marks_them_on_the_timeline(app, client):
    pytest.importorskip("mujoco")
    import planner
    from planner.execution import Perturbation

    from workbench.worker import Report

    _solve(app, client)
    client.set_value("Closed loop (repair or replan on drift)", True)
    client.set_value("Perturb (friction, mass ±20%, poses ±5 mm)", True)
    client.click("Execute in MuJoCo")

    text = client.wait_for(lambda: _markdown_starting(client, "MuJoCo (closed-loop):"), PLAN_TIMEOUT,
                           "the closed-loop verdict")
    assert "Closed loop:" in text and "repairs" in text and "replans" in text
    client.wait_for(lambda: app.state.showing_run, UI_TIMEOUT, "the run in the player")
    # A run that had to correct itself (2 cm start offsets, 1 cm threshold) puts its corrections on the timeline.
    plan = app.state.run_of
    run = planner.execute_closed_loop(plan, perturbation=Perturbation(0.2, 0.2, 0.02), seed=0, trial=2,
                                      loop=planner.ClosedLoopSettings(threshold=0.01, replan_budget=300.0,
                                                                      planning_budget=600.0))
    c = run.corrections
    assert c.repairs + c.replans > 0
    with app.lock:
        app.player._on_execute_message(plan, Report.DONE, run)
    svg = app.player.timeline.content
    assert svg.count('class="mark repair"') == c.repairs and svg.count('class="mark replan"') == c.replans
    assert svg.count('class="mark retreat"') == c.retreats


def test_a_plan_with_a_robustness_estimate_shows_it_in_the_plan_table(app, client):
    import planner
    from planner.execution.robustness import with_robustness

    _solve(app, client)
    plan = app.state.plan
    estimate = planner.estimate_robustness(plan, 2)
    app.open_plan(with_robustness(plan, estimate))
    assert app.wait_idle(UI_TIMEOUT)
    text = app.player.stats.content
    assert f"| robustness | {estimate.estimate:.0%} [95% " in text and "of 2 perturbed replays" in text


@contextlib.contextmanager
def _served_with_the_registry_as_it_is(tmp_path: Path):
    """A workbench started now (its planner list read from the registry as it is), and a client of it."""
    import shutil

    from workbench.app import free_port, serve

    scenes = tmp_path / "scenes"
    scenes.mkdir()
    shutil.copy(Path(__file__).parent / "data" / "first_push.yaml", scenes)
    app = serve(scenes / "first_push.yaml", port=free_port(), scenes=scenes, plans=tmp_path / "plans", block=False)
    try:
        with ViserClient(app.server.get_port()) as client:
            yield app, client
    finally:
        app.close()
        app.server.stop()


def test_the_algorithm_list_follows_the_planner_registry(tmp_path: Path):
    """A registered planner appears in the list; one whose extra is missing is marked and refused with the install line."""
    import planner

    info = planner.PlannerInfo("wiring_test_planner", "Wiring test planner", "needs a package nobody has",
                               extra="nowhere", module="no_such_module_for_the_workbench_test")
    planner.register(info, lambda problem, search: None)
    try:
        with _served_with_the_registry_as_it_is(tmp_path) as (app, client):
            options = client.element(client.uuid("Algorithm"))["props"]["options"]
            assert options[:len(planner.planners()) - 1] == [p.label for p in planner.planners()][:-1]
            assert options[-1] == "Wiring test planner (not installed)"
            assert client.value("Algorithm") == planner.planner_info(planner.DEFAULT_PLANNER).label  # the default planner
            status = _plan_status(client)
            client.set_value("Algorithm", "Wiring test planner (not installed)")
            client.wait_for(lambda: "pip install" in client.markdown(status), UI_TIMEOUT, "the install line")
            client.click("Plan")
            client.wait_for(lambda: client.markdown(status).startswith("**Not solved**"), UI_TIMEOUT, "the refusal")
            assert info.missing() in client.markdown(status)
            assert app.job is None and app.events == []
    finally:
        planner.unregister(info.name)


def test_a_planner_registered_at_run_time_is_listed_and_plans_in_the_background(tmp_path: Path):
    """The background process registers the chosen planner too, so a plug-in registered here really runs."""
    import planner
    from toy_planner import INFO, MISSED, straight_push

    planner.register(INFO, straight_push)
    try:
        with _served_with_the_registry_as_it_is(tmp_path) as (app, client):
            assert INFO.label in client.element(client.uuid("Algorithm"))["props"]["options"]
            status = _plan_status(client)
            client.set_value("Algorithm", INFO.label)
            client.click("Plan")
            client.wait_for(lambda: MISSED in client.markdown(status), PLAN_TIMEOUT, "the toy planner's verdict")
            assert app.events == [("plan:done", False)]
    finally:
        planner.unregister(INFO.name)


def test_the_tree_has_edges_dims_when_solved_and_toggles_from_the_player(app, client):
    from workbench.geometry import mix
    from workbench.view import TREE_HAND_RGB, WHITE

    client.set_value("Workers (cores)", 1)
    _solve(app, client)
    names = list(client.scene)
    assert any(n.startswith("/tree/hand/") for n in names) and any(n.startswith("/tree/hand_edges/") for n in names)
    assert _has_label(client, "Show search tree")                           # the toggle is in the Player too
    hand = next(n for n in names if n.startswith("/tree/hand/"))
    dim = mix(TREE_HAND_RGB, WHITE, 0.7)
    client.wait_for(lambda: tuple(np.frombuffer(client.node(hand)["props"]["colors"], np.uint8)[:3]) == dim,
                    UI_TIMEOUT, "the tree dimmed once the plan solved")
    assert app.view.tree_dimmed and app.view.tree_size() > 0
    client.set_value("Show search tree", False)
    client.wait_for(lambda: client.node("/tree") is not None and not client.node("/tree")["visible"], UI_TIMEOUT,
                    "the tree hidden from the Player")
    client.wait_for(lambda: client.value("Show tree") is False, UI_TIMEOUT, "the Plan tab's box following")
    client.set_value("Show tree", True)
    client.wait_for(lambda: client.node("/tree")["visible"] and client.value("Show search tree") is True, UI_TIMEOUT,
                    "shown again from the Plan tab")
