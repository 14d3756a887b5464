"""Benchmark report: the paper's Figs. 4, 7 and 8 and its statistics, from a results folder.

>>> from planner.experiments.report import make_report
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

``planner_summaries(records)`` gives, per planner, the trials, the fraction solved and the medians of
the solved trials' plan time (s), hand path length and object displacement (m), as :class:`PlannerSummary`
values for a table, computed as the report computes them.

Statistics use numpy and scipy only. Matplotlib (the ``experiments`` or ``docs`` extra) is imported
only when :func:`make_report` draws the figures, so ``import planner.experiments.report`` works without it.

The modules, by concern: :mod:`.load` (reading and checking a results folder), :mod:`.stats`
(the statistical tests), :mod:`.summary` (every number of the report), :mod:`.figures`,
:mod:`.markdown` (the README), :mod:`.make` (:func:`make_report`); :mod:`.labels` and :mod:`.text`
hold the planner labels and colours and the number formats they share.
"""

from .load import FORMAT, BenchResults, load_results
from .make import make_report
from .stats import (
    bootstrap_median_ci,
    cochran_q,
    expected_success,
    holm,
    mcnemar_exact,
    wilcoxon_paired,
    wilson_interval,
)
from .summary import PAPER, PlannerSummary, planner_summaries

__all__ = [
    "FORMAT",
    "PAPER",
    "BenchResults",
    "PlannerSummary",
    "bootstrap_median_ci",
    "cochran_q",
    "expected_success",
    "holm",
    "load_results",
    "make_report",
    "mcnemar_exact",
    "planner_summaries",
    "wilcoxon_paired",
    "wilson_interval",
]
