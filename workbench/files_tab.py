"""The Files tab: download, upload, save and open plan files; download a MuJoCo run; export an HTML recording.

*Download plan* and *Save plan* save the plan: the plan of the history the player shows, or the
plan the shown MuJoCo run executed, never the run. *Download run* saves the last MuJoCo run (or
the one shown) as ``<scene>_run.json``: a plan file of its recorded states, no actions, marked as a
run in ``stats.mujoco_run`` (:class:`planner.planning.types.RunRecord`), which ``rearrange replay``
and ``shortcut`` refuse. *Export HTML recording* records what the player shows, a plan or a run.

Files are read and written only through :class:`~workbench.files.Workspace` (the scenes and
plans folders, checked names). Opening a plan replaces the edited scene with the plan's, so it
asks first when that scene has unsaved edits; an opened run file plays, and says it is a run.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

import viser

from planner import PlanResult

from .editor import EditError
from .folder_watch import FileLists, show_plan_files
from .recording import export_recording

if TYPE_CHECKING:
    from .app import Workbench

__all__ = ["FilesTab"]


class FilesTab:
    """Controls of the Files tab."""

    def __init__(self, app: Workbench) -> None:
        self.app = app
        ui, gui, workspace = app.ui, app.server.gui, app.workspace
        self.download_button = gui.add_button("Download plan", disabled=True,
                                              hint="the plan (never a MuJoCo run) as <scene>_plan.json")
        ui.on_click(self.download_button, self._on_download)
        self.download_run_button = gui.add_button("Download run", disabled=True,
                                                  hint="the MuJoCo run: its recorded states, no actions, "
                                                       "as <scene>_run.json")
        ui.on_click(self.download_run_button, self._on_download_run)
        self.upload = gui.add_upload_button("Load plan file", mime_type=".json,application/json")
        ui.on_upload(self.upload, self._on_upload)
        with gui.add_folder("Plans folder"):
            self.plan_file = gui.add_dropdown("Saved plan", workspace.plan_names() or ["(none)"])
            self.open_plan_button = gui.add_button("Open plan")
            ui.on_click(self.open_plan_button, self._on_open_plan)
            self.plan_name = gui.add_text("Plan name", initial_value=f"{app.editor.name}_plan")
            self.save_plan_button = gui.add_button("Save plan", disabled=True)
            ui.on_click(self.save_plan_button, self._on_save_plan)
        self.export_button = gui.add_button("Export HTML recording", disabled=True)
        ui.on_click(self.export_button, self._on_export)
        gui.add_markdown(f"Scenes: `{workspace.scenes}`  \nPlans: `{workspace.plans}`")
        self.lists = FileLists(app, self)   # the Scene and Saved plan dropdowns follow the folders on disk

    def close(self) -> None:
        """Stop following the folders (it also stops by itself when the server stops)."""
        self.lists.close()

    def set_plan_available(self, available: bool) -> None:
        """Enable the buttons that need a plan (or, for *Download run*, a MuJoCo run) in the player."""
        st = self.app.state
        planned = st.planned if available else None
        has_plan = planned is not None and planned.stats.run is None
        has_run = available and (st.run is not None or (st.plan is not None and st.plan.stats.run is not None))
        self.download_button.disabled = self.save_plan_button.disabled = not has_plan
        self.download_run_button.disabled = not has_run
        self.export_button.disabled = not available

    def _plan(self) -> PlanResult:
        """The plan (never a run: :meth:`~workbench.app.Workbench.current_plan`), without its search tree."""
        return replace(self.app.current_plan(), tree=None)

    def _shown(self) -> PlanResult:
        """What the player shows, a plan or a MuJoCo run, without its search tree."""
        shown = self.app.state.plan
        if shown is None:
            raise EditError("there is no plan yet")
        return replace(shown, tree=None)

    def _send(self, client: viser.ClientHandle | None, name: str, data: bytes) -> None:
        # save_immediately: the browser saves the file at once (one click), no toast with a link to click again.
        (client or self.app.server).send_file_download(name, data, save_immediately=True)

    def _on_download(self, client: viser.ClientHandle | None) -> None:
        self._send(client, f"{self.app.editor.name}_plan.json", self.app.plan_bytes())

    def _on_download_run(self, client: viser.ClientHandle | None) -> None:
        self._send(client, f"{self.app.editor.name}_run.json", self.app.run_bytes())

    def _on_export(self, client: viser.ClientHandle | None) -> None:
        shown = self._shown()
        kind = "run" if shown.stats.run is not None else "plan"
        self._send(client, f"{self.app.editor.name}_{kind}.html", export_recording(shown).encode())

    def _open(self, client: viser.ClientHandle | None, plan: PlanResult, name: str) -> None:
        """Open ``plan`` (from the file ``name``) in the player; a run file is said to be one."""
        self.app.open_plan(plan)
        run = plan.stats.run
        if run is not None and self.app.state.planned is plan:
            verdict = "reached the goal" if plan.success else f"missed the goal by {100 * run.goal_distance:.1f} cm"
            text = (f"Loaded {run.describe()} of a {plan.algorithm} plan ({len(plan.states)} recorded states, no "
                    f"actions; it {verdict}): it plays in the player, but it is not a plan, so it cannot be replayed "
                    "or shortcut.")
            self.app.plan_tab.status.content = text
            self.app.ui.notify(client, "A MuJoCo run, not a plan", f"{name}: {text}")

    def _on_upload(self, upload: Any, client: viser.ClientHandle | None) -> None:
        self.app.refuse_while_busy("load a plan")
        plan = self.app.workspace.plan_from_upload(upload.name, upload.content)
        self.app.scene_tab.replace_scene(client, f"open {upload.name}", lambda: self._open(client, plan, upload.name))

    def _on_open_plan(self, client: viser.ClientHandle | None) -> None:
        self.app.refuse_while_busy("open a plan")
        name = self.plan_file.value
        if name not in self.app.workspace.plan_names():
            raise EditError(f"no plan file {name!r} in the plans folder {self.app.workspace.plans}")
        plan = self.app.workspace.load_plan(name)
        self.app.scene_tab.replace_scene(client, f"open {name}", lambda: self._open(client, plan, name))

    def _on_save_plan(self, client: viser.ClientHandle | None) -> None:
        plan, name = self._plan(), self.plan_name.value
        path = self.app.workspace.plan_path(name)

        def save(overwrite: bool) -> None:
            saved = self.app.workspace.save_plan(plan, name, overwrite=overwrite)
            show_plan_files(self, self.app.workspace.plan_names(), select=saved.name)
            self.app.ui.notify(client, "Saved", f"{saved.name} in {self.app.workspace.plans}")

        if path.exists():
            self.app.ui.confirm_overwrite(client, path.name, lambda: save(True))
        else:
            save(False)
