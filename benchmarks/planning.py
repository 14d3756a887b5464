"""Planning benchmark: success rate, plan time and tree size per shipped scene; shortcutting.

    .venv/bin/python benchmarks/planning.py [--seeds 20] [--budget 60] [--shortcut 15] [--workers 2]
        [--scenes low_clutter,table_edge,high_clutter,seven_objects] [--out results/planning.jsonl]
        [--algorithm pc_rrt] [--set goal_bias=0.2,object_pushes=0 --label name] [--plan-workers 1]
        [--scene-dir results/scenes35]

Each (scene, seed) run plans with ``--algorithm`` (its own default settings, changed by ``--set``:
comma-separated ``field=value`` of ``planner.PlannerSettings``, for ablations; ``--label`` names
the variant in the file and the summary) for at most ``--budget`` seconds, then shortcuts a
solution for ``--shortcut`` seconds. Every finished run is appended to ``--out`` as one JSON
line, so an interrupted benchmark resumes where it stopped (runs already in the file are
skipped). The summary is printed from the whole file. Runs go to ``--workers`` processes;
plan times are wall-clock seconds of one process on one core each (``--plan-workers N``: N
searches raced per plan, in N processes; give ``--workers 1`` beside it). ``--scene-dir`` plans
the scenes of another folder (default: every scene in it), e.g. ``results/scenes35``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

SCENES = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]


def settings_of(algorithm: str, overrides: str):
    """The algorithm's default settings with ``field=value,...`` applied (``planner.planning.settings.settings_with``)."""
    import planner
    from planner.planning.settings import settings_with

    return settings_with(planner.planner_info(algorithm).default_settings(), overrides)


def run_one(scene_name: str, seed: int, budget: float, shortcut_budget: float, algorithm: str = "pc_rrt",
            overrides: str = "", label: str = "", plan_workers: int = 1, scene_dir: str = "") -> dict:
    import planner

    scene = planner.load_scene(Path(scene_dir or planner.scenes_dir()) / f"{scene_name}.yaml")
    result = planner.plan(scene, algorithm, time_budget=budget, seed=seed, settings=settings_of(algorithm, overrides),
                          workers=plan_workers)
    row = {"scene": scene_name, "seed": seed, "budget": budget, "algorithm": algorithm, "label": label or algorithm,
           "success": result.success, "plan_time": result.plan_time,
           "iterations": result.stats.iterations, "tree_size": result.stats.tree_size,
           "propagations": result.stats.propagations, "physics_steps": result.stats.physics_steps}
    if result.success and shortcut_budget > 0:
        short = planner.shortcut(scene, result, time_budget=shortcut_budget, seed=seed)
        for key in ("path_length_joint", "path_length_hand", "object_displacement"):
            row[f"{key}_before"] = getattr(short.stats.shortcut, f"{key}_before")
            row[f"{key}_after"] = getattr(short.stats, key)
    return row


def print_summary(rows: list[dict], budget: float, label: str = "pc_rrt", scenes: list[str] = SCENES) -> None:
    rows = [r for r in rows if r.get("label", "pc_rrt") == label]
    print(f"{label}:")
    print(f"{'scene':15s} {'runs':>4s} {'solved':>7s} {'median s':>9s} {'p90 s':>7s} {'median nodes':>13s} {'path -%':>8s}")
    for name in list(scenes) + ["all"]:
        sel = [r for r in rows if (r["scene"] == name or name == "all") and r["budget"] == budget]
        if not sel:
            continue
        times = sorted(r["plan_time"] if r["success"] else float("inf") for r in sel)
        solved = sum(r["success"] for r in sel)
        med = statistics.median(times)
        p90 = float(np.percentile(np.array(times), 90, method="higher"))
        nodes = statistics.median(r["tree_size"] for r in sel)
        red = [1 - r["path_length_joint_after"] / r["path_length_joint_before"] for r in sel if "path_length_joint_after" in r]
        fmt = lambda t: f"{t:.1f}" if np.isfinite(t) else f">{budget:g}"  # noqa: E731
        print(f"{name:15s} {len(sel):4d} {solved / len(sel):7.0%} {fmt(med):>9s} {fmt(p90):>7s} {nodes:13.0f} "
              f"{(100 * statistics.mean(red)) if red else float('nan'):8.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--shortcut", type=float, default=15.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scenes", default="", help="comma-separated scene names (default: the four shipped ones, "
                        "or every scene of --scene-dir)")
    parser.add_argument("--scene-dir", type=Path, default=None, help="folder of the scenes (default: the shipped scenes/)")
    parser.add_argument("--out", type=Path, default=Path("results/planning.jsonl"))
    parser.add_argument("--algorithm", default="pc_rrt")
    parser.add_argument("--set", default="", help="field=value,... changes to the algorithm's settings")
    parser.add_argument("--label", default="", help="the variant's name (default: the algorithm's)")
    parser.add_argument("--plan-workers", type=int, default=1,
                        help="searches raced per plan (planner.plan's workers; give --workers 1 beside it)")
    args = parser.parse_args()
    label = args.label or args.algorithm
    scene_dir = str(args.scene_dir or "")
    if args.scenes:
        names = args.scenes.split(",")
    elif args.scene_dir is not None:
        names = sorted(f.stem for f in args.scene_dir.glob("*.yaml"))
    else:
        names = SCENES
    from planner.errors import RearrangementError

    try:
        settings_of(args.algorithm, args.set)  # refuse a bad --set before any run
    except RearrangementError as exc:
        raise SystemExit(f"error: {exc}") from None
    args.out.parent.mkdir(parents=True, exist_ok=True)
    rows = [json.loads(line) for line in args.out.read_text().splitlines() if line.strip()] if args.out.exists() else []
    done = {(r["scene"], r["seed"], r["budget"], r.get("label", "pc_rrt")) for r in rows}
    todo = [(s, seed) for s in names for seed in range(args.seeds)
            if (s, seed, args.budget, label) not in done]
    print(f"machine: {describe()}; {len(todo)} runs to do, {len(rows)} in {args.out}", flush=True)
    started = time.perf_counter()
    from planner import exit_with_parent

    with ProcessPoolExecutor(max_workers=args.workers, initializer=exit_with_parent, initargs=(0.2, os.getpid())) as pool, args.out.open("a") as fh:
        futures = {pool.submit(run_one, s, seed, args.budget, args.shortcut, args.algorithm, args.set, label,
                               args.plan_workers, scene_dir): (s, seed)
                   for s, seed in todo}
        for k, future in enumerate(as_completed(futures), 1):
            row = future.result()
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            rows.append(row)
            print(f"[{k}/{len(todo)} {time.perf_counter() - started:6.0f} s] {row['scene']} seed {row['seed']}: "
                  f"{'solved' if row['success'] else 'not solved'} in {row['plan_time']:.1f} s", flush=True)
    print_summary(rows, args.budget, label, names if args.scene_dir is not None else SCENES)


if __name__ == "__main__":
    main()
