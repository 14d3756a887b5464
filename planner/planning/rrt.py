r"""The kinodynamic RRT over the joint state of the arm and the objects: the paper's Algorithm 1.

State ``x = (q, o_1, …, o_M)``: the arm configuration and every object's ``(x, y, θ)``.
Each iteration samples a state uniformly (rejecting invalid ones, :class:`~.sampling.StateSampler`),
finds the nearest tree node under the weighted metric (:class:`~.metric.Metric`, Sec. III-D),
samples ``k`` actions, propagates each with :class:`~.propagation.Propagator` (Alg. 2), and keeps
the one that ends nearest the sample. It stops when a state in the goal region is reached
(checked after every physics step), or when the budget is spent.

Registered as ``pc_rrt``, exactly as published (k = 3, uniform sampling, no bias, by the default
:class:`~.settings.PlannerSettings`), and as ``static_rrt``, the paper's first baseline: the same
search in a scene where every object but the goal object is a static obstacle
(:func:`~.problem.static_scene`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..engine.native import NativeUnavailable
from .metric import Metric
from .nearest import MetricTree
from .problem import PlanningProblem
from .settings import PUSH_RRT_SETTINGS, ArmSampling
from .propagation import Action, PropagatedStep, Propagation, PropagationEnd
from .pushes import ObjectPushes
from .registry import PlannerInfo, register
from .sampling import StateSampler
from .search import Search
from .types import PlanAction, PlanResult, PlanState, SearchTree, StopReason

__all__ = ["Tree", "plan_rrt", "PUSH_RRT_SETTINGS"]


class Tree:
    """The search tree in preallocated arrays: configurations, object poses, parents, edges.

    Nearest-neighbour queries go to an exact k-d tree in the compiled library (:class:`~.nearest.MetricTree`),
    filled as nodes are added. Where the library cannot be built they scan every node with numpy; then
    nodes whose object poses equal their parent's (the arm moved through free space) share one entry
    of :attr:`layouts`, the distinct object arrangements, and the scan computes the objects' part of
    the metric once per arrangement, not once per node.
    """

    def __init__(self, nq: int, m: int, capacity: int = 1024) -> None:
        self.q = np.zeros((capacity, nq))
        self.poses = np.zeros((capacity, m, 3))
        self.parent = np.full(capacity, -1, dtype=np.int64)
        self.layout = np.zeros(capacity, dtype=np.int64)
        """Each node's index into :attr:`layouts`."""
        self.layouts = np.zeros((capacity, m, 3))
        """The distinct object arrangements (the first :attr:`n_layouts` rows), (·, M, 3)."""
        self.n_layouts = 0
        self.edges: list[tuple[Action, list[PropagatedStep]] | None] = []
        self.size = 0
        self._scratch: tuple[np.ndarray, np.ndarray] | None = None
        self._index: MetricTree | None = None
        self._indexed_metric: Metric | None = None
        self._scan = False  # no compiled library: nearest() scans

    def add(self, q: np.ndarray, poses: np.ndarray, parent: int, edge: tuple[Action, list[PropagatedStep]] | None) -> int:
        """Append a node (its state, parent index and the edge that reached it); return its index."""
        if self.size == len(self.q):
            grow = len(self.q)
            self.q = np.concatenate([self.q, np.zeros_like(self.q[:grow])])
            self.poses = np.concatenate([self.poses, np.zeros_like(self.poses[:grow])])
            self.parent = np.concatenate([self.parent, np.full(grow, -1, dtype=np.int64)])
            self.layout = np.concatenate([self.layout, np.zeros(grow, dtype=np.int64)])
        i = self.size
        self.q[i] = q
        self.poses[i] = poses
        self.parent[i] = parent
        if parent >= 0 and np.array_equal(self.poses[parent], self.poses[i]):
            self.layout[i] = self.layout[parent]
        else:
            if self.n_layouts == len(self.layouts):
                self.layouts = np.concatenate([self.layouts, np.zeros_like(self.layouts)])
            self.layouts[self.n_layouts] = self.poses[i]
            self.layout[i] = self.n_layouts
            self.n_layouts += 1
        self.edges.append(edge)
        self.size += 1
        return i

    def nearest(self, metric: Metric, q: np.ndarray, poses: np.ndarray) -> int:
        """The index of the node nearest ``(q, poses)`` under ``metric`` (exact; the first of equals).

        The k-d tree is built on the first query (with the nodes so far) and kept up to date after it,
        so a tree only drawn (the OMPL peer's) never builds one.
        """
        if not self._scan:
            index = self._index
            if index is None or self._indexed_metric is not metric:
                try:
                    index = self._index = MetricTree(metric, self.q.shape[1], self.poses.shape[1])
                    self._indexed_metric = metric
                except NativeUnavailable:
                    self._scan = True
            if index is not None and not self._scan:
                for i in range(len(index), self.size):
                    index.add(self.q[i], self.poses[i])
                return index.nearest(q, poses)
        return self.scan(metric, q, poses)

    def scan(self, metric: Metric, q: np.ndarray, poses: np.ndarray) -> int:
        """:meth:`nearest` by a scan over every node with numpy: the arm's part over every node, the
        objects' part over the distinct arrangements only."""
        n, L = self.size, self.n_layouts
        dq, dp = self.scratch()
        d = metric.arm_distances(self.q[:n], q, dq)
        if poses.size:
            d += metric.object_distances(self.layouts[:L], poses, dp)[self.layout[:n]]
        return int(np.argmin(d))

    def scratch(self) -> tuple[np.ndarray, np.ndarray]:
        """Work arrays as large as the tree, for :meth:`~.metric.Metric.distances` (kept between queries)."""
        if self._scratch is None or len(self._scratch[0]) < self.size:
            self._scratch = (np.empty_like(self.q), np.empty_like(self.poses))
        return self._scratch

    def frozen(self) -> SearchTree:
        """A copy of the nodes, for drawing."""
        n = self.size
        return SearchTree(self.q[:n].copy(), self.poses[:n].copy(), self.parent[:n].copy())

    def path_to(self, node: int, dt: float) -> tuple[list[PlanState], list[PlanAction]]:
        """The states (one per physics step) and actions from the root to ``node``."""
        chain = []
        while node > 0:
            chain.append(node)
            node = int(self.parent[node])
        chain.reverse()
        states = [PlanState(0.0, self.q[0].copy(), self.poses[0].copy(), ())]
        actions = []
        for n in chain:
            action, steps = self.edges[n]  # type: ignore[misc]
            start = len(states) - 1
            for s in steps:
                states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
            actions.append(PlanAction(action, start, len(states) - 1))
        return states, actions


def plan_rrt(problem: PlanningProblem, search: Search) -> PlanResult:
    """Grow the kinodynamic RRT of Alg. 1 in ``problem`` until the goal is reached or ``search`` stops."""
    settings, propagator, metric = problem.settings, problem.propagator, problem.metric
    rng = search.rng
    start = problem.start
    q0, p0 = start.q, start.poses
    tree = Tree(len(q0), len(p0))
    tree.add(q0, p0, -1, None)
    search.tree_size = 1
    if search.best_goal_distance == 0.0:
        return search.finish(reason=StopReason.SOLVED, states=[PlanState(0.0, q0, p0, ())], tree=tree.frozen())

    sampler = StateSampler(problem, rng)
    reported = [0]  # tree nodes already streamed through progress

    def new_nodes() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        Q, P = tree.q[reported[0]:tree.size].copy(), tree.poses[reported[0]:tree.size]
        parents = tree.parent[reported[0]:tree.size].copy()
        reported[0] = tree.size
        return Q, P, parents

    search.new_nodes = new_nodes

    def propagate(node: int, action: Action) -> Propagation:
        """Apply ``action`` from tree node ``node``, counted in the search's statistics (a robust search refuses a
        push of the goal object whose outcome its sampled models scatter: it reaches nothing)."""
        prop = propagator.propagate(tree.q[node], tree.poses[node], action, stop=problem.goal_test)
        search.propagations += 1
        search.physics_steps += len(prop.steps)
        return goals.checked(node, prop)

    def grow(parent: int, action: Action, prop: Propagation) -> int:
        """Add the node ``prop`` (with steps) reached from ``parent``; return its index."""
        final = prop.steps[-1]
        node = tree.add(final.q, final.poses, parent, (replace(action, duration=len(prop.steps) * propagator.dt),
                                                       prop.steps))
        search.tree_size = tree.size
        search.best_goal_distance = min(search.best_goal_distance, problem.goal_distance(final.q, final.poses))
        return node

    pushes = ObjectPushes(problem) if settings.object_pushes > 0 and problem.goal_index is not None else None
    pushed = 0  # extensions that were object-centric pushes
    goal_node = -1
    from .robust import goal_test   # robust.py imports this module to register robust_push_rrt

    goals = goal_test(problem, search, tree)
    while True:
        reason = search.interrupted() or search.exhausted() or goals.out_of_patience()
        if reason is not None:
            break
        search.iterations += 1
        target = sampler.sample()
        search.sample_failures = sampler.failures
        near = tree.nearest(metric, target.q, target.poses)
        if pushes is not None and rng.uniform() < settings.object_pushes:
            sequence = pushes.actions(rng, tree.q[near], tree.poses[near], settings.actions)
            if sequence:
                pushed += 1
                node = near
                for action in sequence:  # each leg a node of its own: the tree keeps what it reached
                    prop = propagate(node, action)
                    if not prop.steps:
                        break
                    node = grow(node, action, prop)
                    if prop.end == PropagationEnd.GOAL:
                        goal_node = goals.accepted(node)
                        break
                    if prop.end != PropagationEnd.COMPLETED:
                        break
                if goal_node >= 0:
                    reason = StopReason.SOLVED
                    break
                continue
        best: tuple[float, Action, Propagation] | None = None
        for _ in range(settings.k):
            action = propagator.sample_action(rng, settings.actions)
            prop = propagate(near, action)
            if not prop.steps:
                continue
            if prop.end == PropagationEnd.GOAL:
                best = (-1.0, action, prop)
                break
            final = prop.steps[-1]
            d = float(metric.distances(final.q[None], final.poses[None], target.q, target.poses)[0])
            if best is None or d < best[0]:
                best = (d, action, prop)
        if best is None:
            continue
        _, action, prop = best
        node = grow(near, action, prop)
        if prop.end == PropagationEnd.GOAL and goals.accepted(node) >= 0:
            goal_node, reason = node, StopReason.SOLVED
            break

    goal_node, reason = goals.settled(goal_node, reason)
    states, actions = tree.path_to(goal_node, propagator.dt) if goal_node >= 0 else ([], [])
    extra = {"object_pushes": pushed, "ik_failures": sampler.ik_failures} if pushes is not None or \
        settings.arm_sampling != ArmSampling.JOINT_SPACE else {}
    return search.finish(reason=reason, states=states, actions=actions, tree=tree.frozen(), **extra, **goals.stats())


register(PlannerInfo("pc_rrt", "PC-RRT", "the paper's planner: a kinodynamic RRT through the pushing physics (Alg. 1)",
                     in_paper=True, color="#2ca02c"), plan_rrt)
register(PlannerInfo("static_rrt", "Static RRT", "the paper's first baseline: PC-RRT with every object but the goal "
                     "object static", static_objects=True, in_paper=True, color="#9467bd"), plan_rrt)
register(PlannerInfo("push_rrt", "Push-RRT", "PC-RRT with joint-space arm samples that need only the arm valid, goal and "
                     "target bias, and object-centric pushes among its actions", color="#d62728", settings=PUSH_RRT_SETTINGS), plan_rrt)
