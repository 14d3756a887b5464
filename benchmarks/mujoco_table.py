"""The paper's Table I in simulation: PC-RRT plans for the shipped scenes, executed open-loop in MuJoCo.

For each shipped scene, plan with PC-RRT (seeds 0, 1, ... with ``--budget`` each until one
solves; the plan is kept under ``results/execution/plans/``), then execute it ``--trials`` times
without perturbations and ``--trials`` times with ``friction=0.2,mass=0.2,pose=0.005``. Writes
``results/execution/table.json`` and ``table.md``. Resumable: existing plans are reused.

Usage: ``.venv/bin/python benchmarks/mujoco_table.py [--trials 10] [--budget 90]``
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

import planner  # noqa: E402
from planner.execution.mujoco import parse_perturbation, run_trials  # noqa: E402

SCENES = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]
PERTURB = "friction=0.2,mass=0.2,pose=0.005"


def plan_for(name: str, budget: float, out: Path) -> planner.PlanResult:
    path = out / "plans" / f"{name}.json"
    if path.exists():
        return planner.load_plan(path)
    scene = planner.load_scene(ROOT / "scenes" / f"{name}.yaml")
    for seed in range(10):
        result = planner.plan(scene, "pc_rrt", time_budget=budget, seed=seed)
        print(f"  {name}: seed {seed}: {'solved' if result.success else 'not solved'} in {result.plan_time:.1f} s", flush=True)
        if result.success:
            path.parent.mkdir(parents=True, exist_ok=True)
            planner.save_plan(result, path)
            return planner.load_plan(path)
    raise SystemExit(f"no plan for {name} in 10 seeds")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--budget", type=float, default=90.0)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "execution")
    args = parser.parse_args()
    print(describe())
    rows = []
    for name in SCENES:
        plan = plan_for(name, args.budget, args.out)
        row = {"scene": name, "plan_seed": plan.seed, "plan_time": plan.plan_time, "plan_steps": len(plan.states)}
        for label, text in (("nominal", None), ("perturbed", PERTURB)):
            trials = run_trials(plan, args.trials, perturbation=parse_perturbation(text), seed=0)
            row[label] = {"successes": sum(t.success for t in trials), "trials": len(trials),
                          "goal_miss_cm": [round(100 * t.goal_distance, 2) for t in trials],
                          "median_goal_object_error_cm": round(100 * sorted(t.object_errors[plan.scene.goal.object][0]
                                                                            for t in trials)[len(trials) // 2], 2),
                          "max_tracking_error_rad": max(t.max_tracking_error for t in trials)}
            print(f"  {name} {label}: {row[label]['successes']}/{len(trials)} reached the goal", flush=True)
        rows.append(row)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.json").write_text(json.dumps({"machine": describe(), "perturbation": PERTURB, "rows": rows}, indent=1))
    lines = ["| scene | plan (seed, time) | nominal | perturbed | goal object error, median (nominal) | misses by (nominal, cm) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | seed {r['plan_seed']}, {r['plan_time']:.1f} s | {r['nominal']['successes']}/{r['nominal']['trials']} "
                     f"| {r['perturbed']['successes']}/{r['perturbed']['trials']} | {r['nominal']['median_goal_object_error_cm']} cm "
                     f"| {', '.join(str(x) for x in r['nominal']['goal_miss_cm'] if x > 0) or '–'} |")
    total_n = sum(r["nominal"]["successes"] for r in rows)
    total_p = sum(r["perturbed"]["successes"] for r in rows)
    n = sum(r["nominal"]["trials"] for r in rows)
    lines.append(f"| all | | {total_n}/{n} | {total_p}/{n} | | |")
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
