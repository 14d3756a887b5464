"""The report's numbers: a checked results folder turned into one JSON-able summary dict.

:func:`summary_of` computes every number the figures, ``summary.json`` and ``README.md`` show:
per-planner success and plan time (overall and per number of objects), the expected-success
curves, the between-planner and shortcut tests, and the rows comparing with the paper.
:func:`planner_summaries` gives a few of them per planner, typed, for a table (``rearrange bench``'s
closing lines, the workbench): the report's own success rate and medians, computed the same way.
"""

from __future__ import annotations

import math
import zlib
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .labels import label
from .load import BenchResults, is_number, listed_algorithms
from .stats import (
    bootstrap_median_ci,
    cochran_q,
    expected_success,
    friedman,
    holm,
    mcnemar_exact,
    wilcoxon_paired,
    wilson_interval,
)
from .text import general, p_is, percent

__all__ = ["PAPER", "SHORTCUT_METRICS", "TESTED_METRICS", "PlannerSummary", "planner_summaries", "shortcut_pairs",
           "summary_of"]

# The paper's numbers (King et al., ICRA 2015, Sec. V), used by the "compare with the paper" table.
PAPER = {
    "budget": 300.0,            # s; a trial succeeds if solved within 300 s
    "shortcut_budget": 15.0,    # s of shortcutting per solved path
    "scenes": 35,
    "runs": 20,
    "pc_rrt_success": 0.75,     # Fig. 7, at 300 s
    "darrt_success": 0.39,      # Fig. 7, at 300 s
    "pc_minus_static_success": 0.17,   # Fig. 4a: "improves success rate by 17%"
    "pc_vs_static_plan_time": -0.09,   # Fig. 4b: "reduces plan time by 9%" (average over successful runs)
    "shortcut_path_change": -0.14,     # Fig. 8a: "14% reduction in manipulator path length"
    "shortcut_displacement_p": 0.285,  # Fig. 8b: no significant change, F(1,1023) = 1.14
}

# Shortcut metric → the trial fields holding it (before, after shortcutting).
SHORTCUT_METRICS = {
    "path_joint": ("path_length_joint", "short_path_length_joint"),
    "path_hand": ("path_length_hand", "short_path_length_hand"),
    "displacement": ("object_displacement", "short_object_displacement"),
}
TESTED_METRICS = ("path_joint", "displacement")     # the shortcut metrics tested and drawn


def summary_of(res: BenchResults) -> dict:
    """Every number the report shows, as a JSON-able dict (NaN as None only when written)."""
    seed = _seed(res.config)
    budget = res.budget
    by_alg = {a: res.trials_of(a) for a in res.algorithms}
    counts = sorted({int(t["objects"]) for t in res.trials})
    planners = {a: _group_stats(a, ts, budget, _rng(seed, f"{a}/all")) for a, ts in by_alg.items()}
    by_objects: dict[str, dict] = {}
    curves = {a: {"all": _curve(ts, budget), "by_objects": {}} for a, ts in by_alg.items()}
    for c in counts:
        by_objects[str(c)] = {}
        for a, ts in by_alg.items():
            sub = [t for t in ts if int(t["objects"]) == c]
            if sub:
                by_objects[str(c)][a] = _group_stats(a, sub, budget, _rng(seed, f"{a}/{c}"))
                curves[a]["by_objects"][str(c)] = _curve(sub, budget)
    summary = {
        "format": "rearrangement-report/1", "results": str(res.folder), "settings": _settings(res, counts),
        "warnings": list(res.warnings), "planners": planners, "by_objects": by_objects,
        "expected_success": curves,
        "tests": {"between_planners": _between_planner_tests(res), "shortcut": _shortcut_tests(res)},
    }
    summary["paper"] = _paper_rows(summary)
    return summary


@dataclass(frozen=True)
class PlannerSummary:
    """One planner's trials in a few numbers (:func:`planner_summaries`); the medians are over its solved trials,
    before shortcutting, and None when none was solved."""

    algorithm: str
    """The planner's name as the records give it (a variant's name for a variant)."""
    trials: int
    solved: int
    success: float
    """The fraction of the trials solved, 0..1."""
    median_plan_time: float | None
    """s."""
    median_path_length: float | None
    """The hand's path length (``path_length_hand``), m."""
    median_object_displacement: float | None
    """The objects' displacement (``object_displacement``), m."""
    solve_times: tuple[float, ...]
    """The solved trials' plan times, s, sorted: the fraction solved within t is (how many are <= t) / ``trials``."""


def planner_summaries(records: list[dict]) -> list[PlannerSummary]:
    """A :class:`PlannerSummary` per planner in ``records`` (trial records as ``trials.jsonl`` holds them), in the
    order the planners first appear. Every record counts (a trial recorded twice counts twice)."""
    by_alg: dict[str, list[dict]] = {}
    for r in records:
        by_alg.setdefault(r["algorithm"], []).append(r)
    return [_summary(a, ts) for a, ts in by_alg.items()]


def _solved_values(trials: list[dict], key: str) -> np.ndarray:
    """``key`` of the solved trials that record it as a number, in their order, as an (n,) array."""
    return np.array([float(t[key]) for t in trials if t["success"] and is_number(t.get(key))], float)


def _median(x: np.ndarray) -> float | None:
    """The median of ``x`` (the mean of the two middle values for an even count); None when empty."""
    return float(np.median(x)) if x.size else None


def _summary(algorithm: str, trials: list[dict]) -> PlannerSummary:
    """The :class:`PlannerSummary` of these trials of ``algorithm`` (success NaN when there are none)."""
    times = _solved_values(trials, "plan_time")
    solved = sum(bool(t["success"]) for t in trials)
    return PlannerSummary(algorithm, len(trials), solved, solved / len(trials) if trials else math.nan,
                          _median(times), _median(_solved_values(trials, "path_length_hand")),
                          _median(_solved_values(trials, "object_displacement")), tuple(sorted(times.tolist())))


def shortcut_pairs(trials: list[dict], metric: str) -> tuple[np.ndarray, np.ndarray]:
    """A :data:`SHORTCUT_METRICS` metric before and after shortcutting: two (n,) arrays, the solved trials with both."""
    before, after = SHORTCUT_METRICS[metric]
    pairs = [(float(t[before]), float(t[after])) for t in trials
             if t["success"] and is_number(t.get(before)) and is_number(t.get(after))]
    arr = np.array(pairs, float).reshape(-1, 2)
    return arr[:, 0], arr[:, 1]


def _seed(config: dict) -> int:
    """config.json's seed if it is a non-negative integer, else 0."""
    s = config.get("seed")
    return int(s) if isinstance(s, int) and not isinstance(s, bool) and s >= 0 else 0


def _rng(seed: int, key: str) -> np.random.Generator:
    """A generator for one group's bootstrap, fixed by the seed and the group's key (``"pc_rrt/3"``)."""
    return np.random.default_rng([seed, zlib.crc32(key.encode())])


def _curve(trials: list[dict], budget: float) -> dict[str, list[float]]:
    """The expected-success curve of these trials (:func:`expected_success`)."""
    return expected_success([t["plan_time"] for t in trials], [t["success"] for t in trials], budget)


def _settings(res: BenchResults, counts: list[int]) -> dict:
    """The benchmark's settings as the report lists them; ``counts`` are the numbers of objects present."""
    cfg = res.config
    scenes = cfg.get("scenes") if isinstance(cfg.get("scenes"), list) else []
    machines = Counter(str(t.get("machine", "unknown")) for t in res.trials)
    return {
        "algorithms": listed_algorithms(cfg),
        "runs": cfg.get("runs"), "budget": res.budget, "shortcut_budget": cfg.get("shortcut_budget"),
        "scenes": len(scenes),
        "scene_objects": {str(s.get("name")): s.get("objects") for s in scenes if isinstance(s, dict)},
        "seed": cfg.get("seed"), "created": cfg.get("created"), "machines": dict(machines),
        "trials": len(res.trials), "object_counts": counts,
    }


def _is_error(t: dict) -> bool:
    """Whether a trial failed because the planner raised (its reason starts with "error")."""
    return not t["success"] and str(t.get("reason", "")).startswith("error")


def _relative_change(b: np.ndarray, a: np.ndarray) -> float:
    """Mean of a / b − 1 over the pairs with b > 0 (NaN if none)."""
    keep = b > 0
    return float(np.mean(a[keep] / b[keep] - 1.0)) if keep.any() else math.nan


def _group_stats(algorithm: str, trials: list[dict], budget: float, rng: np.random.Generator) -> dict:
    """Success, plan time and shortcut means of one group of trials of ``algorithm`` (maybe of one object count)."""
    s = _summary(algorithm, trials)
    solved_times = _solved_values(trials, "plan_time")  # in file order, as the bootstrap has always resampled them
    lo, hi = wilson_interval(s.solved, s.trials)
    med_lo, med_hi = bootstrap_median_ci(solved_times, rng)
    out = {
        "trials": s.trials, "errors": sum(_is_error(t) for t in trials), "successes": s.solved,
        "success_rate": s.success, "success_ci": [lo, hi],
        "median_plan_time": s.median_plan_time if s.median_plan_time is not None else math.nan,
        "median_plan_time_ci": [med_lo, med_hi],
        "mean_plan_time": float(np.mean(solved_times)) if solved_times.size else math.nan,
    }
    shortcut = {}
    for name in SHORTCUT_METRICS:
        b, a = shortcut_pairs(trials, name)
        shortcut[name] = {"n": int(b.size), "mean_before": float(b.mean()) if b.size else math.nan,
                          "mean_after": float(a.mean()) if a.size else math.nan,
                          "mean_relative_change": _relative_change(b, a)}
    out["shortcut"] = shortcut
    return out


def _blocks(trials: list[dict], algorithms: Sequence[str]) -> dict[tuple, dict[str, dict]]:
    """(scene, run) → {algorithm: trial}, only blocks that have every one of ``algorithms``."""
    table: dict[tuple, dict[str, dict]] = {}
    for t in trials:
        if t["algorithm"] in algorithms:
            table.setdefault((t["scene"], t["run"]), {})[t["algorithm"]] = t
    return {key: row for key, row in sorted(table.items()) if all(a in row for a in algorithms)}


def _censored_time(t: dict, budget: float) -> float:
    """A trial's plan time, s, counted as the budget if unsolved (and capped at it if solved)."""
    return min(float(t["plan_time"]), budget) if t["success"] else budget


def _with_holm(rows: list[dict]) -> None:
    """Add each row's Holm-adjusted p-value (``p_holm``) within the family ``rows``."""
    for row, adjusted in zip(rows, holm([r["p"] for r in rows]), strict=False):
        row["p_holm"] = adjusted


def _between_planner_tests(res: BenchResults) -> dict:
    """Paired tests of success and censored plan time between the planners: omnibus (3+ planners) and pairwise."""
    algs = res.algorithms
    out: dict[str, Any] = {"planners": list(algs)}
    if len(algs) < 2:
        out["skipped"] = f"only one planner ({label(algs[0])}) has trials, so there is nothing to compare"
        return out
    success: dict[str, Any] = {"omnibus": None, "pairs": []}
    ptime: dict[str, Any] = {"omnibus": None, "pairs": []}
    if len(algs) >= 3:
        success["omnibus"], ptime["omnibus"] = _omnibus_tests(res)
    for i, a in enumerate(algs):
        for b in algs[i + 1:]:
            pair = _blocks(res.trials, (a, b))
            sa = np.array([row[a]["success"] for row in pair.values()], bool)
            sb = np.array([row[b]["success"] for row in pair.values()], bool)
            success["pairs"].append({"a": a, "b": b, **mcnemar_exact(sa, sb)})
            ta = [_censored_time(row[a], res.budget) for row in pair.values()]
            tb = [_censored_time(row[b], res.budget) for row in pair.values()]
            ptime["pairs"].append({"a": a, "b": b, **wilcoxon_paired(ta, tb)})
    for family in (success, ptime):
        _with_holm(family["pairs"])
    out["success"], out["plan_time"] = success, ptime
    return out


def _omnibus_tests(res: BenchResults) -> tuple[dict, dict]:
    """Cochran's Q on success and Friedman on censored plan time, over the blocks that have every planner."""
    algs = res.algorithms
    full = _blocks(res.trials, algs)
    if not full:
        none = {"test": "none", "n": 0, "note": "no (scene, run) block has all planners"}
        return none, none
    x = np.array([[row[a]["success"] for a in algs] for row in full.values()], float)
    success = {"test": "Cochran's Q", **cochran_q(x), "rates": dict(zip(algs, x.mean(axis=0).tolist(), strict=False))}
    m = np.array([[_censored_time(row[a], res.budget) for a in algs] for row in full.values()], float)
    medians = dict(zip(algs, np.median(m, axis=0).tolist(), strict=True))
    return success, {"test": "Friedman", **friedman(m), "medians": medians}


def _shortcut_tests(res: BenchResults) -> dict:
    """Wilcoxon tests of after vs before shortcutting, per planner (Holm-corrected) and pooled, per metric."""
    out: dict[str, Any] = {}
    for metric in TESTED_METRICS:
        rows = []
        for alg in res.algorithms:
            b, a = shortcut_pairs(res.trials_of(alg), metric)
            if b.size:
                rows.append({"planner": alg, **wilcoxon_paired(a, b), "mean_relative_change": _relative_change(b, a)})
        _with_holm(rows)
        b, a = shortcut_pairs(res.trials, metric)
        pooled = None
        if b.size:
            pooled = {"planner": "all", **wilcoxon_paired(a, b), "mean_relative_change": _relative_change(b, a),
                      "change_of_means": float(a.mean() / b.mean() - 1.0) if b.mean() > 0 else math.nan}
        out[metric] = {"per_planner": rows, "pooled": pooled}
    return out


def _curve_at(curve: dict, t: float) -> float:
    """The expected-success curve's fraction at time t (it is a right-continuous step function)."""
    i = int(np.searchsorted(np.asarray(curve["t"]), t, side="right")) - 1
    return curve["fraction"][max(i, 0)]


def _whole_percent(x: float | None, signed: bool = False) -> str | None:
    """A fraction as a whole percentage (``"75%"``, ``"+17%"`` if signed), or None if missing."""
    if x is None or not math.isfinite(x):
        return None
    return percent(x, 0, signed)


def _paper_rows(s: dict) -> list[dict]:
    """The "compare with the paper" table: quantity, the paper's value, ours and a note, one dict a row."""
    return [*_paper_success_rows(s), *_paper_pc_vs_static_rows(s), *_paper_shortcut_rows(s),
            {"quantity": "Trials per planner", "paper": "700 (35 scenes x 20 runs)",
             "ours": _trials_per_planner(s), "note": ""}]


def _paper_success_rows(s: dict) -> list[dict]:
    """PC-RRT's and DARRT's success within 300 s (read off our curve at the shorter of 300 s and our budget)."""
    budget = s["settings"]["budget"]
    horizon = min(PAPER["budget"], budget)
    if budget > PAPER["budget"]:
        within = f"read off our Fig. 7 curve at 300 s (our budget is {budget:g} s)"
    elif budget < PAPER["budget"]:
        within = f"within our budget of {budget:g} s, shorter than the paper's 300 s"
    else:
        within = "same 300 s budget"
    rows = []
    for alg, key in (("pc_rrt", "pc_rrt_success"), ("darrt", "darrt_success")):
        ours = _whole_percent(_curve_at(s["expected_success"][alg]["all"], horizon)) if alg in s["planners"] else None
        rows.append({"quantity": f"{label(alg)} success within 300 s", "paper": _whole_percent(PAPER[key]),
                     "ours": ours or "not run", "note": within if ours else ""})
    return rows


def _paper_pc_vs_static_rows(s: dict) -> list[dict]:
    """PC-RRT against Static RRT: the difference in success rate and the relative change of mean plan time."""
    budget = s["settings"]["budget"]
    pc, st = s["planners"].get("pc_rrt"), s["planners"].get("static_rrt")
    if pc and st:
        d = f"{100 * (pc['success_rate'] - st['success_rate']):+.1f} points"
        t = pc["mean_plan_time"] / st["mean_plan_time"] - 1 if st["successes"] and pc["successes"] else math.nan
        t_txt = _whole_percent(t, signed=True)
    else:
        d = t_txt = None
    note_b = "" if budget == PAPER["budget"] else f"our budget {budget:g} s, the paper's 300 s"
    return [{"quantity": "PC-RRT vs Static RRT: success rate", "paper": "+17%", "ours": d or "not run",
             "note": "ours in percentage points (the paper does not say points or relative)"
                     + (f"; {note_b}" if note_b and d else "")},
            {"quantity": "PC-RRT vs Static RRT: mean plan time of solved trials", "paper": "-9%",
             "ours": (t_txt or "no solved trials") if pc and st else "not run",
             "note": "relative change of the mean, as in the paper's Fig. 4b"}]


def _paper_shortcut_rows(s: dict) -> list[dict]:
    """Shortcutting: the change of the mean path length, and the displacement change with its test."""
    sc_budget = s["settings"]["shortcut_budget"]
    sc_note = ("same 15 s shortcut budget" if sc_budget == PAPER["shortcut_budget"]
               else f"our shortcut budget is {general(sc_budget)} s, the paper's 15 s")
    pooled = s["tests"]["shortcut"]["path_joint"]["pooled"]
    disp = s["tests"]["shortcut"]["displacement"]["pooled"]
    return [{"quantity": "Shortcutting: mean manipulator path length", "paper": "-14%",
             "ours": ((_whole_percent(pooled["change_of_means"], signed=True) or "n/a") if pooled
                      else "no shortcut results"),
             "note": "relative change of the mean over all solved trials (paper's Fig. 8a); " + sc_note},
            {"quantity": "Shortcutting: object displacement", "paper": "no significant change (p = 0.285)",
             "ours": (f"{_whole_percent(disp['change_of_means'], signed=True)}, Wilcoxon {p_is(disp['p'])}"
                      if disp else "no shortcut results"),
             "note": "paper: repeated-measures ANOVA; ours: Wilcoxon signed-rank"}]


def _trials_per_planner(s: dict) -> str:
    """Trials per planner: runs x scenes from the settings, else the largest group's count."""
    st = s["settings"]
    runs, scenes = st["runs"], st["scenes"]
    if isinstance(runs, int) and scenes:
        return f"{runs * scenes} ({scenes} scenes x {runs} runs)"
    return str(max(g["trials"] for g in s["planners"].values()))
