"""The report's ``README.md``, written from the summary.

It holds the settings, the tables, the statistical tests (named and explained), the figures and a
comparison with the paper's numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from .figures import FIG4, FIG7, FIG8
from .labels import label
from .stats import N_BOOT
from .text import general, p_is, p_value, percent

__all__ = ["readme"]


def readme(s: dict, figures: dict[str, str | None]) -> str:
    """The README's text for summary ``s``; ``figures`` maps each figure's file name to the file drawn, or None."""
    sections = [_intro(s), _settings(s), _headline(s), _by_objects(s), _figures(s, figures), _tests(s), _paper(s)]
    return "\n".join(_spaced(sections)) + "\n"


def _spaced(blocks: Iterable[list[str]]) -> list[str]:
    """The lines of ``blocks``, with a blank line between one block and the next."""
    lines: list[str] = []
    for block in blocks:
        lines += ([""] if lines else []) + block
    return lines


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """A Markdown table, one line a row."""
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def _sec(x: float | None) -> str:
    """A time in seconds to about three significant digits, ``–`` if missing."""
    if x is None or not math.isfinite(x):
        return "–"
    if abs(x) >= 100:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    if abs(x) >= 1:
        return f"{x:.2f}"
    return f"{x:.3g}"


def _num(x: float | None, digits: int = 1) -> str:
    """A number to ``digits`` decimals, ``–`` if missing."""
    if x is None or not math.isfinite(x):
        return "–"
    return f"{x:.{digits}f}"


def _success_cell(g: dict) -> str:
    """A group's success rate with its 95% Wilson interval, in %."""
    lo, hi = g["success_ci"]
    return f"{percent(g['success_rate'])} [{100 * lo:.1f}, {100 * hi:.1f}]" if g["trials"] else "–"


def _time_cell(g: dict) -> str:
    """A group's median plan time of solved trials with its bootstrap interval, s."""
    if not g["successes"]:
        return "– (none solved)"
    lo, hi = g["median_plan_time_ci"]
    return f"{_sec(g['median_plan_time'])} [{_sec(lo)}, {_sec(hi)}]"


def _change_cell(g: dict, key: str = "path_joint") -> str:
    """A group's mean relative change of a shortcut metric, with the number of trials it is over."""
    sc = g["shortcut"][key]
    return f"{percent(sc['mean_relative_change'], signed=True)} (n={sc['n']})" if sc["n"] else "–"


def _pair(r: dict) -> str:
    """A pairwise test's planners, ``A vs B``."""
    return f"{label(r['a'])} vs {label(r['b'])}"


def _intro(s: dict) -> list[str]:
    """The title, where the results came from, and any warnings about them."""
    lines = [f"# Benchmark report: {Path(s['results']).name}", "",
             (f"Results read from `{s['results']}` (`config.json`, `trials.jsonl`). "
              "Every number below is also in `summary.json`.")]
    if s["warnings"]:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in s["warnings"]]
    return lines


def _settings(s: dict) -> list[str]:
    """The settings table: planners, runs, scenes, budgets, seed, machines."""
    st = s["settings"]
    machines = ", ".join(f"{m} ({n} trials)" for m, n in st["machines"].items())
    objects = ", ".join(f"{n}: {c}" for n, c in st["scene_objects"].items())
    return ["## Settings", ""] + _table(["setting", "value"], [
        ["algorithms", ", ".join(f"{label(a)} (`{a}`)" for a in st["algorithms"]) or "–"],
        ["runs per scene", st["runs"]],
        ["scenes", f"{st['scenes']} (movable objects per scene: {objects})" if objects else st["scenes"]],
        ["time budget per trial", f"{st['budget']:g} s"],
        ["shortcut budget per solved trial", f"{general(st['shortcut_budget'])} s"],
        ["seed", st["seed"]], ["created", st["created"]],
        ["machine(s)", machines], ["finished trials read", st["trials"]],
    ])


def _headline(s: dict) -> list[str]:
    """Success, plan time and path change per planner over all its trials."""
    text = (f"Success: solved within the {s['settings']['budget']:g} s budget (a planner error counts as a failure; "
            "errors are also counted separately). Plan time: median over solved trials, with a seeded 95% "
            f"percentile bootstrap interval ({N_BOOT} resamples). Success intervals: 95% Wilson. Path change: mean "
            "over solved, shortcut trials of (after − before) / before of the joint-space path length.")
    table = _table(["planner", "trials", "errors", "solved", "success [95% CI]",
                    "median plan time, s [95% CI]", "mean path change after shortcut"],
                   [[label(a), g["trials"], g["errors"], g["successes"], _success_cell(g), _time_cell(g),
                     _change_cell(g)] for a, g in s["planners"].items()])
    return _spaced([["## Headline"], [text], table])


def _by_objects(s: dict) -> list[str]:
    """The headline's numbers per number of objects, with the object displacement change."""
    rows = [[c, label(a), g["trials"], _success_cell(g), _time_cell(g), _change_cell(g),
             _change_cell(g, "displacement")] for c, per in s["by_objects"].items() for a, g in per.items()]
    table = _table(["objects", "planner", "trials", "success [95% CI]", "median plan time, s [95% CI]",
                    "path change after shortcut", "object displacement change"], rows)
    return _spaced([["## By number of objects"],
                    ["Number of movable objects in the scene, including the goal object."], table])


def _figures(s: dict, figures: dict[str, str | None]) -> list[str]:
    """The figures, embedded by relative path, each with its caption; a note where Fig. 8 was not drawn."""
    fig4 = [f"![Fig. 4 analogue: success rate and plan time]({figures[FIG4]})", "",
            ("**Fig. 4 analogue.** (a) Success rate per planner with 95% Wilson intervals, over all trials and "
             "per number of objects. (b) Plan time of solved trials: median with a 95% bootstrap interval; "
             "groups a planner solved nothing in are marked “none”.")]
    fig7 = [f"![Fig. 7 analogue: expected success against time budget]({figures[FIG7]})", "",
            (f"**Fig. 7 analogue.** Expected success given a time budget t: the fraction of a planner's trials "
             f"solved within t, for t from 0 to {s['settings']['budget']:g} s, with a pointwise 95% Wilson band; "
             "all trials and per number of objects. It ends at the planner's success rate.")]
    if figures.get(FIG8):
        fig8 = [(f"![Fig. 8 analogue: path length and object displacement before and after shortcutting]"
                 f"({figures[FIG8]})"), "",
                ("**Fig. 8 analogue.** Solved trials before and after shortcutting: (a) manipulator path length "
                 "in joint space, (b) total object displacement (boxes: quartiles, whiskers 1.5 IQR, triangles "
                 "means; the mean relative change is printed above each pair), and the mean relative change "
                 "per number of objects (c, d).")]
    else:
        fig8 = ["**Fig. 8 analogue** not drawn: no solved trial has shortcut results."]
    return _spaced([["## Figures"], fig4, fig7, fig8])


def _tests(s: dict) -> list[str]:
    """The statistical tests: why these tests, then between planners (success, plan time) and shortcutting."""
    intro = ("The paper ran a repeated-measures ANOVA with Tukey HSD post-hoc tests. ANOVA assumes roughly "
             "normal, equal-variance residuals; success is binary and plan time is skewed and *censored* at the "
             "budget (an unsolved trial's time is only known to exceed it), so we use paired tests made for "
             "those outcomes instead. Trials are paired by (scene, run) block: the same scene and run index for "
             "each planner, so scene difficulty cancels out. Blocks of one scene are not independent of each "
             "other, so with few scenes the p-values are somewhat optimistic. Significance level α = 0.05; "
             "pairwise p-values are Holm-corrected within each family.")
    bp = s["tests"]["between_planners"]
    if "skipped" in bp:
        between = [[f"**Between-planner tests skipped:** {bp['skipped']}."]]
    else:
        between = [_success_tests(bp["success"]), _time_tests(bp["plan_time"], s["settings"]["budget"])]
    # The trailing blank line leaves two before the next section, as the README has always had.
    return _spaced([["## Statistical tests"], [intro], *between, _shortcut_tests(s["tests"]["shortcut"])]) + [""]


def _omnibus(om: dict | None, name: str, describe: Callable[[dict], str]) -> list[str]:
    """An omnibus test's line: why it was not run, or ``describe(om)``, its result."""
    if om is None:
        return ["With two planners the omnibus test is the single pairwise test below."]
    if om["n"] == 0:
        return [f"{name}: not computed ({om['note']})."]
    return [describe(om)]


def _cochran_result(om: dict) -> str:
    """Cochran's Q's result, with each planner's success rate on the blocks it used."""
    rates = ", ".join(f"{label(a)} {percent(r)}" for a, r in om["rates"].items())
    return (f"Cochran's Q = {om['statistic']:.2f}, df = {om['df']}, n = {om['n']} blocks, "
            f"{p_is(om['p'])} (success on these blocks: {rates}).")


def _friedman_result(om: dict) -> str:
    """The Friedman test's result, with each planner's censored median plan time."""
    medians = ", ".join(f"{label(a)} {_sec(m)} s" for a, m in om["medians"].items())
    return (f"Friedman χ² = {om['statistic']:.2f}, df = {om['df']}, n = {om['n']} blocks, "
            f"{p_is(om['p'])}, Kendall's W = {om['kendall_w']:.2f} (censored medians: {medians}).")


def _success_tests(sc: dict) -> list[str]:
    """Cochran's Q and the pairwise exact McNemar tests of success."""
    text = ("**Cochran's Q** (omnibus: do the planners' success rates differ?) on the blocks that have a "
            "trial of every planner, Q = (k − 1)(k Σ C_j² − N²) / (k N − Σ R_i²) with column sums C_j, "
            "block sums R_i and N successes, against χ² with k − 1 degrees of freedom. Then pairwise "
            "**exact McNemar tests** (a two-sided binomial test on the discordant blocks, where one planner "
            "solved and the other did not) on the blocks both planners have. Effect size: the difference "
            "in success rate on those blocks.")
    table = _table(["pair (A vs B)", "n blocks", "only A solved", "only B solved", "success A − B",
                    "p (exact)", "p (Holm)"],
                   [[_pair(r), r["n"], r["only_a"], r["only_b"],
                     percent(r["difference"], signed=True).replace("%", " pts"), p_value(r["p"]),
                     p_value(r["p_holm"])] for r in sc["pairs"]])
    omnibus = _omnibus(sc["omnibus"], "Cochran's Q", _cochran_result)
    return _spaced([["### Success rate"], [text], omnibus, table])


def _time_tests(tm: dict, budget: float) -> list[str]:
    """The Friedman test and the pairwise Wilcoxon signed-rank tests of plan time, censored at ``budget`` s."""
    text = (f"Unsolved trials are counted at the budget ({budget:g} s), so this compares *time to solve, "
            "censored at the budget*: a planner that fails more often ranks slower even if its solved "
            "trials are quick. **Friedman test** (omnibus) on the blocks with every planner, with Kendall's W "
            "as the effect size: it ranks the planners within each block, and a common censoring point keeps "
            "those ranks right (an unsolved trial is slower than any solved one; two unsolved ones tie). Then "
            "pairwise **Wilcoxon signed-rank tests** on the blocks both planners have (blocks with equal "
            "times, e.g. both unsolved, carry no sign and are dropped). Its signs are right under censoring "
            "but the size of a difference involving an unsolved trial is understated, so read its p-value as "
            "approximate. "
            "Effect sizes: the median paired difference A − B over all blocks and the matched-pairs "
            "rank-biserial correlation r (negative: A faster).")
    table = _table(["pair (A vs B)", "n blocks", "n differing", "W", "median A − B, s", "r", "p", "p (Holm)"],
                   [[_pair(r), r["n"], r["n_nonzero"], _num(r["statistic"]), _sec(r["median_difference"]),
                     _num(r["rank_biserial"], 2), p_value(r["p"]), p_value(r["p_holm"])] for r in tm["pairs"]])
    omnibus = _omnibus(tm["omnibus"], "Friedman", _friedman_result)
    return _spaced([["### Plan time (censored comparison)"], [text], omnibus, table])


def _shortcut_tests(shortcut: dict) -> list[str]:
    """The Wilcoxon signed-rank tests of after vs before shortcutting, per planner and pooled, per metric."""
    text = ("**Wilcoxon signed-rank test**, after vs before shortcutting, on each solved trial that has a "
            "shortcut result: manipulator path length in joint space, and total object displacement. Trials "
            "whose shortcut changed nothing are dropped from the test (n differing). Effect sizes: the median "
            "paired difference after − before, the rank-biserial r (negative: shorter after) and the mean "
            "relative change. Holm correction across the planners of each metric.")
    rows = []
    for metric, name, unit in (("path_joint", "path length (joint)", "rad"),
                               ("displacement", "object displacement", "m")):
        t = shortcut[metric]
        for r in t["per_planner"] + ([t["pooled"]] if t["pooled"] else []):
            rows.append([name, "all planners" if r["planner"] == "all" else label(r["planner"]), r["n"],
                         r["n_nonzero"], _num(r["statistic"]), f"{_num(r['median_difference'], 3)} {unit}",
                         _num(r["rank_biserial"], 2), percent(r["mean_relative_change"], signed=True),
                         p_value(r["p"]), p_value(r.get("p_holm", math.nan)) if r["planner"] != "all" else "–"])
    if rows:
        table = _table(["metric", "planner", "n", "n differing", "W", "median after − before", "r",
                        "mean relative change", "p", "p (Holm)"], rows)
    else:
        table = ["No solved trial has shortcut results, so there is nothing to test."]
    return _spaced([["### Shortcutting"], [text], table])


def _paper(s: dict) -> list[str]:
    """The table comparing our numbers with the paper's."""
    text = "The paper's numbers (King et al., ICRA 2015, Sec. V) are constants here; ours come from this run."
    return _spaced([["## Compare with the paper"], [text],
                    _table(["quantity", "paper", "ours", "note"],
                           [[r["quantity"], r["paper"], r["ours"], r["note"]] for r in s["paper"]])])
