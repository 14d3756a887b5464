"""The reference engine's compiled quasistatic solve against numpy's, in one process.

    .venv/bin/python benchmarks/coupled_solve.py [--iterations 600] [--rounds 3]

push_rrt searches on the reference engine, of a fixed number of iterations, on seven_objects.yaml and
high_clutter.yaml (seeds 1 and 2; one core, BLAS threads pinned to 1), timed with
``physics.quasistatic_solve`` compiled (``planner/physics/compiled.py``) and numpy
(``planner/physics/quasistatic_numpy.py``), alternating, ``--rounds`` times each. The figure is the ratio of the median
physics steps per second of the whole search (contact queries, kinematics and tree included, not
the solve alone), compiled / Python: the kernels change twists by round-off, which is enough for
two searches of the same seed to grow different trees after a while, so the steps they take differ
(both are printed) and their wall times alone would not compare.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

import planner  # noqa: E402

COMPILED, PYTHON = planner.QuasistaticSolve.COMPILED, planner.QuasistaticSolve.NUMPY


def _search(scene, seed: int, iterations: int, solve: planner.QuasistaticSolve) -> tuple[float, int, int]:
    settings = planner.planner_info("push_rrt").default_settings()
    settings = replace(settings, physics=replace(settings.physics, engine=planner.Engine.REFERENCE, quasistatic_solve=solve))
    started = time.perf_counter()
    r = planner.plan(scene, "push_rrt", max_iterations=iterations, time_budget=3600, seed=seed, workers=1, settings=settings)
    return time.perf_counter() - started, r.stats.iterations, r.stats.physics_steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--iterations", type=int, default=600)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print(describe())
    for name in ("seven_objects", "high_clutter"):
        scene = planner.load_scene(planner.scenes_dir() / f"{name}.yaml")
        _search(scene, 0, 20, COMPILED)   # numba's cache loaded, Pinocchio warm
        for seed in (1, 2):
            rates: dict[str, list[float]] = {"python": [], "compiled": []}
            steps: dict[str, int] = {}
            for _ in range(args.rounds):
                for label, solve in (("python", PYTHON), ("compiled", COMPILED)):
                    t, _iterations, n = _search(scene, seed, args.iterations, solve)
                    rates[label].append(n / t)
                    steps[label] = n
            py, co = statistics.median(rates["python"]), statistics.median(rates["compiled"])
            print(f"{name} seed {seed}, {args.iterations} iterations: {py:,.0f} physics steps/s (Python, "
                  f"{steps['python']:,} steps) against {co:,.0f} (compiled, {steps['compiled']:,} steps): x{co / py:.2f}")


if __name__ == "__main__":
    main()
