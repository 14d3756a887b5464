"""A small benchmark like the paper's experiment (Sec. V), and its report.

Shows:

* a random scene set (``planner.experiments.generator``): every scene valid, the same goal object
  and goal region, 1 to N movable objects;
* ``run_bench``: every (scene, planner, run) trial on this machine's cores, each record appended to
  ``trials.jsonl`` as it finishes (an interrupted run resumes where it stopped), planners sharing
  the seed of a (scene, run);
* ``make_report``: the paper's Figs. 4, 7 and 8 as PNGs, ``summary.json`` and a README with the
  paired statistical tests (matplotlib is needed: the ``experiments`` extra).

Run it: ``python examples/04_small_benchmark.py [--scenes 4] [--budget 20] [--out bench_out]``
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from planner.experiments.bench import load_trials, run_bench, summary_lines
from planner.experiments.generator import generate_scenes, write_scenes
from planner.experiments.report import make_report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=4, help="scenes in the set")
    parser.add_argument("--objects", type=int, default=3, help="at most this many movable objects per scene")
    parser.add_argument("--algorithms", default="pc_rrt,static_rrt", help="planners, comma-separated")
    parser.add_argument("--runs", type=int, default=2, help="runs per scene and planner")
    parser.add_argument("--budget", type=float, default=20.0, help="seconds per trial")
    parser.add_argument("--shortcut", type=float, default=2.0, help="seconds of shortcutting per solution")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: every core)")
    parser.add_argument("--out", type=Path, default=None, help="results folder (default: a temporary one)")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "bench"
        scenes = write_scenes(generate_scenes(args.scenes, (1, args.objects), seed=2015), out / "scenes")
        print(f"{len(scenes)} scenes in {out / 'scenes'}")
        run_bench(out / "scenes", args.algorithms.split(","), args.runs, args.budget, out / "results",
                  shortcut_budget=args.shortcut, seed=0, workers=args.workers)
        records, _ = load_trials(out / "results")
        print("\n".join(summary_lines(records)))
        readme = make_report(out / "results", out / "report")
        print(f"report: {readme} and {', '.join(sorted(p.name for p in readme.parent.glob('*.png')))}")


if __name__ == "__main__":
    main()
