"""The shipped arms' scenes in MuJoCo: each scene planned with the default planner, then followed open- and
closed-loop under the standard perturbation (friction and mass ±20%, poses ±5 mm), the same draws for both.

    .venv/bin/python benchmarks/arm_execution.py --arms panda,ur5 --trials 4 --out results/arm_execution

One plan per scene (``--plan-seed``, ``--budget`` s, one worker); the closed loop is issue #14's
(:class:`planner.ClosedLoopSettings` defaults). Writes ``OUT/SCENE.plan.json.gz`` and ``OUT/summary.json``
(per trial: success, the goal distance, what stopped a closed-loop trial) and prints a table. ``--set`` changes
planner settings for the plans (``physics.tipping=true``), as ``rearrange plan --set`` does.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PERTURB = "friction=0.2,mass=0.2,pose=0.005"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", default="panda,ur5", help="shipped arms whose scenes/ARM/ folder is run")
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--budget", type=float, default=30.0, help="planning budget per scene (s)")
    parser.add_argument("--plan-seed", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0, help="the perturbation draws' seed")
    parser.add_argument("--set", default="", help="planner settings for the plans, FIELD=VALUE,...")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)

    import planner
    from planner.execution import ClosedLoopSettings, ExecutionSettings, run_trials
    from planner.execution.settings import parse_perturbation
    from planner.planning.settings import settings_with
    from planner.experiments.bench import cpu_name
    from planner.util import code_version

    settings = settings_with(planner.PlannerSettings(), args.set) if args.set else None
    perturbation = parse_perturbation(PERTURB)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for arm in args.arms.split(","):
        for path in sorted((ROOT / "scenes" / arm).glob("*.yaml")):
            scene = planner.load_scene(path)
            start = time.perf_counter()
            plan = planner.plan(scene, time_budget=args.budget, seed=args.plan_seed, workers=1, settings=settings)
            row = {"arm": arm, "scene": scene.name, "solved": plan.success, "plan_time": time.perf_counter() - start}
            if plan.success:
                planner.save_plan(plan, args.out / f"{scene.name}.plan.json.gz")
                for mode, loop in (("open", None), ("closed", ClosedLoopSettings())):
                    trials = run_trials(plan, args.trials, perturbation=perturbation, seed=args.seed,
                                        settings=ExecutionSettings(), loop=loop)
                    row[mode] = [{"success": t.success, "goal_distance": t.goal_distance,
                                  "stopped": t.failure_detail or ""} for t in trials]
            rows.append(row)
            done = {m: sum(t["success"] for t in row.get(m, [])) for m in ("open", "closed")}
            print(f"{arm:6s} {scene.name:20s} plan {row['plan_time']:5.1f} s {'solved' if plan.success else 'NOT solved'}"
                  f"  open-loop {done['open']}/{args.trials}  closed-loop {done['closed']}/{args.trials}", flush=True)
    summary = {"command": " ".join(sys.argv), "perturbation": PERTURB, "trials": args.trials, "budget": args.budget,
               "plan_seed": args.plan_seed, "seed": args.seed, "set": args.set, "code": code_version(),
               "machine": f"{platform.node()}: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}",
               "rows": rows}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
    for mode in ("open", "closed"):
        ok = sum(t["success"] for r in rows for t in r.get(mode, []))
        total = sum(len(r.get(mode, [])) for r in rows)
        print(f"{mode}-loop: {ok} of {total} trials reached the goal")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
