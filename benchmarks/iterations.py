"""Search iterations per second, on both engines side by side, and where an iteration's time goes.

    .venv/bin/python benchmarks/iterations.py [--scene seven_objects] [--iterations 2000]

``push_rrt`` on a shipped scene with its goal moved out of reach (the search never stops early),
a fixed number of iterations from seed 0, one core. Rows: the compiled engine with the planner's
own settings, the same with whole-state sample validity (``sample_validity=state``, the paper's),
and the reference engine (its Python physics) with the planner's settings. For the compiled rows, cProfile's split of the iteration (its own
overhead inflates the Python parts): the state sampler, nearest neighbour, the propagation of
actions, and everything else (the object-centric pushes' planning, the tree, the metric).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import commit, describe
from nearest import unreachable

import planner
from planner.planning.problem import PlanningProblem
from planner.planning.settings import settings_with

PARTS = {  # (file suffix, function name) -> part
    ("planning/sampling.py", "sample"): "sampler",
    ("planning/rrt.py", "nearest"): "nearest",
    ("planning/propagation.py", "propagate"): "propagate",
}


def run(scene: planner.Scene, algorithm: str, changes: str, iterations: int, profile: bool):
    settings = planner.planner_info(algorithm).default_settings()
    if changes:
        settings = settings_with(settings, changes)
    problem = PlanningProblem.for_algorithm(scene, algorithm, settings)
    profiler = cProfile.Profile() if profile else None
    t0 = time.perf_counter()
    if profiler:
        profiler.enable()
    result = planner.plan(problem, algorithm, time_budget=1e6, seed=0, max_iterations=iterations, workers=1)
    if profiler:
        profiler.disable()
    elapsed = time.perf_counter() - t0
    shares = {}
    if profiler:
        stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
        total = sum(own for (_, _, own, _, _) in stats.values())  # every function's own time
        for (path, _, name), (_, _, _, cumulative, _) in stats.items():
            for (suffix, fn), part in PARTS.items():
                if path.endswith(suffix) and name == fn:
                    shares[part] = shares.get(part, 0.0) + cumulative / total
        shares["rest"] = 1.0 - sum(shares.values())
    return result.stats.iterations / elapsed, result.stats.tree_size, shares


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="seven_objects")
    parser.add_argument("--algorithm", default="push_rrt")
    parser.add_argument("--iterations", type=int, default=2000)
    args = parser.parse_args()
    print(f"machine: {describe()}; commit {commit()}")
    scene = unreachable(planner.load_scene(planner.scenes_dir() / f"{args.scene}.yaml"))
    rows = [("compiled", ""), ("compiled, sample_validity=state", "sample_validity=state"),
            ("reference", "physics.engine=reference")]
    print(f"{args.algorithm} on {args.scene} (goal out of reach), seed 0, {args.iterations} iterations")
    print(f"{'engine':32s} {'it/s':>8s} {'nodes':>6s} {'x ref':>6s}   untimed cProfile split")
    results = []
    for label, changes in rows:
        rate, nodes, _ = run(scene, args.algorithm, changes, args.iterations, profile=False)
        results.append((label, changes, rate, nodes))
    reference = results[-1][2]
    for label, changes, rate, nodes in results:
        split = ""
        if "reference" not in label:
            _, _, shares = run(scene, args.algorithm, changes, args.iterations, profile=True)
            split = "  ".join(f"{k} {v:.0%}" for k, v in shares.items())
        print(f"{label:32s} {rate:8.0f} {nodes:6d} {rate / reference:6.1f}   {split}")


if __name__ == "__main__":
    main()
