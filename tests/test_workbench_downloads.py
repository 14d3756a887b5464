"""What the Files tab downloads (issue #29, item 1): *Download plan* saves the plan, never the MuJoCo run the player
shows; *Download run* saves the run, marked as one (``stats.mujoco_run``), which ``rearrange replay`` and
``shortcut`` refuse in one line; an opened run file plays and says what it is; the HTML recording of a run is
titled as a MuJoCo run of its plan; downloaded files load from any folder, a scene with a mesh included.

The workbench tests drive the app through viser's websocket protocol (``tests/viser_protocol.py``) with a client
that also keeps the files the server sends. A run is injected (``app.state.set_run``) from a short open-loop
``planner.execute_plan``, or, where MuJoCo does not matter, from a :class:`~planner.execution.TrialResult` made by
hand from the plan's own states.
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path

import numpy as np
import pytest
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_solve as _solve
from viser import _messages
from viser_protocol import ViserClient

import planner
from planner.execution import TrialResult, executed_plan
from planner.planning.types import RUN_KEY, RunRecord

DATA = Path(__file__).parent / "data"


class FilesClient(ViserClient):
    """A protocol client that also keeps the content of every file the server sends: ``files[filename]``."""

    def __init__(self, port: int) -> None:
        self.files: dict[str, bytes] = {}
        self._transfers: dict[str, tuple[str, int, dict[int, bytes]]] = {}
        super().__init__(port)

    def _apply(self, m: dict) -> None:
        super()._apply(m)
        if m["type"] == "FileTransferStartDownload":
            self._transfers[m["transfer_uuid"]] = (m["filename"], m["part_count"], {})
        elif m["type"] == "FileTransferPart" and m["transfer_uuid"] in self._transfers:
            name, count, parts = self._transfers[m["transfer_uuid"]]
            parts[m["part_index"]] = bytes(m["content"])
            if len(parts) == count:
                self.files[name] = b"".join(parts[i] for i in range(count))

    def download(self, button: str, filename: str) -> bytes:
        """Press ``button`` and return the file ``filename`` it sends (a fresh one, not an earlier download)."""
        with self.lock:
            self.files.pop(filename, None)
        self.click(button)
        return self.wait_for(lambda: self.files.get(filename), UI_TIMEOUT, f"{filename} downloaded by {button}")

    def upload(self, button: str, filename: str, content: bytes) -> None:
        """Send ``content`` to the upload button ``button`` as the browser does (one part)."""
        source, transfer = self.uuid(button), uuid.uuid4().hex
        self.send(_messages.FileTransferStartUpload(source, transfer, filename, "application/json", 1, len(content)))
        self.send(_messages.FileTransferPart(source, transfer, 0, content))

    def disabled(self, label: str) -> bool:
        return bool(self.element(self.uuid(label))["props"]["disabled"])


@pytest.fixture
def files_client(app):
    with FilesClient(app.server.get_port()) as tab:
        yield tab


def _hand_made_run(plan: planner.PlanResult, success: bool = True) -> planner.PlanResult:
    """A "run" of ``plan`` without MuJoCo: its own states as the recorded trajectory."""
    return executed_plan(plan, TrialResult(success=success, goal_distance=0.0 if success else 0.042,
                                           trajectory=list(plan.states)))


def _inject_run(app, run: planner.PlanResult, of: planner.PlanResult) -> None:
    """What a finished MuJoCo job does: keep the run and show it (Show: Executed in MuJoCo)."""
    def show() -> None:
        app.state.set_run(run, of)
        app.player.show(run=True)

    app.ui.run(show)


def _elsewhere(tmp_path: Path, name: str, data: bytes, monkeypatch: pytest.MonkeyPatch) -> planner.PlanResult:
    """``data`` saved as ``name`` in a fresh folder outside the repository (also the working folder), loaded there."""
    folder = tmp_path / "elsewhere"
    folder.mkdir(exist_ok=True)
    (folder / name).write_bytes(data)
    monkeypatch.chdir(folder)
    return planner.load_plan(name)


# ---------------------------------------------------------------------- the workbench
def test_download_plan_saves_the_plan_while_the_player_shows_its_mujoco_run(app, files_client, tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    client = files_client
    assert client.disabled("Download plan") and client.disabled("Download run")
    _solve(app, client)
    plan = app.history[-1]
    client.wait_for(lambda: not client.disabled("Download plan"), UI_TIMEOUT, "Download plan enabled")
    assert client.disabled("Download run"), "no MuJoCo run yet"

    run = executed_plan(plan, planner.execute_plan(plan))
    _inject_run(app, run, plan)
    client.wait_for(lambda: client.value("Show") == "Executed in MuJoCo", UI_TIMEOUT, "the run shown")
    client.wait_for(lambda: not client.disabled("Download run"), UI_TIMEOUT, "Download run enabled")
    assert app.state.plan is run and len(run.states) != len(plan.states)

    # Download plan: the plan the run executed, not the run (the defect: the run's states, no actions, no stats).
    doc = json.loads(client.download("Download plan", "first_push_plan.json"))
    assert len(doc["states"]) == len(plan.states) and len(doc["actions"]) == len(plan.actions) > 0
    assert RUN_KEY not in doc["stats"] and doc["stats"]["iterations"] == plan.stats.iterations > 0
    saved = _elsewhere(tmp_path, "first_push_plan.json", client.files["first_push_plan.json"], monkeypatch)
    assert saved.stats.run is None and planner.check_replay(saved).confirmed

    # Download run: the run, marked as one, under its own name.
    doc = json.loads(client.download("Download run", "first_push_run.json"))
    assert doc["format"] == "rearrangement-plan/1" and doc["actions"] == []
    assert len(doc["states"]) == len(run.states)
    assert doc["stats"][RUN_KEY] == {"closed_loop": False, "goal_distance": run.stats.run.goal_distance,
                                     "failure": run.stats.run.failure, "repairs": 0, "replans": 0, "retreats": 0,
                                     "plan_states": len(plan.states), "plan_actions": len(plan.actions)}
    loaded = _elsewhere(tmp_path, "first_push_run.json", client.files["first_push_run.json"], monkeypatch)
    assert loaded.stats.run == run.stats.run
    with pytest.raises(planner.RearrangementError, match="MuJoCo run .* no actions to replay"):
        planner.check_replay(loaded)

    # Save plan (the plans folder) saves the plan too.
    client.set_value("Plan name", "kept")
    client.click("Save plan")
    path = app.workspace.plans / "kept.json"
    client.wait_for(path.exists, UI_TIMEOUT, "kept.json in the plans folder")
    kept = planner.load_plan(path)
    assert kept.stats.run is None and len(kept.states) == len(plan.states) and len(kept.actions) == len(plan.actions)

    # A new plan drops the run: nothing to download as a run any more.
    client.click("Plan")
    client.wait_for(lambda: app.state.run is None and app.history and app.history[-1] is not plan, UI_TIMEOUT * 2,
                    "the new plan")
    client.wait_for(lambda: client.disabled("Download run"), UI_TIMEOUT, "Download run disabled again")


def test_the_html_recording_of_a_run_is_titled_as_a_mujoco_run_of_its_plan(app, files_client):
    client = files_client
    _solve(app, client)
    plan = app.history[-1]
    html = client.download("Export HTML recording", "first_push_plan.html").decode()
    assert "push_rrt plan, solved" in html and "<title>first_push: push_rrt plan, solved</title>" in html

    _inject_run(app, _hand_made_run(plan, success=False), plan)
    client.wait_for(lambda: client.value("Show") == "Executed in MuJoCo", UI_TIMEOUT, "the run shown")
    html = client.download("Export HTML recording", "first_push_run.html").decode()
    title = "open-loop MuJoCo run of its push_rrt plan, missed the goal by 4.2 cm"
    assert f"<b>first_push</b>: {title}" in html and f"<title>first_push: {title}</title>" in html
    assert "plan, solved" not in html and "plan, not solved" not in html
    assert f"<td>executed plan</td><td>{len(plan.states)} states, {len(plan.actions)} actions</td>" in html


def test_an_opened_run_file_plays_and_says_it_is_a_run(app, files_client):
    client = files_client
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    run = _hand_made_run(plan)
    content = json.dumps(planner.plan_to_dict(run), indent=1).encode()

    client.upload("Load plan file", "first_push_run.json", content)
    client.wait_for(lambda: app.history and app.history[-1].stats.run is not None, UI_TIMEOUT, "the run file opened")
    notice = client.wait_for(lambda: next((n for n in client.notifications if n.get("title") == "A MuJoCo run, not a plan"),
                                          None), UI_TIMEOUT, "the notification that it is a run")
    assert "first_push_run.json: Loaded an open-loop MuJoCo run of a push_rrt plan" in notice["body"]
    assert "cannot be replayed or shortcut" in app.plan_tab.status.content
    assert app.playback is not None and len(app.playback) == len(run.states)   # it plays
    client.wait_for(lambda: not client.disabled("Download run"), UI_TIMEOUT, "Download run enabled")
    assert client.disabled("Download plan") and client.disabled("Save plan")

    # Download plan has no plan to save (the button shows disabled; a click anyway is refused, not crashed).
    client.click("Download plan")
    refusal = client.wait_for(lambda: next((n for n in client.notifications if n.get("title") == "Not applied"), None),
                              UI_TIMEOUT, "the refusal")
    assert "recorded MuJoCo run" in refusal["body"] and "first_push_plan.json" not in client.files
    # Download run gives the same file back.
    assert json.loads(client.download("Download run", "first_push_run.json")) == json.loads(content)
    # Shortcut reaches the planner, which refuses it in one line (the workbench stays up).
    app.shortcut()
    assert app.wait_idle(UI_TIMEOUT * 2)
    assert any(k == "shortcut:refused" and str(v).startswith("this is an open-loop MuJoCo run") for k, v in app.events)
    assert "Shortcut refused: this is an open-loop MuJoCo run" in app.player.shortcut_status.content


def test_downloads_of_a_scene_with_a_mesh_load_from_any_folder(app, files_client, tmp_path, monkeypatch):
    client = files_client
    scene = planner.load_scene(planner.scenes_dir() / "high_clutter.yaml")
    bowl = next(o for o in scene.objects if o.name == "bowl")
    assert bowl.mesh is not None and bowl.mesh.is_file()
    poses = np.array([o.pose for o in scene.objects], dtype=float)
    q = np.asarray(scene.robot.start, dtype=float)
    states = [planner.PlanState(0.01 * k, q, poses + [0.001 * k, 0.0, 0.0]) for k in range(3)]
    plan = planner.PlanResult(True, planner.StopReason.SOLVED, 0.0, "push_rrt", 0, scene, states)
    app.open_plan(plan)
    client.wait_for(lambda: app.editor.name == "high_clutter" and not client.disabled("Download plan"), UI_TIMEOUT,
                    "the high_clutter plan in the player")
    _inject_run(app, _hand_made_run(app.history[-1]), app.history[-1])
    client.wait_for(lambda: not client.disabled("Download run"), UI_TIMEOUT, "Download run enabled")

    for button, name in (("Download plan", "high_clutter_plan.json"), ("Download run", "high_clutter_run.json")):
        data = client.download(button, name)
        entry = next(o for o in json.loads(data)["scene"]["objects"] if o["name"] == "bowl")
        assert entry["mesh"] == "static:meshes/bowl.stl", entry   # the shipped mesh by resource name, not a path
        loaded = _elsewhere(tmp_path, name, data, monkeypatch)
        moved = next(o for o in loaded.scene.objects if o.name == "bowl")
        assert moved.mesh is not None and moved.mesh.is_file() and moved.mesh.resolve() == bowl.mesh.resolve()
        assert (loaded.stats.run is not None) == (button == "Download run")


# ---------------------------------------------------------------------- the planner and the command line
def test_a_run_is_marked_in_its_file_and_plans_are_not(tmp_path):
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    assert RUN_KEY not in planner.plan_to_dict(plan)["stats"]
    run = _hand_made_run(plan, success=False)
    assert run.stats.run == RunRecord(False, 0.042, "", 0, 0, 0, len(plan.states), len(plan.actions))
    back = planner.load_plan(planner.save_plan(run, tmp_path / "run.json"))
    assert back.stats.run == run.stats.run and RUN_KEY not in back.stats.planner
    for refuse in (lambda p: planner.check_replay(p), lambda p: planner.replay(p.scene, p),
                   lambda p: planner.shortcut(p.scene, p, max_attempts=5)):
        with pytest.raises(planner.RearrangementError, match="^this is an open-loop MuJoCo run of a push_rrt plan"):
            refuse(back)
    # A record of another release (fields missing, or of a kind it did not expect) still marks a run.
    odd = planner.PlanStats.from_dict({**planner.plan_to_dict(run)["stats"], RUN_KEY: {"closed_loop": True, "repairs": "?"}})
    assert odd.run == RunRecord(closed_loop=True) and RUN_KEY not in odd.planner


@pytest.mark.parametrize("success", [True, False])
@pytest.mark.parametrize("command", ["replay", "shortcut"])
def test_rearrange_refuses_a_run_file_in_one_line(run_cli, tmp_path, command, success):
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    path = planner.save_plan(_hand_made_run(plan, success), tmp_path / "first_push_run.json")
    out = run_cli(command, path, cwd=tmp_path)
    assert out.returncode == 2, (out.stdout, out.stderr)   # bad input, as for a plan of a planner that does not replay
    assert out.stdout == "" and out.stderr.count("\n") == 1, out.stderr
    assert out.stderr.startswith("error: this is an open-loop MuJoCo run of a push_rrt plan (")
    assert "no actions to replay" in out.stderr
    assert not (tmp_path / "first_push_run.short.json").exists()
