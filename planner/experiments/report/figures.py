"""The report's figures, analogues of the paper's Figs. 4, 7 and 8, drawn from the summary.

matplotlib (the ``experiments`` extra) is imported only by :func:`figure_class`, so importing
this package works without it. Figures are made without pyplot and rendered by Agg: nothing global.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...errors import RearrangementError
from .labels import colors, label
from .load import BenchResults
from .summary import TESTED_METRICS, shortcut_pairs
from .text import general, percent

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["FIG4", "FIG7", "FIG8", "draw_figures", "figure_class"]

FIG4 = "fig4_success_time.png"
FIG7 = "fig7_expected_success.png"
FIG8 = "fig8_shortcut.png"

# Fig. 8's y-axis label of each tested shortcut metric.
_FIG8_NAMES = {"path_joint": "manipulator path length (rad)", "displacement": "object displacement (m)"}


def figure_class() -> type[Figure]:
    """matplotlib's ``Figure`` (on the Agg backend unless pyplot is already open); an error if matplotlib is missing."""
    try:
        import matplotlib
    except ImportError:
        raise RearrangementError("the report needs matplotlib: "
                                 "pip install 'whole-arm-rearrangement[experiments]'") from None
    if "matplotlib.pyplot" not in sys.modules:   # switching an already-open pyplot would close its figures
        matplotlib.use("Agg")
    from matplotlib.figure import Figure  # figures without pyplot: rendered by Agg, nothing global

    return Figure


def draw_figures(s: dict, res: BenchResults, figure: type[Figure], out: Path) -> dict[str, str | None]:
    """Write Figs. 4, 7 and 8 into ``out``; return each figure's file name → the file written, or None.

    Fig. 8 is not drawn when no solved trial has shortcut results; a stale file of it from an
    earlier report is then removed, so that the README cannot embed it.
    """
    _fig4(s, figure, out / FIG4)
    _fig7(s, figure, out / FIG7)
    drew8 = _fig8(s, res, figure, out / FIG8)
    if not drew8 and (out / FIG8).exists():
        (out / FIG8).unlink()
    return {FIG4: FIG4, FIG7: FIG7, FIG8: FIG8 if drew8 else None}


def _group_labels(s: dict) -> list[tuple[str, str]]:
    """The groups of trials the figures show, (key, label): all trials, then each number of objects."""
    counts = s["settings"]["object_counts"]
    return [("all", "all")] + [(str(c), f"{c} object{'s' if c != 1 else ''}") for c in counts]


def _group(s: dict, key: str, alg: str) -> dict | None:
    """The summary's statistics of one planner in one group (see :func:`_group_labels`), or None if it has none."""
    return s["planners"].get(alg) if key == "all" else s["by_objects"].get(key, {}).get(alg)


def _fig4(s: dict, figure: type[Figure], path: Path) -> None:
    """Fig. 4: (a) success rate and (b) median plan time of solved trials, per planner and group, as bars."""
    algs = list(s["planners"])
    color = colors(algs)
    groups = _group_labels(s)
    x = np.arange(len(groups))
    width = 0.8 / len(algs)
    fig = figure(figsize=(max(7.0, 1.0 + 0.45 * len(groups) * len(algs)), 7.0), layout="constrained")
    ax_s, ax_t = fig.subplots(2, 1)
    tallest = 0.0
    for i, a in enumerate(algs):
        off = x - 0.4 + width * (i + 0.5)
        for ax, kind in ((ax_s, "success"), (ax_t, "time")):
            tallest = max(tallest, _fig4_bars(ax, kind, s, groups, a, off, width, color[a]))
    ax_s.set_ylim(0, 105)
    ax_s.set_ylabel("success rate (%)")
    ax_s.set_title(f"(a) success within {s['settings']['budget']:g} s (95% Wilson CI)", fontsize=10, loc="left")
    ax_t.set_ylabel("plan time of solved trials (s)")
    ax_t.set_ylim(0, max(tallest * 1.1, 1e-3))
    ax_t.set_title("(b) plan time of solved trials: median, 95% bootstrap CI", fontsize=10, loc="left")
    for ax in (ax_s, ax_t):
        ax.set_xticks(x, [name for _, name in groups])
        ax.grid(axis="y", alpha=0.3)
        ax.set_axisbelow(True)
        if len(groups) > 1:
            ax.axvline(0.5, color="grey", lw=0.6, ls=":")
    ax_t.set_xlabel("number of movable objects")
    fig.suptitle("Fig. 4 analogue: success rate and plan time per planner", fontsize=11)
    ax_s.legend(ncol=len(algs), fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False,
                borderaxespad=0.2)
    fig.savefig(path, dpi=110)


def _fig4_bars(ax: Axes, kind: str, s: dict, groups: Sequence[tuple[str, str]], alg: str, offsets: np.ndarray,
               width: float, color: str) -> float:
    """Draw one planner's bars of panel (a) (``kind`` "success", %) or (b) ("time", s), one per group at ``offsets``.

    A group the planner solved nothing in is marked "none" in panel (b). Returns the highest
    interval end drawn in panel (b), s (0 for panel (a)).
    """
    xs, ys, lo, hi = [], [], [], []
    tallest = 0.0
    for j, (key, _) in enumerate(groups):
        g = _group(s, key, alg)
        if g is None or not g["trials"]:
            continue
        if kind == "success":
            v, (l, h) = 100 * g["success_rate"], (100 * g["success_ci"][0], 100 * g["success_ci"][1])
        elif g["successes"]:
            v, (l, h) = g["median_plan_time"], g["median_plan_time_ci"]
            tallest = max(tallest, h)
        else:
            ax.text(offsets[j], 0, "none", rotation=90, ha="center", va="bottom", fontsize=7, color=color)
            continue
        xs.append(offsets[j]), ys.append(v), lo.append(max(v - l, 0.0)), hi.append(max(h - v, 0.0))
    ax.bar(xs, ys, width * 0.95, yerr=[lo, hi], capsize=2, color=color, edgecolor="black", lw=0.4,
           error_kw={"lw": 0.8}, label=label(alg))
    return tallest


def _fig7(s: dict, figure: type[Figure], path: Path) -> None:
    """Fig. 7: each planner's expected success against the time budget, one panel per group."""
    algs = list(s["planners"])
    groups = _group_labels(s)
    if len(groups) == 2:     # one object count: the per-count panel would repeat "all"
        groups = groups[:1]
    ncols = min(4, len(groups))
    nrows = math.ceil(len(groups) / ncols)
    fig = figure(figsize=(3.4 * ncols, 2.9 * nrows + 0.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharey=True, squeeze=False)).ravel()
    for panel, (ax, (key, name)) in enumerate(zip(axes, groups, strict=False)):
        _fig7_panel(ax, panel, s, algs, key, name)
    for ax in axes[::ncols]:
        ax.set_ylabel("solved within t (%)", fontsize=8)
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    fig.suptitle("Fig. 7 analogue: expected success given a time budget (pointwise 95% Wilson band)", fontsize=11)
    fig.savefig(path, dpi=110)


def _fig7_panel(ax: Axes, panel: int, s: dict, algs: Sequence[str], key: str, name: str) -> None:
    """Draw one group's curves with their Wilson bands; panel 0 (all trials) is drawn bolder and has the legend."""
    color = colors(algs)
    ns = []
    for a in algs:
        curves = s["expected_success"][a]
        c = curves["all"] if key == "all" else curves["by_objects"].get(key)
        if c is None:
            continue
        ns.append(_group(s, key, a)["trials"])
        t = np.asarray(c["t"])
        ax.step(t, 100 * np.asarray(c["fraction"]), where="post", color=color[a], lw=1.6 if panel else 2.0,
                label=label(a))
        ax.fill_between(t, 100 * np.asarray(c["low"]), 100 * np.asarray(c["high"]), step="post",
                        color=color[a], alpha=0.18 if panel == 0 else 0.12, lw=0)
    ax.set_xlim(0, s["settings"]["budget"])
    ax.set_ylim(0, 100)
    n_text = f"n = {ns[0]} per planner" if len(set(ns)) == 1 else "n = " + "/".join(map(str, ns))
    ax.set_title(f"{'all trials' if key == 'all' else name} ({n_text})", fontsize=9)
    ax.grid(alpha=0.3)
    if panel == 0:
        ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("time budget t (s)", fontsize=8)
    ax.tick_params(labelsize=7)


def _fig8(s: dict, res: BenchResults, figure: type[Figure], path: Path) -> bool:
    """Fig. 8: path length and object displacement before and after shortcutting; False (nothing drawn) if no data."""
    algs = list(s["planners"])
    data = {m: {a: shortcut_pairs(res.trials_of(a), m) for a in algs} for m in TESTED_METRICS}
    if not any(b.size for per in data.values() for b, _ in per.values()):
        return False
    fig = figure(figsize=(max(8.0, 2.2 * len(algs) * 2), 7.0), layout="constrained")
    axes = fig.subplots(2, 2)
    for col, metric in enumerate(TESTED_METRICS):
        _fig8_boxes(axes[0, col], col, s, metric, data[metric])
        _fig8_by_objects(axes[1, col], col, s, metric)
    fig.suptitle(f"Fig. 8 analogue: shortcutting ({general(s['settings']['shortcut_budget'])} s per solved path)",
                 fontsize=11)
    fig.savefig(path, dpi=110)
    return True


def _fig8_boxes(ax: Axes, col: int, s: dict, metric: str, pairs: dict[str, tuple[np.ndarray, np.ndarray]]) -> None:
    """Panel (a) or (b): box plots before (light) and after (dark) per planner, the mean relative change above."""
    algs = list(s["planners"])
    color = colors(algs)
    name = _FIG8_NAMES[metric]
    ticks, tick_labels = [], []
    top = 0.0
    for i, a in enumerate(algs):
        b, af = pairs[a]
        centre = 3 * i + 0.5
        ticks.append(centre)
        if not b.size:
            tick_labels.append(f"{label(a)}\n(none solved)")
            continue
        tick_labels.append(f"{label(a)}\n(n={b.size})")
        bp = ax.boxplot([b, af], positions=[3 * i, 3 * i + 1], widths=0.7, patch_artist=True, showmeans=True,
                        meanprops={"marker": "^", "markerfacecolor": "white", "markeredgecolor": "black",
                                   "markersize": 5},
                        medianprops={"color": "black"}, flierprops={"markersize": 2, "alpha": 0.5})
        for patch, alpha in zip(bp["boxes"], (0.3, 0.9), strict=False):
            patch.set_facecolor(color[a])
            patch.set_alpha(alpha)
        hi = max(float(np.max(b)), float(np.max(af)))
        top = max(top, hi)
        change = s["planners"][a]["shortcut"][metric]["mean_relative_change"]
        ax.text(centre, hi, percent(change, 0, signed=True), ha="center", va="bottom", fontsize=8)
    ax.set_xticks(ticks, tick_labels, fontsize=8)
    ax.set_xlim(-1, 3 * len(algs) - 0.5)
    ax.set_ylim(0, top * 1.12 if top > 0 else 1)
    ax.set_ylabel(name, fontsize=8)
    ax.set_title(f"({'ab'[col]}) {name.split(' (')[0]}: before (light) vs after (dark) shortcutting", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)


def _fig8_by_objects(ax: Axes, col: int, s: dict, metric: str) -> None:
    """Panel (c) or (d): each planner's mean relative change after shortcutting, %, against the number of objects."""
    algs = list(s["planners"])
    color = colors(algs)
    name = _FIG8_NAMES[metric]
    counts = s["settings"]["object_counts"]
    for a in algs:
        xs, ys = [], []
        for c in counts:
            g = s["by_objects"].get(str(c), {}).get(a)
            if g and g["shortcut"][metric]["n"]:
                v = g["shortcut"][metric]["mean_relative_change"]
                if v is not None and math.isfinite(v):
                    xs.append(c), ys.append(100 * v)
        if xs:
            ax.plot(xs, ys, "-o", color=color[a], label=label(a), ms=4)
    ax.axhline(0, color="black", lw=0.7)
    ax.set_xticks(counts)
    ax.set_xlabel("number of movable objects", fontsize=8)
    ax.set_ylabel("mean relative change (%)", fontsize=8)
    ax.set_title(f"({'cd'[col]}) {name.split(' (')[0]}: mean change after shortcutting", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
