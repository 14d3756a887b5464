"""The workbench app: viser wiring between the browser, the scene editor, the view and the jobs.

One :class:`Workbench` serves every browser tab the same scene and state (all GUI and scene
handles are the server's, not a client's). Callbacks only translate GUI events into calls on
:class:`~workbench.editor.SceneEditor`, :class:`~workbench.jobs.BackgroundJob` and
:class:`~workbench.playback.Playback`, and draw the outcome with
:class:`~workbench.view.SceneView`. User mistakes become notifications and status lines; they
never reach the server loop.

Interface labels used by tests and docs: **Plan**, **Cancel**, **Solved**, **Not solved**,
**Time**, **Shortcut**.
"""

from __future__ import annotations

import contextlib
import json
import math
import socket
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import viser

from planner import PlanResult, RearrangementError, Scene, scene_to_dict
from planner.plan_file import plan_to_dict
from planner.scene import PRESSURES

from .editor import EditError, SceneEditor
from .files import Workspace
from .jobs import BackgroundJob
from .playback import Playback
from .view import SceneView

__all__ = ["ALGORITHM_LABELS", "Workbench", "serve"]

ALGORITHM_LABELS = {"PC-RRT": "pc_rrt", "Static RRT": "static_rrt", "DARRT": "darrt", "OMPL RRT": "ompl_rrt"}
"""Planner choices in the Plan tab (OMPL RRT needs the optional ``peers`` extra)."""
PLAY_RATE = 30.0
"""Player frames per second."""


def _yaw_of(wxyz: np.ndarray) -> float:
    w, x, y, z = (float(v) for v in wxyz)
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _yaw_wxyz(theta: float) -> tuple[float, float, float, float]:
    return (math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2))


def _fmt(seconds: float) -> str:
    return f"{seconds:.1f} s"


class Workbench:
    """The app. ``server`` is a running :class:`viser.ViserServer`; ``scene`` the scene opened first."""

    def __init__(self, server: viser.ViserServer, scene: Scene, workspace: Workspace) -> None:
        self.server = server
        self.workspace = workspace
        self._lock = threading.RLock()
        self._quiet = threading.local()
        self.editor = SceneEditor(scene, base_dir=scene.source.parent if scene.source else workspace.scenes)
        self.view = SceneView(server.scene, self.editor.robot)
        self.job: BackgroundJob | None = None
        self.job_kind: str | None = None
        self.history: list[PlanResult] = []   # plans; the last is the current one, the one before it "before shortcut"
        self.showing = -1                     # index into history of the plan in the player
        self.playback: Playback | None = None
        self._playbacks: dict[int, Playback] = {}  # by id() of a plan in history: summaries cost FK over every state
        self.playing = False
        self.last_status = ""
        self.events: list[tuple[str, Any]] = []  # final job messages, for tests and the soak check
        self._gizmos: dict[str, viser.TransformControlsHandle] = {}
        self._stop = threading.Event()

        frame_camera(server, scene)
        server.gui.configure_theme(control_width="large")
        self._build_gui()
        self._redraw_scene()
        self._player_thread = threading.Thread(target=self._play_loop, daemon=True, name="workbench-player")
        self._player_thread.start()

    # ================================================================== helpers
    @contextlib.contextmanager
    def _silently(self) -> Iterator[None]:
        """Set GUI values without running their callbacks (viser calls them synchronously)."""
        depth = getattr(self._quiet, "depth", 0)
        self._quiet.depth = depth + 1
        try:
            yield
        finally:
            self._quiet.depth = depth

    def _is_quiet(self) -> bool:
        return getattr(self._quiet, "depth", 0) > 0

    def _notify(self, client: viser.ClientHandle | None, title: str, body: str, *, error: bool = False) -> None:
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(title, body, auto_close_seconds=6.0, color="red" if error else None)

    def _guarded(self, fn: Callable[[Any], None]) -> Callable[[Any], None]:
        """Wrap a callback: skip echoes of our own updates; turn user mistakes into a notification."""
        def run(event: Any) -> None:
            if self._is_quiet():
                return
            try:
                with self._lock:
                    fn(event)
            except RearrangementError as exc:
                self._notify(getattr(event, "client", None), "Not applied", str(exc), error=True)
                self._sync_editor_controls()
            except Exception as exc:  # a bug must not take the app down; say what happened
                import traceback

                traceback.print_exc()
                self._notify(getattr(event, "client", None), "Internal error", f"{type(exc).__name__}: {exc}", error=True)
        return run

    # ================================================================== GUI
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.add_markdown("**Whole-arm rearrangement workbench** — King et al., ICRA 2015")
        self.scene_status = gui.add_markdown("")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Scene", icon=viser.Icon.BOX if hasattr(viser.Icon, "BOX") else None):
            self._build_scene_tab()
        with tabs.add_tab("Plan"):
            self._build_plan_tab()
        with tabs.add_tab("Player"):
            self._build_player_tab()
        with tabs.add_tab("Files"):
            self._build_files_tab()

    # ------------------------------------------------------------------ Scene tab
    def _build_scene_tab(self) -> None:
        gui = self.server.gui
        with gui.add_folder("Scene file"):
            names = self.workspace.scene_names() or ["(none)"]
            current = Path(self.editor.scene.source).name if self.editor.scene and self.editor.scene.source else names[0]
            self.scene_file = gui.add_dropdown("Scene", names, initial_value=current if current in names else names[0])
            self.load_button = gui.add_button("Load scene")
            self.load_button.on_click(self._guarded(self._on_load_scene))
            self.save_name = gui.add_text("Save as", initial_value=self.editor.name)
            self.save_button = gui.add_button("Save scene")
            self.save_button.on_click(self._guarded(self._on_save_scene))
            self.random_objects = gui.add_slider("Random: objects", min=1, max=7, step=1, initial_value=4,
                                                 hint="movable objects, the goal object included")
            self.random_seed = gui.add_number("Random: seed", 0, min=0, max=2**31 - 1, step=1)
            self.random_button = gui.add_button("New random scene")
            self.random_button.on_click(self._guarded(self._on_random_scene))
        with gui.add_folder("Objects"):
            self.object_choice = gui.add_dropdown("Object", self.editor.object_names or ["(none)"])
            self.object_choice.on_update(self._guarded(lambda e: self._sync_editor_controls()))
            self.object_name = gui.add_text("Name", initial_value="")
            self.rename_button = gui.add_button("Rename")
            self.rename_button.on_click(self._guarded(self._on_rename))
            self.object_pose = gui.add_vector3("Pose x, y, θ", (0.0, 0.0, 0.0), step=0.005)
            self.object_pose.on_update(self._guarded(self._on_pose_field))
            self.object_size = gui.add_vector3("Size", (0.1, 0.1, 0.1), step=0.005, min=(0.005, 0.005, 0.005),
                                               max=(1.0, 1.0, 1.0), hint="box: x, y, z; cylinder: radius, height, –")
            self.object_size.on_update(self._guarded(self._on_size))
            self.object_mass = gui.add_number("Mass (kg)", 0.5, min=0.001, step=0.01)
            self.object_mass.on_update(self._guarded(lambda e: self._on_property("mass", self.object_mass.value)))
            self.object_friction = gui.add_number("Table friction", 0.4, min=0.0, step=0.01)
            self.object_friction.on_update(self._guarded(lambda e: self._on_property("friction", self.object_friction.value)))
            self.object_contact_friction = gui.add_number("Arm friction", 0.3, min=0.0, step=0.01)
            self.object_contact_friction.on_update(
                self._guarded(lambda e: self._on_property("contact_friction", self.object_contact_friction.value)))
            self.object_pressure = gui.add_dropdown("Pressure", PRESSURES, initial_value="uniform",
                                                    hint="support pressure: uniform, on the rim, or at the corners")
            self.object_pressure.on_update(self._guarded(lambda e: self._on_property("pressure", self.object_pressure.value)))
            self.make_goal_button = gui.add_button("Make goal object")
            self.make_goal_button.on_click(self._guarded(self._on_make_goal))
            self.delete_button = gui.add_button("Delete object", color="red")
            self.delete_button.on_click(self._guarded(self._on_delete))
            self.add_buttons = gui.add_button_group("Add", ("Box", "Cylinder"))
            self.add_buttons.on_click(self._guarded(self._on_add))
        with gui.add_folder("Goal region"):
            self.goal_radius = gui.add_number("Goal radius (m)", 0.1, min=0.01, step=0.01)
            self.goal_radius.on_update(self._guarded(self._on_goal_radius))
            gui.add_markdown("Drag the disc's gizmo to move the goal.")
        with gui.add_folder("Arm start", expand_by_default=False):
            robot = self.editor.robot
            self.joint_sliders = []
            for i, name in enumerate(robot.joint_names):
                s = gui.add_slider(name, min=float(robot.lower[i]), max=float(robot.upper[i]), step=0.001,
                                   initial_value=float(self.editor.start[i]))
                s.on_update(self._guarded(lambda e, i=i: self._on_joint(i)))
                self.joint_sliders.append(s)
            self.hand_toggle = gui.add_checkbox("Hand gizmo", True, hint="Drag the hand on the push plane")
            self.hand_toggle.on_update(self._guarded(lambda e: self._place_gizmos()))

    # ------------------------------------------------------------------ Plan tab
    def _build_plan_tab(self) -> None:
        gui = self.server.gui
        self.algorithm = gui.add_dropdown("Algorithm", tuple(ALGORITHM_LABELS), initial_value="PC-RRT")
        self.budget = gui.add_number("Time budget (s)", 60.0, min=0.5, max=3600.0, step=1.0)
        self.seed = gui.add_number("Seed", 0, min=0, max=2**31 - 1, step=1)
        self.k = gui.add_number("k (actions per extension)", 3, min=1, max=20, step=1)
        self.object_contact = gui.add_checkbox("Object–object contact", True)
        self.plan_button = gui.add_button("Plan", color="green")
        self.plan_button.on_click(self._guarded(self._on_plan))
        self.cancel_button = gui.add_button("Cancel", disabled=True)
        self.cancel_button.on_click(self._guarded(self._on_cancel))
        self.show_tree = gui.add_checkbox("Show tree", True)
        self.show_tree.on_update(self._guarded(lambda e: self._set_tree_visible()))
        self.progress_bar = gui.add_progress_bar(0.0, animated=False)
        self.plan_status = gui.add_markdown("Ready.")
        self.plan_progress = gui.add_markdown("")

    # ------------------------------------------------------------------ Player tab
    def _build_player_tab(self) -> None:
        gui = self.server.gui
        self.time_slider = gui.add_slider("Time", min=0.0, max=1.0, step=0.05, initial_value=0.0, disabled=True)
        self.time_slider.on_update(self._guarded(self._on_time))
        self.play_button = gui.add_button("Play", disabled=True)
        self.play_button.on_click(self._guarded(lambda e: self._set_playing(True)))
        self.pause_button = gui.add_button("Pause", visible=False)
        self.pause_button.on_click(self._guarded(lambda e: self._set_playing(False)))
        self.speed = gui.add_slider("Speed", min=0.25, max=4.0, step=0.25, initial_value=1.0)
        self.show_plan = gui.add_dropdown("Show", ("Current",), initial_value="Current", disabled=True)
        self.show_plan.on_update(self._guarded(self._on_show_plan))
        self.edit_button = gui.add_button("Back to editing", disabled=True)
        self.edit_button.on_click(self._guarded(lambda e: self._leave_player()))
        self.timeline = gui.add_uplot((np.zeros(2), np.zeros(2)), ({"label": "t (s)"}, {"label": "contacts"}),
                                      title="Contacts per link", aspect=2.0, visible=False,
                                      scales={"x": {"time": False}, "y": {"range": [0, 1]}},
                                      axes=({"label": "time (s)"}, {"label": "link"}))
        self.stats = gui.add_markdown("No plan yet: plan one in the Plan tab, or load a plan file.")
        with gui.add_folder("Execute in MuJoCo"):
            self.execute_perturb = gui.add_checkbox("Perturb (friction, mass ±20%, poses ±5 mm)", False)
            self.execute_button = gui.add_button("Execute in MuJoCo", disabled=True,
                                                 hint="follow the plan open-loop under full dynamics (mujoco extra)")
            self.execute_button.on_click(self._guarded(self._on_execute))
            self.execute_status = gui.add_markdown("")
        with gui.add_folder("Shortcutting"):
            self.shortcut_budget = gui.add_number("Shortcut budget (s)", 15.0, min=0.5, max=600.0, step=1.0)
            self.shortcut_button = gui.add_button("Shortcut", disabled=True)
            self.shortcut_button.on_click(self._guarded(self._on_shortcut))
            self.undo_button = gui.add_button("Undo shortcut", disabled=True)
            self.undo_button.on_click(self._guarded(self._on_undo))
            self.shortcut_bar = gui.add_progress_bar(0.0, animated=False)
            self.shortcut_status = gui.add_markdown("")

    # ------------------------------------------------------------------ Files tab
    def _build_files_tab(self) -> None:
        gui = self.server.gui
        self.download_button = gui.add_button("Download plan", disabled=True)
        self.download_button.on_click(self._guarded(self._on_download))
        self.upload = gui.add_upload_button("Load plan file", mime_type=".json,application/json")
        self.upload.on_upload(self._guarded(self._on_upload))
        with gui.add_folder("Plans folder"):
            plans = self.workspace.plan_names() or ["(none)"]
            self.plan_file = gui.add_dropdown("Saved plan", plans)
            self.open_plan_button = gui.add_button("Open plan")
            self.open_plan_button.on_click(self._guarded(self._on_open_plan))
            self.plan_name = gui.add_text("Plan name", initial_value=f"{self.editor.name}_plan")
            self.save_plan_button = gui.add_button("Save plan", disabled=True)
            self.save_plan_button.on_click(self._guarded(self._on_save_plan))
        self.export_button = gui.add_button("Export HTML recording", disabled=True)
        self.export_button.on_click(self._guarded(self._on_export))
        gui.add_markdown(f"Scenes: `{self.workspace.scenes}`  \nPlans: `{self.workspace.plans}`")

    # ================================================================== scene editing
    def _redraw_scene(self) -> None:
        """Draw the edited scene from scratch (after a structural edit or a load)."""
        scene = self.editor.display_scene()
        with self.server.atomic():
            self.view.draw_scene(scene)
            self.view.clear_paths()
            self.view.clear_paths("/paths_before")
        self._rebuild_gizmos()
        self._show_edit_state()
        self._sync_editor_controls()

    def _rebuild_gizmos(self) -> None:
        for g in self._gizmos.values():
            g.remove()
        self._gizmos.clear()
        z = self.editor.data["table"]["height"]
        for name in self.editor.object_names:
            g = self.server.scene.add_transform_controls(f"/gizmos/objects/{name}", scale=0.12, active_axes=(True, True, False),
                                                         depth_test=False, line_width=2.0)
            g.on_update(self._guarded(lambda e, name=name: self._on_object_drag(name, e)))
            self._gizmos[name] = g
        if "object" in self.editor.data["goal"]:
            g = self.server.scene.add_transform_controls("/gizmos/goal", scale=0.1, active_axes=(True, True, False),
                                                         disable_rotations=True, depth_test=False)
            g.on_update(self._guarded(self._on_goal_drag))
            self._gizmos["__goal__"] = g
        g = self.server.scene.add_transform_controls("/gizmos/hand", scale=0.1, active_axes=(True, True, False),
                                                     disable_rotations=True, depth_test=False)
        g.on_update(self._guarded(self._on_hand_drag))
        self._gizmos["__hand__"] = g
        self._place_gizmos(z)

    def _place_gizmos(self, z: float | None = None) -> None:
        """Put every gizmo where its thing is (after edits, clamping, or a load)."""
        z = self.editor.data["table"]["height"] if z is None else z
        editing = self.playback is None or not self._in_player()
        with self._silently():
            for name, pose in zip(self.editor.object_names, self.editor.poses()):
                g = self._gizmos.get(name)
                if g is not None:
                    g.position = (pose[0], pose[1], z + 0.02)
                    g.wxyz = _yaw_wxyz(pose[2])
                    g.visible = editing
            goal = self._gizmos.get("__goal__")
            if goal is not None:
                gx, gy = self.editor.data["goal"]["position"]
                goal.position = (gx, gy, z + 0.01)
                goal.visible = editing
            hand = self._gizmos.get("__hand__")
            if hand is not None:
                hand.position = tuple(self.editor.hand_position())
                hand.wxyz = (1.0, 0.0, 0.0, 0.0)
                hand.visible = editing and bool(self.hand_toggle.value)

    def _in_player(self) -> bool:
        return self.playback is not None and not self.edit_button.disabled

    def _show_edit_state(self) -> None:
        """Draw the start state with the editor's validity (red parts), and the status line."""
        v = self.editor.validity
        with self.server.atomic():
            self.view.set_robot(self.editor.start, (), v.links)
            self.view.set_objects(self.editor.poses(), (), v.objects)
            goal = self.editor.data["goal"]
            if "object" in goal:
                self.view.set_goal(tuple(goal["position"]), float(goal.get("radius", 0.1)), v.goal)
        self.scene_status.content = ("Scene **valid**." if v.ok else
                                     f"<span style='color:#d22'>**Invalid scene** — {v.reason}</span>")

    def _sync_editor_controls(self) -> None:
        """Show the selected object's values and the arm's joints in the Scene tab."""
        names = self.editor.object_names
        with self._silently():
            if tuple(self.object_choice.options) != tuple(names):
                self.object_choice.options = names
            name = self.object_choice.value
            if name in names:
                o = self.editor.object(name)
                self.object_name.value = name
                self.object_pose.value = tuple(float(v) for v in o["pose"])
                size = list(o.get("size") or [0.0, 0.0, 0.0]) + [0.0] * 3
                self.object_size.value = tuple(float(v) if v > 0 else 0.005 for v in size[:3])
                self.object_size.disabled = o["shape"] not in ("box", "cylinder")
                self.object_mass.value = float(o.get("mass", 0.5))
                self.object_friction.value = float(o.get("friction", 0.4))
                self.object_contact_friction.value = float(o.get("contact_friction", 0.3))
                self.object_pressure.value = str(o.get("pressure", "uniform"))
            goal = self.editor.data["goal"]
            if "radius" in goal or "object" in goal:
                self.goal_radius.value = float(goal.get("radius", 0.1))
            for s, v in zip(self.joint_sliders, self.editor.start):
                s.value = float(v)
            self.plan_name.value = f"{self.editor.name}_plan"

    def _selected(self) -> str:
        name = self.object_choice.value
        self.editor.object(name)
        return name

    def _edited(self, structural: bool = False) -> None:
        """After an edit: leave the player, redraw what changed, update controls and gizmos."""
        self._leave_player(redraw=False)
        if structural:
            self._redraw_scene()
        else:
            self._show_edit_state()
            self._place_gizmos()

    def _on_object_drag(self, name: str, event: Any) -> None:
        g = self._gizmos[name]
        x, y, _ = g.position
        pose = self.editor.move_object(name, x, y, _yaw_of(g.wxyz))
        self._leave_player(redraw=False)
        self._show_edit_state()
        clamped = abs(pose[0] - x) > 1e-9 or abs(pose[1] - y) > 1e-9
        # Put the gizmo back where the object really is (clamped) — unless a newer drag update
        # has moved it meanwhile (callbacks run on a thread pool, possibly out of order).
        if (getattr(event, "phase", "end") == "end" or clamped) and tuple(g.position[:2]) == (x, y):
            with self._silently():
                g.position = (pose[0], pose[1], self.editor.data["table"]["height"] + 0.02)
                g.wxyz = _yaw_wxyz(pose[2])
        if self.object_choice.value == name:
            with self._silently():
                self.object_pose.value = pose

    def _on_pose_field(self, _: Any) -> None:
        x, y, theta = self.object_pose.value
        self.editor.move_object(self._selected(), x, y, theta)
        self._edited()
        self._sync_editor_controls()

    def _on_goal_drag(self, event: Any) -> None:
        g = self._gizmos["__goal__"]
        x, y, _ = g.position
        self.editor.move_goal(x, y)
        self._leave_player(redraw=False)
        self._show_edit_state()
        if getattr(event, "phase", "end") == "end":
            self._place_gizmos()

    def _on_goal_radius(self, _: Any) -> None:
        self.editor.set_goal_radius(self.goal_radius.value)
        self._edited()

    def _on_hand_drag(self, event: Any) -> None:
        g = self._gizmos["__hand__"]
        x, y, _ = g.position
        self.editor.drag_hand(x, y)
        self._leave_player(redraw=False)
        self._show_edit_state()
        with self._silently():
            for s, v in zip(self.joint_sliders, self.editor.start):
                s.value = float(v)
        if getattr(event, "phase", "end") == "end":
            self._place_gizmos()

    def _on_joint(self, i: int) -> None:
        self.editor.set_joint(i, self.joint_sliders[i].value)
        self._edited()

    def _on_rename(self, _: Any) -> None:
        old = self._selected()
        new = self.editor.rename_object(old, self.object_name.value)
        with self._silently():
            self.object_choice.options = self.editor.object_names
            self.object_choice.value = new
        self._edited(structural=True)

    def _on_size(self, _: Any) -> None:
        name = self._selected()
        o = self.editor.object(name)
        n = 3 if o["shape"] == "box" else 2
        self.editor.resize_object(name, list(self.object_size.value)[:n])
        self._edited(structural=True)

    def _on_property(self, key: str, value: Any) -> None:
        if self._is_quiet():
            return
        self.editor.set_property(self._selected(), key, value)
        self._show_edit_state()

    def _on_make_goal(self, _: Any) -> None:
        self.editor.set_goal_object(self._selected())
        self._edited(structural=True)

    def _on_delete(self, _: Any) -> None:
        self.editor.delete_object(self._selected())
        with self._silently():
            self.object_choice.options = self.editor.object_names
            self.object_choice.value = self.editor.object_names[0]
        self._edited(structural=True)

    def _on_add(self, event: Any) -> None:
        shape = {"Box": "box", "Cylinder": "cylinder"}[str(self.add_buttons.value)]
        name = self.editor.add_object(shape)
        with self._silently():
            self.object_choice.options = self.editor.object_names
            self.object_choice.value = name
        self._edited(structural=True)

    # ------------------------------------------------------------------ scene files
    def _on_load_scene(self, _: Any) -> None:
        self._refuse_while_running("load a scene")
        scene = self.workspace.load_scene(self.scene_file.value)
        self.open_scene(scene)

    def _on_random_scene(self, _: Any) -> None:
        from planner.scene_generator import random_scene

        self._refuse_while_running("make a new scene")
        n, seed = int(self.random_objects.value), int(self.random_seed.value)
        scene = random_scene(n, np.random.default_rng(seed), name=f"random_{n}obj_seed{seed}")
        self.open_scene(scene)

    def open_scene(self, scene: Scene) -> None:
        """Replace the edited scene (the arm must be the same model)."""
        editor = SceneEditor(scene, base_dir=scene.source.parent if scene.source else self.workspace.scenes)
        if editor.robot.urdf != self.editor.robot.urdf:
            self.view.api.remove_by_name("/robot")
            self.view = SceneView(self.server.scene, editor.robot)
        self.editor = editor
        self._forget_plans()
        with self._silently():
            self.save_name.value = self.editor.name
            self.object_choice.options = self.editor.object_names
            self.object_choice.value = self.editor.object_names[0]
        self._redraw_scene()

    def _on_save_scene(self, event: Any) -> None:
        scene = self.editor.current()
        name = self.save_name.value
        path = self.workspace.scene_path(name)  # checks the name before anything else
        if path.exists():
            self._confirm_overwrite(event.client, path.name, lambda: self._save_scene(scene, name, overwrite=True, client=event.client))
        else:
            self._save_scene(scene, name, overwrite=False, client=event.client)

    def _save_scene(self, scene: Scene, name: str, *, overwrite: bool, client: viser.ClientHandle | None) -> None:
        path = self.workspace.save_scene(replace(scene, name=Path(self.workspace.scene_path(name)).stem), name, overwrite=overwrite)
        with self._silently():
            self.scene_file.options = self.workspace.scene_names()
            self.scene_file.value = path.name
        self._notify(client, "Saved", f"{path.name} in {self.workspace.scenes}")

    def _confirm_overwrite(self, client: viser.ClientHandle | None, filename: str, then: Callable[[], None]) -> None:
        if client is None:
            raise EditError(f"{filename} exists: confirm to overwrite it")
        with client.gui.add_modal(f"Overwrite {filename}?") as modal:
            client.gui.add_markdown(f"`{filename}` exists. Replace it?")
            yes = client.gui.add_button("Overwrite", color="red")
            no = client.gui.add_button("Keep the file")

            @yes.on_click
            def _(_: Any) -> None:
                modal.close()
                self._guarded(lambda e: then())(None)

            @no.on_click
            def _(_: Any) -> None:
                modal.close()

    # ================================================================== planning
    def _refuse_while_running(self, what: str) -> None:
        if self.job is not None and self.job.running:
            raise EditError(f"cannot {what} while the {self.job_kind} runs: cancel it first")

    def _on_plan(self, event: Any) -> None:
        if self.job is not None and self.job.running:
            self.plan_status.content = f"A {self.job_kind} is already running: **Cancel** it first."
            return
        if not self.editor.validity.ok:
            reason = self.editor.validity.reason
            self.plan_status.content = f"**Not solved** — {reason if reason.startswith('invalid start') else 'invalid start: ' + reason}"
            return
        scene = self.editor.current()
        payload = {"scene": scene_to_dict(scene, self.editor.base_dir), "base_dir": str(self.editor.base_dir),
                   "algorithm": ALGORITHM_LABELS[self.algorithm.value], "time_budget": float(self.budget.value),
                   "seed": int(self.seed.value), "k": int(self.k.value), "object_contact": bool(self.object_contact.value)}
        self._leave_player(redraw=True)
        self.view.clear_tree()
        self._set_tree_visible()
        self._start_job("plan", payload)
        self.plan_status.content = f"Planning with {self.algorithm.value} (budget {_fmt(payload['time_budget'])})…"
        self.plan_progress.content = ""

    def _start_job(self, kind: str, payload: dict) -> None:
        self.job_kind = kind
        self.job = BackgroundJob(kind, payload, self._on_job_message).start()
        self._set_busy(True)

    def _set_busy(self, busy: bool) -> None:
        self.execute_button.disabled = busy or not self._can_execute()
        self.plan_button.disabled = busy
        self.cancel_button.disabled = not busy
        self.shortcut_button.disabled = busy or not self._can_shortcut()
        self.load_button.disabled = busy

    def _on_cancel(self, _: Any) -> None:
        if self.job is not None and self.job.running:
            self.job.cancel()
            self.plan_status.content = "Cancelling…"

    def _on_job_message(self, kind: str, value: Any) -> None:
        """Called from the job's monitor thread."""
        with self._lock:
            if self.job_kind == "plan":
                self._on_plan_message(kind, value)
            elif self.job_kind == "execute":
                self._on_execute_message(kind, value)
            else:
                self._on_shortcut_message(kind, value)
            if kind != "progress":
                self.events.append((f"{self.job_kind}:{kind}", getattr(value, "success", value)))
                self._set_busy(False)

    def _on_plan_message(self, kind: str, value: Any) -> None:
        if kind == "progress":
            budget = float(self.budget.value)
            self.progress_bar.value = min(100.0, 100.0 * value["elapsed"] / max(budget, 1e-9))
            self.plan_progress.content = (
                f"elapsed **{_fmt(value['elapsed'])}** · iterations {value['iterations']} · tree {value['tree_size']} nodes  \n"
                f"{value['propagations_per_second']:.0f} propagations/s · best goal distance "
                f"{value['best_goal_distance'] * 100:.1f} cm")
            if "new_hand" in value:
                self.view.add_tree_points(value["new_hand"], value.get("new_goal_xy"))
            return
        self.progress_bar.value = 100.0
        if kind == "done":
            result: PlanResult = value
            if result.success:
                self.plan_status.content = f"**Solved** in {_fmt(result.plan_time)} ({len(result.states)} steps)."
                self.history = [result]
                self._enter_player(len(self.history) - 1)
            else:
                why = {"budget spent": "the time budget is spent", "cancelled": "cancelled"}.get(result.reason, result.reason)
                self.plan_status.content = f"**Not solved** — {why} after {_fmt(result.plan_time)}."
        elif kind == "refused":
            self.plan_status.content = f"**Not solved** — invalid start: {value}"
        else:
            self.plan_status.content = f"**Not solved** — the planner process failed: {str(value).strip().splitlines()[-1]}"

    # ================================================================== player
    def _forget_plans(self) -> None:
        self.history = []
        self._leave_player(redraw=False)
        self.playback = None
        self.view.clear_tree()
        for b in (self.play_button, self.shortcut_button, self.download_button, self.save_plan_button, self.export_button,
                  self.undo_button, self.execute_button):
            b.disabled = True
        self.time_slider.disabled = True
        self.timeline.visible = False
        self.stats.content = "No plan yet: plan one in the Plan tab, or load a plan file."

    def _can_shortcut(self) -> bool:
        """Shortcutting re-propagates actions: plans without them (DARRT's primitives) cannot be shortcut."""
        return bool(self.history) and self.history[-1].success and bool(self.history[-1].actions)

    def _playback_of(self, plan: PlanResult) -> Playback:
        """The plan's Playback, made once while the plan is in the history."""
        live = {id(p) for p in self.history}
        for key in [k for k in self._playbacks if k not in live]:
            del self._playbacks[key]
        if id(plan) not in self._playbacks:
            self._playbacks[id(plan)] = Playback(plan, self.editor.robot.link_names)
        return self._playbacks[id(plan)]

    def _enter_player(self, index: int) -> None:
        """Show plan ``history[index]`` in the player, at time 0."""
        plan = self.history[index]
        self.showing = index
        self.playback = self._playback_of(plan)
        pb = self.playback
        with self._silently():
            self.time_slider.max = max(pb.duration, 1e-3)
            self.time_slider.step = float(np.median(np.diff(pb.times))) if len(pb) > 1 else 0.05
            self.time_slider.value = 0.0
            self.time_slider.disabled = False
            labels = ["Current"] if len(self.history) < 2 else ["After shortcut", "Before shortcut"]
            self.show_plan.options = labels
            self.show_plan.value = labels[0] if index == len(self.history) - 1 else labels[-1]
            self.show_plan.disabled = len(self.history) < 2
        for b in (self.play_button, self.download_button, self.save_plan_button, self.export_button):
            b.disabled = False
        self.execute_button.disabled = not self._can_execute()
        self.view.clear_paths("/paths_executed")
        self.shortcut_button.disabled = not self._can_shortcut() or (self.job is not None and self.job.running)
        self.undo_button.disabled = len(self.history) < 2
        self.edit_button.disabled = False
        self.timeline.visible = True
        self._draw_plan_paths()
        self._write_stats()
        self._place_gizmos()
        self.render_time(0.0)

    def _draw_plan_paths(self) -> None:
        assert self.playback is not None
        with self.server.atomic():
            self.view.draw_paths(self.playback.object_paths())
            if len(self.history) >= 2:
                other = self.history[-2] if self.showing == len(self.history) - 1 else self.history[-1]
                paths = self._playback_of(other).object_paths()
                self.view.draw_paths(paths, "/paths_before", rgb=(150, 150, 150))
            else:
                self.view.clear_paths("/paths_before")

    def _write_stats(self) -> None:
        assert self.playback is not None
        s = self.playback.summary
        rows = [("duration", _fmt(s["duration"])), ("steps", str(s["steps"])),
                ("manipulator path (joints)", f"{s['path_length_joint']:.2f} rad"),
                ("manipulator path (hand)", f"{s['path_length_hand']:.2f} m"),
                ("object displacement", f"{s['object_displacement']:.3f} m"),
                ("segments", f"{s['transit_segments']} transit · {s['transfer_segments']} transfer"),
                ("links that push", ", ".join(s["contact_links"]) or "none")]
        text = "| plan | |\n|---|---|\n" + "\n".join(f"| {k} | {v} |" for k, v in rows)
        if len(self.history) >= 2:
            before = self._playback_of(self.history[-2]).summary
            after = self._playback_of(self.history[-1]).summary
            change = 100.0 * (after["path_length_joint"] / max(before["path_length_joint"], 1e-12) - 1.0)
            text += (f"\n\n| path length | before | after |\n|---|---|---|\n"
                     f"| joints (rad) | {before['path_length_joint']:.2f} | {after['path_length_joint']:.2f} ({change:+.0f}%) |\n"
                     f"| hand (m) | {before['path_length_hand']:.2f} | {after['path_length_hand']:.2f} |\n"
                     f"| objects (m) | {before['object_displacement']:.3f} | {after['object_displacement']:.3f} |")
        self.stats.content = text

    def _leave_player(self, redraw: bool = True) -> None:
        self.playing = False
        self.play_button.visible, self.pause_button.visible = True, False
        if self.edit_button.disabled:
            return
        self.edit_button.disabled = True
        self.view.clear_paths()
        self.view.clear_paths("/paths_before")
        self.view.clear_paths("/paths_executed")
        if redraw:
            self._show_edit_state()
        self._place_gizmos()

    def _on_time(self, _: Any) -> None:
        if self.playback is None:
            return
        if self.edit_button.disabled:  # came back from editing: show the plan again
            self._enter_player(self.showing)
        self.render_time(float(self.time_slider.value))

    def render_time(self, t: float) -> float:
        """Show the plan at time ``t``: arm, objects, contact highlights, timeline. Returns seconds spent."""
        started = time.perf_counter()
        pb = self.playback
        if pb is None:
            return 0.0
        f = pb.frame(pb.index_at(t))
        with self.server.atomic():
            self.view.set_robot(f.q, f.links)
            self.view.set_objects(f.poses, f.objects)
        self._update_timeline(f.t)
        return time.perf_counter() - started

    def _update_timeline(self, t: float) -> None:
        pb = self.playback
        if pb is None:
            return
        colors = {o.name: o.color for o in pb.plan.scene.objects}
        data, series = pb.timeline(t, colors)
        rows = pb.timeline_rows()
        title = "Contacts per link: " + ", ".join(f"{i + 1} {n}" for i, n in enumerate(rows)) if rows else "No contacts"
        key = (title, tuple(x["label"] for x in series))
        if getattr(self, "_timeline_key", None) != key:
            self._timeline_key = key
            self.timeline.title = title
            self.timeline.series = tuple(series)
            self.timeline.scales = {"x": {"time": False}, "y": {"range": [0, len(rows) + 1.5]}}
        self.timeline.data = data

    def _set_playing(self, on: bool) -> None:
        if self.playback is None:
            return
        if on and self.edit_button.disabled:
            self._enter_player(self.showing)
        if on and self.time_slider.value >= self.playback.duration - 1e-9:
            with self._silently():
                self.time_slider.value = 0.0
        self.playing = on
        self.play_button.visible, self.pause_button.visible = not on, on

    def _play_loop(self) -> None:
        last_timeline = 0.0
        while not self._stop.wait(1.0 / PLAY_RATE):
            if not self.playing or self.playback is None:
                continue
            with self._lock:
                if not self.playing or self.playback is None:
                    continue
                t = min(self.time_slider.value + float(self.speed.value) / PLAY_RATE, self.playback.duration)
                with self._silently():
                    self.time_slider.value = t
                f = self.playback.frame(self.playback.index_at(t))
                with self.server.atomic():
                    self.view.set_robot(f.q, f.links)
                    self.view.set_objects(f.poses, f.objects)
                now = time.perf_counter()
                if now - last_timeline > 0.25 or t >= self.playback.duration:
                    self._update_timeline(f.t)
                    last_timeline = now
                if t >= self.playback.duration:
                    self._set_playing(False)

    def _on_show_plan(self, _: Any) -> None:
        if len(self.history) < 2:
            return
        index = len(self.history) - 1 if self.show_plan.value == "After shortcut" else len(self.history) - 2
        self._enter_player(index)

    def _set_tree_visible(self) -> None:
        handle = self.server.scene.get_handle_by_name("/tree")
        if handle is not None:
            handle.visible = bool(self.show_tree.value)

    # ================================================================== shortcutting
    def _on_shortcut(self, _: Any) -> None:
        if self.job is not None and self.job.running:
            self.shortcut_status.content = f"A {self.job_kind} is already running."
            return
        if not self._can_shortcut():
            raise EditError("there is no solved plan to shortcut" if not self.history or not self.history[-1].success
                            else f"a {self.history[-1].algorithm} plan has no actions to re-propagate: it cannot be shortcut")
        plan = self.history[-1]
        self._shortcut_from = plan
        self._shortcut_budget = float(self.shortcut_budget.value)
        payload = {"plan": replace(plan, tree=None), "time_budget": self._shortcut_budget, "seed": int(self.seed.value),
                   "k": int(self.k.value), "object_contact": bool(self.object_contact.value)}
        self._start_job("shortcut", payload)
        self.shortcut_bar.value = 0.0
        before = plan.stats.get("path_length_joint") or self._playback_of(plan).summary["path_length_joint"]
        self._shortcut_original = float(before)
        self.shortcut_status.content = f"Shortcutting for {_fmt(self._shortcut_budget)}… original path {before:.2f} rad"

    def _on_shortcut_message(self, kind: str, value: Any) -> None:
        if kind == "progress":
            self.shortcut_bar.value = min(100.0, 100.0 * value["elapsed"] / max(self._shortcut_budget, 1e-9))
            self.shortcut_status.content = (f"Shortcutting… **{value['path_length_joint']:.2f} rad** against "
                                            f"{self._shortcut_original:.2f} rad original · {value['accepted']} of "
                                            f"{value['attempts']} shortcuts accepted")
            return
        self.shortcut_bar.value = 100.0
        if kind == "done":
            result: PlanResult = value
            length = result.stats.get("path_length_joint", float("nan"))
            self.history.append(result)
            self.shortcut_status.content = (f"Shortcut done: **{length:.2f} rad** against {self._shortcut_original:.2f} rad "
                                            f"({100 * (length / max(self._shortcut_original, 1e-12) - 1):+.0f}%).")
            self._enter_player(len(self.history) - 1)
        elif kind == "refused":
            self.shortcut_status.content = f"Shortcut refused: {value}"
        else:
            self.shortcut_status.content = f"The shortcut process failed: {str(value).strip().splitlines()[-1]}"

    # ================================================================== MuJoCo
    def _can_execute(self) -> bool:
        import importlib.util

        return bool(self.history) and self.current_plan().success and importlib.util.find_spec("mujoco") is not None

    def _on_execute(self, _: Any) -> None:
        if self.job is not None and self.job.running:
            self.execute_status.content = f"A {self.job_kind} is already running."
            return
        if not self._can_execute():
            raise EditError("there is no solved plan to execute, or the mujoco extra is not installed "
                            "(pip install 'whole-arm-rearrangement[mujoco]')")
        payload = {"plan": replace(self.current_plan(), tree=None), "seed": int(self.seed.value),
                   "perturb": "friction=0.2,mass=0.2,pose=0.005" if self.execute_perturb.value else None}
        self._start_job("execute", payload)
        self.execute_status.content = "Executing open-loop in MuJoCo…"

    def _on_execute_message(self, kind: str, value: Any) -> None:
        if kind == "progress":
            self.execute_status.content = f"Executing open-loop in MuJoCo… {100 * value['fraction']:.0f}%"
            return
        if kind == "done":
            r = value
            goal = self.current_plan().scene.goal.object  # type: ignore[union-attr]
            verdict = "**reached the goal**" if r.success else f"**missed the goal** by {100 * r.goal_distance:.1f} cm"
            self.execute_status.content = (f"MuJoCo: {verdict}; {goal} ended {100 * r.object_errors[goal][0]:.1f} cm from "
                                           f"the plan; arm tracking error {r.max_tracking_error:.3f} rad. Executed paths: "
                                           f"dark lines beside the planned ones.")
            self.view.draw_paths(r.paths, "/paths_executed", rgb=(40, 40, 40))
        elif kind == "refused":
            self.execute_status.content = f"Not executed: {value}"
        else:
            self.execute_status.content = f"The MuJoCo process failed: {str(value).strip().splitlines()[-1]}"

    def _on_undo(self, _: Any) -> None:
        if len(self.history) < 2:
            return
        self.history.pop()
        self.shortcut_status.content = "Shortcut undone."
        self._enter_player(len(self.history) - 1)

    # ================================================================== files
    def current_plan(self) -> PlanResult:
        if not self.history:
            raise EditError("there is no plan yet")
        return self.history[self.showing if 0 <= self.showing < len(self.history) else -1]

    def plan_bytes(self) -> bytes:
        return json.dumps(plan_to_dict(replace(self.current_plan(), tree=None), self.workspace.plans), indent=1).encode()

    def _on_download(self, event: Any) -> None:
        data = self.plan_bytes()
        client = event.client if event is not None and event.client is not None else None
        name = f"{self.editor.name}_plan.json"
        (client or self.server).send_file_download(name, data)

    def _on_upload(self, _: Any) -> None:
        self._refuse_while_running("load a plan")
        upload = self.upload.value
        self._open_plan(self.workspace.plan_from_upload(upload.name, upload.content))

    def _on_open_plan(self, _: Any) -> None:
        self._refuse_while_running("open a plan")
        self._open_plan(self.workspace.load_plan(self.plan_file.value))

    def _open_plan(self, plan: PlanResult) -> None:
        self.open_scene(plan.scene)
        self.history = [plan]
        self.plan_status.content = (f"Loaded a {'solved' if plan.success else 'failed'} {plan.algorithm} plan "
                                    f"({len(plan.states)} steps).")
        self._enter_player(0)

    def _on_save_plan(self, event: Any) -> None:
        plan = replace(self.current_plan(), tree=None)
        name = self.plan_name.value
        path = self.workspace.plan_path(name)

        def save(overwrite: bool) -> None:
            saved = self.workspace.save_plan(plan, name, overwrite=overwrite)
            with self._silently():
                self.plan_file.options = self.workspace.plan_names()
                self.plan_file.value = saved.name
            self._notify(event.client if event is not None else None, "Saved", f"{saved.name} in {self.workspace.plans}")

        if path.exists():
            self._confirm_overwrite(event.client if event is not None else None, path.name, lambda: save(True))
        else:
            save(False)

    def _on_export(self, event: Any) -> None:
        html = export_recording(self.current_plan())
        name = f"{self.editor.name}_plan.html"
        client = event.client if event is not None and event.client is not None else None
        (client or self.server).send_file_download(name, html.encode())

    # ================================================================== the same actions, for scripts and tests
    def plan(self) -> None:
        """Press **Plan**."""
        self._guarded(self._on_plan)(None)

    def cancel(self) -> None:
        """Press **Cancel**."""
        self._guarded(self._on_cancel)(None)

    def shortcut(self) -> None:
        """Press **Shortcut**."""
        self._guarded(self._on_shortcut)(None)

    def undo_shortcut(self) -> None:
        """Press **Undo shortcut**."""
        self._guarded(self._on_undo)(None)

    def open_plan(self, plan: PlanResult) -> None:
        """Open a plan (its scene replaces the edited one) in the player."""
        self._guarded(lambda e: self._open_plan(plan))(None)

    def wait_idle(self, timeout: float = 60.0) -> bool:
        """Wait until no job runs; return whether that happened within ``timeout``."""
        job = self.job
        return job is None or job.wait(timeout)

    # ================================================================== lifetime
    def close(self) -> None:
        self._stop.set()
        if self.job is not None and self.job.running:
            self.job.kill()


# ====================================================================== recording
def frame_camera(server: viser.ViserServer, scene: Scene) -> None:
    """z up; the initial camera looks at the table from the front right, the arm in view."""
    server.scene.set_up_direction("+z")
    t = scene.table
    server.initial_camera.look_at = (t.position[0] - 0.1, t.position[1], t.height)
    server.initial_camera.position = (t.position[0] + 0.95, t.position[1] - 1.0, t.height + 0.75)


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on ``host`` now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def export_recording(plan: PlanResult, rate: float = 20.0) -> str:
    """Return a self-contained HTML page that plays ``plan`` (viser's scene serializer, no server needed).

    Drawn on a private, short-lived viser server on loopback so no browser sees it happen.
    """
    from planner import build_robot

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        frame_camera(server, plan.scene)
        view = SceneView(server.scene, build_robot(plan.scene))
        view.draw_scene(plan.scene)
        pb = Playback(plan, view.robot.link_names)
        view.draw_paths(pb.object_paths())
        serializer = server.get_scene_serializer()
        step = max(1, int(round((1.0 / rate) / max(np.median(np.diff(pb.times)) if len(pb) > 1 else 1.0, 1e-9))))
        indices = list(range(0, len(pb), step))
        if indices[-1] != len(pb) - 1:
            indices.append(len(pb) - 1)
        previous_t = pb.times[indices[0]]
        for i in indices:
            f = pb.frame(i)
            serializer.insert_sleep(max(0.0, f.t - previous_t))
            previous_t = f.t
            view.set_robot(f.q, f.links)
            view.set_objects(f.poses, f.objects)
        serializer.insert_sleep(1.0)
        return serializer.as_html()
    finally:
        server.stop()


# ====================================================================== entry point
def serve(scene_path: str | Path | None = None, *, host: str = "127.0.0.1", port: int = 8080,
          scenes: str | Path | None = None, plans: str | Path | None = None,
          ready: Callable[[Workbench, str], None] | None = None, block: bool = True) -> Workbench:
    """Start the workbench on ``host:port`` with ``scene_path`` (default: the shipped high_clutter scene)."""
    from planner import load_scene
    from planner.resources import scenes_dir

    workspace = Workspace(scenes, plans)
    path = Path(scene_path) if scene_path is not None else scenes_dir() / "high_clutter.yaml"
    scene = load_scene(path)
    server = viser.ViserServer(host=host, port=port, label="Rearrangement workbench", verbose=False)
    app = Workbench(server, scene, workspace)
    shown = "127.0.0.1" if host in ("0.0.0.0", "") else host
    url = f"http://{shown}:{server.get_port()}"
    if ready is not None:
        ready(app, url)
    if block:
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass
        finally:
            app.close()
            server.stop()
    return app
