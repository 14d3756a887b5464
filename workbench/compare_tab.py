"""The Compare tab: a benchmark of the edited scene in one click.

It runs N seeds of each chosen planner on the scene, in the background, with the experiment code of
``rearrange bench`` (:func:`planner.experiments.bench.run_bench`): each run on one core, under the paper's
experiment settings, seeds paired across planners. While it runs, a table and a plot fill in: per planner the
share solved, the median plan time, hand path length and object displacement of the solved runs
(:func:`planner.experiments.report.planner_summaries`), and the fraction solved by each time. Any finished
run opens in the Player. The results folder is a temporary one until *Save results folder* copies it into the
plans folder, where ``rearrange report`` makes the full report of it.

A comparison takes at most :func:`compare_budget` seconds of search (its runs' budgets, as many at once as it
has cores); *Cancel* ends it within a second, keeping the runs that finished.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from planner import DEFAULT_PLANNER, load_plan, planners, scene_to_dict
from planner.experiments.report import planner_summaries
from planner.planning.settings import default_workers
from planner.experiments.report.labels import colors, label

from .editor import EditError, scene_key
from .plan_tab import seconds
from .state import JobKind
from .worker import Report

if TYPE_CHECKING:
    from .app import Workbench

__all__ = ["DEFAULT_COMPARED", "CompareTab", "compare_budget", "summary_table"]

DEFAULT_COMPARED = (DEFAULT_PLANNER, "pc_rrt", "static_rrt")
"""The planners a comparison runs unless the user chooses others (those of them that are registered)."""
NO_RUN = "(no run yet)"


def compare_budget(trials: int, parallel: int, budget: float, shortcut_budget: float) -> float:
    """The most seconds of search ``trials`` runs take on ``parallel`` cores, each run at most ``budget`` s of
    planning and ``shortcut_budget`` s of shortcutting."""
    return math.ceil(trials / max(1, parallel)) * (budget + shortcut_budget)


def _cell(value: float | None, scale: float = 1.0, unit: str = "") -> str:
    return "–" if value is None else f"{value * scale:.2f}{unit}"


def _in_order(records: list[dict], order: list[str] | None) -> list:
    """The records' planner summaries, in ``order`` (the planners as chosen) where given."""
    summaries = planner_summaries(records)
    return summaries if order is None else sorted(summaries, key=lambda s: order.index(s.algorithm))


def summary_table(records: list[dict], order: list[str] | None = None) -> str:
    """The comparison so far as a Markdown table, one row per planner (in ``order`` where given; medians over the
    solved runs)."""
    rows = ["| planner | solved | median time | hand path | objects moved |", "|---|---|---|---|---|"]
    for s in _in_order(records, order):
        rows.append(f"| {label(s.algorithm)} | {s.solved}/{s.trials} ({s.success:.0%}) | "
                    f"{_cell(s.median_plan_time, unit=' s')} | {_cell(s.median_path_length, unit=' m')} | "
                    f"{_cell(s.median_object_displacement, unit=' m')} |")
    return "\n".join(rows)


def _run_label(record: dict) -> str:
    verdict = f"solved in {record['plan_time']:.1f} s" if record.get("success") else "not solved"
    return f"{label(record['algorithm'])} · run {record['run']} (seed {record['seed']}): {verdict}"


class CompareTab:
    """Controls of the Compare tab, the comparison's results so far and its results folder."""

    def __init__(self, app: Workbench) -> None:
        self.app = app
        ui, gui = app.ui, app.server.gui
        gui.add_markdown("Runs each chosen planner on this scene with several seeds, as `rearrange bench` does "
                         "(one core per run, the paper's experiment settings).")
        infos = [info for info in planners() if info.available()]
        with gui.add_folder("Planners"):
            self.chosen = {info.name: gui.add_checkbox(info.label, info.name in DEFAULT_COMPARED) for info in infos}
        self.runs = gui.add_number("Seeds per planner", 5, min=1, max=100, step=1)
        self.budget = gui.add_number("Budget per run (s)", 20.0, min=1.0, max=3600.0, step=1.0,
                                     hint="seconds of search of each run")
        self.shortcut_budget = gui.add_number("Shortcut per run (s)", 0.0, min=0.0, max=600.0, step=1.0,
                                              hint="seconds of shortcutting each solution (0: none)")
        self.seed = gui.add_number("Base seed", 0, min=0, max=2**31 - 1, step=1,
                                   hint="run r of every planner gets the same seed, derived from this one")
        cores = default_workers()
        self.workers = gui.add_number("Cores", cores, min=1, max=max(os.cpu_count() or 1, cores, 64), step=1,
                                      hint="runs at once, one core each")
        self.compare_button = gui.add_button("Compare", color="green")
        ui.on_click(self.compare_button, lambda client: self.compare())
        self.cancel_button = gui.add_button("Cancel comparison", disabled=True)
        ui.on_click(self.cancel_button, lambda client: self.cancel())
        self.progress_bar = gui.add_progress_bar(0.0, animated=False)
        self.status = gui.add_markdown("")
        self.table = gui.add_markdown("")
        self.plot = gui.add_uplot((np.zeros(2), np.zeros(2)), ({"label": "time (s)"}, {"label": "solved"}),
                                  title="fraction solved by time", aspect=1.6, visible=False)
        self.run_choice = gui.add_dropdown("Run", (NO_RUN,), disabled=True)
        self.open_button = gui.add_button("Open run in Player", disabled=True)
        ui.on_click(self.open_button, lambda client: self.open_run())
        self.save_button = gui.add_button("Save results folder", disabled=True,
                                          hint="copy the comparison's results into the plans folder, for "
                                               "rearrange report")
        ui.on_click(self.save_button, lambda client: self.save())
        self.records: list[dict] = []
        self._runs: dict[str, dict] = {}
        self._order: list[str] = []          # the planners of the last comparison, as chosen
        self._folder: tempfile.TemporaryDirectory | None = None
        self._key: str | None = None       # the compared scene, as scene_key gives it
        self._total = 0
        self._started = 0.0
        self.bound = 0.0           # the last comparison's budgets, s (compare_budget)

    @property
    def results(self) -> Path | None:
        """The results folder of the last comparison (``rearrange bench``'s layout; None before the first)."""
        return None if self._folder is None else Path(self._folder.name) / "results"

    def algorithms(self) -> list[str]:
        """The planners ticked, in registry order."""
        return [name for name, box in self.chosen.items() if box.value]

    # ------------------------------------------------------------------ running
    def compare(self) -> None:
        """Press **Compare**: run the comparison in the background, or say why not."""
        app = self.app
        if app.state.busy:
            self.status.content = f"A {app.state.job_kind.label} is already running: cancel it first."  # type: ignore[union-attr]
            return
        algorithms = self.algorithms()
        if not algorithms:
            self.status.content = "**Not compared** — tick at least one planner."
            return
        validity = app.editor.check()
        if not validity.ok:
            self.status.content = f"**Not compared** — invalid start: {validity.reason}"
            return
        runs, budget = int(self.runs.value), float(self.budget.value)
        shortcut, workers = float(self.shortcut_budget.value), max(1, int(self.workers.value))
        if not (budget >= 1.0 and shortcut >= 0 and runs >= 1):
            self.status.content = "**Not compared** — needs at least 1 seed and a budget of at least 1 s per run."
            return
        self._drop_folder()
        self._folder = tempfile.TemporaryDirectory(prefix="compare-")
        scene = app.editor.current()
        self._key = scene_key(scene)
        self.records, self._runs, self._order = [], {}, algorithms
        self._total = runs * len(algorithms)
        self.bound = compare_budget(self._total, workers, budget, shortcut)
        payload = {"scene": scene_to_dict(scene, app.editor.base_dir), "base_dir": str(app.editor.base_dir),
                   "algorithms": algorithms, "runs": runs, "budget": budget, "shortcut_budget": shortcut,
                   "seed": int(self.seed.value), "workers": workers, "out": self._folder.name}
        self._started = time.monotonic()
        self._show()
        app.start_job(JobKind.COMPARE, payload, self._on_message)
        self.status.content = (f"Comparing {', '.join(label(a) for a in algorithms)}: {self._total} runs, at most "
                               f"{seconds(self.bound)} of search on {workers} core{'s' if workers > 1 else ''}…")

    def cancel(self) -> None:
        """Press **Cancel comparison**: end the runs that run; the finished ones stay."""
        job = self.app.state.job
        if self.app.state.busy and job is not None and self.app.state.job_kind is JobKind.COMPARE:
            job.cancel()
            self.status.content = "Cancelling…"

    def _on_message(self, report: Report, value: Any) -> None:
        if report is Report.PROGRESS:
            self.records.append(value)
            self._show()
            elapsed = time.monotonic() - self._started
            self.status.content = (f"{len(self.records)} of {self._total} runs done · {seconds(elapsed)} elapsed "
                                   f"(at most {seconds(self.bound)} of search)")
            return
        elapsed = time.monotonic() - self._started
        if report is Report.DONE:
            cancelled = value["cancelled"]
            self.status.content = (f"**{'Cancelled' if cancelled else 'Compared'}**: {len(self.records)} of "
                                   f"{self._total} runs in {seconds(elapsed)}. Open any run in the Player, or save "
                                   "the results folder for `rearrange report`.")
        elif report is Report.REFUSED:
            self.status.content = f"**Not compared** — {value}"
        else:
            self.status.content = f"**Not compared** — the comparison's process failed: {str(value).strip().splitlines()[-1]}"
        self.progress_bar.value = 100.0 * len(self.records) / max(self._total, 1)
        self.save_button.disabled = not self.records

    def _show(self) -> None:
        """The table, the plot and the run list of the records so far."""
        self.progress_bar.value = 100.0 * len(self.records) / max(self._total, 1)
        self.table.content = summary_table(self.records, self._order) if self.records else ""
        saved = sorted((r for r in self.records if r.get("plan_file")),
                       key=lambda r: (self._order.index(r["algorithm"]) if r["algorithm"] in self._order else -1, r["run"]))
        self._runs = {_run_label(r): r for r in saved}
        names = tuple(self._runs) or (NO_RUN,)
        self.run_choice.options = names
        if self.run_choice.value not in names:
            self.run_choice.value = names[0]
        self.run_choice.disabled = self.open_button.disabled = not self._runs
        self._plot()

    def _plot(self) -> None:
        summaries = _in_order(self.records, self._order)
        if not summaries:
            self.plot.visible = False
            return
        budget = float(self.budget.value)
        t = np.linspace(0.0, budget, 101)
        series: list[dict] = [{"label": "time (s)"}]
        data = [t]
        palette = colors([s.algorithm for s in summaries])
        for s in summaries:
            solved = np.asarray(s.solve_times, dtype=float)
            data.append(np.array([(solved <= x).sum() / s.trials for x in t]))
            series.append({"label": label(s.algorithm), "stroke": palette[s.algorithm], "width": 2})
        self.plot.data = tuple(data)
        self.plot.series = tuple(series)
        self.plot.scales = {"x": {"time": False, "range": [0.0, budget]}, "y": {"range": [0.0, 1.0]}}
        self.plot.visible = True

    # ------------------------------------------------------------------ what the results give
    def open_run(self) -> None:
        """Press **Open run in Player**: play the chosen run's plan (the compared scene must be the edited one)."""
        record = self._runs.get(self.run_choice.value)
        if record is None or self.results is None:
            raise EditError("no finished run to open")
        if scene_key(self.app.editor.current()) != self._key:
            raise EditError("the scene was edited after this comparison: compare again, or undo the edits")
        plan = load_plan(self.results / record["plan_file"])
        self.app.show_plans([plan])
        self.status.content = f"In the Player: {self.run_choice.value}."

    def save(self) -> Path:
        """Press **Save results folder**: copy it into the plans folder; say where, and the report command."""
        if self.results is None or not self.records:
            raise EditError("there are no comparison results to save yet")
        stamp = time.strftime("%Y%m%d-%H%M%S")
        target = self.app.workspace.plans / f"compare-{self.app.editor.name}-{stamp}"
        shutil.copytree(self.results, target)
        self.status.content = (f"Saved to `{target}`. The full report: `rearrange report {target} "
                               f"--out {target}/report`")
        return target

    def _drop_folder(self) -> None:
        if self._folder is not None:
            self._folder.cleanup()
            self._folder = None

    def close(self) -> None:
        """Remove the temporary results folder."""
        self._drop_folder()

    def set_busy(self, busy: bool) -> None:
        self.compare_button.disabled = busy
        compare_runs = self.app.state.job_kind is JobKind.COMPARE
        self.cancel_button.disabled = not (busy and compare_runs)
        self.save_button.disabled = busy or not self.records
