"""The search tree's nearest-neighbour index: exact (the scan's answer) under the weighted metric."""

from __future__ import annotations

import numpy as np
import pytest

import planner
from planner.planning.metric import Metric
from planner.planning.nearest import MetricTree
from planner.planning.problem import PlanningProblem
from planner.planning.rrt import Tree


def _states(rng: np.random.Generator, n: int, nq: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    Q = rng.uniform(-2.0, 2.0, (n, nq))
    P = np.stack([rng.uniform(0.2, 0.8, (n, m)), rng.uniform(-0.4, 0.4, (n, m)), rng.uniform(-7.0, 7.0, (n, m))], -1)
    return Q, P


@pytest.mark.parametrize("m", [0, 1, 4])
def test_index_answers_what_a_scan_answers(m: int) -> None:
    """Random states, some objects never moving, headings beyond ±π, duplicates: the k-d tree's
    answer is the lowest index at the smallest distance, as the metric's own scan finds it."""
    rng = np.random.default_rng(m)
    nq, n = 7, 3000
    metric = Metric(1.0, np.linspace(10.0, 1.0, m), 0.1)
    Q, P = _states(rng, n, nq, m)
    if m > 1:
        P[:, 1:] = P[0, 1:]  # the others stay where they started, as in most of a search tree
    Q[n // 2:n // 2 + 40] = Q[7]  # repeated states: ties go to the first
    P[n // 2:n // 2 + 40] = P[7]
    index = MetricTree(metric, nq, m)
    for i in range(n):
        assert index.add(Q[i], P[i]) == i
    visited = []
    for k in range(300):
        if k % 10 == 0:  # a query at a stored state, and at it with a heading turned a whole turn
            q, p = Q[n // 2 + 3].copy(), P[n // 2 + 3].copy()
            if m:
                p[:, 2] += 2 * np.pi
        else:
            q, p = _states(rng, 1, nq, m)
            q, p = q[0], p[0]
        i = index.nearest(q, p)
        visited.append(index.visited)
        d = index.distances(q, p)
        assert i == int(np.argmin(d)), (k, i, int(np.argmin(d)))
        reference = metric.distances(Q, P, q, p)
        assert abs(d[i] - reference.min()) <= 1e-12 * max(1.0, reference.min())
        np.testing.assert_allclose(d, reference, rtol=1e-12, atol=1e-12)
    assert np.median(visited) < n / 2, "the index evaluates most states: it prunes nothing"


def test_search_tree_uses_the_index_and_agrees_with_its_scan() -> None:
    """A real search tree (push_rrt on seven_objects): Tree.nearest (the index) and Tree.scan (numpy) agree."""
    scene = planner.load_scene(planner.scenes_dir() / "seven_objects.yaml")
    problem = PlanningProblem.for_algorithm(scene, "push_rrt")
    result = planner.plan(problem, "push_rrt", seed=3, max_iterations=600)
    nodes = result.tree
    tree = Tree(nodes.q.shape[1], nodes.poses.shape[1])
    for i in range(len(nodes.q)):
        tree.add(nodes.q[i], nodes.poses[i], int(nodes.parent[i]), None)
    rng = np.random.default_rng(0)
    from planner.planning.sampling import StateSampler

    sampler = StateSampler(problem, rng)
    for _ in range(200):
        s = sampler.sample()
        a, b = tree.nearest(problem.metric, s.q, s.poses), tree.scan(problem.metric, s.q, s.poses)
        if a != b:  # only a tie in the last bits may differ
            d = problem.metric.distances(nodes.q[[a, b]], nodes.poses[[a, b]], s.q, s.poses)
            assert abs(d[0] - d[1]) <= 1e-12 * d.max(), (a, b, d)
    assert tree._index is not None and len(tree._index) == tree.size
