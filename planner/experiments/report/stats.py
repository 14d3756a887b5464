"""The report's statistics: proportions, bootstrap intervals and paired tests (numpy and scipy only).

scipy is imported inside the tests that need it, so importing this module costs numpy only.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "N_BOOT",
    "bootstrap_median_ci",
    "cochran_q",
    "expected_success",
    "friedman",
    "holm",
    "mcnemar_exact",
    "wilcoxon_paired",
    "wilson_interval",
]

Z95 = 1.959963984540054     # the standard normal's 97.5% quantile
N_BOOT = 2000               # bootstrap resamples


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
