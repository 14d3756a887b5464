"""The workbench app: the composition root that wires the tabs, the state, the view and the jobs.

One :class:`Workbench` serves every browser tab the same scene and state (all GUI and scene
handles are the server's, not a client's). It owns the explicit state
(:class:`~workbench.state.WorkbenchState`), the scene editor, the 3D view and one controller per
tab (:mod:`~workbench.scene_tab`, :mod:`~workbench.plan_tab`, :mod:`~workbench.player_tab`,
:mod:`~workbench.files_tab`, :mod:`~workbench.compare_tab`), starts the background jobs and routes their messages to the tab
that started them. User events reach the tabs in order through :class:`~workbench.ui.Ui`; user
mistakes become notifications and status lines and never reach the server loop.

Interface labels used by tests and docs: **Plan**, **Cancel**, **Solved**, **Not solved**,
**Time**, **Shortcut**.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import viser

from planner import PlanResult, Scene, load_scene, plan_to_dict, scenes_dir

from .camera import frame_camera
from .editor import EditError, SceneEditor
from .compare_tab import CompareTab
from .files import Workspace
from .files_tab import FilesTab
from .jobs import BackgroundJob, JobProcesses
from .net import free_port
from .plan_tab import PlanTab
from .playback import Playback
from .player_tab import PlayerTab
from .scene_tab import SceneTab
from .state import JobKind, WorkbenchState
from .ui import Ui
from .view import SceneView
from .worker import Report

__all__ = ["LOOPBACK", "Workbench", "free_port", "serve"]

LOOPBACK = ("127.0.0.1", "localhost", "::1")
"""The addresses only this machine reaches; :func:`serve` warns in one line when it listens on any other."""


class Workbench:
    """The app on a running :class:`viser.ViserServer`, editing ``scene`` first.

    Attributes:
        server: the viser server.
        workspace: the scenes and plans folders.
        state: the explicit state (mode, plans, player time, running job).
        editor: the scene being edited (replaced when another scene is opened).
        view: the 3D view.
        events: every job's final message, ``("plan:done", success)``, ``("shortcut:crashed", reason)``…,
            for tests and the soak check.
        scene_tab, plan_tab, player, files, compare: the tab controllers.
    """

    def __init__(self, server: viser.ViserServer, scene: Scene, workspace: Workspace) -> None:
        self.server = server
        self.workspace = workspace
        self.lock = threading.RLock()
        self.state = WorkbenchState()
        self.events: list[tuple[str, Any]] = []
        self.editor = SceneEditor(scene, base_dir=scene.source.parent if scene.source else workspace.scenes)
        self.view = SceneView(server.scene, self.editor.robot)
        self.ui = Ui(server, self.lock, on_refused=lambda: self.scene_tab.sync_controls())
        frame_camera(server, scene)
        server.gui.configure_theme(control_width="large")
        server.gui.add_markdown("**Whole-arm rearrangement workbench** — King et al., ICRA 2015")
        scene_status = server.gui.add_markdown("")
        tabs = server.gui.add_tab_group()
        with self.lock:
            with tabs.add_tab("Scene"):
                self.scene_tab = SceneTab(self, scene_status)
            with tabs.add_tab("Plan"):
                self.plan_tab = PlanTab(self)
            with tabs.add_tab("Player"):
                self.player = PlayerTab(self)
            with tabs.add_tab("Files"):
                self.files = FilesTab(self)
            with tabs.add_tab("Compare"):
                self.compare = CompareTab(self)
            self.scene_tab.redraw()
        self.player.start()
        # the first job's process, started now: it warms up (the planner imported, the compiled engine loaded, as
        # many search workers started as the Plan tab says) while nobody waits, so the first plan reports at once
        self.jobs = JobProcesses(lambda: self.plan_tab.settings["workers"])
        self.jobs.prepare()

    # ------------------------------------------------------------------ read-only views of the state
    @property
    def history(self) -> list[PlanResult]:
        """The plans of the edited scene, oldest first (the last one is a shortcut of the one before, if two)."""
        return self.state.history

    @property
    def playback(self) -> Playback | None:
        """The :class:`Playback` of the plan in the player (None without a plan)."""
        return self.player.playback

    @property
    def job(self) -> BackgroundJob | None:
        """The last background job started (running or not)."""
        return self.state.job

    def current_plan(self) -> PlanResult:
        """The plan in the player (the last solved or opened one, or the one *Show* picks), or the plan the shown
        MuJoCo run executed: never a run. EditError if none, or if the player holds an opened run file."""
        plan = self.state.planned
        if plan is None:
            raise EditError("there is no plan yet")
        if plan.stats.run is not None:
            raise EditError("the player holds a recorded MuJoCo run (an opened run file), not a plan: "
                            "Download run saves it")
        return plan

    def current_run(self) -> PlanResult:
        """The MuJoCo run the player shows, else the last one (of a plan of the history); EditError if none."""
        shown = self.state.plan
        if shown is not None and shown.stats.run is not None:
            return shown
        if self.state.run is not None:
            return self.state.run
        raise EditError("there is no MuJoCo run yet: execute the plan in MuJoCo first (Player tab)")

    def plan_bytes(self) -> bytes:
        """The plan in the player as a plan file (JSON, ``rearrangement-plan/1``), without its search tree: the
        plan, never a MuJoCo run (:meth:`current_plan`)."""
        return json.dumps(plan_to_dict(replace(self.current_plan(), tree=None)), indent=1).encode()

    def run_bytes(self) -> bytes:
        """The MuJoCo run (:meth:`current_run`) as a plan file marked as a run (``stats.mujoco_run``): its recorded
        states and no actions."""
        return json.dumps(plan_to_dict(replace(self.current_run(), tree=None)), indent=1).encode()

    # ------------------------------------------------------------------ what the tabs share
    def refuse_while_busy(self, what: str) -> None:
        """Raise :class:`EditError` if a background job runs (``what``: "load a scene"…)."""
        if self.state.busy:
            raise EditError(f"cannot {what} while the {self.state.job_kind.label} runs: cancel it first")  # type: ignore[union-attr]

    def start_job(self, kind: JobKind, payload: dict, on_message: Callable[[Report, Any], None]) -> None:
        """Start a background job; its messages go to ``on_message`` (under the lock, from the job's monitor)."""
        def deliver(report: Report, value: Any) -> None:
            with self.lock:
                if report.final:
                    self.state.finish_job()
                    self.events.append((f"{kind.value}:{report.value}", getattr(value, "success", value)))
                on_message(report, value)
                if report.final:
                    self.set_busy(False)
                    self.jobs.prepare_next(job)   # the next job's process: this one's, kept, or a new one

        job = self.jobs.take()
        self.state.start_job(kind, job)
        job.run(kind, payload, deliver)
        self.set_busy(True)

    def set_busy(self, busy: bool) -> None:
        """Enable or disable what may not run beside a background job."""
        self.plan_tab.set_busy(busy)
        self.player.set_busy(busy)
        self.scene_tab.set_busy(busy)
        self.compare.set_busy(busy)

    def open_scene(self, scene: Scene) -> None:
        """Replace the edited scene (and drop the plans of the previous one)."""
        editor = SceneEditor(scene, base_dir=scene.source.parent if scene.source else self.workspace.scenes)
        self.plan_tab.forget()
        self.player.forget()   # back to editing the old scene first: its arm is the one drawn until here
        if editor.robot.urdf != self.editor.robot.urdf:
            self.view.api.remove_by_name("/robot")
            self.view = SceneView(self.server.scene, editor.robot)
        self.editor = editor
        self.scene_tab.reload()

    def show_plans(self, plans: list[PlanResult]) -> None:
        """Make ``plans`` the history and show the last one from time 0."""
        self.state.set_plans(plans)
        self.player.show()

    def open_plan(self, plan: PlanResult) -> None:
        """Open a plan (its scene replaces the edited one, without asking) in the player."""
        def run() -> None:
            self.open_scene(plan.scene)
            self.show_plans([plan])
            self.plan_tab.status.content = (f"Loaded a {'solved' if plan.success else 'failed'} {plan.algorithm} plan "
                                            f"({len(plan.states)} steps).")

        self.ui.run(run)

    # ------------------------------------------------------------------ the buttons, for scripts and tests
    def plan(self) -> None:
        """Press **Plan**."""
        self.ui.run(self.plan_tab.plan)

    def cancel(self) -> None:
        """Press **Cancel**."""
        self.ui.run(self.plan_tab.cancel)

    def shortcut(self) -> None:
        """Press **Shortcut**."""
        self.ui.run(self.player.shortcut)

    def undo_shortcut(self) -> None:
        """Press **Undo shortcut**."""
        self.ui.run(self.player.undo_shortcut)

    def render_time(self, t: float) -> float:
        """Show the plan at time ``t``, as setting **Time** does; return the seconds the frame took."""
        with self.lock:
            return self.player.scrub(t)

    def wait_idle(self, timeout: float = 60.0) -> bool:
        """Wait until no job runs and every user event received so far is handled; return whether within ``timeout``."""
        deadline = time.monotonic() + timeout
        job = self.state.job
        if job is not None and not job.wait(timeout):
            return False
        return self.ui.settle(max(0.0, deadline - time.monotonic()))

    # ------------------------------------------------------------------ lifetime
    def wait_warm(self, timeout: float = 60.0) -> bool:
        """Wait until the next job's process is warm (ready to plan at once); False if not within ``timeout``, or if
        there is no such process now (a job runs)."""
        return self.jobs.wait_warm(timeout)

    def close(self) -> None:
        """Stop the player and the event thread, and end a running job's process and the one started ahead for the
        next job (waiting until they are gone)."""
        self.files.close()   # stop following the scenes and plans folders
        self.player.close()
        self.ui.close()
        self.jobs.close()
        job = self.state.job
        if job is not None:
            job.kill()
            job.wait(5)
        self.compare.close()   # the comparison's temporary folder, once nothing writes to it


def serve(scene_path: str | Path | None = None, *, host: str = "127.0.0.1", port: int = 8080,
          scenes: str | Path | None = None, plans: str | Path | None = None,
          ready: Callable[[Workbench, str], None] | None = None, block: bool = True) -> Workbench:
    """Start the workbench on ``host:port`` with ``scene_path`` (default: the shipped high_clutter scene).

    ``ready(app, url)`` is called once it serves. With ``block`` it serves until SIGINT or
    SIGTERM, then ends every process it started and stops the server; without, it returns the
    running app (stop it with ``app.close()`` and ``app.server.stop()``).
    """
    workspace = Workspace(scenes, plans)
    path = Path(scene_path) if scene_path is not None else scenes_dir() / "high_clutter.yaml"
    scene = load_scene(path)
    server = viser.ViserServer(host=host, port=port, label="Rearrangement workbench", verbose=False)
    app = Workbench(server, scene, workspace)
    shown = "127.0.0.1" if host in ("0.0.0.0", "") else host
    if host not in LOOPBACK:
        print(f"warning: listening on {host or 'every address'}: anyone who can reach port {server.get_port()} can "
              "edit scenes and start plans on this machine", file=sys.stderr, flush=True)
    if ready is not None:
        ready(app, f"http://{shown}:{server.get_port()}")
    if block:
        stop = threading.Event()
        handled = (signal.SIGINT, signal.SIGTERM)
        main = threading.current_thread() is threading.main_thread()  # signal handlers can be set there only
        previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in handled} if main else {}
        try:
            while not stop.wait(0.5):
                pass
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            app.close()
            server.stop()
    return app
