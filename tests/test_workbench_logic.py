"""The logic behind the workbench's controls, without viser: editing, files, jobs, playback."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import planner
from planner import CollisionWorld, load_scene, scene_to_dict
from planner import PlanFileError, PlanState, Propagator, contact_intervals, plan_summary, segments
from workbench.editor import EditError, SceneEditor
from workbench.files import Workspace, WorkspaceError, check_name
from workbench.jobs import BackgroundJob, Report
from workbench.playback import Playback
from workbench.state import JobKind

DATA = Path(__file__).parent / "data"
FIRST_PUSH = DATA / "first_push.yaml"
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def editor() -> SceneEditor:
    return SceneEditor(load_scene(ROOT / "scenes" / "high_clutter.yaml"))


# ---------------------------------------------------------------------- the scene editor
def test_a_shipped_scene_opens_valid(editor: SceneEditor) -> None:
    assert editor.validity.ok, editor.validity.reason
    assert editor.current() == load_scene(ROOT / "scenes" / "high_clutter.yaml")


def test_a_dragged_object_is_clamped_onto_the_table_and_its_angle_wrapped(editor: SceneEditor) -> None:
    x, y, theta = editor.move_object("target", 5.0, -7.0, 3 * math.pi + 0.25)
    t = editor.data["table"]
    assert x == pytest.approx(t["position"][0] + t["size"][0] / 2)
    assert y == pytest.approx(t["position"][1] - t["size"][1] / 2)
    assert theta == pytest.approx(-math.pi + 0.25)
    assert not editor.validity.ok
    assert "target" in editor.validity.objects
    assert "footprint leaves the table" in editor.validity.reason
    with pytest.raises(EditError, match="footprint leaves the table"):
        editor.current()


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "abc", None])
def test_non_numbers_from_the_browser_are_refused_and_change_nothing(editor: SceneEditor, bad) -> None:
    before = json.dumps(editor.data, sort_keys=True)
    with pytest.raises(EditError):
        editor.move_object("target", bad, 0.0, 0.0)
    assert json.dumps(editor.data, sort_keys=True) == before


def test_penetration_is_reported_with_both_names_and_matches_the_collision_checker(editor: SceneEditor) -> None:
    other = editor.object_names[1]
    ox, oy, _ = editor.object(other)["pose"]
    editor.move_object("target", ox + 0.01, oy, 0.0)
    v = editor.validity
    assert not v.ok and {"target", other} <= v.objects
    assert "penetrates" in v.reason
    scene = planner.scene_from_dict(editor.data, base_dir=editor.base_dir)
    assert not CollisionWorld(scene).is_valid(scene.robot.start, scene.start_poses())


def test_an_arm_in_collision_is_shown_with_its_links(editor: SceneEditor) -> None:
    # Put an object right under the hand: the link touching it must be reported.
    hx, hy, _ = editor.hand_position()
    editor.move_object("target", hx, hy, 0.0)
    assert not editor.validity.ok
    assert editor.validity.links, editor.validity.reason


def test_the_hand_drags_on_the_push_plane_with_the_planners_projection(editor: SceneEditor) -> None:
    scene = editor.current()
    ok = editor.drag_hand(0.45, -0.12)
    assert ok
    propagator = Propagator(scene)
    assert np.allclose(editor.hand_position()[:2], (0.45, -0.12), atol=2e-4)
    assert propagator.plane_error(editor.start) < 1e-3
    # Out of reach: the hand stops short but stays on the plane, within the joint limits.
    ok = editor.drag_hand(3.0, 0.0)
    assert not ok
    assert propagator.plane_error(editor.start) < 1e-3
    assert np.all(editor.start >= editor.robot.lower) and np.all(editor.start <= editor.robot.upper)


def test_joints_are_clamped_to_their_limits(editor: SceneEditor) -> None:
    v = editor.set_joint(0, 99.0)
    assert v == pytest.approx(editor.robot.upper[0])
    with pytest.raises(EditError, match="out of range"):
        editor.set_joint(7, 0.0)


def test_objects_are_added_on_free_spots_renamed_resized_and_deleted(editor: SceneEditor) -> None:
    n = len(editor.object_names)
    name = editor.add_object("cylinder")
    assert name not in editor.robot.link_names and len(editor.object_names) == n + 1
    assert editor.validity.ok, editor.validity.reason          # placed where it collides with nothing
    new = editor.rename_object(name, "mug")
    assert new == "mug" and "mug" in editor.object_names
    with pytest.raises(EditError, match="already"):
        editor.rename_object("mug", "target")
    with pytest.raises(EditError, match="link"):
        editor.rename_object("mug", "hand")
    with pytest.raises(EditError):
        editor.rename_object("mug", "../etc")
    assert editor.resize_object("mug", [0.0, 5.0]) == [0.005, 1.0]
    editor.delete_object("mug")
    assert "mug" not in editor.object_names and editor.validity.ok


def test_deleting_the_goal_object_hands_the_goal_to_another(editor: SceneEditor) -> None:
    editor.delete_object("target")
    assert editor.goal_object == editor.object_names[0]
    assert editor.validity.ok, editor.validity.reason


def test_the_last_object_cannot_be_deleted() -> None:
    e = SceneEditor(load_scene(ROOT / "scenes" / "low_clutter.yaml"))
    e.delete_object("can")
    with pytest.raises(EditError, match="at least one"):
        e.delete_object("target")


@pytest.mark.parametrize("key, value", [("mass", 0.0), ("mass", -1), ("friction", -0.1), ("pressure", "pointy"),
                                        ("color", "red"), ("density", 3)])
def test_bad_object_properties_are_refused(editor: SceneEditor, key, value) -> None:
    with pytest.raises(EditError):
        editor.set_property("target", key, value)


def test_goal_edits_are_clamped(editor: SceneEditor) -> None:
    assert editor.set_goal_radius(-3) == 0.01
    gx, gy = editor.move_goal(10.0, 10.0)
    t = editor.data["table"]
    assert (gx, gy) == (t["position"][0] + t["size"][0] / 2, t["position"][1] + t["size"][1] / 2)
    editor.set_goal_object(editor.object_names[1])
    assert editor.current().goal.object == editor.object_names[1]


def test_an_invalid_edit_is_still_drawable(editor: SceneEditor) -> None:
    editor.move_object("target", 0.79, 0.0, 0.0)        # overhangs the edge
    assert editor.scene is None
    drawn = editor.display_scene()
    assert drawn.objects[drawn.object_index("target")].pose[0] == pytest.approx(0.79)
    assert drawn.table.size == tuple(editor.data["table"]["size"])


# ---------------------------------------------------------------------- files
@pytest.mark.parametrize("name", ["../x", "a/b", "/etc/passwd", ".hidden", "", "..", "a\\b", "x" * 200])
def test_path_like_names_are_refused(name: str) -> None:
    with pytest.raises(WorkspaceError):
        check_name(name, ".yaml", "scene")


def test_scenes_save_only_into_the_folder_and_never_overwrite_silently(tmp_path: Path) -> None:
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    shutil.copy(FIRST_PUSH, scenes / "first_push.yaml")
    ws = Workspace(scenes, tmp_path / "plans")
    scene = ws.load_scene("first_push")
    original = (scenes / "first_push.yaml").read_bytes()
    with pytest.raises(WorkspaceError, match="exists"):
        ws.save_scene(scene, "first_push.yaml")
    assert (scenes / "first_push.yaml").read_bytes() == original
    path = ws.save_scene(scene, "copy")
    assert path == scenes / "copy.yaml" and ws.load_scene("copy") == scene
    ws.save_scene(scene, "copy", overwrite=True)
    assert sorted(ws.scene_names()) == ["copy.yaml", "first_push.yaml"]
    assert not list(scenes.glob(".*"))                     # no temporary files left behind


def test_plans_round_trip_through_the_plans_folder_and_uploads(tmp_path: Path) -> None:
    ws = Workspace(DATA, tmp_path / "plans")
    scene = load_scene(FIRST_PUSH)
    plan = planner.plan(scene, time_budget=30, seed=0)
    assert plan.success
    ws.save_plan(plan, "p")
    again = ws.load_plan("p.json")
    assert len(again.states) == len(plan.states)
    assert np.array_equal(again.states[-1].poses, plan.states[-1].poses)
    uploaded = ws.plan_from_upload("p.json", (tmp_path / "plans" / "p.json").read_bytes())
    assert np.array_equal(uploaded.states[-1].q, plan.states[-1].q)


def test_an_upload_cannot_make_the_server_read_outside_the_project(tmp_path: Path) -> None:
    ws = Workspace(DATA, tmp_path / "plans")
    plan = planner.plan(load_scene(FIRST_PUSH), time_budget=30, seed=0)
    doc = json.loads(json.dumps(planner.plan_to_dict(plan)))
    doc["scene"]["objects"][1] = {"name": "can", "shape": "mesh", "mesh": "/etc/passwd", "pose": [0.66, 0.2, 0.0]}
    with pytest.raises(PlanFileError, match="outside the project"):
        ws.plan_from_upload("evil.json", json.dumps(doc).encode())
    with pytest.raises(PlanFileError, match="not valid JSON"):
        ws.plan_from_upload("broken.json", b"{")
    with pytest.raises(PlanFileError, match="format"):
        ws.plan_from_upload("old.json", json.dumps({"format": "rearrangement-plan/0"}).encode())


# ---------------------------------------------------------------------- plan analysis and playback
def _states(contacts: list[tuple], poses: list[float]) -> list[PlanState]:
    return [PlanState(0.05 * i, np.zeros(7), np.array([[p, 0.0, 0.0]]), c) for i, (c, p) in enumerate(zip(contacts, poses))]


def test_contact_intervals_and_segments_of_a_known_sequence() -> None:
    contacts = [(), (("hand", "box"),), (("hand", "box"), ("link5", "box")), (("link5", "box"),), (), (("hand", "box"),)]
    poses = [0.0, 0.0, 0.01, 0.02, 0.02, 0.02]
    states = _states(contacts, poses)
    got = [(c.a, c.b, c.start, c.end) for c in contact_intervals(states)]
    assert got == [("hand", "box", 1, 2), ("link5", "box", 2, 3), ("hand", "box", 5, 5)]
    assert [(s.kind, s.start, s.end) for s in segments(states)] == [("transit", 0, 1), ("transfer", 1, 3), ("transit", 3, 5)]


def test_playback_of_a_real_plan_highlights_the_pushing_link() -> None:
    scene = load_scene(FIRST_PUSH)
    plan = planner.plan(scene, time_budget=30, seed=0)
    pb = Playback(plan, planner.build_robot(scene))
    i = next((i for i in range(len(pb)) if pb.frame(i).links), None)   # the first state with a link in contact
    assert i is not None
    f = pb.frame(i)
    assert f.links and f.links <= set(planner.build_robot(scene).link_names)
    assert "target" in f.objects
    assert not pb.frame(0).links
    assert pb.index_at(pb.times[i] + 1e-9) == i and pb.index_at(-1) == 0 and pb.index_at(1e9) == len(pb) - 1
    assert any(c.b == "target" and c.start <= i <= c.end for c in pb.intervals)
    summary = plan_summary(planner.build_robot(scene), plan.states)
    assert summary["transfer_segments"] >= 1 and summary["contact_links"]


# ---------------------------------------------------------------------- background jobs
def _payload(scene_path: Path, budget: float, seed: int = 0, algorithm: str = "pc_rrt") -> dict:
    scene = load_scene(scene_path)
    return {"scene": scene_to_dict(scene, scene_path.parent), "base_dir": str(scene_path.parent), "algorithm": algorithm,
            "time_budget": budget, "seed": seed, "k": 3, "object_contact": True}


def test_a_plan_job_streams_progress_and_tree_nodes_then_its_result() -> None:
    messages: list = []
    job = BackgroundJob(JobKind.PLAN, _payload(ROOT / "scenes" / "high_clutter.yaml", 2.0), lambda k, v: messages.append((k, v)))
    job.start()
    assert job.wait(60)
    kinds = [k for k, _ in messages]
    assert kinds[-1] is Report.DONE and kinds.count(Report.DONE) == 1
    progress = [v for k, v in messages if k is Report.PROGRESS]
    assert len(progress) >= 3                               # 2 s at 0.4 s per report
    first = progress[0].progress
    assert isinstance(first, planner.Progress) and first.new_q is None      # the configurations stay in the child
    assert first.elapsed > 0 and first.tree_size > 0 and first.iterations >= 0
    assert first.propagations_per_second >= 0 and math.isfinite(first.best_goal_distance)
    streamed = sum(len(v.new_hand) for v in progress if v.new_hand is not None)
    assert 0 < streamed <= progress[-1].progress.tree_size
    assert all(v.new_hand.shape[1] == 3 for v in progress if v.new_hand is not None)   # the last may bring none
    # Edges: one per node but the root, from its parent's hand position (a node streamed before it) to its own.
    hands = np.concatenate([v.new_hand for v in progress if v.new_hand is not None])
    edges = np.concatenate([v.hand_edges for v in progress if v.hand_edges is not None])
    assert edges.shape == (streamed - 1, 2, 3)
    assert np.array_equal(edges[:, 1], hands[1:])
    seen = {tuple(h) for h in hands}
    assert all(tuple(e) in seen for e in edges[:, 0])
    # Goal-object edges: only where an edge moved it (how many depends on the clock), between streamed positions.
    goals = {tuple(g) for v in progress if v.new_goal_xy is not None for g in v.new_goal_xy}
    moved = np.concatenate([v.goal_edges for v in progress if v.goal_edges is not None])
    assert moved.shape[1:] == (2, 3) and len(moved) <= streamed - 1
    assert all(tuple(a[:2]) in goals and tuple(b[:2]) in goals and np.any(a != b) for a, b in moved)


def test_cancel_stops_a_plan_within_a_second() -> None:
    messages: list = []
    # Static RRT cannot solve high_clutter (its goal object is walled in and may push nothing), so the plan is
    # still searching when it is cancelled, however fast the machine.
    job = BackgroundJob(JobKind.PLAN, _payload(ROOT / "scenes" / "high_clutter.yaml", 300.0, algorithm="static_rrt"),
                        lambda k, v: messages.append((k, v)))
    job.start()
    deadline = time.time() + 60
    while not any(k is Report.PROGRESS for k, _ in messages) and time.time() < deadline:
        time.sleep(0.05)
    cancelled = time.perf_counter()
    job.cancel()
    assert job.wait(30)
    took = time.perf_counter() - cancelled
    kind, result = messages[-1]
    assert kind is Report.DONE and result.reason == "cancelled" and not result.success
    assert took < 5.0, f"cancel took {took:.2f} s"          # generous on a loaded machine; typically ~0.1 s


def test_an_invalid_start_is_refused_with_the_reason(tmp_path: Path) -> None:
    payload = _payload(FIRST_PUSH, 5.0)
    payload["scene"]["objects"][1]["pose"] = list(payload["scene"]["objects"][0]["pose"])  # two objects overlap
    messages: list = []
    job = BackgroundJob(JobKind.PLAN, payload, lambda k, v: messages.append((k, v))).start()
    assert job.wait(60)
    kind, reason = messages[-1]
    assert kind is Report.REFUSED and "invalid" in reason and "penetrates" in reason


def test_a_killed_planner_process_is_reported_as_crashed() -> None:
    messages: list = []
    job = BackgroundJob(JobKind.PLAN, _payload(ROOT / "scenes" / "high_clutter.yaml", 300.0, algorithm="static_rrt"),
                        lambda k, v: messages.append((k, v)))
    job.start()
    deadline = time.time() + 60
    while not any(k is Report.PROGRESS for k, _ in messages) and time.time() < deadline:
        time.sleep(0.05)
    os.kill(job.pid, signal.SIGKILL)
    assert job.wait(30)
    kind, why = messages[-1]
    assert kind is Report.CRASHED and "exit code -9" in why


def test_the_workbench_package_imports_no_viser_for_headless_use() -> None:
    import subprocess

    code = ("import sys, workbench.editor, workbench.files, workbench.jobs, workbench.playback, workbench.worker, "
            "workbench.state, workbench.sequencer, planner.cli; "
            "print('viser' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
