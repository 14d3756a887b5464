"""Defects a new user hit in the workbench, each driven as the browser drives it (tests/viser_protocol.py).

* the first Time after *Back to editing*, a *Show* switch or a plan that did not solve goes where it was put;
* *Load scene* asks before it discards unsaved edits, and leaves no plan of the previous scene behind;
* a refused Plan leaves no progress line of an earlier run, a cancelled run leaves no tree;
* the editor calls a scene valid only when the planner's start checks pass (``planner.check_start``);
* values set in the GUI are saved rounded (0.1 mm, 1e-3 rad, 1e-5 rad for joints, 1e-4 for masses and frictions).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import (
    WORKBENCH_PLAN_TIMEOUT,
    WORKBENCH_UI_TIMEOUT,
    workbench_endless,
    workbench_has_label,
    workbench_plan_status,
    workbench_scene_status,
    workbench_solve,
)
from viser_protocol import ViserClient, yaw_wxyz

import planner
from workbench.editor import SceneEditor

DATA = Path(__file__).resolve().parent / "data"
HAND_MESH = "/robot/hand_0"


# ---------------------------------------------------------------------- helpers
def _hand_placement(app, t: float) -> np.ndarray:
    """Where the hand's mesh is drawn when the shown plan is at time ``t`` (world, (3,))."""
    pb = app.playback
    return app.view.placements(pb.frame(pb.index_at(t)).q)[HAND_MESH.rsplit("/", 1)[-1]][1]


def _hand_drawn_at(client: ViserClient, where: np.ndarray) -> bool:
    node = client.node(HAND_MESH)
    return node is not None and node["position"] is not None and math.dist(node["position"], where) < 1e-6


def _a_time_away_from_the_start(app) -> float:
    """A time of the shown plan whose arm is drawn at least 2 cm from where it is at t = 0."""
    pb = app.playback
    start = _hand_placement(app, 0.0)
    for i in range(len(pb) // 2, len(pb)):
        t = float(pb.times[i])
        if math.dist(_hand_placement(app, t), start) > 0.02:
            return t
    raise AssertionError("the plan never moves the hand 2 cm from its start")


def _scrub_and_expect(app, client: ViserClient, t: float) -> None:
    """Type ``t`` into Time; the arm must be drawn at ``t`` and the slider must stay there."""
    client.set_value("Time", t)
    where = _hand_placement(app, t)
    client.wait_for(lambda: _hand_drawn_at(client, where), WORKBENCH_UI_TIMEOUT, f"the arm drawn at t = {t}")
    client.wait_for(lambda: abs(float(client.value("Time")) - t) < 1e-9, WORKBENCH_UI_TIMEOUT, f"Time showing {t}")
    assert abs(float(client.value("Time")) - t) < 1e-9


def _drag(client: ViserClient, app, name: str, x: float, y: float, theta: float = 0.0) -> None:
    z = app.editor.data["table"]["height"] + 0.02
    client.drag(f"/gizmos/objects/{name}", (x, y, z), yaw_wxyz(theta))
    client.wait_for(lambda: app.editor.object(name)["pose"][:2] == pytest.approx([x, y], abs=1e-4), WORKBENCH_UI_TIMEOUT,
                    f"{name} dragged to ({x}, {y})")


def _solve_then_cancel_a_second_run(app, client: ViserClient) -> tuple[str, str]:
    """Solve; move the target far from the goal; plan again and cancel once it reports progress and grows a tree.

    Returns the uuids of the plan status and of the progress line.
    """
    status = workbench_solve(app, client)
    _drag(client, app, "target", 0.7, 0.3)
    client.set_value("Time budget (s)", 300.0)
    workbench_endless(app, client)
    client.click("Plan")
    client.wait_for(lambda: "elapsed" in client.markdown(status) or any(
        "elapsed" in str(e["props"].get("_markdown", "")) for e in list(client.gui.values())), WORKBENCH_PLAN_TIMEOUT,
        "the second run reporting progress")
    progress = client.markdown_uuid(lambda s: s.startswith("elapsed"))
    client.wait_for(lambda: any(n.startswith("/tree/") for n in list(client.scene)), WORKBENCH_PLAN_TIMEOUT,
                    "the second run's tree drawn")
    client.click("Cancel")
    client.wait_for(lambda: "cancelled" in client.markdown(status), WORKBENCH_PLAN_TIMEOUT, "the run cancelled")
    return status, progress


# ---------------------------------------------------------------------- the first scrub
def test_the_first_time_after_back_to_editing_goes_where_it_was_put(app, client):
    workbench_solve(app, client)
    t = _a_time_away_from_the_start(app)
    client.click("Back to editing")
    client.wait_for(lambda: (client.node("/gizmos/objects/target") or {}).get("visible") is True, WORKBENCH_UI_TIMEOUT,
                    "the gizmos shown again (editing)")
    _scrub_and_expect(app, client, t)


def test_the_first_time_after_switching_show_goes_where_it_was_put(app, client):
    workbench_solve(app, client)
    client.set_value("Shortcut budget (s)", 1.0)
    client.click("Shortcut")
    client.wait_for(lambda: len(app.history) == 2 and any(e == ("shortcut:done", True) for e in app.events),
                    WORKBENCH_PLAN_TIMEOUT, "the shortcut done")
    before = app.history[0]
    client.set_value("Show", "Before shortcut")
    client.wait_for(lambda: app.playback is not None and app.playback.plan is before, WORKBENCH_UI_TIMEOUT,
                    "the plan before the shortcut in the player")
    _scrub_and_expect(app, client, _a_time_away_from_the_start(app))


def test_the_first_time_after_a_plan_that_did_not_solve_goes_where_it_was_put(app, client):
    _solve_then_cancel_a_second_run(app, client)
    assert len(app.history) == 1 and app.history[0].success
    _scrub_and_expect(app, client, _a_time_away_from_the_start(app))


# ---------------------------------------------------------------------- stale status and tree
def test_a_cancelled_run_leaves_no_tree_over_the_plan_that_plays(app, client):
    _solve_then_cancel_a_second_run(app, client)
    client.wait_for(lambda: not any(n.startswith("/tree/") for n in list(client.scene)), WORKBENCH_UI_TIMEOUT,
                    "the cancelled run's tree removed")
    _scrub_and_expect(app, client, _a_time_away_from_the_start(app))   # the solved plan plays...
    assert not any(n.startswith("/tree/") for n in list(client.scene))  # ...with no tree over it


def test_a_refused_plan_leaves_no_progress_line_of_an_earlier_run(app, client):
    status, progress = _solve_then_cancel_a_second_run(app, client)
    cx, cy, _ = app.editor.object("can")["pose"]
    _drag(client, app, "target", cx + 0.02, cy)                       # onto the can: invalid
    client.wait_for(lambda: not app.editor.validity.ok, WORKBENCH_UI_TIMEOUT, "the placement judged invalid")
    client.click("Plan")
    client.wait_for(lambda: "invalid start" in client.markdown(status), WORKBENCH_UI_TIMEOUT, "the refusal")
    client.wait_for(lambda: "elapsed" not in client.markdown(progress), WORKBENCH_UI_TIMEOUT,
                    "the earlier run's progress line cleared")
    assert client.markdown(progress) == ""


# ---------------------------------------------------------------------- loading scenes
def test_load_scene_asks_before_it_discards_unsaved_edits(app, client):
    original = app.editor.object("target")["pose"]
    _drag(client, app, "target", 0.5, 0.05)
    client.set_value("Scene", "first_push.yaml")
    client.click("Load scene")
    client.wait_for(lambda: workbench_has_label(client, "Keep editing"), WORKBENCH_UI_TIMEOUT, "the discard question")
    assert app.editor.object("target")["pose"][:2] == pytest.approx([0.5, 0.05])   # nothing loaded before the answer
    client.click("Keep editing")
    client.wait_for(lambda: not workbench_has_label(client, "Keep editing"), WORKBENCH_UI_TIMEOUT, "the question closed")
    assert app.editor.object("target")["pose"][:2] == pytest.approx([0.5, 0.05])

    client.click("Load scene")
    client.wait_for(lambda: workbench_has_label(client, "Discard edits"), WORKBENCH_UI_TIMEOUT, "the question again")
    client.click("Discard edits")
    client.wait_for(lambda: app.editor.object("target")["pose"] == pytest.approx(original), WORKBENCH_UI_TIMEOUT,
                    "the file loaded")
    # The loaded scene has no unsaved edits: loading again asks nothing.
    app.editor.object("target")  # still there
    client.click("Load scene")
    client.wait_for(lambda: app.editor.object("target")["pose"] == pytest.approx(original), WORKBENCH_UI_TIMEOUT,
                    "loaded again")
    assert not workbench_has_label(client, "Keep editing")


def test_loading_a_scene_clears_the_plan_of_the_previous_one(app, client):
    status = workbench_solve(app, client)
    client.click("Play")
    client.set_value("Scene", "first_push.yaml")
    client.click("Load scene")
    client.wait_for(lambda: not app.history, WORKBENCH_UI_TIMEOUT, "the plan history cleared")
    client.wait_for(lambda: client.element(client.uuid("Time"))["props"]["disabled"] is True, WORKBENCH_UI_TIMEOUT,
                    "the player disabled")
    assert app.playback is None
    # The browser hears of the removals over the websocket, after the server made them.
    client.wait_for(lambda: not any(n.startswith(("/tree/", "/paths")) for n in list(client.scene)),
                    WORKBENCH_UI_TIMEOUT, "the tree and paths removed")
    assert app.view.tree_size() == 0 and app.server.scene.get_handle_by_name("/tree") is None
    client.wait_for(lambda: "Solved" not in client.markdown(status), WORKBENCH_UI_TIMEOUT, "the plan status cleared")
    assert client.element(client.uuid("Show"))["props"]["disabled"] is True


# ---------------------------------------------------------------------- the planner's start checks
def _first_push_with(**changes) -> planner.Scene:
    data = yaml.safe_load((DATA / "first_push.yaml").read_text())
    data.update(changes)
    return planner.scene_from_dict(data, base_dir=DATA)


def test_the_editor_refuses_a_hand_off_the_push_plane_as_the_planner_does():
    scene = _first_push_with(push_height=0.09)            # the hand is then 1 cm below the plane
    with pytest.raises(planner.InvalidStateError, match="push plane"):
        planner.check_start(scene)
    editor = SceneEditor(scene, base_dir=DATA)
    assert not editor.validity.ok
    assert "push plane" in editor.validity.reason


def test_the_editor_is_valid_exactly_when_the_planner_accepts_the_start():
    """Random edits of the goal (a table large enough for unreachable goals), the arm and the objects."""
    scene = _first_push_with(table={"position": [0.6, 0.0], "size": [1.8, 1.8], "height": 0.74})
    editor = SceneEditor(scene, base_dir=DATA)
    rng = np.random.default_rng(3)
    seen = set()
    for _ in range(40):
        what = rng.integers(4)
        if what == 0:
            editor.move_goal(*rng.uniform([-0.3, -0.9], [1.5, 0.9]))
        elif what == 1:
            editor.drag_hand(*rng.uniform([0.2, -0.5], [0.9, 0.5]))
        elif what == 2:
            editor.set_joint(int(rng.integers(7)), float(editor.start[0] + rng.normal(0, 0.05)))
        else:
            editor.move_object("can", *rng.uniform([0.2, -0.6], [1.2, 0.6]), 0.0)
        try:
            planner.check_start(planner.scene_from_dict(editor.data, base_dir=DATA))
            accepted = True
        except planner.RearrangementError:
            accepted = False
        assert editor.validity.ok == accepted, (editor.validity, editor.data)
        seen.add(accepted)
    assert seen == {True, False}, "the edits should give both valid and invalid scenes"


def test_a_scene_the_planner_refuses_is_shown_invalid_and_not_planned(tmp_path: Path):
    from workbench.app import free_port, serve

    scenes = tmp_path / "scenes"
    scenes.mkdir()
    data = yaml.safe_load((DATA / "first_push.yaml").read_text())
    data["push_height"] = 0.09
    (scenes / "high_hand.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    app = serve(scenes / "high_hand.yaml", port=free_port(), scenes=scenes, plans=tmp_path / "plans", block=False)
    try:
        with ViserClient(app.server.get_port()) as client:
            scene_status = workbench_scene_status(client)
            assert "Invalid scene" in client.markdown(scene_status) and "push plane" in client.markdown(scene_status)
            status = workbench_plan_status(client)
            client.click("Plan")
            text = client.wait_for(lambda: "Not solved" in client.markdown(status) and client.markdown(status),
                                   WORKBENCH_UI_TIMEOUT, "the refusal")
            assert "push plane" in text
            assert app.job is None and app.events == []
    finally:
        app.close()
        app.server.stop()


# ---------------------------------------------------------------------- rounding
_LONG_DECIMALS = re.compile(r"\d\.\d{6,}")


def _decimals(value: float) -> int:
    text = repr(float(value))
    return 0 if "." not in text or "e" in text else len(text.split(".")[1].rstrip("0"))


def test_values_set_in_the_gui_are_saved_rounded_and_round_trip(app, client):
    noisy = 1e-13

    def applied(predicate, what: str) -> None:
        client.wait_for(predicate, WORKBENCH_UI_TIMEOUT, what)

    target = lambda: app.editor.object("target")  # noqa: E731
    client.set_value("Object", "target")
    client.set_value("Pose x, y, θ", (0.42 + noisy, -0.13 - noisy, 0.3 + noisy))
    applied(lambda: target()["pose"][2] == pytest.approx(0.3), "the pose field applied")
    client.set_value("Mass (kg)", 0.3 + 3e-17)
    client.set_value("Table friction", 0.45 + 7e-16)
    applied(lambda: target()["mass"] == pytest.approx(0.3) and target()["friction"] == pytest.approx(0.45),
            "mass and friction applied")
    client.set_value("Size", (0.08 + noisy, 0.0812345678, 0.15 + noisy))
    applied(lambda: target()["size"][1] == pytest.approx(0.0812, abs=1e-4), "the size applied")
    z = app.editor.data["table"]["height"]
    client.drag("/gizmos/objects/can", (0.6600000000000001, 0.20000000000000004, z + 0.02), yaw_wxyz(0.123456789))
    applied(lambda: app.editor.object("can")["pose"][2] == pytest.approx(0.123, abs=1e-3), "the can dragged")
    client.drag("/gizmos/goal", (0.31999999999999995, -0.22000000000000003, z + 0.01), (1.0, 0.0, 0.0, 0.0))
    client.set_value("j3", -0.6123456789)   # a joint slider
    applied(lambda: app.editor.start[2] == pytest.approx(-0.6123, abs=1e-4), "the joint set")
    hand = app.editor.hand_position()
    client.drag("/gizmos/hand", (hand[0] - 0.0123456789, hand[1] + 0.00987654321, hand[2]), (1.0, 0.0, 0.0, 0.0))
    applied(lambda: abs(app.editor.hand_position()[0] - (hand[0] - 0.0123456789)) < 2e-3, "the hand dragged")

    client.set_value("Save as", "rounded")
    client.click("Save scene")
    path = app.workspace.scenes / "rounded.yaml"
    client.wait_for(path.exists, WORKBENCH_UI_TIMEOUT, "the scene saved")
    text = path.read_text()
    assert not _LONG_DECIMALS.findall(text), f"long decimals in the saved scene: {_LONG_DECIMALS.findall(text)}\n{text}"
    saved = yaml.safe_load(text)
    target = next(o for o in saved["objects"] if o["name"] == "target")
    can = next(o for o in saved["objects"] if o["name"] == "can")
    assert target["pose"] == [0.42, -0.13, 0.3] and can["pose"] == [0.66, 0.2, 0.123]
    assert target["size"] == [0.08, 0.0812, 0.15] and target["mass"] == 0.3 and target["friction"] == 0.45
    assert saved["goal"]["position"] == [0.32, -0.22]
    assert all(_decimals(v) <= 5 for v in saved["robot"]["start"]), saved["robot"]["start"]
    # The hand stays on the push plane after rounding: the scene is still valid, and it loads back the same.
    assert app.editor.validity.ok, app.editor.validity.reason
    again = app.workspace.load_scene("rounded")
    assert planner.scene_to_dict(again, app.workspace.scenes)["objects"] == saved["objects"]
    assert list(again.robot.start) == saved["robot"]["start"]
    planner.check_start(again)
