"""The Scene tab: scene files, objects, the goal region, the arm's start, and the gizmos in the 3D view.

Every edit goes to the :class:`~workbench.editor.SceneEditor` (which clamps and validates it)
rounded to the stored precision (:func:`~workbench.editor.rounded`); the tab then draws the
start state in the editor's colours and writes the status line above the tabs. Drags are
applied in the order they were made (:class:`~workbench.ui.Ui`); a drag's updates run the quick
checks, its end the planner's start checks too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

from planner import PRESSURES, random_scene
from planner.experiments.generator import scene_robots
from planner.scene import Pressure, ShapeKind

from .editor import DEFAULT_SIZES, EditError, rounded
from .folder_watch import scene_file, show_scene_files
from .geometry import yaw_of, yaw_wxyz
from .page_script import NUMBER_GUARD_JS, script_html
from .ui import PinnedNote, Pose

if TYPE_CHECKING:
    from .app import Workbench

__all__ = ["SceneTab"]

GOAL, HAND = "/gizmos/goal", "/gizmos/hand"
"""Gizmo names of the goal region and the hand (objects: ``/gizmos/objects/NAME``)."""
_LIFT = 0.02
"""Gizmos float this high above the table top (m), to be seen above the objects' bases."""


def _object_gizmo(name: str) -> str:
    return f"/gizmos/objects/{name}"


class SceneTab:
    """Controls of the Scene tab and the scene's gizmos; ``status`` is the scene status line above the tabs."""

    def __init__(self, app: Workbench, status: viser.GuiMarkdownHandle) -> None:
        self.app = app
        self.status = status
        self.invalid_note = PinnedNote(app.server)
        ui, gui, editor = app.ui, app.server.gui, app.editor
        # the edited scene's file in the scenes folder, None for a random scene or a plan's (folder_watch.scene_file)
        self.edited_file = scene_file(app.workspace, editor.base_dir / f"{editor.name}.yaml")
        self.file_gone = False
        with gui.add_folder("Scene file"):
            names = app.workspace.scene_names() or ["(none)"]
            current = self.edited_file if self.edited_file in names else names[0]
            self.scene_file = gui.add_dropdown("Scene", names, initial_value=current)
            self.load_button = gui.add_button("Load scene")
            ui.on_click(self.load_button, self._on_load_scene)
            self.save_name = gui.add_text("Save as", initial_value=editor.name)
            self.save_button = gui.add_button("Save scene")
            ui.on_click(self.save_button, self._on_save_scene)
            self.random_objects = gui.add_slider("Random: objects", min=1, max=7, step=1, initial_value=4,
                                                 hint="movable objects, the goal object included")
            self.random_seed = gui.add_number("Random: seed", 0, min=0, max=2**31 - 1, step=1)
            arms = scene_robots()
            self.random_arm = gui.add_dropdown("Random: arm", arms, initial_value="wam7" if "wam7" in arms else arms[0],
                                               hint="the arm a new random scene is laid out for, in its workspace")
            self.random_button = gui.add_button("New random scene")
            ui.on_click(self.random_button, self._on_random_scene)
        with gui.add_folder("Objects"):
            self.object_choice = gui.add_dropdown("Object", editor.object_names or ["(none)"],
                                                  hint="the object edited here; click an object in the view to pick it")
            ui.on_change(self.object_choice, lambda v, c: self._on_select())
            self.all_gizmos = gui.add_checkbox("Gizmos on every object", False,
                                               hint="off: only the selected object (and the goal) has its gizmo")
            ui.on_change(self.all_gizmos, lambda v, c: self.place_gizmos())
            self.object_name = gui.add_text("Name", initial_value="")
            self.rename_button = gui.add_button("Rename")
            ui.on_click(self.rename_button, self._on_rename)
            self.object_pose = gui.add_vector3("Pose x, y, θ", (0.0, 0.0, 0.0), step=0.005)
            ui.on_change(self.object_pose, self._on_pose_field)
            self.object_size = gui.add_vector3("Size", (0.1, 0.1, 0.1), step=0.005, min=(0.005, 0.005, 0.005),
                                               max=(1.0, 1.0, 1.0), hint="box: x, y, z; cylinder: radius, height, –")
            ui.on_change(self.object_size, self._on_size)
            self.object_mass = gui.add_number("Mass (kg)", 0.5, min=0.001, step=0.01)
            ui.on_change(self.object_mass, lambda v, c: self._on_property("mass", rounded(v, "property")))
            self.object_friction = gui.add_number("Table friction", 0.4, min=0.0, step=0.01)
            ui.on_change(self.object_friction, lambda v, c: self._on_property("friction", rounded(v, "property")))
            self.object_contact_friction = gui.add_number("Arm friction", 0.3, min=0.0, step=0.01)
            ui.on_change(self.object_contact_friction,
                         lambda v, c: self._on_property("contact_friction", rounded(v, "property")))
            self.object_pressure = gui.add_dropdown("Pressure", PRESSURES, initial_value=Pressure.UNIFORM,
                                                    hint="support pressure: uniform, on the rim, or at the corners")
            ui.on_change(self.object_pressure, lambda v, c: self._on_property("pressure", v))
            self.make_goal_button = gui.add_button("Make goal object")
            ui.on_click(self.make_goal_button, self._on_make_goal)
            self.delete_button = gui.add_button("Delete object", color="red")
            ui.on_click(self.delete_button, self._on_delete)
            self.undo_delete_button = gui.add_button("Undo delete", disabled=True, hint="bring the last deleted object back")
            ui.on_click(self.undo_delete_button, self._on_undo_delete)
            self.add_buttons = gui.add_button_group("Add", ("Box", "Cylinder"))
            ui.on_choice(self.add_buttons, self._on_add)
        with gui.add_folder("Goal region"):
            self.goal_x = gui.add_number("Goal x (m)", 0.0, step=0.005)
            ui.on_change(self.goal_x, lambda v, c: self._on_goal_field(0, v))
            self.goal_y = gui.add_number("Goal y (m)", 0.0, step=0.005)
            ui.on_change(self.goal_y, lambda v, c: self._on_goal_field(1, v))
            self.goal_radius = gui.add_number("Goal radius (m)", 0.1, min=0.01, step=0.01)
            ui.on_change(self.goal_radius, self._on_goal_radius)
            gui.add_markdown("Type the centre, or drag the disc's gizmo.")
        with gui.add_folder("Arm start", expand_by_default=False) as self.arm_folder:
            self.hand_toggle = gui.add_checkbox("Hand gizmo", True, hint="Drag the hand on the push plane")
            ui.on_change(self.hand_toggle, lambda v, c: self.place_gizmos())
        self.joint_sliders: list[viser.GuiSliderHandle] = []
        self._build_joint_sliders()
        gui.add_html(script_html(NUMBER_GUARD_JS))

    # ------------------------------------------------------------------ drawing
    def redraw(self) -> None:
        """Draw the edited scene from scratch (after a structural edit or a load), gizmos and controls too."""
        app = self.app
        with app.server.atomic():
            app.view.draw_scene(app.editor.display_scene())
            app.view.clear_paths()
            app.view.clear_paths("/paths_before")
        self._listen_to_clicks()
        self._sync_gizmos()
        self.show_edit_state()
        self.sync_controls()

    def show_edit_state(self) -> None:
        """Draw the start state with the editor's validity (red parts), and write the status line."""
        app, v = self.app, self.app.editor.validity
        if not app.state.in_player:
            with app.server.atomic():
                app.view.set_robot(app.editor.start, (), v.links)
                app.view.set_objects(app.editor.poses(), (), v.objects)
                goal = app.editor.data["goal"]
                if "object" in goal:
                    app.view.set_goal(tuple(goal["position"]), float(goal.get("radius", 0.1)), v.goal)
        self.write_status()
        app.player.show_stale()

    def write_status(self) -> None:
        """Write the status line (the validity, and whether the edited scene's file is gone) and the pinned note."""
        v = self.app.editor.validity
        if v.ok:
            text = "Scene **valid**."
        elif not v.checked:
            text = "Checking the scene…"
        else:
            text = f"<span style='color:#d22'>**Invalid scene** — {v.reason}</span>"
        if self.file_gone:
            text += (f"  \n<span style='color:#b60'>`{self.edited_file}` is gone from the scenes folder: the edits "
                     "are kept here, and **Save scene** writes the file again.</span>")
        self.status.content = text
        if v.checked and not v.ok:   # pinned over the view too: the line above the tabs scrolls away
            self.invalid_note.set("Invalid scene", str(v.reason))
        elif v.checked:
            self.invalid_note.clear()

    def _on_select(self) -> None:
        self.sync_controls()
        self.place_gizmos()

    def select(self, name: str) -> None:
        """Pick object ``name`` (a click on it in the view, while editing): its values in the tab, its gizmo shown."""
        if self.app.state.in_player or name not in self.app.editor.object_names:
            return
        self.object_choice.value = name
        self._on_select()

    def _listen_to_clicks(self) -> None:
        """Clicking an object in the view selects it (its mesh is drawn again with each scene)."""
        for name, handle in self.app.view.objects.items():
            self.app.ui.on_click(handle, lambda client, name=name: self.select(name))

    def _sync_gizmos(self) -> None:
        """One gizmo per object, one for an object goal and one for the hand; then place them."""
        ui, editor = self.app.ui, self.app.editor
        want = {_object_gizmo(n): n for n in editor.object_names}
        if "object" in editor.data["goal"]:
            want[GOAL] = GOAL
        want[HAND] = HAND
        for name in ui.gizmo_names():
            if name not in want:
                ui.remove_gizmo(name)
        for name, what in want.items():
            if name in ui.gizmo_names():
                continue
            if what == GOAL:
                ui.add_gizmo(GOAL, self._goal_pose(), self._on_goal_drag, scale=0.1, active_axes=(True, True, False),
                             disable_rotations=True, depth_test=False)
            elif what == HAND:
                ui.add_gizmo(HAND, self._hand_pose(), self._on_hand_drag, scale=0.1, active_axes=(True, True, False),
                             disable_rotations=True, depth_test=False)
            else:
                ui.add_gizmo(name, self._object_pose(what), lambda phase, pose, count, what=what:
                             self._on_object_drag(what, phase, pose, count),
                             scale=0.12, active_axes=(True, True, False), depth_test=False, line_width=2.0)
        self.place_gizmos()

    def _object_pose(self, name: str) -> Pose:
        x, y, theta = self.app.editor.object(name)["pose"]
        return (x, y, self.app.editor.data["table"]["height"] + _LIFT), yaw_wxyz(theta)

    def _goal_pose(self) -> Pose:
        gx, gy = self.app.editor.data["goal"]["position"]
        return (gx, gy, self.app.editor.data["table"]["height"] + _LIFT / 2), (1.0, 0.0, 0.0, 0.0)

    def _hand_pose(self) -> Pose:
        return tuple(float(v) for v in self.app.editor.hand_position()), (1.0, 0.0, 0.0, 0.0)  # type: ignore[return-value]

    def place_gizmos(self) -> None:
        """Put every gizmo where its thing is; show them while editing, hide them in the player."""
        ui, editor, editing = self.app.ui, self.app.editor, not self.app.state.in_player
        every = bool(self.all_gizmos.value)
        selected = self.object_choice.value
        for name in editor.object_names:   # the selected object's gizmo (all of them when asked), and the goal's
            ui.place_gizmo(_object_gizmo(name), self._object_pose(name), visible=editing and (every or name == selected))
        if "object" in editor.data["goal"]:
            ui.place_gizmo(GOAL, self._goal_pose(), visible=editing)
        ui.place_gizmo(HAND, self._hand_pose(), visible=editing and bool(self.hand_toggle.value))

    def sync_controls(self) -> None:
        """Show the selected object's values and the arm's joints in the tab."""
        editor = self.app.editor
        names = editor.object_names
        if tuple(self.object_choice.options) != tuple(names):
            self.object_choice.options = names
        name = self.object_choice.value
        if name in names:
            o = editor.object(name)
            self.object_name.value = name
            self.object_pose.value = tuple(float(v) for v in o["pose"])
            size = list(o.get("size") or [0.0, 0.0, 0.0]) + [0.0] * 3
            self.object_size.value = tuple(float(v) if v > 0 else 0.005 for v in size[:3])
            self.object_size.disabled = o["shape"] not in DEFAULT_SIZES
            self.object_mass.value = float(o.get("mass", 0.5))
            self.object_friction.value = float(o.get("friction", 0.4))
            self.object_contact_friction.value = float(o.get("contact_friction", 0.3))
            self.object_pressure.value = str(o.get("pressure", Pressure.UNIFORM))
        goal = editor.data["goal"]
        if "radius" in goal or "object" in goal:
            self.goal_radius.value = float(goal.get("radius", 0.1))
        self._sync_goal()
        self._sync_joints()
        self.app.files.plan_name.value = f"{editor.name}_plan"

    def _sync_goal(self) -> None:
        goal = self.app.editor.data["goal"]
        for field, v in zip((self.goal_x, self.goal_y), goal.get("position", (0.0, 0.0))):
            field.value = float(v)
            field.disabled = "object" not in goal   # an arm-configuration goal has no region

    def _build_joint_sliders(self) -> None:
        """One slider per joint of the edited scene's arm, in the Arm start folder (built again for another arm)."""
        robot, ui = self.app.editor.robot, self.app.ui
        if [s.label for s in self.joint_sliders] == list(robot.joint_names) and all(
                s.min == float(lo) and s.max == float(hi) for s, lo, hi in zip(self.joint_sliders, robot.lower, robot.upper)):
            return
        for s in self.joint_sliders:
            s.remove()
        self.joint_sliders = []
        with self.arm_folder:
            for i, name in enumerate(robot.joint_names):
                s = self.app.server.gui.add_slider(name, min=float(robot.lower[i]), max=float(robot.upper[i]), step=0.001,
                                                   initial_value=float(self.app.editor.start[i]))
                ui.on_change(s, lambda v, c, i=i: self._on_joint(i, v))
                self.joint_sliders.append(s)

    def _sync_joints(self) -> None:
        for s, v in zip(self.joint_sliders, self.app.editor.start):
            s.value = float(v)

    def reload(self) -> None:
        """A new scene is being edited: its name, its objects, everything drawn again."""
        editor = self.app.editor
        self.edited_file, self.file_gone = None, False   # Load scene says which file it read, after this
        self.save_name.value = editor.name
        self.object_choice.options = editor.object_names
        self.object_choice.value = editor.object_names[0]
        if editor.robot.name in self.random_arm.options:   # a random scene next: for this scene's arm
            self.random_arm.value = editor.robot.name
        self._build_joint_sliders()
        self._sync_undo()
        self.redraw()

    def set_busy(self, busy: bool) -> None:
        self.load_button.disabled = busy
        self.random_button.disabled = busy

    # ------------------------------------------------------------------ edits
    def _selected(self) -> str:
        name = self.object_choice.value
        self.app.editor.object(name)
        return name

    def _edited(self, structural: bool = False) -> None:
        """After an edit: leave the player, redraw what changed, update gizmos."""
        self.app.player.leave()
        if structural:
            self.redraw()
        else:
            self.show_edit_state()
            self.place_gizmos()

    def _dragged(self, phase: str, apply: Callable[[], Any]) -> Any:
        """Apply a drag: its updates with the quick checks only, its end with all of them."""
        editor = self.app.editor
        if phase == "update":
            with editor.quick():
                out = apply()
        else:
            out = apply()
        self.app.player.leave()
        self.show_edit_state()
        return out

    def _on_object_drag(self, name: str, phase: str, pose: Pose, count: int) -> None:
        editor = self.app.editor
        if name not in editor.object_names:  # the object went (deleted, renamed) while the drag was on its way
            return
        (x, y, _), wxyz = pose
        want = (rounded(x, "length"), rounded(y, "length"), rounded(yaw_of(wxyz), "angle"))
        got = self._dragged(phase, lambda: editor.move_object(name, *want))
        # Put the gizmo where the object is (on its plane, clamped) at the end, or at once if it was clamped;
        # not if the user has dragged it again since (the newer drag places it).
        if phase == "end" or tuple(got[:2]) != want[:2]:
            self.app.ui.place_gizmo(_object_gizmo(name), self._object_pose(name), unless_dragged_after=count)
        if self.object_choice.value == name:
            self.object_pose.value = tuple(got)

    def _on_goal_drag(self, phase: str, pose: Pose, count: int) -> None:
        (x, y, _), _ = pose
        editor = self.app.editor
        self._dragged(phase, lambda: editor.move_goal(rounded(x, "length"), rounded(y, "length")))
        self._sync_goal()
        if phase == "end":
            self.app.ui.place_gizmo(GOAL, self._goal_pose(), unless_dragged_after=count)

    def _on_hand_drag(self, phase: str, pose: Pose, count: int) -> None:
        (x, y, _), _ = pose
        editor = self.app.editor
        self._dragged(phase, lambda: editor.drag_hand(x, y))
        self._sync_joints()
        if phase == "end":
            self.app.ui.place_gizmo(HAND, self._hand_pose(), unless_dragged_after=count)

    def _on_pose_field(self, value: Any, _: Any) -> None:
        x, y, theta = value
        self.app.editor.move_object(self._selected(), rounded(x, "length"), rounded(y, "length"), rounded(theta, "angle"))
        self._edited()
        self.sync_controls()

    def _on_goal_field(self, axis: int, value: Any) -> None:
        xy = list(self.app.editor.data["goal"].get("position", (0.0, 0.0)))
        xy[axis] = value
        self.app.editor.move_goal(rounded(xy[0], "length"), rounded(xy[1], "length"))
        self._edited()
        self._sync_goal()   # clamped onto the table: the field says where the goal went

    def _on_goal_radius(self, value: Any, _: Any) -> None:
        self.app.editor.set_goal_radius(rounded(value, "length"))
        self._edited()

    def _on_joint(self, i: int, value: Any) -> None:
        self.app.editor.set_joint(i, rounded(value, "joint"))
        self._edited()

    def _on_rename(self, _: Any) -> None:
        new = self.app.editor.rename_object(self._selected(), self.object_name.value)
        self.object_choice.options = self.app.editor.object_names
        self.object_choice.value = new
        self._edited(structural=True)

    def _on_size(self, value: Any, _: Any) -> None:
        name = self._selected()
        n = len(DEFAULT_SIZES.get(self.app.editor.object(name)["shape"], ()))
        self.app.editor.resize_object(name, [rounded(v, "length") for v in list(value)[:n]])
        self._edited(structural=True)

    def _on_property(self, key: str, value: Any) -> None:
        self.app.editor.set_property(self._selected(), key, value)
        self.show_edit_state()

    def _on_make_goal(self, _: Any) -> None:
        self.app.editor.set_goal_object(self._selected())
        self._edited(structural=True)

    def _on_delete(self, _: Any) -> None:
        self.app.editor.delete_object(self._selected())
        self.object_choice.options = self.app.editor.object_names
        self.object_choice.value = self.app.editor.object_names[0]
        self._sync_undo()
        self._edited(structural=True)

    def _on_undo_delete(self, _: Any) -> None:
        name = self.app.editor.undo_delete()
        self.object_choice.options = self.app.editor.object_names
        self.object_choice.value = name
        self._sync_undo()
        self._edited(structural=True)

    def _sync_undo(self) -> None:
        last = self.app.editor.last_deleted
        self.undo_delete_button.disabled = last is None
        self.undo_delete_button.label = "Undo delete" if last is None else f"Undo delete ({last})"

    def _on_add(self, option: str, _: Any) -> None:
        name = self.app.editor.add_object({"Box": ShapeKind.BOX, "Cylinder": ShapeKind.CYLINDER}[option])
        self.object_choice.options = self.app.editor.object_names
        self.object_choice.value = name
        self._edited(structural=True)

    # ------------------------------------------------------------------ scene files
    def replace_scene(self, client: viser.ClientHandle | None, what: str, action: Callable[[], None]) -> None:
        """Run ``action`` (which replaces the edited scene); first ask ``client`` if unsaved edits would be lost.

        A script (no client) is not asked: it says what it wants.
        """
        self.app.refuse_while_busy(what)
        editor = self.app.editor
        if client is None or not editor.modified:
            action()
            return
        self.app.ui.confirm(client, "Discard unsaved edits?",
                            f"The scene **{editor.name}** has edits that are not saved. {what.capitalize()} and lose them?",
                            yes="Discard edits", no="Keep editing", then=action,
                            refuse=f"cannot {what}: the edited scene has unsaved edits")

    def _on_load_scene(self, client: viser.ClientHandle | None) -> None:
        name, workspace = self.scene_file.value, self.app.workspace
        if name not in workspace.scene_names():
            raise EditError(f"no scene file {name!r} in the scenes folder {workspace.scenes}")

        def load() -> None:
            self.app.open_scene(workspace.load_scene(name))
            self.edited_file = workspace.scene_path(name).name

        self.replace_scene(client, f"load {name}", load)

    def _on_random_scene(self, client: viser.ClientHandle | None) -> None:
        n, seed, arm = int(self.random_objects.value), int(self.random_seed.value), str(self.random_arm.value)
        name = f"random_{n}obj_seed{seed}" if arm == "wam7" else f"random_{arm}_{n}obj_seed{seed}"

        def make() -> None:
            self.app.open_scene(random_scene(n, np.random.default_rng(seed), name=name, robot=arm))

        self.replace_scene(client, "make a new random scene", make)

    def _on_save_scene(self, client: viser.ClientHandle | None) -> None:
        self.app.editor.current()  # an invalid scene is not saved: say why before asking anything
        name = self.save_name.value
        path = self.app.workspace.scene_path(name)  # checks the name before anything else
        if path.exists():
            self.app.ui.confirm_overwrite(client, path.name, lambda: self._save_scene(name, overwrite=True, client=client))
        else:
            self._save_scene(name, overwrite=False, client=client)

    def _save_scene(self, name: str, *, overwrite: bool, client: viser.ClientHandle | None) -> None:
        """Save the edited scene (as it is now) as ``name``, which becomes its name."""
        workspace, editor = self.app.workspace, self.app.editor
        stem = workspace.scene_path(name).stem
        path = workspace.save_scene(replace(editor.current(), name=stem), name, overwrite=overwrite)
        editor.mark_saved(stem)
        self.edited_file = path.name
        show_scene_files(self, workspace.scene_names(), select=path.name)
        self.save_name.value = stem
        self.app.files.plan_name.value = f"{stem}_plan"
        self.app.ui.notify(client, "Saved", f"{path.name} in {workspace.scenes}")
