"""The Player tab: scrub or play a plan, compare it with its shortcut, shortcut it, execute it in MuJoCo.

What is shown and at what time lives in :class:`~workbench.state.WorkbenchState`; the slider
and the 3D view only mirror it. **Time** always goes where the user put it: typed or clicked
while editing, it brings the player back at that time (never at 0).
"""

from __future__ import annotations

import importlib.util
import threading
import time
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from planner import (
    DEFAULT_SHORTCUT_BUDGET,
    ExecutionSettings,
    PlanResult,
    RearrangementError,
    ShortcutProgress,
    planner_info,
)
from planner.execution import ClosedLoopSettings, divergence, executed_plan

from .editor import EditError, scene_key
from .geometry import rgb_to_hex
from .plan_tab import PERTURBATION, seconds
from .playback import Playback
from .state import JobKind, Mode
from .timeline import MARK_SYMBOLS, MERGED_NOTE, Mark, link_rows, timeline_svg
from .worker import Report

if TYPE_CHECKING:
    from .app import Workbench

__all__ = ["PLAY_RATE", "PlayerTab"]

PLAY_RATE = 30.0
"""Player frames per second."""
NO_PLAN = "No plan yet: plan one in the Plan tab, or load a plan file."
AFTER, BEFORE, CURRENT, RUN = "After shortcut", "Before shortcut", "Current", "Executed in MuJoCo"
"""The entries of the **Show** dropdown."""
OTHER_PATH_RGB = (120, 60, 170)
"""The other plan's object paths (before or after shortcutting), dashed beside the shown plan's solid ones."""
_OTHER_PATH_HEX = rgb_to_hex(OTHER_PATH_RGB)
TIMELINE_CAPTION = ("**Contacts per link** (bars in the object's colour; outlined: the goal object; hover a bar "
                    "for its interval; black line: now)")
STALE = ("<span style='color:#d22'>**Stale plan**</span> — the scene was edited after this plan was made. The player "
         "shows it in the scene it was planned in; plan again for the edited scene.")
"""The Player's note while the scene edited differs from the shown plan's."""


class PlayerTab:
    """Controls of the Player tab, the plans' :class:`Playback` objects and the play loop's thread."""

    def __init__(self, app: Workbench) -> None:
        self.app = app
        ui, gui = app.ui, app.server.gui
        self.stale_note = gui.add_markdown(STALE, visible=False)
        self._own_scene = False   # the view shows the (stale) plan's own scene, not the edited one
        self._key: tuple[PlanResult, str] | None = None   # the last plan asked about, and its scene_key
        self.time_slider = gui.add_slider("Time", min=0.0, max=1.0, step=0.05, initial_value=0.0, disabled=True)
        ui.on_change(self.time_slider, lambda value, client: self.scrub(float(value)))
        self.play_button = gui.add_button("Play", disabled=True)
        ui.on_click(self.play_button, lambda client: self.set_playing(True))
        self.pause_button = gui.add_button("Pause", visible=False)
        ui.on_click(self.pause_button, lambda client: self.set_playing(False))
        self.speed = gui.add_slider("Speed", min=0.25, max=4.0, step=0.25, initial_value=1.0)
        self.show_plan = gui.add_dropdown("Show", (CURRENT,), initial_value=CURRENT, disabled=True)
        ui.on_change(self.show_plan, self._on_show_plan)
        self.edit_button = gui.add_button("Back to editing", disabled=True)
        ui.on_click(self.edit_button, lambda client: self.leave())
        self.show_tree = gui.add_checkbox("Show search tree", True, hint="the tree the plan grew (dimmed once solved)")
        ui.on_change(self.show_tree, lambda value, client: app.plan_tab.set_tree_visible(bool(value)))
        self.timeline_caption = gui.add_markdown(TIMELINE_CAPTION, visible=False)
        self.timeline = gui.add_html("", visible=False)
        self._marks: list[Mark] = []  # on the timeline now: the shown run's corrections and divergence (plan time, s)
        self._run_marks: list[Mark] = []  # the last run's
        self._run_verdict = ""           # the last run's verdict, for the statistics
        self._mode = "open-loop"
        self.stats = gui.add_markdown(NO_PLAN)
        with gui.add_folder("Execute in MuJoCo"):
            self.execute_perturb = gui.add_checkbox("Perturb (friction, mass ±20%, poses ±5 mm)", False)
            self.execute_closed = gui.add_checkbox("Closed loop (repair or replan on drift)", False,
                                                   hint="watch the objects; when one drifts 2 cm from the plan, "
                                                        "re-propagate the rest of the plan or replan from there")
            loop = ClosedLoopSettings()
            self.execute_drift = gui.add_number("Drift threshold (cm)", 100 * loop.threshold, min=0.1, max=50.0, step=0.1,
                                                hint="closed loop: an object this far from the plan is corrected")
            self.execute_tilt = gui.add_number("Tilt threshold (rad)", loop.tilt_threshold, min=0.005, max=1.0,
                                               step=0.005, hint="closed loop: an object tilted this far makes the "
                                                                "arm back off (rearrange execute --tilt-threshold)")
            self.execute_tilt_safety = gui.add_number("Tilt safety", loop.tilt_safety, min=1.0, max=10.0, step=0.1,
                                                      hint="closed loop: once an object tilted, replans push it only "
                                                           "at 1/F of its tipping condition (1: no such lesson)")
            self.execute_button = gui.add_button("Execute in MuJoCo", disabled=True,
                                                 hint="follow the plan under full dynamics (mujoco extra)")
            ui.on_click(self.execute_button, lambda client: self.execute())
            self.execute_status = gui.add_markdown("")
        with gui.add_folder("Shortcutting"):
            self.shortcut_budget = gui.add_number("Shortcut budget (s)", DEFAULT_SHORTCUT_BUDGET, min=0.5, max=600.0, step=1.0)
            self.shortcut_button = gui.add_button("Shortcut", disabled=True)
            ui.on_click(self.shortcut_button, lambda client: self.shortcut())
            self.undo_button = gui.add_button("Undo shortcut", disabled=True)
            ui.on_click(self.undo_button, lambda client: self.undo_shortcut())
            self.shortcut_bar = gui.add_progress_bar(0.0, animated=False)
            self.shortcut_status = gui.add_markdown("")
        self._playbacks: dict[int, Playback] = {}  # by id() of a plan in the history: summaries cost FK over every state
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._play_loop, daemon=True, name="workbench-player")

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5)

    # ------------------------------------------------------------------ what is shown
    @property
    def playback(self) -> Playback | None:
        """The :class:`Playback` of the plan the player shows (or shows again when back from editing)."""
        plan = self.app.state.plan
        return None if plan is None else self._playback_of(plan)

    def _playback_of(self, plan: PlanResult) -> Playback:
        """The plan's Playback, made once while the plan is in the history."""
        live = {id(p) for p in self.app.state.history} | {id(self.app.state.run)}
        for key in [k for k in self._playbacks if k not in live]:
            del self._playbacks[key]
        if id(plan) not in self._playbacks:
            self._playbacks[id(plan)] = Playback(plan, self.app.editor.robot)
        return self._playbacks[id(plan)]

    def show(self, index: int | None = None, t: float | None = None, run: bool = False) -> None:
        """Show ``history[index]`` (default: the plan shown last), or with ``run`` the last MuJoCo run, at time ``t``
        (default: where it was) in the player."""
        app, st = self.app, self.app.state
        if run and st.run is not None:
            st.show_run(t)
        elif index is not None or not st.showing_run:
            st.show(st.showing if index is None else index, t)
        pb = self.playback
        assert pb is not None
        st.time = float(np.clip(st.time, 0.0, pb.duration))
        self.time_slider.max = max(pb.duration, 1e-3)
        self.time_slider.step = float(np.median(np.diff(pb.times))) if len(pb) > 1 else 0.05
        self.time_slider.value = st.time
        self.time_slider.disabled = False
        labels = [CURRENT] if len(st.history) < 2 else [AFTER, BEFORE]
        if st.run is not None:
            labels.append(RUN)
        self.show_plan.options = labels
        self.show_plan.value = RUN if st.showing_run else labels[0] if st.showing == len(st.history) - 1 else labels[1]
        self.show_plan.disabled = len(labels) < 2
        self.play_button.disabled = False
        self.edit_button.disabled = False
        self.undo_button.disabled = len(st.history) < 2
        self.set_busy(st.busy)
        self.timeline.visible = self.timeline_caption.visible = True
        app.files.set_plan_available(True)
        app.plan_tab.keep_tree_for(st.history)
        app.view.clear_paths("/paths_executed")
        self._draw_scene(pb.plan)
        self._marks = list(self._run_marks) if st.showing_run else []
        self.timeline_caption.content = TIMELINE_CAPTION + (f"  \n{MERGED_NOTE}" if pb.is_run else "")
        self._draw_plan_paths()
        self._write_stats()
        app.scene_tab.place_gizmos()
        self._render(st.time)

    def leave(self) -> None:
        """Back to editing: the edited scene's start state and the gizmos (the player keeps its plan and time)."""
        app, st = self.app, self.app.state
        self._set_play_buttons(False)
        if not st.in_player:
            return
        st.edit()
        self.edit_button.disabled = True
        app.view.clear_paths()
        app.view.clear_paths("/paths_before")
        app.view.clear_paths("/paths_executed")
        if self._own_scene:   # the edited scene again
            self._own_scene = False
            app.scene_tab.redraw()
            return
        app.scene_tab.show_edit_state()
        app.scene_tab.place_gizmos()

    def is_stale(self) -> bool:
        """Whether the scene edited differs from the scene the shown plan was made in (False without a plan)."""
        plan = self.app.state.plan
        if plan is None:
            return False
        if self._key is None or self._key[0] is not plan:
            self._key = (plan, scene_key(plan.scene))
        edited = self.app.editor.scene
        return edited is None or scene_key(edited) != self._key[1]

    def _draw_scene(self, plan: PlanResult) -> None:
        """Draw the scene a stale plan was made in (never play it over the edited one), else the edited scene."""
        if self.show_stale():
            if self.app.view.scene is not plan.scene:
                self.app.view.draw_scene(plan.scene)
                self._own_scene = True
        elif self._own_scene:
            self._own_scene = False
            self.app.scene_tab.redraw()

    def show_stale(self) -> bool:
        """Show the stale-plan note if the shown plan is stale (after each edit, and when a plan is shown); return it."""
        stale = self.is_stale()
        if self.stale_note.visible != stale:
            self.stale_note.visible = stale
        return stale

    def forget(self) -> None:
        """No plans any more (a new scene): the player is empty and says so."""
        self.leave()
        self.app.state.forget_plans()
        self._playbacks.clear()
        for b in (self.play_button, self.shortcut_button, self.undo_button, self.execute_button, self.edit_button):
            b.disabled = True
        self.app.files.set_plan_available(False)
        self.time_slider.disabled = True
        self.show_plan.options = [CURRENT]
        self.show_plan.disabled = True
        self.timeline.visible = self.timeline_caption.visible = False
        self.stats.content = NO_PLAN
        self.stale_note.visible = False
        self.shortcut_status.content = self.execute_status.content = ""
        self.shortcut_bar.value = 0.0

    def _on_show_plan(self, value: Any, _: Any) -> None:
        n = len(self.app.state.history)
        if value == RUN:
            self.show(run=True)
        elif n >= 2:
            self.show(n - 1 if value == AFTER else n - 2)
        elif n == 1:
            self.show(0)

    # ------------------------------------------------------------------ time
    def scrub(self, t: float) -> float:
        """Show the plan at time ``t`` (entering the player if need be); return the seconds the frame took."""
        if self.playback is None:
            return 0.0
        started = time.perf_counter()
        if self.app.state.in_player:
            self.app.state.time = float(np.clip(t, 0.0, self.playback.duration))
            self.time_slider.value = self.app.state.time
            self._render(self.app.state.time)
        else:
            self.show(t=t)
        return time.perf_counter() - started

    def _render(self, t: float, timeline: bool = True) -> None:
        """Draw the shown plan at ``t``: arm, objects, contact highlights (and the timeline's now line)."""
        pb = self.playback
        assert pb is not None
        f = pb.frame(pb.index_at(t))
        with self.app.server.atomic():
            self.app.view.set_robot(f.q, f.links)
            self.app.view.set_objects(f.poses, f.objects)
        if timeline:
            self._update_timeline(f.t)

    def timeline_rows(self) -> list[str]:
        """The timeline's link rows: those touching something in any plan of the history (same rows for each)."""
        pb = self.playback
        assert pb is not None
        return link_rows(pb.link_names, [self._playback_of(p).intervals for p in self.app.state.history] + [pb.intervals])

    def _update_timeline(self, t: float) -> None:
        pb = self.playback
        assert pb is not None
        svg = timeline_svg(pb.intervals, self.timeline_rows(), pb.duration, t, pb.colors, pb.goal_object, self._marks)
        if self.timeline.content != svg:
            self.timeline.content = svg

    def _set_play_buttons(self, playing: bool) -> None:
        self.play_button.visible, self.pause_button.visible = not playing, playing

    def set_playing(self, on: bool) -> None:
        """Press **Play** or **Pause**."""
        st, pb = self.app.state, self.playback
        if pb is None:
            return
        if on and not st.in_player:
            self.show()
        if on and st.time >= pb.duration - 1e-9:
            st.time = 0.0
        st.play(on)
        self._set_play_buttons(st.mode is Mode.PLAYING)

    def _play_loop(self) -> None:
        last_timeline = 0.0
        while not self._stop.wait(1.0 / PLAY_RATE):
            if self.app.state.mode is not Mode.PLAYING:
                continue
            with self.app.lock:
                st, pb = self.app.state, self.playback
                if st.mode is not Mode.PLAYING or pb is None:
                    continue
                st.time = min(st.time + float(self.speed.value) / PLAY_RATE, pb.duration)
                self.time_slider.value = st.time
                now = time.perf_counter()
                ended = st.time >= pb.duration
                timeline = ended or now - last_timeline > 0.25
                self._render(st.time, timeline=timeline)
                if timeline:
                    last_timeline = now
                if ended:
                    self.set_playing(False)

    # ------------------------------------------------------------------ drawing a plan
    def _draw_plan_paths(self) -> None:
        st, pb = self.app.state, self.playback
        assert pb is not None
        goal = pb.goal_object

        def label(p: Playback, which: str) -> dict[str, str]:
            return {} if goal is None else {goal: f"{which}: hand {p.summary['path_length_hand']:.2f} m, "
                                                  f"arm {p.summary['path_length_joint']:.1f} rad"}
        # The two plans' labels at one point, where the shown plan leaves the goal object: the shown one's above it,
        # the other's below, so they stack on screen from every angle (view.draw_paths).
        at = None if goal is None else tuple(pb.object_paths()[pb.plan.scene.object_names.index(goal)][-1])
        shown, other_label = {"label_at": at, "label_anchor": "bottom-right"}, {"label_at": at, "label_anchor": "top-right"}
        with self.app.server.atomic():
            if st.showing_run and st.run_of is not None:   # executed (solid) beside planned (dashed)
                planned = self._playback_of(st.run_of)
                self.app.view.draw_paths(pb.object_paths(), labels=label(pb, "executed in MuJoCo (solid)"), **shown)
                self.app.view.draw_paths(planned.object_paths(), "/paths_before", rgb=OTHER_PATH_RGB, dashed=True,
                                         labels=label(planned, "planned (dashed)"), **other_label)
                return
            if st.run is not None and st.run_of is pb.plan:   # the plan's last run, dark beside it
                self.app.view.draw_paths(self._playback_of(st.run).object_paths(), "/paths_executed", rgb=(40, 40, 40))
            if len(st.history) >= 2:
                shown_after = st.showing == len(st.history) - 1
                other = self._playback_of(st.history[-2] if shown_after else st.history[-1])
                here, there = ("after", "before") if shown_after else ("before", "after")
                self.app.view.draw_paths(pb.object_paths(), labels=label(pb, f"{here} (shown, solid)"), **shown)
                self.app.view.draw_paths(other.object_paths(), "/paths_before", rgb=OTHER_PATH_RGB, dashed=True,
                                         labels=label(other, f"{there} (dashed)"), **other_label)
            else:
                self.app.view.draw_paths(pb.object_paths())
                self.app.view.clear_paths("/paths_before")

    def _write_stats(self) -> None:
        st, pb = self.app.state, self.playback
        assert pb is not None
        rows = pb.stat_rows()
        text = f"| {'run' if st.showing_run else 'plan'} | |\n|---|---|\n" + "\n".join(f"| {k} | {v} |" for k, v in rows)
        if st.showing_run:
            text = (f"**MuJoCo run** of the plan: {self._run_verdict}\n\nExecuted object paths **solid**, planned "
                    f"<span style='color:{_OTHER_PATH_HEX}'>**dashed**</span>; the dashed line on the timeline is "
                    f"where they part.\n\n{text}")
        elif len(st.history) >= 2:
            text += ("\n\nObject paths: the shown plan's **solid** in each object's colour, the other's "
                     f"<span style='color:{_OTHER_PATH_HEX}'>**dashed** purple</span>.")
            before = self._playback_of(st.history[-2]).summary
            after = self._playback_of(st.history[-1]).summary
            change = 100.0 * (after["path_length_joint"] / max(before["path_length_joint"], 1e-12) - 1.0)
            text += (f"\n\n| path length | before | after |\n|---|---|---|\n"
                     f"| joints (rad) | {before['path_length_joint']:.2f} | {after['path_length_joint']:.2f} ({change:+.0f}%) |\n"
                     f"| hand (m) | {before['path_length_hand']:.2f} | {after['path_length_hand']:.2f} |\n"
                     f"| objects (m) | {before['object_displacement']:.3f} | {after['object_displacement']:.3f} |")
        self.stats.content = text

    # ------------------------------------------------------------------ shortcutting
    def _say_busy(self, status: Any) -> bool:
        """Whether a background job runs; if one does, say so in the markdown ``status``."""
        st = self.app.state
        if st.busy:
            status.content = f"A {st.job_kind.label} is already running."  # type: ignore[union-attr]
        return st.busy

    def can_shortcut(self) -> bool:
        """Whether the last plan can be shortcut: it solved, and its planner's plans shortcut (the registry says)."""
        history = self.app.state.history
        if not history or not history[-1].success:
            return False
        try:
            return planner_info(history[-1].algorithm).shortcuts
        except RearrangementError:  # a plan file from a planner this installation does not know
            return False

    def shortcut(self) -> None:
        """Press **Shortcut**: shortcut the last plan in the background."""
        app = self.app
        if self._say_busy(self.shortcut_status):
            return
        if not self.can_shortcut():
            history = app.state.history
            raise EditError("there is no solved plan to shortcut" if not history or not history[-1].success
                            else f"{history[-1].algorithm} plans cannot be shortcut (their steps are not re-propagated actions)")
        plan = app.state.history[-1]
        budget = float(self.shortcut_budget.value)
        before = float(plan.stats.path_length_joint or self._playback_of(plan).summary["path_length_joint"])
        app.start_job(JobKind.SHORTCUT, {"plan": replace(plan, tree=None), "time_budget": budget, **app.plan_tab.settings},
                      lambda report, value: self._on_shortcut_message(budget, before, report, value))
        self.shortcut_bar.value = 0.0
        self.shortcut_status.content = f"Shortcutting for {seconds(budget)}… original path {before:.2f} rad"

    def _on_shortcut_message(self, budget: float, before: float, report: Report, value: Any) -> None:
        """A message of the shortcut job: ``budget`` (s) it was given, ``before`` the path length (rad) it started from."""
        if report is Report.PROGRESS:
            p: ShortcutProgress = value
            self.shortcut_bar.value = min(100.0, 100.0 * p.elapsed / max(budget, 1e-9))
            self.shortcut_status.content = (f"Shortcutting… **{p.path_length_joint:.2f} rad** against {before:.2f} rad "
                                            f"original · {p.accepted} of {p.attempts} shortcuts accepted")
            return
        self.shortcut_bar.value = 100.0
        if report is Report.DONE:
            result: PlanResult = value
            length = result.stats.path_length_joint
            self.shortcut_status.content = (f"Shortcut done: **{length:.2f} rad** against {before:.2f} rad "
                                            f"({100 * (length / max(before, 1e-12) - 1):+.0f}%).")
            self.app.state.add_shortcut(result)
            self.show()
        elif report is Report.REFUSED:
            self.shortcut_status.content = f"Shortcut refused: {value}"
        else:
            self.shortcut_status.content = f"The shortcut process failed: {str(value).strip().splitlines()[-1]}"

    def undo_shortcut(self) -> None:
        """Press **Undo shortcut**: drop the last shortcut, show the plan before it."""
        if self.app.state.undo_shortcut():
            self.shortcut_status.content = "Shortcut undone."
            self.show()

    # ------------------------------------------------------------------ MuJoCo
    def can_execute(self) -> bool:
        plan = self.app.state.planned
        return plan is not None and plan.success and importlib.util.find_spec("mujoco") is not None

    def execute(self) -> None:
        """Press **Execute in MuJoCo**: run the shown plan open-loop in MuJoCo in the background."""
        app = self.app
        if self._say_busy(self.execute_status):
            return
        if not self.can_execute():
            raise EditError("there is no solved plan to execute, or the mujoco extra is not installed "
                            "(pip install 'whole-arm-rearrangement[mujoco]')")
        plan = app.state.planned
        assert plan is not None
        closed = bool(self.execute_closed.value)
        payload = {"plan": replace(plan, tree=None), "seed": int(app.plan_tab.seed.value),
                   "perturb": PERTURBATION if self.execute_perturb.value else None, "closed_loop": closed,
                   "loop": {"threshold": float(self.execute_drift.value) / 100,
                            "tilt_threshold": float(self.execute_tilt.value),
                            "tilt_safety": float(self.execute_tilt_safety.value)}}
        app.start_job(JobKind.EXECUTE, payload, lambda report, value: self._on_execute_message(plan, report, value))
        self._mode = "closed-loop" if closed else "open-loop"
        self.execute_status.content = f"Executing {self._mode} in MuJoCo…"

    def _on_execute_message(self, plan: PlanResult, report: Report, value: Any) -> None:
        if report is Report.PROGRESS:
            self.execute_status.content = f"Executing {self._mode} in MuJoCo… {100 * value:.0f}%"
            return
        if report is Report.DONE:
            r = value
            goal = plan.scene.goal.object  # type: ignore[union-attr]
            verdict = "**reached the goal**" if r.success else f"**missed the goal** by {100 * r.goal_distance:.1f} cm"
            loop = ""
            c = r.corrections
            if c is not None:
                loop = (f" Closed loop: {c.repairs} repairs, {c.replans} replans, {c.retreats} retreats, "
                        f"{c.planning_time:.1f} s of planning" + (f"; gave up: {r.failure_detail}" if r.failure_detail else "")
                        + " (marked on the timeline: ▲ repair, ◆ replan, ▼ retreat).")
            self._run_verdict = (f"{verdict}; {goal} ended {100 * r.object_errors[goal][0]:.1f} cm from the plan; arm "
                                 f"tracking error {r.max_tracking_error:.3f} rad.{loop}")
            self.execute_status.content = (f"MuJoCo ({self._mode}): {self._run_verdict} The run is in the player "
                                           f"(*Show*: {RUN}): scrub it beside the plan.")
            slowdown = ExecutionSettings().slowdown
            self._run_marks = [Mark(e.t / slowdown, str(e.kind), e.detail) for e in (c.events if c is not None else [])
                               if e.kind in MARK_SYMBOLS]
            parted = divergence(plan, r)
            if parted is not None:
                t, name, d = parted
                self._run_marks.append(Mark(t, "diverged", f"{name} {100 * d:.1f} cm from the plan"))
            st = self.app.state
            if r.trajectory and any(p is plan for p in st.history):
                st.set_run(executed_plan(plan, r), plan)
                self.show(run=True)
        elif report is Report.REFUSED:
            self.execute_status.content = f"Not executed: {value}"
        else:
            self.execute_status.content = f"The MuJoCo process failed: {str(value).strip().splitlines()[-1]}"

    def set_busy(self, busy: bool) -> None:
        self.execute_button.disabled = busy or not self.can_execute()
        self.shortcut_button.disabled = busy or not self.can_shortcut()
