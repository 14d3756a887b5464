"""The workbench's views and editing aids (issue #15): gizmos on the selected object, undoing a delete, the
pinned invalid-scene note, one-click downloads. Protocol-level client (tests/viser_protocol.py), real server."""

from __future__ import annotations

from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_has_label as _has_label
from conftest import workbench_solve as _solve
from viser_protocol import yaw_wxyz


def _visible(client, name: str) -> bool:
    node = client.node(name)
    return node is not None and node["visible"]


def test_only_the_selected_object_and_the_goal_have_gizmos_unless_all_are_asked_for(app, client):
    target, can = "/gizmos/objects/target", "/gizmos/objects/can"
    client.wait_for(lambda: _visible(client, target) and not _visible(client, can) and _visible(client, "/gizmos/goal"),
                    UI_TIMEOUT, "the first object's gizmo only (and the goal's)")
    client.set_value("Object", "can")
    client.wait_for(lambda: _visible(client, can) and not _visible(client, target), UI_TIMEOUT, "the can's gizmo")
    client.set_value("Gizmos on every object", True)
    client.wait_for(lambda: _visible(client, can) and _visible(client, target), UI_TIMEOUT, "every gizmo")
    client.set_value("Gizmos on every object", False)
    with app.lock:
        app.scene_tab.select("target")          # what a click on the target in the view does
    client.wait_for(lambda: client.value("Object") == "target" and _visible(client, target) and not _visible(client, can),
                    UI_TIMEOUT, "the clicked object selected")


def test_a_deleted_object_comes_back_with_undo(app, client):
    pose = list(app.editor.object("can")["pose"])
    client.set_value("Object", "can")
    client.click("Delete object")
    client.wait_for(lambda: app.editor.object_names == ["target"], UI_TIMEOUT, "the can deleted")
    client.wait_for(lambda: _has_label(client, "Undo delete (can)"), UI_TIMEOUT, "the undo button naming the can")
    assert client.element(client.uuid("Undo delete (can)"))["props"]["disabled"] is False
    client.click("Undo delete (can)")
    client.wait_for(lambda: app.editor.object_names == ["target", "can"], UI_TIMEOUT, "the can back")
    assert app.editor.object("can")["pose"] == pose
    client.wait_for(lambda: client.value("Object") == "can", UI_TIMEOUT, "the can selected again")
    client.wait_for(lambda: client.node("/scene/objects/can") is not None, UI_TIMEOUT, "the can drawn again")
    client.wait_for(lambda: _has_label(client, "Undo delete"), UI_TIMEOUT, "the undo button plain again")
    undo = client.uuid("Undo delete")
    client.wait_for(lambda: client.element(undo)["props"]["disabled"] is True, UI_TIMEOUT, "nothing left to undo")


def test_an_invalid_scene_is_pinned_over_the_view_until_it_is_valid_again(app, client):
    z = app.editor.data["table"]["height"] + 0.02
    x0, y0, _ = app.editor.object("target")["pose"]
    cx, cy, _ = app.editor.object("can")["pose"]
    client.drag("/gizmos/objects/target", (cx + 0.02, cy, z), yaw_wxyz(0.0))     # onto the can
    note = client.wait_for(lambda: next((n for n in client.notifications if n.get("title") == "Invalid scene"), None),
                           UI_TIMEOUT, "the pinned note")
    assert "can" in note["body"] and note.get("with_close_button") is False
    assert app.scene_tab.invalid_note.text is not None
    client.drag("/gizmos/objects/target", (x0, y0, z), yaw_wxyz(0.0))           # back where it was
    client.wait_for(lambda: app.editor.validity.ok and app.scene_tab.invalid_note.text is None, UI_TIMEOUT,
                    "the note gone once the scene is valid")


def test_download_plan_saves_in_one_click(app, client):
    _solve(app, client)
    client.click("Download plan")
    d = client.wait_for(lambda: client.downloads and client.downloads[-1], UI_TIMEOUT, "the download")
    assert d["filename"].endswith("_plan.json") and d["save_immediately"] is True and d["size_bytes"] > 0
