"""Benchmark report: the paper's Figs. 4, 7 and 8 and its statistics, from a results folder.

>>> from planner.report import make_report
>>> readme = make_report("results/bench", "results/bench/report")     # doctest: +SKIP

``make_report(results_dir, out_dir)`` reads ``results_dir/config.json`` and
``results_dir/trials.jsonl`` (format ``rearrangement-bench/1``, written by the benchmark
runner) and writes into ``out_dir``:

* ``fig4_success_time.png``: success rate (95% Wilson intervals) and plan time of solved trials
  (median, seeded 95% bootstrap interval) per planner, overall and per number of objects;
* ``fig7_expected_success.png``: fraction of trials solved within a time budget t, for t from 0
  to the benchmark's budget, with a pointwise 95% Wilson band; overall and per number of objects;
* ``fig8_shortcut.png``: manipulator path length (joint space) and object displacement of solved
  trials before and after shortcutting, and the mean relative change per number of objects;
* ``summary.json``: every number in the report, machine-readable;
* ``README.md``: settings, tables, the statistical tests (named and explained), the figures and a
  comparison with the paper's numbers. Its path is returned.

Statistics use numpy and scipy only. Matplotlib (the ``docs`` extra) is imported inside
:func:`make_report`, so ``import planner.report`` works without it.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
import zlib
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import RearrangementError

__all__ = [
    "FORMAT",
    "PAPER",
    "BenchResults",
    "bootstrap_median_ci",
    "cochran_q",
    "expected_success",
    "holm",
    "load_results",
    "make_report",
    "mcnemar_exact",
    "wilcoxon_paired",
    "wilson_interval",
]

FORMAT = "rearrangement-bench/1"
Z95 = 1.959963984540054
ALPHA = 0.05
N_BOOT = 2000

_SPARE_COLORS = ["#d62728", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"]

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

REQUIRED = {"scene": str, "objects": int, "algorithm": str, "run": int, "success": bool, "plan_time": (int, float)}

FIG4 = "fig4_success_time.png"
FIG7 = "fig7_expected_success.png"
FIG8 = "fig8_shortcut.png"


# --------------------------------------------------------------------------------------------
# Loading


@dataclass
class BenchResults:
    """A results folder, read and checked: the config, the finished trials and what was odd."""

    folder: Path
    config: dict
    trials: list[dict]
    algorithms: list[str]          # planners with trials, in config order, then any others
    budget: float                  # the time horizon of Figs. 7 and of the censored comparison
    warnings: list[str] = field(default_factory=list)


def _registered(algorithm: str):
    """The registry's entry for a planner, or None (results may name a planner this install lacks)."""
    from . import api  # noqa: F401  (registers the built-in planners)
    from .registry import planners

    return next((p for p in planners() if p.name == algorithm), None)


def label(algorithm: str) -> str:
    """The planner's label for people (the registry's), or its name if it is not registered."""
    info = _registered(algorithm)
    return info.label if info is not None else algorithm


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def load_results(results_dir: str | Path) -> BenchResults:
    """Read ``config.json`` and ``trials.jsonl``; raise :class:`RearrangementError` (one line) if unusable.

    A last line of ``trials.jsonl`` that is not valid JSON (an interrupted run) is skipped with a
    warning; an invalid line elsewhere is an error. A trial repeated for the same (algorithm,
    scene, run) keeps its last record, with a warning.
    """
    folder = Path(results_dir)
    if not folder.is_dir():
        raise RearrangementError(f"{folder}: no such folder of benchmark results")
    cfg_path = folder / "config.json"
    if not cfg_path.is_file():
        raise RearrangementError(f"{folder}: no config.json, so not a benchmark results folder")
    try:
        config = json.loads(cfg_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise RearrangementError(f"{cfg_path}: cannot be read ({e})") from None
    except json.JSONDecodeError as e:
        raise RearrangementError(f"{cfg_path}: not valid JSON ({e.msg} at line {e.lineno})") from None
    if not isinstance(config, dict):
        raise RearrangementError(f"{cfg_path}: expected a JSON object, got {type(config).__name__}")
    if config.get("format") != FORMAT:
        raise RearrangementError(f"{cfg_path}: format: expected {FORMAT!r}, got {config.get('format')!r}")

    trials_path = folder / "trials.jsonl"
    if not trials_path.is_file():
        raise RearrangementError(f"{folder}: no trials.jsonl, so no trials have finished")
    try:
        lines = trials_path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as e:
        raise RearrangementError(f"{trials_path}: cannot be read ({e})") from None
    numbered = [(i + 1, line) for i, line in enumerate(lines) if line.strip()]
    notes: list[str] = []
    records: list[dict] = []
    for pos, (lineno, line) in enumerate(numbered):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as e:
            if pos == len(numbered) - 1:
                notes.append(f"trials.jsonl line {lineno} is not valid JSON (an interrupted run?) and was skipped")
                continue
            raise RearrangementError(f"{trials_path}: line {lineno}: not valid JSON ({e.msg})") from None
        if not isinstance(rec, dict):
            raise RearrangementError(f"{trials_path}: line {lineno}: expected a JSON object, got {type(rec).__name__}")
        for key, kind in REQUIRED.items():
            if key not in rec:
                raise RearrangementError(f"{trials_path}: line {lineno}: {key}: missing")
            value = rec[key]
            ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
            if ok and kind == (int, float):
                ok = math.isfinite(value)
            if not ok:
                raise RearrangementError(f"{trials_path}: line {lineno}: {key}: expected {_kind_name(kind)}, "
                                         f"got {value!r}")
        records.append(rec)
    if not records:
        raise RearrangementError(f"{folder}: no finished trials in trials.jsonl")

    by_key: dict[tuple, dict] = {}
    for rec in records:
        by_key[(rec["algorithm"], rec["scene"], rec["run"])] = rec
    if len(by_key) < len(records):
        notes.append(f"{len(records) - len(by_key)} trial(s) repeated for the same (planner, scene, run); "
                     "the last record of each was kept")
    trials = list(by_key.values())

    listed = [a for a in config.get("algorithms", []) if isinstance(a, str)]
    present = {t["algorithm"] for t in trials}
    algorithms = [a for a in listed if a in present]
    extra = [a for a in dict.fromkeys(t["algorithm"] for t in trials) if a not in listed]
    algorithms += extra
    for a in listed:
        if a not in present:
            notes.append(f"{label(a)} is listed in config.json but has no finished trials")
    if extra:
        notes.append("not listed in config.json but found in trials.jsonl: " + ", ".join(label(a) for a in extra))

    trial_budgets = sorted({float(t["budget"]) for t in trials if _is_number(t.get("budget"))})
    if _is_number(config.get("budget")) and config["budget"] > 0:
        budget = float(config["budget"])
    elif trial_budgets:
        budget = trial_budgets[-1]
        notes.append(f"config.json has no usable budget; using the trials' largest, {budget:g} s")
    else:
        budget = max(float(t["plan_time"]) for t in trials)
        notes.append(f"no budget in config.json or the trials; using the longest plan time, {budget:g} s")
    if any(abs(b - budget) > 1e-9 for b in trial_budgets):
        notes.append("some trials ran with a budget other than config.json's "
                     f"({', '.join(f'{b:g}' for b in trial_budgets)} s); all are read against {budget:g} s")

    runs, scenes = config.get("runs"), config.get("scenes")
    if isinstance(runs, int) and isinstance(scenes, list) and listed:
        expected = runs * len(scenes) * len(listed)
        if len(trials) < expected:
            notes.append(f"incomplete: {len(trials)} of {expected} trials ({len(listed)} planners x "
                         f"{len(scenes)} scenes x {runs} runs) have finished")
    return BenchResults(folder, config, trials, algorithms, budget, notes)


def _kind_name(kind: Any) -> str:
    if kind == (int, float):
        return "a number"
    return {str: "a string", int: "an integer", bool: "true or false"}[kind]


# --------------------------------------------------------------------------------------------
# Statistics (numpy and scipy only)


def wilson_interval(k: Any, n: Any, z: float = Z95) -> tuple[Any, Any]:
    """95% Wilson score interval of a proportion k/n (arrays allowed); NaN where n is 0."""
    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        d = 1.0 + z * z / n
        centre = (p + z * z / (2 * n)) / d
        half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
        lo, hi = np.clip(centre - half, 0.0, 1.0), np.clip(centre + half, 0.0, 1.0)
        lo, hi = np.where(k <= 0, 0.0, lo), np.where(k >= n, 1.0, hi)     # exact ends, no rounding residue
    lo, hi = np.where(n > 0, lo, np.nan), np.where(n > 0, hi, np.nan)
    if lo.ndim == 0:
        return float(lo), float(hi)
    return lo, hi


def bootstrap_median_ci(x: Sequence[float], rng: np.random.Generator, n_boot: int = N_BOOT) -> tuple[float, float]:
    """Percentile bootstrap 95% interval of the median of ``x`` (NaN, NaN when empty)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return math.nan, math.nan
    medians = np.empty(n_boot)
    chunk = max(1, 2_000_000 // x.size)
    for start in range(0, n_boot, chunk):
        stop = min(n_boot, start + chunk)
        idx = rng.integers(0, x.size, size=(stop - start, x.size))
        medians[start:stop] = np.median(x[idx], axis=1)
    lo, hi = np.percentile(medians, [2.5, 97.5])
    return float(lo), float(hi)


def expected_success(plan_times: Sequence[float], successes: Sequence[bool], budget: float) -> dict[str, list[float]]:
    """Fraction of trials solved within t, for t in [0, budget], as an exact step function.

    Returns ``t`` (0, every solved trial's time, ``budget``), ``fraction`` (right-continuous: the
    fraction with plan time <= t), and the pointwise 95% Wilson band ``low``, ``high``. A solved
    trial's time is clipped to the budget (it finished within it; a few ms over is bookkeeping).
    """
    t_all = np.asarray(plan_times, dtype=float)
    ok = np.asarray(successes, dtype=bool)
    n = t_all.size
    solved = np.sort(np.clip(t_all[ok], 0.0, budget))
    t = np.unique(np.concatenate([[0.0], solved, [budget]]))
    k = np.searchsorted(solved, t, side="right")
    lo, hi = wilson_interval(k, np.full(k.shape, n))
    frac = k / n if n else np.full(k.shape, np.nan)
    return {"t": t.tolist(), "fraction": np.asarray(frac, float).tolist(),
            "low": np.asarray(lo, float).tolist(), "high": np.asarray(hi, float).tolist()}


def holm(p: Sequence[float]) -> list[float]:
    """Holm step-down adjusted p-values, in the input order."""
    p = np.asarray(p, dtype=float)
    m = p.size
    order = np.argsort(p)
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted.tolist()


def cochran_q(x: np.ndarray) -> dict[str, float]:
    """Cochran's Q test of k paired binary outcomes; ``x`` is (blocks, k) of 0/1."""
    from scipy import stats

    x = np.asarray(x, dtype=float)
    b, k = x.shape
    col, row, total = x.sum(axis=0), x.sum(axis=1), x.sum()
    denominator = k * total - (row ** 2).sum()
    if denominator == 0:    # every block has the same outcome for all planners: no evidence of a difference
        return {"n": b, "df": k - 1, "statistic": 0.0, "p": 1.0}
    q = (k - 1) * (k * (col ** 2).sum() - total ** 2) / denominator
    return {"n": b, "df": k - 1, "statistic": float(q), "p": float(stats.chi2.sf(q, k - 1))}


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> dict[str, float]:
    """Exact McNemar test: a two-sided binomial test on the discordant pairs."""
    from scipy import stats

    a, b = np.asarray(a, bool), np.asarray(b, bool)
    only_a, only_b = int((a & ~b).sum()), int((~a & b).sum())
    p = 1.0 if only_a + only_b == 0 else float(stats.binomtest(only_a, only_a + only_b, 0.5).pvalue)
    n = int(a.size)
    return {"n": n, "only_a": only_a, "only_b": only_b, "p": p,
            "rate_a": float(a.mean()) if n else math.nan, "rate_b": float(b.mean()) if n else math.nan,
            "difference": (only_a - only_b) / n if n else math.nan}


def wilcoxon_paired(x: Sequence[float], y: Sequence[float]) -> dict[str, float]:
    """Wilcoxon signed-rank test of x − y (zero differences dropped), with effect sizes.

    Returns n (pairs), n_nonzero, W (the smaller signed-rank sum, scipy's statistic), p, the
    median paired difference over all pairs, and the matched-pairs rank-biserial correlation
    r = (W+ − W−) / (W+ + W−) (positive: x tends to be larger).
    """
    from scipy import stats

    d = np.asarray(x, float) - np.asarray(y, float)
    nz = d[d != 0]
    out = {"n": int(d.size), "n_nonzero": int(nz.size), "statistic": math.nan, "p": 1.0,
           "median_difference": float(np.median(d)) if d.size else math.nan, "rank_biserial": math.nan}
    if nz.size == 0:
        return out
    ranks = stats.rankdata(np.abs(nz))
    w_plus, w_minus = ranks[nz > 0].sum(), ranks[nz < 0].sum()
    out["rank_biserial"] = float((w_plus - w_minus) / (w_plus + w_minus))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.wilcoxon(nz)
    out["statistic"], out["p"] = float(res.statistic), float(res.pvalue)
    if not math.isfinite(out["p"]):
        out["p"] = 1.0
    return out


def friedman(m: np.ndarray) -> dict[str, float]:
    """Friedman test on (blocks, k) values, with Kendall's W = chi² / (n (k − 1))."""
    from scipy import stats

    m = np.asarray(m, float)
    n, k = m.shape
    if n < 2 or np.all(m == m[:, :1]):
        return {"n": n, "df": k - 1, "statistic": 0.0, "p": 1.0, "kendall_w": 0.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.friedmanchisquare(*m.T)
    stat = float(res.statistic)
    return {"n": n, "df": k - 1, "statistic": stat, "p": float(res.pvalue), "kendall_w": stat / (n * (k - 1))}


# --------------------------------------------------------------------------------------------
# Summaries


def _seed(config: dict) -> int:
    s = config.get("seed")
    return int(s) if isinstance(s, int) and not isinstance(s, bool) and s >= 0 else 0


def _rng(seed: int, key: str) -> np.random.Generator:
    return np.random.default_rng([seed, zlib.crc32(key.encode())])


def _nan_to_none(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _nan_to_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_nan_to_none(v) for v in x]
    return x


def _is_error(t: dict) -> bool:
    return not t["success"] and str(t.get("reason", "")).startswith("error")


def _shortcut_pairs(trials: list[dict], before: str, after: str) -> tuple[np.ndarray, np.ndarray]:
    pairs = [(float(t[before]), float(t[after])) for t in trials
             if t["success"] and _is_number(t.get(before)) and _is_number(t.get(after))]
    arr = np.array(pairs, float).reshape(-1, 2)
    return arr[:, 0], arr[:, 1]


def _relative_change(b: np.ndarray, a: np.ndarray) -> float:
    keep = b > 0
    return float(np.mean(a[keep] / b[keep] - 1.0)) if keep.any() else math.nan


def _group_stats(trials: list[dict], budget: float, rng: np.random.Generator) -> dict:
    n = len(trials)
    solved_times = np.array([float(t["plan_time"]) for t in trials if t["success"]])
    k = int(solved_times.size)
    lo, hi = wilson_interval(k, n)
    med_lo, med_hi = bootstrap_median_ci(solved_times, rng)
    out = {
        "trials": n, "errors": sum(_is_error(t) for t in trials), "successes": k,
        "success_rate": k / n if n else math.nan, "success_ci": [lo, hi],
        "median_plan_time": float(np.median(solved_times)) if k else math.nan,
        "median_plan_time_ci": [med_lo, med_hi],
        "mean_plan_time": float(np.mean(solved_times)) if k else math.nan,
    }
    shortcut = {}
    for name, before, after in (("path_joint", "path_length_joint", "short_path_length_joint"),
                                ("path_hand", "path_length_hand", "short_path_length_hand"),
                                ("displacement", "object_displacement", "short_object_displacement")):
        b, a = _shortcut_pairs(trials, before, after)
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
    return min(float(t["plan_time"]), budget) if t["success"] else budget


def _between_planner_tests(res: BenchResults) -> dict:
    algs = res.algorithms
    out: dict[str, Any] = {"planners": list(algs)}
    if len(algs) < 2:
        out["skipped"] = f"only one planner ({label(algs[0])}) has trials, so there is nothing to compare"
        return out
    budget = res.budget
    full = _blocks(res.trials, algs)
    success: dict[str, Any] = {"omnibus": None, "pairs": []}
    ptime: dict[str, Any] = {"omnibus": None, "pairs": []}
    if len(algs) >= 3:
        if full:
            x = np.array([[row[a]["success"] for a in algs] for row in full.values()], float)
            success["omnibus"] = {"test": "Cochran's Q", **cochran_q(x),
                                  "rates": dict(zip(algs, x.mean(axis=0).tolist(), strict=False))}
            m = np.array([[_censored_time(row[a], budget) for a in algs] for row in full.values()], float)
            medians = dict(zip(algs, np.median(m, axis=0).tolist(), strict=True))
            ptime["omnibus"] = {"test": "Friedman", **friedman(m), "medians": medians}
        else:
            success["omnibus"] = ptime["omnibus"] = {"test": "none", "n": 0,
                                                    "note": "no (scene, run) block has all planners"}
    for i, a in enumerate(algs):
        for b in algs[i + 1:]:
            pair = _blocks(res.trials, (a, b))
            sa = np.array([row[a]["success"] for row in pair.values()], bool)
            sb = np.array([row[b]["success"] for row in pair.values()], bool)
            success["pairs"].append({"a": a, "b": b, **mcnemar_exact(sa, sb)})
            ta = [_censored_time(row[a], budget) for row in pair.values()]
            tb = [_censored_time(row[b], budget) for row in pair.values()]
            ptime["pairs"].append({"a": a, "b": b, **wilcoxon_paired(ta, tb)})
    for family in (success, ptime):
        adjusted = holm([p["p"] for p in family["pairs"]])
        for p, adj in zip(family["pairs"], adjusted, strict=False):
            p["p_holm"] = adj
    out["success"], out["plan_time"] = success, ptime
    return out


def _shortcut_tests(res: BenchResults) -> dict:
    out: dict[str, Any] = {}
    for metric, before, after in (("path_joint", "path_length_joint", "short_path_length_joint"),
                                  ("displacement", "object_displacement", "short_object_displacement")):
        rows = []
        for alg in res.algorithms:
            b, a = _shortcut_pairs([t for t in res.trials if t["algorithm"] == alg], before, after)
            if b.size:
                rows.append({"planner": alg, **wilcoxon_paired(a, b), "mean_relative_change": _relative_change(b, a)})
        adjusted = holm([r["p"] for r in rows]) if rows else []
        for r, adj in zip(rows, adjusted, strict=False):
            r["p_holm"] = adj
        b, a = _shortcut_pairs(res.trials, before, after)
        pooled = None
        if b.size:
            pooled = {"planner": "all", **wilcoxon_paired(a, b), "mean_relative_change": _relative_change(b, a),
                      "change_of_means": float(a.mean() / b.mean() - 1.0) if b.mean() > 0 else math.nan}
        out[metric] = {"per_planner": rows, "pooled": pooled}
    return out


def summarise(res: BenchResults) -> dict:
    """Every number the report shows, as a JSON-able dict (NaN as None only when written)."""
    seed = _seed(res.config)
    budget = res.budget
    by_alg = {a: [t for t in res.trials if t["algorithm"] == a] for a in res.algorithms}
    counts = sorted({int(t["objects"]) for t in res.trials})
    planners = {a: _group_stats(ts, budget, _rng(seed, f"{a}/all")) for a, ts in by_alg.items()}
    by_objects: dict[str, dict] = {}
    curves: dict[str, dict] = {}
    for a, ts in by_alg.items():
        curves[a] = {"all": expected_success([t["plan_time"] for t in ts], [t["success"] for t in ts], budget),
                     "by_objects": {}}
    for c in counts:
        by_objects[str(c)] = {}
        for a, ts in by_alg.items():
            sub = [t for t in ts if int(t["objects"]) == c]
            if sub:
                by_objects[str(c)][a] = _group_stats(sub, budget, _rng(seed, f"{a}/{c}"))
                curves[a]["by_objects"][str(c)] = expected_success([t["plan_time"] for t in sub],
                                                                   [t["success"] for t in sub], budget)
    machines = Counter(str(t.get("machine", "unknown")) for t in res.trials)
    cfg = res.config
    scenes = cfg.get("scenes") if isinstance(cfg.get("scenes"), list) else []
    settings = {
        "algorithms": [a for a in cfg.get("algorithms", []) if isinstance(a, str)],
        "runs": cfg.get("runs"), "budget": budget, "shortcut_budget": cfg.get("shortcut_budget"),
        "scenes": len(scenes),
        "scene_objects": {str(s.get("name")): s.get("objects") for s in scenes if isinstance(s, dict)},
        "seed": cfg.get("seed"), "created": cfg.get("created"), "machines": dict(machines),
        "trials": len(res.trials), "object_counts": counts,
    }
    summary = {
        "format": "rearrangement-report/1", "results": str(res.folder), "settings": settings,
        "warnings": list(res.warnings), "planners": planners, "by_objects": by_objects,
        "expected_success": curves,
        "tests": {"between_planners": _between_planner_tests(res), "shortcut": _shortcut_tests(res)},
    }
    summary["paper"] = _paper_rows(summary)
    return summary


def _curve_at(curve: dict, t: float) -> float:
    i = int(np.searchsorted(np.asarray(curve["t"]), t, side="right")) - 1
    return curve["fraction"][max(i, 0)]


def _paper_rows(s: dict) -> list[dict]:
    budget = s["settings"]["budget"]
    planners = s["planners"]
    horizon = min(PAPER["budget"], budget)
    if budget > PAPER["budget"]:
        within = f"read off our Fig. 7 curve at 300 s (our budget is {budget:g} s)"
    elif budget < PAPER["budget"]:
        within = f"within our budget of {budget:g} s, shorter than the paper's 300 s"
    else:
        within = "same 300 s budget"
    rows = []

    def pct(x: float | None, signed: bool = False) -> str | None:
        if x is None or not math.isfinite(x):
            return None
        return f"{100 * x:+.0f}%" if signed else f"{100 * x:.0f}%"

    for alg, key in (("pc_rrt", "pc_rrt_success"), ("darrt", "darrt_success")):
        ours = pct(_curve_at(s["expected_success"][alg]["all"], horizon)) if alg in planners else None
        rows.append({"quantity": f"{label(alg)} success within 300 s", "paper": pct(PAPER[key]),
                     "ours": ours or "not run", "note": within if ours else ""})
    pc, st = planners.get("pc_rrt"), planners.get("static_rrt")
    if pc and st:
        d = f"{100 * (pc['success_rate'] - st['success_rate']):+.1f} points"
        t = pc["mean_plan_time"] / st["mean_plan_time"] - 1 if st["successes"] and pc["successes"] else math.nan
        t_txt = pct(t, signed=True)
    else:
        d = t_txt = None
    note_b = "" if budget == PAPER["budget"] else f"our budget {budget:g} s, the paper's 300 s"
    rows.append({"quantity": "PC-RRT vs Static RRT: success rate", "paper": "+17%", "ours": d or "not run",
                 "note": "ours in percentage points (the paper does not say points or relative)"
                         + (f"; {note_b}" if note_b and d else "")})
    rows.append({"quantity": "PC-RRT vs Static RRT: mean plan time of solved trials", "paper": "-9%",
                 "ours": (t_txt or "no solved trials") if pc and st else "not run",
                 "note": "relative change of the mean, as in the paper's Fig. 4b"})
    sc_budget = s["settings"]["shortcut_budget"]
    sc_note = ("same 15 s shortcut budget" if sc_budget == PAPER["shortcut_budget"]
               else f"our shortcut budget is {_g(sc_budget)} s, the paper's 15 s")
    pooled = s["tests"]["shortcut"]["path_joint"]["pooled"]
    rows.append({"quantity": "Shortcutting: mean manipulator path length", "paper": "-14%",
                 "ours": (pct(pooled["change_of_means"], signed=True) or "n/a") if pooled else "no shortcut results",
                 "note": "relative change of the mean over all solved trials (paper's Fig. 8a); " + sc_note})
    disp = s["tests"]["shortcut"]["displacement"]["pooled"]
    rows.append({"quantity": "Shortcutting: object displacement", "paper": "no significant change (p = 0.285)",
                 "ours": (f"{pct(disp['change_of_means'], signed=True)}, Wilcoxon {_p_is(disp['p'])}"
                          if disp else "no shortcut results"),
                 "note": "paper: repeated-measures ANOVA; ours: Wilcoxon signed-rank"})
    rows.append({"quantity": "Trials per planner", "paper": "700 (35 scenes x 20 runs)",
                 "ours": _trials_per_planner(s), "note": ""})
    return rows


# --------------------------------------------------------------------------------------------
# Formatting


def _p(p: float) -> str:
    if p is None or not math.isfinite(p):
        return "–"
    return "< 0.0001" if p < 1e-4 else f"{p:.4f}"


def _p_is(p: float) -> str:
    """``p = 0.0123`` or ``p < 0.0001``."""
    text = _p(p)
    return f"p {text}" if text.startswith("<") else f"p = {text}"


def _sec(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    if abs(x) >= 100:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    if abs(x) >= 1:
        return f"{x:.2f}"
    return f"{x:.3g}"


def _pct(x: float | None, digits: int = 1, signed: bool = False) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    return f"{100 * x:{'+' if signed else ''}.{digits}f}%"


def _success_cell(g: dict) -> str:
    lo, hi = g["success_ci"]
    return f"{_pct(g['success_rate'])} [{100 * lo:.1f}, {100 * hi:.1f}]" if g["trials"] else "–"


def _time_cell(g: dict) -> str:
    if not g["successes"]:
        return "– (none solved)"
    lo, hi = g["median_plan_time_ci"]
    return f"{_sec(g['median_plan_time'])} [{_sec(lo)}, {_sec(hi)}]"


def _change_cell(g: dict, key: str = "path_joint") -> str:
    sc = g["shortcut"][key]
    return f"{_pct(sc['mean_relative_change'], signed=True)} (n={sc['n']})" if sc["n"] else "–"


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def _markdown(s: dict, figures: dict[str, str | None]) -> str:
    st = s["settings"]
    planners = s["planners"]
    budget = st["budget"]
    L: list[str] = [f"# Benchmark report: {Path(s['results']).name}", "",
                    (f"Results read from `{s['results']}` (`config.json`, `trials.jsonl`). "
                    "Every number below is also in `summary.json`."), ""]
    if s["warnings"]:
        L += ["## Warnings", ""] + [f"- {w}" for w in s["warnings"]] + [""]

    machines = ", ".join(f"{m} ({n} trials)" for m, n in st["machines"].items())
    objects = ", ".join(f"{n}: {c}" for n, c in st["scene_objects"].items())
    L += ["## Settings", ""]
    L += _table(["setting", "value"], [
        ["algorithms", ", ".join(f"{label(a)} (`{a}`)" for a in st["algorithms"]) or "–"],
        ["runs per scene", st["runs"]],
        ["scenes", f"{st['scenes']} (movable objects per scene: {objects})" if objects else st["scenes"]],
        ["time budget per trial", f"{budget:g} s"],
        ["shortcut budget per solved trial", f"{_g(st['shortcut_budget'])} s"],
        ["seed", st["seed"]], ["created", st["created"]],
        ["machine(s)", machines], ["finished trials read", st["trials"]],
    ])
    L += ["", "## Headline", "",
          (f"Success: solved within the {budget:g} s budget (a planner error counts as a failure; errors are "
          "also counted separately). Plan time: median over solved trials, with a seeded 95% percentile "
          f"bootstrap interval ({N_BOOT} resamples). Success intervals: 95% Wilson. Path change: mean over "
          "solved, shortcut trials of (after − before) / before of the joint-space path length."), ""]
    L += _table(["planner", "trials", "errors", "solved", "success [95% CI]",
                 "median plan time, s [95% CI]", "mean path change after shortcut"],
                [[label(a), g["trials"], g["errors"], g["successes"], _success_cell(g), _time_cell(g),
                  _change_cell(g)] for a, g in planners.items()])

    L += ["", "## By number of objects", "",
          "Number of movable objects in the scene, including the goal object.", ""]
    rows = []
    for c, per in s["by_objects"].items():
        for a, g in per.items():
            rows.append([c, label(a), g["trials"], _success_cell(g), _time_cell(g), _change_cell(g),
                         _change_cell(g, "displacement")])
    L += _table(["objects", "planner", "trials", "success [95% CI]", "median plan time, s [95% CI]",
                 "path change after shortcut", "object displacement change"], rows)

    L += ["", "## Figures", ""]
    L += [f"![Fig. 4 analogue: success rate and plan time]({figures[FIG4]})", "",
          ("**Fig. 4 analogue.** (a) Success rate per planner with 95% Wilson intervals, over all trials and "
          "per number of objects. (b) Plan time of solved trials: median with a 95% bootstrap interval; "
          "groups a planner solved nothing in are marked “none”."), ""]
    L += [f"![Fig. 7 analogue: expected success against time budget]({figures[FIG7]})", "",
          (f"**Fig. 7 analogue.** Expected success given a time budget t: the fraction of a planner's trials "
          f"solved within t, for t from 0 to {budget:g} s, with a pointwise 95% Wilson band; all trials and "
          "per number of objects. It ends at the planner's success rate."), ""]
    if figures.get(FIG8):
        L += [(f"![Fig. 8 analogue: path length and object displacement before and after shortcutting]"
              f"({figures[FIG8]})"), "",
              ("**Fig. 8 analogue.** Solved trials before and after shortcutting: (a) manipulator path length "
              "in joint space, (b) total object displacement (boxes: quartiles, whiskers 1.5 IQR, triangles "
              "means; the mean relative change is printed above each pair), and the mean relative change "
              "per number of objects (c, d)."), ""]
    else:
        L += ["**Fig. 8 analogue** not drawn: no solved trial has shortcut results.", ""]

    L += _tests_markdown(s)

    L += ["", "## Compare with the paper", "",
          "The paper's numbers (King et al., ICRA 2015, Sec. V) are constants here; ours come from this run.", ""]
    L += _table(["quantity", "paper", "ours", "note"],
                [[r["quantity"], r["paper"], r["ours"], r["note"]] for r in s["paper"]])
    return "\n".join(L) + "\n"


def _tests_markdown(s: dict) -> list[str]:
    tests = s["tests"]
    budget = s["settings"]["budget"]
    L = ["## Statistical tests", "",
         ("The paper ran a repeated-measures ANOVA with Tukey HSD post-hoc tests. ANOVA assumes roughly "
         "normal, equal-variance residuals; success is binary and plan time is skewed and *censored* at the "
         "budget (an unsolved trial's time is only known to exceed it), so we use paired tests made for "
         "those outcomes instead. Trials are paired by (scene, run) block: the same scene and run index for "
         "each planner, so scene difficulty cancels out. Blocks of one scene are not independent of each "
         "other, so with few scenes the p-values are somewhat optimistic. Significance level α = 0.05; "
         "pairwise p-values are Holm-corrected within each family."), ""]
    bp = tests["between_planners"]
    if "skipped" in bp:
        L += [f"**Between-planner tests skipped:** {bp['skipped']}.", ""]
    else:
        sc, tm = bp["success"], bp["plan_time"]
        L += ["### Success rate", "",
              ("**Cochran's Q** (omnibus: do the planners' success rates differ?) on the blocks that have a "
              "trial of every planner, Q = (k − 1)(k Σ C_j² − N²) / (k N − Σ R_i²) with column sums C_j, "
              "block sums R_i and N successes, against χ² with k − 1 degrees of freedom. Then pairwise "
              "**exact McNemar tests** (a two-sided binomial test on the discordant blocks, where one planner "
              "solved and the other did not) on the blocks both planners have. Effect size: the difference "
              "in success rate on those blocks."), ""]
        om = sc["omnibus"]
        if om is None:
            L += ["With two planners the omnibus test is the single pairwise test below.", ""]
        elif om["n"] == 0:
            L += [f"Cochran's Q: not computed ({om['note']}).", ""]
        else:
            rates = ", ".join(f"{label(a)} {_pct(r)}" for a, r in om["rates"].items())
            L += [(f"Cochran's Q = {om['statistic']:.2f}, df = {om['df']}, n = {om['n']} blocks, "
                  f"{_p_is(om['p'])} (success on these blocks: {rates})."), ""]
        L += _table(["pair (A vs B)", "n blocks", "only A solved", "only B solved", "success A − B",
                     "p (exact)", "p (Holm)"],
                    [[f"{label(r['a'])} vs {label(r['b'])}", r["n"], r["only_a"], r["only_b"],
                      _pct(r["difference"], signed=True).replace("%", " pts"), _p(r["p"]), _p(r["p_holm"])]
                     for r in sc["pairs"]])
        L += ["", "### Plan time (censored comparison)", "",
              (f"Unsolved trials are counted at the budget ({budget:g} s), so this compares *time to solve, "
              "censored at the budget*: a planner that fails more often ranks slower even if its solved "
              "trials are quick. **Friedman test** (omnibus) on the blocks with every planner, with Kendall's W "
              "as the effect size: it ranks the planners within each block, and a common censoring point keeps "
              "those ranks right (an unsolved trial is slower than any solved one; two unsolved ones tie). Then "
              "pairwise **Wilcoxon signed-rank tests** on the blocks both planners have (blocks with equal "
              "times, e.g. both unsolved, carry no sign and are dropped). Its signs are right under censoring "
              "but the size of a difference involving an unsolved trial is understated, so read its p-value as "
              "approximate. "
              "Effect sizes: the median paired difference A − B over all blocks and the matched-pairs "
              "rank-biserial correlation r (negative: A faster)."), ""]
        om = tm["omnibus"]
        if om is None:
            L += ["With two planners the omnibus test is the single pairwise test below.", ""]
        elif om["n"] == 0:
            L += [f"Friedman: not computed ({om['note']}).", ""]
        else:
            medians = ", ".join(f"{label(a)} {_sec(m)} s" for a, m in om["medians"].items())
            L += [(f"Friedman χ² = {om['statistic']:.2f}, df = {om['df']}, n = {om['n']} blocks, "
                  f"{_p_is(om['p'])}, Kendall's W = {om['kendall_w']:.2f} (censored medians: {medians})."), ""]
        L += _table(["pair (A vs B)", "n blocks", "n differing", "W", "median A − B, s", "r", "p", "p (Holm)"],
                    [[f"{label(r['a'])} vs {label(r['b'])}", r["n"], r["n_nonzero"], _num(r["statistic"]),
                      _sec(r["median_difference"]), _num(r["rank_biserial"], 2), _p(r["p"]), _p(r["p_holm"])]
                     for r in tm["pairs"]])
        L += [""]

    L += ["### Shortcutting", "",
          ("**Wilcoxon signed-rank test**, after vs before shortcutting, on each solved trial that has a "
          "shortcut result: manipulator path length in joint space, and total object displacement. Trials "
          "whose shortcut changed nothing are dropped from the test (n differing). Effect sizes: the median "
          "paired difference after − before, the rank-biserial r (negative: shorter after) and the mean "
          "relative change. Holm correction across the planners of each metric."), ""]
    rows = []
    for metric, name, unit in (("path_joint", "path length (joint)", "rad"),
                               ("displacement", "object displacement", "m")):
        t = tests["shortcut"][metric]
        for r in t["per_planner"] + ([t["pooled"]] if t["pooled"] else []):
            rows.append([name, "all planners" if r["planner"] == "all" else label(r["planner"]), r["n"],
                         r["n_nonzero"], _num(r["statistic"]), f"{_num(r['median_difference'], 3)} {unit}",
                         _num(r["rank_biserial"], 2), _pct(r["mean_relative_change"], signed=True), _p(r["p"]),
                         _p(r.get("p_holm", math.nan)) if r["planner"] != "all" else "–"])
    if rows:
        L += _table(["metric", "planner", "n", "n differing", "W", "median after − before", "r",
                     "mean relative change", "p", "p (Holm)"], rows)
    else:
        L += ["No solved trial has shortcut results, so there is nothing to test."]
    return L + [""]


def _g(x: Any) -> str:
    return f"{x:g}" if _is_number(x) else str(x)


def _trials_per_planner(s: dict) -> str:
    st = s["settings"]
    runs, scenes = st["runs"], st["scenes"]
    if isinstance(runs, int) and scenes:
        return f"{runs * scenes} ({scenes} scenes x {runs} runs)"
    return str(max(g["trials"] for g in s["planners"].values()))


def _num(x: float | None, digits: int = 1) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    return f"{x:.{digits}f}"


# --------------------------------------------------------------------------------------------
# Figures


def _colors(algorithms: Sequence[str]) -> dict[str, str]:
    spare = iter(_SPARE_COLORS * 3)
    return {a: (info.color if (info := _registered(a)) is not None else next(spare)) for a in algorithms}


def _group_labels(s: dict) -> list[tuple[str, str]]:
    counts = s["settings"]["object_counts"]
    return [("all", "all")] + [(str(c), f"{c} object{'s' if c != 1 else ''}") for c in counts]


def _group(s: dict, key: str, alg: str) -> dict | None:
    return s["planners"].get(alg) if key == "all" else s["by_objects"].get(key, {}).get(alg)


def _fig4(s: dict, Figure: Any, path: Path) -> None:
    algs = list(s["planners"])
    colors = _colors(algs)
    groups = _group_labels(s)
    x = np.arange(len(groups))
    width = 0.8 / len(algs)
    fig = Figure(figsize=(max(7.0, 1.0 + 0.45 * len(groups) * len(algs)), 7.0), layout="constrained")
    ax_s, ax_t = fig.subplots(2, 1)
    tallest = 0.0
    for i, a in enumerate(algs):
        off = x - 0.4 + width * (i + 0.5)
        for ax, kind in ((ax_s, "success"), (ax_t, "time")):
            xs, ys, lo, hi = [], [], [], []
            for j, (key, _) in enumerate(groups):
                g = _group(s, key, a)
                if g is None or not g["trials"]:
                    continue
                if kind == "success":
                    v, (l, h) = 100 * g["success_rate"], (100 * g["success_ci"][0], 100 * g["success_ci"][1])
                elif g["successes"]:
                    v, (l, h) = g["median_plan_time"], g["median_plan_time_ci"]
                else:
                    ax.text(off[j], 0, "none", rotation=90, ha="center", va="bottom", fontsize=7, color=colors[a])
                    continue
                xs.append(off[j]), ys.append(v), lo.append(max(v - l, 0.0)), hi.append(max(h - v, 0.0))
                tallest = max(tallest, h) if kind == "time" else tallest
            ax.bar(xs, ys, width * 0.95, yerr=[lo, hi], capsize=2, color=colors[a], edgecolor="black", lw=0.4,
                   error_kw={"lw": 0.8}, label=label(a))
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


def _fig7(s: dict, Figure: Any, path: Path) -> None:
    algs = list(s["planners"])
    colors = _colors(algs)
    groups = _group_labels(s)
    if len(groups) == 2:     # one object count: the per-count panel would repeat "all"
        groups = groups[:1]
    ncols = min(4, len(groups))
    nrows = math.ceil(len(groups) / ncols)
    fig = Figure(figsize=(3.4 * ncols, 2.9 * nrows + 0.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharey=True, squeeze=False)).ravel()
    budget = s["settings"]["budget"]
    for panel, (ax, (key, name)) in enumerate(zip(axes, groups, strict=False)):
        ns = []
        for a in algs:
            curves = s["expected_success"][a]
            c = curves["all"] if key == "all" else curves["by_objects"].get(key)
            if c is None:
                continue
            ns.append(_group(s, key, a)["trials"])
            t = np.asarray(c["t"])
            ax.step(t, 100 * np.asarray(c["fraction"]), where="post", color=colors[a], lw=1.6 if panel else 2.0,
                    label=label(a))
            ax.fill_between(t, 100 * np.asarray(c["low"]), 100 * np.asarray(c["high"]), step="post",
                            color=colors[a], alpha=0.18 if panel == 0 else 0.12, lw=0)
        ax.set_xlim(0, budget)
        ax.set_ylim(0, 100)
        n_text = f"n = {ns[0]} per planner" if len(set(ns)) == 1 else "n = " + "/".join(map(str, ns))
        ax.set_title(f"{'all trials' if key == 'all' else name} ({n_text})", fontsize=9)
        ax.grid(alpha=0.3)
        if panel == 0:
            ax.legend(fontsize=7, loc="upper left")
        ax.set_xlabel("time budget t (s)", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[::ncols]:
        ax.set_ylabel("solved within t (%)", fontsize=8)
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    fig.suptitle("Fig. 7 analogue: expected success given a time budget (pointwise 95% Wilson band)", fontsize=11)
    fig.savefig(path, dpi=110)


def _fig8(s: dict, res: BenchResults, Figure: Any, path: Path) -> bool:
    algs = list(s["planners"])
    colors = _colors(algs)
    metrics = (("path_joint", "path_length_joint", "short_path_length_joint", "manipulator path length (rad)"),
               ("displacement", "object_displacement", "short_object_displacement", "object displacement (m)"))
    data = {m[0]: {a: _shortcut_pairs([t for t in res.trials if t["algorithm"] == a], m[1], m[2]) for a in algs}
            for m in metrics}
    if not any(b.size for per in data.values() for b, _ in per.values()):
        return False
    fig = Figure(figsize=(max(8.0, 2.2 * len(algs) * 2), 7.0), layout="constrained")
    axes = fig.subplots(2, 2)
    counts = s["settings"]["object_counts"]
    for col, (metric, _, _, name) in enumerate(metrics):
        ax = axes[0, col]
        ticks, tick_labels = [], []
        top = 0.0
        for i, a in enumerate(algs):
            b, af = data[metric][a]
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
                patch.set_facecolor(colors[a])
                patch.set_alpha(alpha)
            hi = max(float(np.max(b)), float(np.max(af)))
            top = max(top, hi)
            change = s["planners"][a]["shortcut"][metric]["mean_relative_change"]
            ax.text(centre, hi, _pct(change, 0, signed=True), ha="center", va="bottom", fontsize=8)
        ax.set_xticks(ticks, tick_labels, fontsize=8)
        ax.set_xlim(-1, 3 * len(algs) - 0.5)
        ax.set_ylim(0, top * 1.12 if top > 0 else 1)
        ax.set_ylabel(name, fontsize=8)
        ax.set_title(f"({'ab'[col]}) {name.split(' (')[0]}: before (light) vs after (dark) shortcutting", fontsize=9)
        ax.grid(axis="y", alpha=0.3)
        ax.set_axisbelow(True)

        ax = axes[1, col]
        for a in algs:
            xs, ys = [], []
            for c in counts:
                g = s["by_objects"].get(str(c), {}).get(a)
                if g and g["shortcut"][metric]["n"]:
                    v = g["shortcut"][metric]["mean_relative_change"]
                    if v is not None and math.isfinite(v):
                        xs.append(c), ys.append(100 * v)
            if xs:
                ax.plot(xs, ys, "-o", color=colors[a], label=label(a), ms=4)
        ax.axhline(0, color="black", lw=0.7)
        ax.set_xticks(counts)
        ax.set_xlabel("number of movable objects", fontsize=8)
        ax.set_ylabel("mean relative change (%)", fontsize=8)
        ax.set_title(f"({'cd'[col]}) {name.split(' (')[0]}: mean change after shortcutting", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"Fig. 8 analogue: shortcutting ({_g(s['settings']['shortcut_budget'])} s per solved path)",
                 fontsize=11)
    fig.savefig(path, dpi=110)
    return True


# --------------------------------------------------------------------------------------------
# Entry point


def make_report(results_dir: str | Path, out_dir: str | Path) -> Path:
    """Write the figures, ``summary.json`` and ``README.md`` for a results folder into ``out_dir``.

    Returns the path of ``out_dir/README.md``. Raises :class:`RearrangementError` with a one-line
    message if the folder has no config.json, no finished trials, or malformed records, or if
    matplotlib is not installed.
    """
    res = load_results(results_dir)
    try:
        import matplotlib
    except ImportError:
        raise RearrangementError("the report needs matplotlib: pip install 'whole-arm-rearrangement[experiments]'") from None
    if "matplotlib.pyplot" not in sys.modules:   # switching an already-open pyplot would close its figures
        matplotlib.use("Agg")
    from matplotlib.figure import Figure  # figures without pyplot: rendered by Agg, nothing global

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RearrangementError(f"{out}: cannot create the report folder ({e.strerror})") from None
    summary = summarise(res)
    _fig4(summary, Figure, out / FIG4)
    _fig7(summary, Figure, out / FIG7)
    drew8 = _fig8(summary, res, Figure, out / FIG8)
    if not drew8 and (out / FIG8).exists():
        (out / FIG8).unlink()      # a stale figure from an earlier report must not be embedded
    figures = {FIG4: FIG4, FIG7: FIG7, FIG8: FIG8 if drew8 else None}
    summary["figures"] = [f for f in figures.values() if f]
    (out / "summary.json").write_text(json.dumps(_nan_to_none(summary), indent=1, allow_nan=False) + "\n",
                                      encoding="utf-8")
    readme = out / "README.md"
    readme.write_text(_markdown(summary, figures), encoding="utf-8")
    return readme
