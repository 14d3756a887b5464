"""`planner.experiments.report.make_report`: figures and a Markdown summary from synthetic benchmark results."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from planner.errors import RearrangementError
from planner.experiments.report import (
    cochran_q,
    expected_success,
    holm,
    make_report,
    mcnemar_exact,
    wilson_interval,
)

ALGS = ["pc_rrt", "static_rrt", "darrt"]
NAMES = {"pc_rrt": "PC-RRT", "static_rrt": "Static RRT", "darrt": "DARRT"}
SCENES = [("low", 1), ("mid", 3), ("high", 5)]
BUDGET = 30.0
PNG = b"\x89PNG\r\n\x1a\n"


def _trial(rng, scene, objects, alg, run, success, reason="solved"):
    row = {"trial": f"{scene}/{alg}/{run}", "scene": scene, "objects": objects, "algorithm": alg, "run": run,
           "seed": 1000 + run, "budget": BUDGET, "success": success, "reason": reason,
           "plan_time": float(rng.uniform(0.5, 25.0)) if success else BUDGET,
           "iterations": int(rng.integers(10, 1000)), "tree_size": int(rng.integers(10, 1000)),
           "propagations": int(rng.integers(10, 3000)), "path_length_joint": None, "path_length_hand": None,
           "object_displacement": None, "short_path_length_joint": None, "short_path_length_hand": None,
           "short_object_displacement": None, "shortcut_time": None, "machine": "test-box",
           "finished": "2025-01-01T00:00:00"}
    if reason.startswith("error"):
        row["plan_time"] = 0.01
    if success:
        pj, ph, od = rng.uniform(5, 20), rng.uniform(0.5, 3), rng.uniform(0.1, 1.0)
        row.update(path_length_joint=pj, path_length_hand=ph, object_displacement=od,
                   short_path_length_joint=pj * rng.uniform(0.6, 1.0), short_path_length_hand=ph * rng.uniform(0.6, 1),
                   short_object_displacement=od * rng.uniform(0.9, 1.1), shortcut_time=5.0)
    return row


def write_results(folder: Path, algorithms=ALGS, p_success=None, runs=2, truncate=True, seed=7) -> list[dict]:
    """Write config.json and trials.jsonl (3 scenes x runs x algorithms); return the complete trials."""
    rng = np.random.default_rng(seed)
    p_success = p_success or {"pc_rrt": 0.8, "static_rrt": 0.5, "darrt": 0.3}
    folder.mkdir(parents=True, exist_ok=True)
    config = {"format": "rearrangement-bench/1", "algorithms": list(algorithms), "runs": runs, "budget": BUDGET,
              "shortcut_budget": 5.0, "scenes": [{"name": n, "file": f"{n}.yaml", "objects": k} for n, k in SCENES],
              "seed": 3, "created": "2025-01-01T00:00:00"}
    (folder / "config.json").write_text(json.dumps(config))
    trials = []
    for name, objects in SCENES:
        for run in range(runs):
            for alg in algorithms:
                trials.append(_trial(rng, name, objects, alg, run, bool(rng.random() < p_success.get(alg, 0.5))))
    if len(algorithms) > 1:   # one planner error, a failure
        trials[1] = _trial(rng, trials[1]["scene"], trials[1]["objects"], trials[1]["algorithm"], trials[1]["run"],
                           False, reason="error: bad start state")
    text = "".join(json.dumps(t) + "\n" for t in trials)
    if truncate:
        extra = json.dumps(_trial(rng, "low", 1, algorithms[0], runs, True))
        text += extra[: len(extra) // 2]
    (folder / "trials.jsonl").write_text(text)
    return trials


def _headline(readme: str) -> dict[str, list[str]]:
    section = readme.split("## Headline", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ")]
    header = [c.strip() for c in rows[0].strip("|").split("|")]
    return {cells[0]: dict(zip(header, cells, strict=False)) for cells in
            ([c.strip() for c in r.strip("|").split("|")] for r in rows[1:])}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench")
    trials = write_results(root / "results")
    readme = make_report(root / "results", root / "report")
    return trials, readme


def test_report_writes_figures_and_summary(report):
    _, readme = report
    assert readme.name == "README.md" and readme.is_file()
    folder = readme.parent
    for name in ("fig4_success_time.png", "fig7_expected_success.png", "fig8_shortcut.png"):
        data = (folder / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 5000, name
        assert f"]({name})" in readme.read_text()    # embedded by relative path
    text = readme.read_text()
    for name in NAMES.values():
        assert name in text
    for test in ("Cochran's Q", "McNemar", "Holm", "Friedman", "Wilcoxon signed-rank", "censored"):
        assert test in text, test
    assert "not valid JSON" in text      # the truncated last line is reported
    assert "test-box" in text            # the machine
    assert "Compare with the paper" in text and "75%" in text and "39%" in text
    assert "our budget is 30 s" in text or "our budget of 30 s" in text


def test_success_rates_in_summary_match_the_data(report):
    trials, readme = report
    table = _headline(readme.read_text())
    summary = json.loads((readme.parent / "summary.json").read_text())
    for alg in ALGS:
        mine = [t for t in trials if t["algorithm"] == alg]
        k, n = sum(t["success"] for t in mine), len(mine)
        row = table[NAMES[alg]]
        assert row["trials"] == str(n)
        assert row["solved"] == str(k)
        assert row["success [95% CI]"].startswith(f"{100 * k / n:.1f}%")
        assert summary["planners"][alg]["success_rate"] == pytest.approx(k / n)
        lo, hi = summary["planners"][alg]["success_ci"]
        assert lo <= k / n <= hi
        for objects in {t["objects"] for t in mine}:
            sub = [t for t in mine if t["objects"] == objects]
            rate = summary["by_objects"][str(objects)][alg]["success_rate"]
            assert rate == pytest.approx(sum(t["success"] for t in sub) / len(sub))
    assert table[NAMES["pc_rrt"]]["errors"] == "0"
    assert sum(int(table[NAMES[a]]["errors"]) for a in ALGS) == 1


def test_expected_success_curve_is_monotone_and_ends_at_success_rate(report):
    trials, readme = report
    summary = json.loads((readme.parent / "summary.json").read_text())
    for alg in ALGS:
        mine = [t for t in trials if t["algorithm"] == alg]
        curve = summary["expected_success"][alg]["all"]
        t, f = np.array(curve["t"]), np.array(curve["fraction"])
        assert t[0] == 0 and t[-1] == BUDGET
        assert np.all(np.diff(t) > 0) and np.all(np.diff(f) >= 0)
        assert f[-1] == pytest.approx(sum(x["success"] for x in mine) / len(mine))
        assert np.all(np.array(curve["low"]) <= f + 1e-12) and np.all(f <= np.array(curve["high"]) + 1e-12)
        # the fraction at t counts the solved trials with plan time <= t
        mid = BUDGET / 2
        i = np.searchsorted(t, mid, side="right") - 1
        assert f[i] == pytest.approx(sum(x["success"] and x["plan_time"] <= mid for x in mine) / len(mine))


def test_tests_are_consistent_with_the_data(report):
    trials, readme = report
    summary = json.loads((readme.parent / "summary.json").read_text())
    bp = summary["tests"]["between_planners"]
    assert bp["success"]["omnibus"]["n"] == 6        # 3 scenes x 2 runs, all planners present
    assert bp["plan_time"]["omnibus"]["test"] == "Friedman"
    pairs = bp["success"]["pairs"]
    assert len(pairs) == 3
    for p in pairs:
        assert 0 <= p["p"] <= p["p_holm"] <= 1
    sc = summary["tests"]["shortcut"]["path_joint"]["pooled"]
    solved = [t for t in trials if t["success"]]
    assert sc["n"] == len(solved)
    assert sc["mean_relative_change"] < 0          # synthetic shortcuts only shorten


def test_statistics_helpers():
    lo, hi = wilson_interval(0, 10)
    assert lo == 0 and 0.2 < hi < 0.35
    assert all(np.isnan(wilson_interval(0, 0)))
    c = expected_success([1.0, 2.0, 30.0, 5.0], [True, True, False, True], budget=10.0)
    assert c["t"] == [0.0, 1.0, 2.0, 5.0, 10.0] and c["fraction"] == [0.0, 0.25, 0.5, 0.75, 0.75]
    # McNemar exact: 6 vs 0 discordant pairs -> p = 2 * 0.5**6
    r = mcnemar_exact([True] * 6 + [False] * 4, [False] * 6 + [False] * 4)
    assert r["p"] == pytest.approx(2 * 0.5 ** 6) and r["difference"] == pytest.approx(0.6)
    # Cochran's Q with two planners equals McNemar's chi-square without continuity correction (b - c)^2/(b + c)
    x = np.array([[1, 0]] * 5 + [[0, 1]] * 1 + [[1, 1]] * 4)
    assert cochran_q(x)["statistic"] == pytest.approx((5 - 1) ** 2 / 6)
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])


def test_single_planner_skips_between_planner_tests(tmp_path):
    write_results(tmp_path / "r", algorithms=["pc_rrt"], truncate=False)
    text = make_report(tmp_path / "r", tmp_path / "out").read_text()
    assert "Between-planner tests skipped" in text
    assert "McNemar" not in text and "Friedman" not in text
    assert "Wilcoxon" in text                          # the shortcut test still runs
    assert "DARRT success within 300 s | 39% | not run" in text


def test_planner_with_no_successes(tmp_path):
    write_results(tmp_path / "r", p_success={"pc_rrt": 0.9, "static_rrt": 0.6, "darrt": 0.0})
    readme = make_report(tmp_path / "r", tmp_path / "out")
    row = _headline(readme.read_text())["DARRT"]
    assert row["solved"] == "0" and row["success [95% CI]"].startswith("0.0%")
    assert "none solved" in row["median plan time, s [95% CI]"]
    assert (tmp_path / "out" / "fig4_success_time.png").stat().st_size > 0


def test_no_successes_at_all_skips_fig8(tmp_path):
    write_results(tmp_path / "r", p_success={"pc_rrt": 0.0, "static_rrt": 0.0, "darrt": 0.0})
    text = make_report(tmp_path / "r", tmp_path / "out").read_text()
    assert "not drawn" in text and not (tmp_path / "out" / "fig8_shortcut.png").exists()


def _one_line_error(excinfo, *words):
    message = str(excinfo.value)
    assert "\n" not in message
    for w in words:
        assert w in message, message


def test_missing_config_is_an_error(tmp_path):
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "trials.jsonl").write_text("")
    with pytest.raises(RearrangementError) as e:
        make_report(tmp_path / "r", tmp_path / "out")
    _one_line_error(e, str(tmp_path / "r"), "config.json")


@pytest.mark.parametrize("content", [None, "", "\n\n", '{"scene": "low", "obj'])
def test_empty_results_are_an_error(tmp_path, content):
    write_results(tmp_path / "r")
    trials = tmp_path / "r" / "trials.jsonl"
    if content is None:
        trials.unlink()
    else:
        trials.write_text(content)
    with pytest.raises(RearrangementError) as e:
        make_report(tmp_path / "r", tmp_path / "out")
    _one_line_error(e, str(tmp_path / "r"))
    assert not (tmp_path / "out" / "README.md").exists()


def test_bad_records_are_errors(tmp_path):
    write_results(tmp_path / "r", truncate=False)
    path = tmp_path / "r" / "trials.jsonl"
    lines = path.read_text().splitlines()
    path.write_text("\n".join([lines[0], "{not json", *lines[1:]]) + "\n")
    with pytest.raises(RearrangementError) as e:
        make_report(tmp_path / "r", tmp_path / "out")
    _one_line_error(e, "trials.jsonl", "line 2")
    record = json.loads(lines[0])
    del record["success"]
    path.write_text(json.dumps(record) + "\n")
    with pytest.raises(RearrangementError) as e:
        make_report(tmp_path / "r", tmp_path / "out")
    _one_line_error(e, "line 1", "success")
    cfg = tmp_path / "r" / "config.json"
    cfg.write_text(json.dumps({"format": "something-else/2"}))
    with pytest.raises(RearrangementError) as e:
        make_report(tmp_path / "r", tmp_path / "out")
    _one_line_error(e, "config.json", "format")


def test_import_does_not_load_matplotlib():
    code = "import sys, planner.experiments.report; assert 'matplotlib' not in sys.modules, 'matplotlib imported'"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr


def test_unregistered_planners_get_colours_no_registered_planner_has_and_their_names_in_the_legend(tmp_path):
    """Issue #30: the first spare colour was push_rrt's own red, so the two planners' bars could not be told apart."""
    from matplotlib.colors import to_hex

    import planner
    from planner.experiments.report import load_results
    from planner.experiments.report.figures import draw_figures, figure_class
    from planner.experiments.report.labels import colors
    from planner.experiments.report.summary import summary_of

    drawn = []

    class Recording(figure_class()):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            drawn.append(self)

    algs = ["push_rrt", "greedy_push", "pc_rrt", "other_push"]
    write_results(tmp_path / "results", algorithms=algs, truncate=False)
    res = load_results(tmp_path / "results")
    draw_figures(summary_of(res), res, Recording, tmp_path)
    ax = drawn[0].axes[0]                        # Fig. 4, panel (a): one bar series per planner
    shown = {c.get_label(): to_hex(c.patches[0].get_facecolor()) for c in ax.containers if hasattr(c, "patches")}
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    registered = {p.color.lower() for p in planner.planners()}
    assert legend == [planner.planner_info("push_rrt").label, "greedy_push", planner.planner_info("pc_rrt").label,
                      "other_push"]
    assert shown["greedy_push"] not in registered and shown["other_push"] not in registered, shown
    assert len(set(shown.values())) == len(algs), shown
    # read from the registry when asked: a planner registered since takes its colour out of the spares
    spare = colors(["greedy_push"])["greedy_push"]
    planner.register(planner.PlannerInfo("spare_taker", "Spare taker", "takes a colour", color=spare), lambda p, s: None)
    try:
        many = colors([f"unregistered_{i}" for i in range(40)])
        assert spare not in many.values() and len(set(many.values())) == 40
        assert not registered & set(many.values())
    finally:
        planner.unregister("spare_taker")
