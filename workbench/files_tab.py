"""The Files tab: download, upload, save and open plan files; export a plan as an HTML recording.

Files are read and written only through :class:`~workbench.files.Workspace` (the scenes and
plans folders, checked names). Opening a plan replaces the edited scene with the plan's, so it
asks first when that scene has unsaved edits.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

import viser

from planner import PlanResult

from .recording import export_recording

if TYPE_CHECKING:
    from .app import Workbench

__all__ = ["FilesTab"]


class FilesTab:
    """Controls of the Files tab."""

    def __init__(self, app: Workbench) -> None:
        self.app = app
        ui, gui, workspace = app.ui, app.server.gui, app.workspace
        self.download_button = gui.add_button("Download plan", disabled=True)
        ui.on_click(self.download_button, self._on_download)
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

    def set_plan_available(self, available: bool) -> None:
        """Enable the buttons that need a plan in the player."""
        for b in (self.download_button, self.save_plan_button, self.export_button):
            b.disabled = not available

    def _plan(self) -> PlanResult:
        """The plan the player shows, without its search tree."""
        return replace(self.app.current_plan(), tree=None)

    def _send(self, client: viser.ClientHandle | None, name: str, data: bytes) -> None:
        # save_immediately: the browser saves the file at once (one click), no toast with a link to click again.
        (client or self.app.server).send_file_download(name, data, save_immediately=True)

    def _on_download(self, client: viser.ClientHandle | None) -> None:
        self._send(client, f"{self.app.editor.name}_plan.json", self.app.plan_bytes())

    def _on_export(self, client: viser.ClientHandle | None) -> None:
        self._send(client, f"{self.app.editor.name}_plan.html", export_recording(self._plan()).encode())

    def _on_upload(self, upload: Any, client: viser.ClientHandle | None) -> None:
        self.app.refuse_while_busy("load a plan")
        plan = self.app.workspace.plan_from_upload(upload.name, upload.content)
        self.app.scene_tab.replace_scene(client, f"open {upload.name}", lambda: self.app.open_plan(plan))

    def _on_open_plan(self, client: viser.ClientHandle | None) -> None:
        self.app.refuse_while_busy("open a plan")
        plan = self.app.workspace.load_plan(self.plan_file.value)
        self.app.scene_tab.replace_scene(client, f"open {self.plan_file.value}", lambda: self.app.open_plan(plan))

    def _on_save_plan(self, client: viser.ClientHandle | None) -> None:
        plan, name = self._plan(), self.plan_name.value
        path = self.app.workspace.plan_path(name)

        def save(overwrite: bool) -> None:
            saved = self.app.workspace.save_plan(plan, name, overwrite=overwrite)
            self.plan_file.options = self.app.workspace.plan_names()
            self.plan_file.value = saved.name
            self.app.ui.notify(client, "Saved", f"{saved.name} in {self.app.workspace.plans}")

        if path.exists():
            self.app.ui.confirm_overwrite(client, path.name, lambda: save(True))
        else:
            save(False)
