"""Nearest-neighbour cost inside a growing search tree: the k-d tree's share of an iteration, up to 50,000 nodes.

    .venv/bin/python benchmarks/nearest.py [--nodes 50000] [--algorithm push_rrt] [--scene seven_objects] [--seed 0]

Grows one search on the scene with its goal moved out of reach (to the table's far corner, where
the edge margin keeps every object centre away), so that it never stops early, until the tree has
``--nodes`` nodes. Every ``Tree.nearest`` call is timed, and so is every iteration (the time from
one query to the next). Per window of tree sizes it prints the median query, the median
iteration, and the queries' share of the iterations' time. At the end, on the final tree, the
last 200 queries are timed again through the k-d tree and through the numpy scan over every node
(``Tree.scan``, what the tree did before the index), in the same process, with the states each
evaluated.

One core; the machine's description and the commit are printed first.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import commit, describe

import planner
from planner.planning import rrt
from planner.planning.problem import PlanningProblem




def unreachable(scene: planner.Scene) -> planner.Scene:
    """The scene with its goal region shrunk into the table's far corner (no object centre can reach it)."""
    (x0, y0), (sx, sy) = scene.table.position, scene.table.size
    goal = dataclasses.replace(scene.goal, position=(x0 + sx / 2 - 0.002, y0 + sy / 2 - 0.002), radius=0.001)
    return dataclasses.replace(scene, goal=goal)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=50_000)
    parser.add_argument("--algorithm", default="push_rrt")
    parser.add_argument("--scene", default="seven_objects")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--window", type=int, default=5_000)
    args = parser.parse_args()
    print(f"machine: {describe()}; commit {commit()}")
    scene = unreachable(planner.load_scene(planner.scenes_dir() / f"{args.scene}.yaml"))
    problem = PlanningProblem.for_algorithm(scene, args.algorithm)

    records: list[tuple[int, float, float]] = []  # (tree size, query s, iteration s)
    queries: list[tuple[np.ndarray, np.ndarray]] = []
    trees: list[rrt.Tree] = []
    last = [0.0]
    original = rrt.Tree.nearest

    def timed(self: rrt.Tree, metric, q, poses):
        now = time.perf_counter()
        if not trees:
            trees.append(self)
        t0 = time.perf_counter()
        i = original(self, metric, q, poses)
        t1 = time.perf_counter()
        records.append((self.size, t1 - t0, now - last[0] if last[0] else float("nan")))
        last[0] = now
        queries.append((q.copy(), poses.copy()))
        if len(queries) > 200:
            queries.pop(0)
        if self.size >= args.nodes:
            cancel.set()
        return i

    class Flag:
        def __init__(self) -> None:
            self.done = False

        def set(self) -> None:
            self.done = True

        def is_set(self) -> bool:
            return self.done

    cancel = Flag()
    rrt.Tree.nearest = timed  # type: ignore[method-assign]
    next_report = [args.window]

    def progress(p: planner.Progress) -> None:
        if p.tree_size >= next_report[0]:
            print(f"  {p.tree_size:>7,d} nodes after {p.elapsed:6.0f} s", flush=True)
            next_report[0] += args.window

    t0 = time.perf_counter()
    result = planner.plan(problem, args.algorithm, time_budget=1e6, seed=args.seed, progress=progress, cancel=cancel, workers=1)
    rrt.Tree.nearest = original  # type: ignore[method-assign]
    print(f"{args.algorithm} on {args.scene} (goal out of reach), seed {args.seed}: {result.stats.tree_size:,d} nodes, "
          f"{result.stats.iterations:,d} iterations in {time.perf_counter() - t0:.0f} s")

    print(f"{'nodes':>15s} {'query us':>9s} {'iteration ms':>13s} {'query share':>12s}")
    rows = np.array([r for r in records if np.isfinite(r[2])])
    for lo in range(0, args.nodes, args.window):
        sel = rows[(rows[:, 0] >= lo) & (rows[:, 0] < lo + args.window)]
        if len(sel) == 0:
            continue
        share = sel[:, 1].sum() / sel[:, 2].sum()
        print(f"{lo:>7,d}-{lo + args.window:<7,d} {1e6 * np.median(sel[:, 1]):9.0f} {1e3 * np.median(sel[:, 2]):13.2f} "
              f"{share:12.1%}")

    tree, metric = trees[0], problem.metric
    index_t, scan_t, visited = [], [], []
    for q, poses in queries:
        a = time.perf_counter()
        i = tree.nearest(metric, q, poses)
        b = time.perf_counter()
        j = tree.scan(metric, q, poses)
        c = time.perf_counter()
        index_t.append(b - a)
        scan_t.append(c - b)
        visited.append(tree._index.visited if tree._index is not None else tree.size)
        assert i == j or abs(float(np.diff(metric.distances(tree.q[[i, j]], tree.poses[[i, j]], q, poses))[0])) < 1e-9
    med_i, med_s = statistics.median(index_t), statistics.median(scan_t)
    print(f"final tree, {tree.size:,d} nodes, last {len(queries)} queries: k-d tree {1e6 * med_i:.0f} us "
          f"(median {statistics.median(visited):.0f} states evaluated, {statistics.median(visited) / tree.size:.1%}), "
          f"numpy scan {1e6 * med_s:.0f} us: {med_s / med_i:.1f}x")


if __name__ == "__main__":
    main()
