"""Choosing robust_push_rrt's models and rule, and comparing it with the most robust of C candidates (issue #32).

Every variant plans the four shipped scenes with seeds 0..4 (``--budget`` s each, one search at a time); each plan
is then scored by a held-out robustness estimate: ``--samples`` rollouts in the push-moment model under the
standard perturbation with every object's support pressure drawn, from draws the planner never saw (seed
10000 + the plan's seed). Variants:

* ``push_rrt``: the default planner (fixed pressure); ``push_moment``: the same on the push-moment model;
* ``robust K=… spread=… patience=…``: ``robust_push_rrt`` with those settings (its defaults: K=16, spread 1 cm,
  patience 1); ``… in 4``: the spread checked in 4 of the 16 models (``robust_spread_models=4``); ``… all objects``:
  every extension that moves an object checked, every object's landing (``robust_spread_all=true``);
* ``candidates C=4``: the most robust of four ``push_moment`` plans (seeds 4s..4s+3) chosen by successive rejects with
  ``--candidate-samples`` rollouts per candidate on average (:func:`planner.execution.robustness.choose_robust_plan`),
  its time the four searches' and the choice's.

Prints, per variant: plans solved, median and 90th-percentile planning time, and the mean held-out estimate.
Raw rows go to ``--out`` (JSON), each job's as it finishes to the ``.jsonl`` beside it (a run resumes). Usage::

    .venv/bin/python benchmarks/robust_planning.py [--budget 60] [--samples 100] [--workers 1] [--out results/execution/robust_planning.json]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

SCENES = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]
VARIANTS = {
    "push_rrt": ("push_rrt", ""),
    "push_moment": ("push_rrt", "physics.support_load=push_moment"),
    "robust K=16 spread=0": ("robust_push_rrt", "robust_spread=0"),
    "robust K=16 spread=1cm": ("robust_push_rrt", ""),
    "robust K=8 spread=1cm": ("robust_push_rrt", "robust_models=8"),
    "robust K=32 spread=1cm": ("robust_push_rrt", "robust_models=32"),
    "robust K=16 spread=2cm": ("robust_push_rrt", "robust_spread=0.02"),
    "robust K=16 spread=1cm patience=3": ("robust_push_rrt", "robust_patience=3"),
    "robust K=16 spread=1cm in 4": ("robust_push_rrt", "robust_spread_models=4"),
    "robust K=16 spread=1cm all objects": ("robust_push_rrt", "robust_spread_all=true"),
    "robust K=16 spread=1cm all objects in 4": ("robust_push_rrt", "robust_spread_all=true,robust_spread_models=4"),
    "candidates C=4": ("push_rrt", "physics.support_load=push_moment"),
}


def job(args: tuple[str, str, int, float, int, int]) -> dict:
    import planner
    from planner.execution import STANDARD_PERTURBATION
    from planner.execution.robustness import choose_robust_plan, estimate_robustness
    from planner.physics import SupportLoad
    from planner.planning.settings import settings_with

    variant, scene_name, seed, budget, samples, candidate_samples = args
    algorithm, changes = VARIANTS[variant]
    scene = planner.load_scene(ROOT / "scenes" / f"{scene_name}.yaml")
    settings = settings_with(planner.planner_info(algorithm).default_settings(), changes)
    started = time.perf_counter()
    if variant.startswith("candidates"):
        plans = [planner.plan(scene, algorithm, time_budget=budget, seed=4 * seed + c, settings=settings, workers=1)
                 for c in range(4)]
        result = choose_robust_plan(plans, candidate_samples, seed=seed)
        elapsed = time.perf_counter() - started
    else:
        result = planner.plan(scene, algorithm, time_budget=budget, seed=seed, settings=settings, workers=1)
        elapsed = result.plan_time
    row = {"variant": variant, "scene": scene_name, "seed": seed, "solved": result.success, "time": elapsed,
           "robust_rate": result.stats.planner.get("robust_rate")}
    if result.success:
        est = estimate_robustness(result, samples, perturbation=STANDARD_PERTURBATION, seed=10_000 + seed,
                                  support_load=SupportLoad.PUSH_MOMENT)
        row.update(estimate=est.estimate, low=est.low, high=est.high)
    print(f"  {variant:24s} {scene_name:14s} seed {seed}: {'solved' if result.success else 'not solved'} in "
          f"{elapsed:.1f} s" + (f", held-out estimate {row['estimate']:.2f}" if result.success else ""), flush=True)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--samples", type=int, default=100, help="held-out rollouts per plan (default 100)")
    parser.add_argument("--candidate-samples", type=int, default=200, help="rollouts per candidate (default 200)")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated, of: " + ", ".join(VARIANTS))
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "execution" / "robust_planning.json")
    args = parser.parse_args()
    variants = [v.strip() for v in args.variants.split(",") if v.strip()]
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        parser.error(f"--variants: {unknown[0]!r} is not one of {', '.join(VARIANTS)}")
    print(f"machine: {describe()}", flush=True)
    jobs = [(v, s, seed, args.budget, args.samples, args.candidate_samples)
            for v in variants for s in SCENES for seed in range(args.seeds)]
    from planner import exit_with_parent

    log = args.out.with_suffix(".jsonl")   # each finished job, so that a run resumes where it stopped
    done = {}
    if log.exists():
        for line in log.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[(r["variant"], r["scene"], r["seed"])] = r
    todo = [j for j in jobs if (j[0], j[1], j[2]) not in done]
    print(f"{len(jobs) - len(todo)} of {len(jobs)} jobs already done ({log})", flush=True)
    with ProcessPoolExecutor(args.workers, initializer=exit_with_parent, initargs=(0.2, os.getpid())) as pool:
        for row in pool.map(job, todo):
            done[(row["variant"], row["scene"], row["seed"])] = row
            with log.open("a") as f:
                f.write(json.dumps(row) + "\n")
    rows = [done[(j[0], j[1], j[2])] for j in jobs]
    print(f"{'variant':24s} {'solved':>7s} {'median s':>9s} {'p90 s':>7s} {'held-out estimate':>18s}")
    summary = {}
    for v in variants:
        sel = [r for r in rows if r["variant"] == v]
        solved = [r for r in sel if r["solved"]]
        times = sorted(r["time"] for r in sel)
        mean = statistics.fmean(r["estimate"] for r in solved) if solved else float("nan")
        p90 = times[min(len(times) - 1, int(0.9 * len(times)))]
        summary[v] = {"solved": len(solved), "jobs": len(sel), "median_time": statistics.median(times), "p90_time": p90,
                      "mean_estimate": mean}
        print(f"{v:24s} {len(solved):3d}/{len(sel):<3d} {statistics.median(times):9.2f} {p90:7.2f} {mean:18.3f}")
    from planner.util import atomic_write_text

    atomic_write_text(args.out, json.dumps({"machine": describe(), "budget": args.budget, "samples": args.samples,
                                            "candidate_samples": args.candidate_samples, "summary": summary,
                                            "rows": rows}, indent=1) + "\n")
    print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
