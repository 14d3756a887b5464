"""Does the robustness estimate rank plans as MuJoCo does? (issue #14)

For every solved plan of one or more MuJoCo tables made by ``benchmarks/mujoco_table.py``
(``DIR/table.json`` with ``DIR/plans/``), the plan's robustness estimate (``--samples`` replays in
the planner's physics, draw i for replay i from the plan's seed, under the table's perturbation) is
set against its perturbed open-loop MuJoCo success in that table (Spearman's rho over plans, with
its p-value). Two estimates side by side: each object's own support pressure (``--own-pressure``,
the estimate as first built) and the pressure drawn per replay (the default). The tables were made
independently of the estimate: #12's PC-RRT table (10 trials per plan) served to choose the
pressure draw; the push_rrt tables (4 trials per plan) were not looked at when it was chosen, and
check it. Usage::

    .venv/bin/python benchmarks/robustness_check.py [--tables results/execution results/execution/push_rrt ...]
                     [--samples 20] [--support-load plan|fixed|push_moment] [--out results/execution/robustness_check.json]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe, plan_path  # noqa: E402

TABLES = ["results/execution", "results/execution/push_rrt", "results/execution/push_rrt_tipping"]


def estimate_job(plan_file: str, seed: int, samples: int, perturb: str, load: str) -> tuple[float, float]:
    """The plan's estimate with each object's own pressure, and with the pressure drawn (``load``: the rollouts'
    support load, or ``plan`` for the plan's own physics)."""
    import planner
    from planner.execution import parse_perturbation
    from planner.execution.robustness import estimate_robustness
    from planner.physics import SupportLoad

    plan = planner.load_plan(plan_file)
    p = parse_perturbation(perturb)
    support = None if load == "plan" else SupportLoad(load)
    own = estimate_robustness(plan, samples, perturbation=p, seed=seed, pressures=(), support_load=support)
    drawn = estimate_robustness(plan, samples, perturbation=p, seed=seed, support_load=support)
    return own.estimate, drawn.estimate


def main() -> int:
    from scipy.stats import spearmanr

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tables", nargs="+", default=TABLES, help="table folders (each with table.json and plans/)")
    parser.add_argument("--samples", type=int, default=20, help="replays per plan and estimate (default 20)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--support-load", choices=["plan", "fixed", "push_moment"], default="plan",
                        help="the rollouts' support load (physics.support_load), or each plan's own (default)")
    parser.add_argument("--out", type=Path, default=ROOT / "results/execution/robustness_check.json")
    args = parser.parse_args()
    print(f"machine: {describe()}", flush=True)
    report = {"machine": describe(), "samples": args.samples, "support_load": args.support_load, "tables": []}
    with ProcessPoolExecutor(args.workers) as pool:
        for folder in args.tables:
            base = ROOT / folder
            table = json.loads((base / "table.json").read_text())
            rows = [r for r in table["rows"] if r.get("solved")]
            futures = [pool.submit(estimate_job, str(plan_path(base / "plans", f"{r['scene']}_seed{r['seed']}")), r["seed"],
                                   args.samples, table["perturbation"], args.support_load) for r in rows]
            plans = []
            for r, f in zip(rows, futures):
                own, drawn = f.result()
                plans.append({"scene": r["scene"], "seed": r["seed"], "mujoco": r["perturbed"] / r["trials"],
                              "trials": r["trials"], "own_pressure": own, "drawn_pressure": drawn})
            ys = [p["mujoco"] for p in plans]
            entry = {"table": folder, "plans": plans}
            for key in ("own_pressure", "drawn_pressure"):
                rho, pv = spearmanr([p[key] for p in plans], ys)
                entry[key] = {"rho": float(rho), "p": float(pv)}
            report["tables"].append(entry)
            print(f"{folder}: {len(plans)} plans, {rows[0]['trials']} MuJoCo trials each: Spearman rho own pressure "
                  f"{entry['own_pressure']['rho']:.2f} (p = {entry['own_pressure']['p']:.3g}), pressure drawn "
                  f"{entry['drawn_pressure']['rho']:.2f} (p = {entry['drawn_pressure']['p']:.3g})", flush=True)
    from planner.util import atomic_write_text

    atomic_write_text(args.out, json.dumps(report, indent=1) + "\n")
    print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
