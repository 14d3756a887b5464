"""The paper's Table I in simulation: PC-RRT plans executed open-loop in MuJoCo (issue #12's protocol).

Plans: PC-RRT (the default settings, goal margin included) on the four shipped scenes with seeds
0..4, and on six scenes of ``results/scenes35`` (one per object count, 2 to 7) with seeds 0 and 1,
``--budget`` seconds each. Each solved plan is executed once nominally (nominal runs are
deterministic) and ``--trials`` times perturbed (friction ±20%, mass ±20%, start positions ±5 mm).
Success is judged at the goal region's full radius. Reports, per scene: plans solved, nominal and
perturbed successes, and the arm's tracking error (median and maximum over the runs).

Each finished job is appended to ``results/execution/table_jobs.jsonl``, so an interrupted run
resumes where it stopped (delete the file to start over); plans are kept under
``results/execution/plans/``. Writes ``table.json`` and ``table.md`` beside them.

``--algorithm`` and ``--set field=value,...`` plan with another planner or settings (issue #14 compares
push_rrt with and without ``physics.tipping=true``); give them their own ``--out``.

Usage: ``.venv/bin/python benchmarks/mujoco_table.py [--trials 10] [--budget 60] [--workers 1]
[--algorithm pc_rrt] [--set physics.tipping=true] [--scenes shipped] [--out results/execution]``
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

from _machine import describe, plan_path  # noqa: E402

SHIPPED = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]
SCENES35 = ["scene_01_2obj", "scene_02_3obj", "scene_03_4obj", "scene_04_5obj", "scene_05_6obj", "scene_06_7obj"]
from planner.execution import STANDARD_PERTURBATION  # noqa: E402
from planner.execution.robustness import perturbation_text  # noqa: E402

PERTURB = perturbation_text(STANDARD_PERTURBATION)


def scene_path(name: str) -> Path:
    return ROOT / "scenes" / f"{name}.yaml" if name in SHIPPED else ROOT / "results" / "scenes35" / f"{name}.yaml"


def run_job(job: tuple[str, int, float, int, str, str, str]) -> dict:
    import planner
    from planner.execution import parse_perturbation, run_trials
    from planner.planning.settings import settings_with

    name, seed, budget, trials, plans_dir, algorithm, changes = job
    path = plan_path(plans_dir, f"{name}_seed{seed}")
    if path.exists():
        try:
            result = planner.load_plan(path)
        except planner.RearrangementError as exc:   # e.g. a plan file moved away from the meshes it names
            print(f"  {name} seed {seed}: error: {exc}", flush=True)
            return {"scene": name, "seed": seed, "error": str(exc)}
    else:
        settings = settings_with(planner.planner_info(algorithm).default_settings(), changes)
        result = planner.plan(planner.load_scene(scene_path(name)), algorithm, time_budget=budget, seed=seed,
                              settings=settings, workers=1)
        if result.success:
            planner.save_plan(result, path)
    row = {"scene": name, "seed": seed, "solved": result.success, "plan_time": result.plan_time}
    if result.success:
        nominal = run_trials(result, 1, seed=seed)
        perturbed = run_trials(result, trials, perturbation=parse_perturbation(PERTURB), seed=seed)
        runs = nominal + perturbed
        row.update(nominal=sum(t.success for t in nominal), perturbed=sum(t.success for t in perturbed), trials=trials,
                   nominal_miss_cm=round(100 * nominal[0].goal_distance, 2),
                   perturbed_miss_cm=[round(100 * t.goal_distance, 2) for t in perturbed],
                   max_tracking_error=max(t.max_tracking_error for t in runs),
                   median_tracking_error=statistics.median(t.median_tracking_error for t in runs),
                   worst_object_error_cm=round(100 * max(max(e[0] for e in t.object_errors.values()) for t in runs), 2))
    print(f"  {name} seed {seed}: {'solved' if result.success else 'not solved'} in {result.plan_time:.1f} s"
          + (f"; MuJoCo nominal {row['nominal']}/1, perturbed {row['perturbed']}/{trials}, tracking max "
             f"{row['max_tracking_error']:.4f} rad" if result.success else ""), flush=True)
    return row


def table(rows: list[dict]) -> list[str]:
    lines = ["| scene | solved | nominal | perturbed | tracking error, median / max (rad) | nominal misses (cm) |",
             "|---|---|---|---|---|---|"]
    for name in SHIPPED + SCENES35:
        sel = [r for r in rows if r["scene"] == name]
        if not sel:
            continue
        solved = [r for r in sel if r["solved"]]
        nom = sum(r["nominal"] for r in solved)
        per = sum(r["perturbed"] for r in solved)
        per_n = sum(r["trials"] for r in solved)
        track = (f"{statistics.median(r['median_tracking_error'] for r in solved):.4f} / "
                 f"{max(r['max_tracking_error'] for r in solved):.4f}") if solved else "–"
        misses = ", ".join(f"{r['nominal_miss_cm']:g}" for r in solved if r["nominal"] == 0) or "–"
        lines.append(f"| {name} | {len(solved)}/{len(sel)} | {nom}/{len(solved)} | {per}/{per_n} | {track} | {misses} |")
    solved = [r for r in rows if r["solved"]]
    nom, per, per_n = (sum(r["nominal"] for r in solved), sum(r["perturbed"] for r in solved),
                       sum(r["trials"] for r in solved))
    pct = (lambda a, b: f" ({100 * a / b:.0f}%)" if b else "")
    track_max = max((r["max_tracking_error"] for r in solved), default=float("nan"))
    lines.append(f"| **all** | {len(solved)}/{len(rows)} | {nom}/{len(solved)}{pct(nom, len(solved))} "
                 f"| {per}/{per_n}{pct(per, per_n)} | max {track_max:.4f} | |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "execution")
    parser.add_argument("--algorithm", default="pc_rrt", help="the planner of the plans (default: the paper's)")
    parser.add_argument("--set", default="", help="field=value,... changes to its default settings")
    parser.add_argument("--scenes", choices=["all", "shipped"], default="all",
                        help="the shipped scenes and six of results/scenes35 (all), or the shipped scenes only")
    args = parser.parse_args()
    import planner
    from planner.planning.settings import settings_with

    try:
        settings_with(planner.planner_info(args.algorithm).default_settings(), args.set)
    except planner.RearrangementError as exc:
        raise SystemExit(f"error: {exc}") from None
    plans = args.out / "plans"
    plans.mkdir(parents=True, exist_ok=True)
    log = args.out / "table_jobs.jsonl"
    done = {}
    if log.exists():
        for line in log.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[(r["scene"], r["seed"])] = r
    common = (args.budget, args.trials, str(plans), args.algorithm, args.set)
    jobs = [(n, s, *common) for n in SHIPPED for s in range(5)]
    if args.scenes == "all":
        jobs += [(n, s, *common) for n in SCENES35 for s in range(2)]
    todo = [j for j in jobs if (j[0], j[1]) not in done]
    print(describe(), f"; {len(jobs) - len(todo)} of {len(jobs)} jobs already done", flush=True)
    from planner import exit_with_parent

    with mp.get_context("spawn").Pool(args.workers, initializer=exit_with_parent, initargs=(0.2, os.getpid())) as pool:
        failed = []
        for row in pool.imap_unordered(run_job, todo, chunksize=1):
            if "error" in row:   # not logged: a rerun tries it again once the file is mended
                failed.append(row)
                continue
            done[(row["scene"], row["seed"])] = row
            with log.open("a") as f:
                f.write(json.dumps(row) + "\n")
    if failed:
        raise SystemExit(f"error: {len(failed)} of {len(jobs)} jobs failed, no table written; the first: {failed[0]['error']}")
    rows = [done[(j[0], j[1])] for j in jobs]
    lines = table(rows)
    (args.out / "table.json").write_text(json.dumps({"machine": describe(), "budget": args.budget,
                                                     "algorithm": args.algorithm, "settings": args.set,
                                                     "perturbation": PERTURB, "rows": rows}, indent=1))
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
