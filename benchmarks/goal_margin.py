"""Which goal margin makes PC-RRT plans hold in MuJoCo? (issue #12: choosing ``goal_margin`` by measurement)

For each shipped scene, each margin and each seed, plan with PC-RRT (``--budget`` seconds) with
``PlannerSettings(goal_margin=m)``, then execute the plan open-loop in MuJoCo once nominally and
``--trials`` times perturbed (friction ±20%, mass ±20%, start positions ±5 mm). Success is judged at
the goal region's full radius in every case. Reports, per margin: how many searches solved, the
median plan time, and the MuJoCo successes nominal and perturbed. Two processes run the jobs.
Writes ``results/execution/goal_margin.json``.

Usage: ``.venv/bin/python benchmarks/goal_margin.py [--margins 0,0.03,0.05] [--seeds 2] [--budget 45] [--trials 4]``
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

SCENES = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]
from planner.execution import STANDARD_PERTURBATION  # noqa: E402
from planner.execution.robustness import perturbation_text  # noqa: E402

PERTURB = perturbation_text(STANDARD_PERTURBATION)


def run_job(job: tuple[str, float, int, float, int]) -> dict:
    import planner
    from planner.execution import parse_perturbation, run_trials

    name, margin, seed, budget, trials = job
    scene = planner.load_scene(ROOT / "scenes" / f"{name}.yaml")
    result = planner.plan(scene, "pc_rrt", time_budget=budget, seed=seed,
                          settings=planner.PlannerSettings(goal_margin=margin), workers=1)
    row = {"scene": name, "margin": margin, "seed": seed, "solved": result.success, "plan_time": result.plan_time}
    if result.success:
        nominal = run_trials(result, 1, seed=seed)
        perturbed = run_trials(result, trials, perturbation=parse_perturbation(PERTURB), seed=seed)
        row.update(nominal=sum(t.success for t in nominal), perturbed=sum(t.success for t in perturbed),
                   trials=trials, miss_cm=[round(100 * t.goal_distance, 2) for t in nominal + perturbed],
                   max_tracking_error=max(t.max_tracking_error for t in nominal + perturbed))
    print(f"  {name} margin {margin:g} seed {seed}: {'solved' if result.success else 'not solved'} in "
          f"{result.plan_time:.1f} s" + (f"; MuJoCo nominal {row['nominal']}/1, perturbed {row['perturbed']}/{trials}"
                                         if result.success else ""), flush=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--margins", default="0,0.03,0.05")
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--budget", type=float, default=45.0)
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "execution" / "goal_margin.json")
    args = parser.parse_args()
    margins = [float(m) for m in args.margins.split(",")]
    jobs = [(name, m, seed, args.budget, args.trials) for m in margins for name in SCENES for seed in range(args.seeds)]
    print(describe(), flush=True)
    from planner import exit_with_parent

    with mp.get_context("spawn").Pool(args.workers, initializer=exit_with_parent, initargs=(0.2, os.getpid())) as pool:
        rows = pool.map(run_job, jobs, chunksize=1)
    print(f"{'margin (m)':>10s} {'solved':>7s} {'median plan s':>14s} {'nominal':>8s} {'perturbed':>10s}")
    summary = []
    for m in margins:
        sel = [r for r in rows if r["margin"] == m]
        solved = [r for r in sel if r["solved"]]
        nominal = sum(r["nominal"] for r in solved)
        perturbed = sum(r["perturbed"] for r in solved)
        times = [r["plan_time"] for r in solved]
        summary.append({"margin": m, "plans": len(sel), "solved": len(solved), "nominal": nominal,
                        "perturbed": perturbed, "perturbed_trials": sum(r["trials"] for r in solved),
                        "median_plan_time": statistics.median(times) if times else None})
        print(f"{m:10g} {len(solved):3d}/{len(sel):<3d} {statistics.median(times) if times else float('nan'):14.1f} "
              f"{nominal:4d}/{len(solved):<3d} {perturbed:5d}/{sum(r['trials'] for r in solved):<4d}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"machine": describe(), "budget": args.budget, "perturbation": PERTURB,
                                    "summary": summary, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
