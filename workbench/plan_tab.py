"""The Plan tab: choose a planner and its settings, plan in the background, watch the search, cancel.

The planners offered are those of :func:`planner.planners` (by label); one whose optional
extra is missing is marked so, and choosing it shows the install line instead of planning.
While a plan runs, its progress and its growing tree are drawn (with several workers, the first
search's; once another search wins the race, the winner's tree replaces it); a refused, cancelled,
crashed or failed run leaves no progress line and no tree behind, and a tree stays (dimmed) only
while the plan it grew is among the plans shown. A time budget under :data:`MIN_TIME_BUDGET` is
refused with one line, before any job starts.
"""

from __future__ import annotations

import math
import os
import pickle
from typing import TYPE_CHECKING, Any

from planner import (
    DEFAULT_PLANNER,
    DEFAULT_TIME_BUDGET,
    PlannerInfo,
    PlanResult,
    RearrangementError,
    planner_runner,
    planners,
    scene_to_dict,
)
from planner.execution import STANDARD_PERTURBATION
from planner.planning.settings import default_workers
from planner.execution.robustness import perturbation_text

from .state import JobKind
from .view import TREE_LEGEND
from .worker import Report, TreeProgress, plan_settings

if TYPE_CHECKING:
    from .app import Workbench

__all__ = ["MIN_TIME_BUDGET", "PlanTab", "budget_problem", "planner_choices", "seconds"]

PERTURBATION = perturbation_text(STANDARD_PERTURBATION)
"""The perturbation of the robustness replays (``planner.parse_perturbation``)."""
UNAVAILABLE = " (not installed)"
"""Appended to the label of a planner whose optional extra is missing."""
MIN_TIME_BUDGET = 1.0
"""The smallest time budget (s) **Plan** accepts: a search of less shows next to nothing (a raced search's first
progress report comes after 0.4 s)."""


def seconds(t: float) -> str:
    """A duration for people: ``"6.4 s"``."""
    return f"{t:.1f} s"


def budget_problem(budget: float) -> str | None:
    """Why **Plan** refuses a time budget of ``budget`` seconds, in one line; None when it takes it."""
    if not math.isfinite(budget):
        return f"the time budget must be a number of seconds, at least {MIN_TIME_BUDGET:g} s"
    if budget < 0:
        return f"the time budget cannot be negative ({budget:g} s): give at least {MIN_TIME_BUDGET:g} s"
    if budget < MIN_TIME_BUDGET:
        return f"a time budget of {budget:g} s is too small: give at least {MIN_TIME_BUDGET:g} s"
    return None


def planner_choices(infos: tuple[PlannerInfo, ...]) -> dict[str, PlannerInfo]:
    """The Algorithm dropdown's entries: label (marked when not installed) -> planner, in registry order."""
    return {info.label + ("" if info.available() else UNAVAILABLE): info for info in infos}


class PlanTab:
    """Controls of the Plan tab, the progress of a running plan and the search tree it draws."""

    def __init__(self, app: Workbench) -> None:
        self.app = app
        ui, gui = app.ui, app.server.gui
        self.choices = planner_choices(planners())
        default = next((label for label, info in self.choices.items() if info.name == DEFAULT_PLANNER and info.available()), None)
        first = default or next((label for label, info in self.choices.items() if info.available()), next(iter(self.choices)))
        self.algorithm = gui.add_dropdown("Algorithm", tuple(self.choices), initial_value=first,
                                          hint="the registered planners; those marked 'not installed' need an extra")
        ui.on_change(self.algorithm, self._on_algorithm)
        # no minimum here: the browser would clamp what is typed silently; Plan refuses a budget under the minimum
        self.budget = gui.add_number("Time budget (s)", DEFAULT_TIME_BUDGET, max=3600.0, step=1.0,
                                     hint=f"seconds of search (at least {MIN_TIME_BUDGET:g}); starting the search "
                                          "processes is not counted")
        self.seed = gui.add_number("Seed", 0, min=0, max=2**31 - 1, step=1)
        self.k = gui.add_number("k (actions per extension)", self.choices[first].default_settings().k, min=1, max=20,
                                step=1, hint="random actions tried per extension; each planner has its own default")
        cores = default_workers()   # as rearrange plan: one per core, or REARRANGE_WORKERS
        self.workers = gui.add_number("Workers (cores)", cores, min=1, max=max(os.cpu_count() or 1, cores, 64), step=1,
                                      hint="searches raced on this many cores, each with its own seed; the first "
                                           "to solve wins (the first search's tree is drawn while they run, the "
                                           "winner's once one solves)")
        self.object_contact = gui.add_checkbox("Object–object contact", True)
        with gui.add_folder("For MuJoCo or a robot", expand_by_default=False):
            self.tipping = gui.add_checkbox("Refuse pushes that tip objects", False,
                                            hint="the tipping check (physics.tipping): no push that would topple an "
                                                 "object, as MuJoCo or a real one would (rearrange plan --set "
                                                 "physics.tipping=true)")
            self.robustness = gui.add_number("Robustness replays", 0, min=0, max=1000, step=1,
                                             hint="after a solve, replay the plan this many times in the planner's "
                                                  f"physics under {PERTURBATION}, and show the share that reaches "
                                                  "the goal (rearrange plan --robustness N; 0: none)")
            self.changes = gui.add_text("More settings", "",
                                        hint="any planner setting, field=value,... dotted for nested ones, as "
                                             "rearrange plan --set: e.g. goal_margin=0.03,physics.edge_margin=0.025")
        self.plan_button = gui.add_button("Plan", color="green")
        ui.on_click(self.plan_button, lambda client: self.plan())
        self.cancel_button = gui.add_button("Cancel", disabled=True)
        ui.on_click(self.cancel_button, lambda client: self.cancel())
        self.show_tree = gui.add_checkbox("Show tree", True, hint="the search tree (also in the Player tab)")
        ui.on_change(self.show_tree, lambda value, client: self.set_tree_visible(bool(value)))
        self.tree_legend = gui.add_markdown(TREE_LEGEND)
        self.progress_bar = gui.add_progress_bar(0.0, animated=False)
        self.status = gui.add_markdown("Ready.")
        self.progress = gui.add_markdown("")
        self._tree_plan: PlanResult | None = None  # the plan the drawn tree grew (None: no plan of the history)

    @property
    def settings(self) -> dict[str, Any]:
        """The seed, k, workers, object contact, tipping check, robustness replays and other setting changes, as the
        background tasks take them (:func:`workbench.worker.plan_settings`)."""
        return {"seed": int(self.seed.value), "k": int(self.k.value), "workers": max(1, int(self.workers.value)),
                "object_contact": bool(self.object_contact.value), "tipping": bool(self.tipping.value),
                "robustness": max(0, int(self.robustness.value)), "changes": str(self.changes.value).strip()}

    def _chosen(self) -> PlannerInfo:
        return self.choices[self.algorithm.value]

    def _on_algorithm(self, value: Any, _: Any) -> None:
        info = self.choices[value]
        self.k.value = info.default_settings().k
        if not info.available():
            self.status.content = f"**{info.label} is not installed** — {info.missing()}"

    # ------------------------------------------------------------------ planning
    def _refuse(self, why: str) -> None:
        """Say why Plan did nothing; no line of an earlier run stays under it."""
        self.status.content = f"**Not solved** — {why}"
        self.progress.content = ""
        self.progress_bar.value = 0.0

    def plan(self) -> None:
        """Press **Plan**: plan from the edited scene in the background, or say why not."""
        app = self.app
        if app.state.busy:
            self.status.content = f"A {app.state.job_kind.label} is already running: **Cancel** it first."  # type: ignore[union-attr]
            return
        budget = float(self.budget.value)
        if (why := budget_problem(budget)) is not None:
            self._refuse(why)
            return
        info = self._chosen()
        if not info.available():
            self._refuse(info.missing())
            return
        validity = app.editor.check()
        if not validity.ok:
            reason = validity.reason
            self._refuse(reason if reason.startswith("invalid start") else f"invalid start: {reason}")
            return
        try:
            plan_settings({"algorithm": info.name, **self.settings})
        except RearrangementError as exc:
            self._refuse(str(exc))
            return
        registration = (info, planner_runner(info.name))
        try:
            pickle.dumps(registration)  # the background process registers it too: it must travel by reference
        except (pickle.PicklingError, AttributeError, TypeError):
            self._refuse(f"{info.label} cannot run in the background process: register a module-level function")
            return
        scene = app.editor.current()
        payload = {"scene": scene_to_dict(scene, app.editor.base_dir), "base_dir": str(app.editor.base_dir),
                   "algorithm": info.name, "registration": registration, "time_budget": budget, **self.settings}
        app.player.leave()
        self._clear_tree()
        self._set_tree_visible()
        self.progress.content = ""
        self.progress_bar.value = 0.0
        app.start_job(JobKind.PLAN, payload, self._on_message)
        cores = payload["workers"]
        self.status.content = (f"Planning with {info.label} (budget {seconds(budget)}"
                               f"{f', {cores} searches raced' if cores > 1 else ''})…")

    def cancel(self) -> None:
        """Press **Cancel**: ask the running job to stop."""
        if self.app.state.busy and self.app.state.job is not None:
            self.app.state.job.cancel()
            self.status.content = "Cancelling…"

    def _on_message(self, report: Report, value: Any) -> None:
        if report is Report.PROGRESS:
            tree: TreeProgress = value
            p = tree.progress
            self.progress_bar.value = min(100.0, 100.0 * p.elapsed / max(float(self.budget.value), 1e-9))
            self.progress.content = (
                f"elapsed **{seconds(p.elapsed)}** · iterations {p.iterations} · tree {p.tree_size} nodes  \n"
                f"{p.propagations_per_second:.0f} propagations/s · best goal distance {p.best_goal_distance * 100:.1f} cm")
            if tree.restart:   # the winner's whole tree, in place of the first search's
                self.app.view.clear_tree()
            if tree.new_hand is not None:
                self.app.view.add_tree_points(tree.new_hand, tree.new_goal_xy, tree.hand_edges, tree.goal_edges)
                if not self.show_tree.value:   # a new tree's frame: hidden as the boxes say
                    self._set_tree_visible()
            return
        self.progress_bar.value = 100.0
        if report is Report.DONE:
            result: PlanResult = value
            if result.success:
                self.status.content = f"**Solved** in {seconds(result.plan_time)} ({len(result.states)} steps)."
                rb = result.stats.robustness
                if rb is not None:
                    self.status.content += (f" Robustness: {rb.successes} of {rb.samples} perturbed replays reached the "
                                            f"goal, {rb.estimate:.0%} [95% {rb.low:.0%}–{rb.high:.0%}].")
                self._tree_plan = result
                self.app.view.dim_tree()
                self.app.show_plans([result])
            else:   # no tree or progress line of a failed search stays over the plan the player still holds
                self.status.content = (f"**Not solved** — {result.why()} after {seconds(result.plan_time)} "
                                       f"({result.stats.iterations} iterations, tree {result.stats.tree_size} nodes).")
                self.progress.content = ""
                self.progress_bar.value = 0.0
                self._clear_tree()
        elif report is Report.REFUSED:
            self._refuse(f"invalid start: {value}")
            self._clear_tree()
        else:
            self.status.content = f"**Not solved** — the planner process failed: {str(value).strip().splitlines()[-1]}"
            self._clear_tree()

    # ------------------------------------------------------------------ the tree
    def _clear_tree(self) -> None:
        self.app.view.clear_tree()
        self._tree_plan = None

    def set_tree_visible(self, visible: bool) -> None:
        """Show or hide the search tree (the Plan and Player tabs' boxes both follow)."""
        self.show_tree.value = visible
        self.app.player.show_tree.value = visible
        self._set_tree_visible()

    def _set_tree_visible(self) -> None:
        handle = self.app.server.scene.get_handle_by_name("/tree")
        if handle is not None:
            handle.visible = bool(self.show_tree.value)

    def keep_tree_for(self, history: list[PlanResult]) -> None:
        """The player shows plans of ``history``: remove the tree unless it grew one of them."""
        if self._tree_plan is None or not any(p is self._tree_plan for p in history):
            self._clear_tree()

    def forget(self) -> None:
        """A new scene: no status, progress or tree of the previous one."""
        self.status.content = "Ready."
        self.progress.content = ""
        self.progress_bar.value = 0.0
        self._clear_tree()

    def set_busy(self, busy: bool) -> None:
        self.plan_button.disabled = busy
        self.cancel_button.disabled = not busy
