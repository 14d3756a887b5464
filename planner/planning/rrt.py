r"""The kinodynamic RRT over the joint state of the arm and the objects: the paper's Algorithm 1.

State ``x = (q, o_1, …, o_M)``: the arm configuration and every object's ``(x, y, θ)``.
Each iteration samples a state uniformly (rejecting invalid ones), finds the nearest tree node
under the weighted metric (Sec. III-D)

.. math:: \mathrm{Dist}(x, x') = w_q \|q - q'\| + \sum_i w_i \|o_i - o'_i\|,

with ``‖o − o′‖ = √(Δx² + Δy² + (s_θ Δθ)²)`` (angles wrapped) and the goal object weighted
higher, samples ``k`` actions, propagates each with :class:`~planner.propagation.Propagator`
(Alg. 2), and keeps the one that ends nearest the sample. It stops when a state in the goal
region is reached (checked after every physics step), or when the budget is spent.

Static RRT (the paper's first baseline) is the same search in a scene where every object but
the goal object is a static obstacle (:func:`static_scene`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Protocol

import numpy as np

from ..collision import CollisionSettings, CollisionWorld
from ..errors import InvalidStateError, RearrangementError
from ..physics import PhysicsSettings, PushingModel
from .propagation import Action, ActionBounds, Propagation, PropagatedStep, Propagator
from ..registry import PlannerInfo, register
from ..scene import ObjectGoal, Obstacle, RobotGoal, Scene

__all__ = ["PlannerSettings", "PlanResult", "PlanState", "PlanAction", "Tree", "weighted_distance", "plan_rrt", "make_propagator", "static_scene", "goal_distance"]


@dataclass(frozen=True)
class PlannerSettings:
    """Named settings of the RRT, with the paper's values where it gives them.

    Attributes:
        k: control samples per extension (the paper: 3).
        weight_arm: ``w_q`` of the distance metric (per radian).
        weight_object: ``w_i`` of each object but the goal object (per metre).
        weight_goal_object: ``w_G``, higher: the planner prefers moving the goal object.
        angle_scale: metres per radian of an object's turn in the metric.
        goal_bias: probability of sampling the goal object inside the goal region (0: the paper).
        actions: bounds that actions are drawn from.
        physics: the pushing physics' settings.
        max_sample_attempts: rejection-sampling attempts for one valid random state.
        progress_interval: seconds between progress reports (0.4: at least twice a second).
    """

    k: int = 3
    weight_arm: float = 1.0
    weight_object: float = 1.0
    weight_goal_object: float = 10.0
    angle_scale: float = 0.05
    goal_bias: float = 0.0
    actions: ActionBounds = ActionBounds()
    physics: PhysicsSettings = PhysicsSettings()
    max_sample_attempts: int = 1000
    progress_interval: float = 0.4


@dataclass(frozen=True)
class PlanState:
    """One state of a plan: time, arm configuration, object poses, contacts (link, object)."""

    t: float
    q: np.ndarray
    poses: np.ndarray
    contacts: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class PlanAction:
    """An action of a plan and the state indices it spans (``start`` to ``end``, inclusive)."""

    action: Action
    start: int
    end: int


@dataclass
class PlanResult:
    """What a planner returns.

    Attributes:
        success: whether the goal was reached.
        reason: why not (budget spent, cancelled, ...), or ``""``.
        plan_time: seconds spent planning.
        states: the path, one state per physics step (the start first).
        actions: the actions along the path, with the states they span.
        stats: iterations, tree size, propagations, path lengths, object displacement.
        tree: for drawing: ``{"q": (N, nq), "poses": (N, M, 3), "parent": (N,)}``.
    """

    success: bool
    reason: str
    plan_time: float
    algorithm: str
    seed: int | None
    scene: Scene
    states: list[PlanState] = field(default_factory=list)
    actions: list[PlanAction] = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    tree: dict | None = None


class Cancel(Protocol):
    def is_set(self) -> bool: ...


class Tree:
    """The search tree in preallocated arrays: configurations, object poses, parents, edges."""

    def __init__(self, nq: int, m: int, capacity: int = 1024) -> None:
        self.q = np.zeros((capacity, nq))
        self.poses = np.zeros((capacity, m, 3))
        self.parent = np.full(capacity, -1, dtype=np.int64)
        self.edges: list[tuple[Action, list[PropagatedStep]] | None] = []
        self.size = 0
        self._scratch_q: np.ndarray | None = None
        self._scratch_p: np.ndarray | None = None

    def add(self, q: np.ndarray, poses: np.ndarray, parent: int, edge: tuple[Action, list[PropagatedStep]] | None) -> int:
        if self.size == len(self.q):
            grow = len(self.q)
            self.q = np.concatenate([self.q, np.zeros_like(self.q[:grow])])
            self.poses = np.concatenate([self.poses, np.zeros_like(self.poses[:grow])])
            self.parent = np.concatenate([self.parent, np.full(grow, -1, dtype=np.int64)])
        i = self.size
        self.q[i] = q
        self.poses[i] = poses
        self.parent[i] = parent
        self.edges.append(edge)
        self.size += 1
        return i

    def distances(self, q: np.ndarray, poses: np.ndarray, weights_objects: np.ndarray, weight_arm: float,
                  angle_scale: float) -> np.ndarray:
        """Weighted distance from every node to ``(q, poses)``: :func:`weighted_distance`, in place.

        Works in scratch arrays kept with the tree, so a query over 100,000 nodes allocates
        only its result.
        """
        n = self.size
        if self._scratch_q is None or len(self._scratch_q) < n:
            self._scratch_q = np.empty_like(self.q)
            self._scratch_p = np.empty_like(self.poses)
        dq = self._scratch_q[:n]
        np.subtract(self.q[:n], q, out=dq)
        np.multiply(dq, dq, out=dq)
        d = dq.sum(axis=1)
        np.sqrt(d, out=d)
        d *= weight_arm
        if poses.size:
            dp = self._scratch_p[:n]
            np.subtract(self.poses[:n], poses, out=dp)
            th = dp[:, :, 2]
            th += np.pi
            np.mod(th, 2 * np.pi, out=th)
            th -= np.pi
            th *= angle_scale
            np.multiply(dp, dp, out=dp)
            per_object = dp.sum(axis=2)
            np.sqrt(per_object, out=per_object)
            d += per_object @ weights_objects
        return d


def weighted_distance(Q: np.ndarray, P: np.ndarray, q: np.ndarray, poses: np.ndarray, weights_objects: np.ndarray,
                      weight_arm: float, angle_scale: float) -> np.ndarray:
    """Return ``Dist`` (Sec. III-D) from each of the states ``(Q (n, nq), P (n, M, 3))`` to ``(q, poses)``."""
    d = weight_arm * np.sqrt(((Q - q) ** 2).sum(axis=1))
    if poses.size:
        delta = P - poses
        dtheta = (delta[:, :, 2] + np.pi) % (2 * np.pi) - np.pi
        per_object = np.sqrt(delta[:, :, 0] ** 2 + delta[:, :, 1] ** 2 + (angle_scale * dtheta) ** 2)
        d = d + per_object @ weights_objects
    return d


def static_scene(scene: Scene) -> Scene:
    """Return the scene with every object but the goal object made a static obstacle (Static RRT)."""
    if not isinstance(scene.goal, ObjectGoal):
        return replace(scene, objects=(), obstacles=scene.obstacles + tuple(_as_obstacle(scene, o) for o in scene.objects))
    keep = tuple(o for o in scene.objects if o.name == scene.goal.object)
    fixed = tuple(_as_obstacle(scene, o) for o in scene.objects if o.name != scene.goal.object)
    return replace(scene, objects=keep, obstacles=scene.obstacles + fixed)


def _as_obstacle(scene: Scene, obj) -> Obstacle:
    g = obj.geometry()
    x, y, th = obj.pose
    c, s = math.cos(th), math.sin(th)
    bx, by, bz = g.box_center
    return Obstacle(name=obj.name, shape=obj.shape, size=obj.size, mesh=obj.mesh, scale=obj.scale, color=obj.color,
                    pose=(x + c * bx - s * by, y + s * bx + c * by, scene.table.height + bz, th))


def goal_distance(scene: Scene, q: np.ndarray, poses: np.ndarray) -> float:
    """Return how far a state is from the goal region (0 inside it)."""
    goal = scene.goal
    if isinstance(goal, ObjectGoal):
        i = scene.object_index(goal.object)
        return max(0.0, float(np.hypot(*(poses[i, :2] - np.asarray(goal.position)))) - goal.radius)
    assert isinstance(goal, RobotGoal)
    return max(0.0, float(np.linalg.norm(np.asarray(q) - np.asarray(goal.configuration))) - goal.tolerance)


class _Sampler:
    """Uniform valid states: the arm within its limits, objects anywhere on the table."""

    def __init__(self, scene: Scene, world: CollisionWorld, settings: PlannerSettings, rng: np.random.Generator) -> None:
        self.scene, self.world, self.settings, self.rng = scene, world, settings, rng
        (x0, y0), (sx, sy) = scene.table.position, scene.table.size
        self.lo = np.array([x0 - sx / 2, y0 - sy / 2])
        self.hi = np.array([x0 + sx / 2, y0 + sy / 2])
        self.m = len(scene.objects)
        self.goal_index = scene.object_index(scene.goal.object) if isinstance(scene.goal, ObjectGoal) else None

    def sample(self) -> tuple[np.ndarray, np.ndarray]:
        rng, robot = self.rng, self.world.robot
        for _ in range(self.settings.max_sample_attempts):
            q = rng.uniform(robot.lower, robot.upper)
            poses = np.column_stack([rng.uniform(self.lo[0], self.hi[0], self.m), rng.uniform(self.lo[1], self.hi[1], self.m),
                                     rng.uniform(-np.pi, np.pi, self.m)]) if self.m else np.zeros((0, 3))
            if self.goal_index is not None and self.settings.goal_bias > 0 and rng.uniform() < self.settings.goal_bias:
                goal = self.scene.goal
                r = goal.radius * math.sqrt(rng.uniform())  # type: ignore[union-attr]
                a = rng.uniform(-math.pi, math.pi)
                poses[self.goal_index, :2] = np.asarray(goal.position) + r * np.array([math.cos(a), math.sin(a)])  # type: ignore[union-attr]
            if self.world.is_valid(q, poses):
                return q, poses
        # Rejection failed (a crowded table): keep the last sample; distances still guide the search.
        return q, poses


def check_problem(scene: Scene, world: CollisionWorld, propagator: Propagator) -> None:
    """Raise :class:`InvalidStateError` for a start state or goal the planner cannot use."""
    q0, p0 = np.asarray(scene.robot.start), scene.start_poses()
    where = f"{scene.source}: " if scene.source else ""
    v = world.violations(q0, p0)
    if v:
        raise InvalidStateError(f"{where}robot.start: the start state is invalid: {v[0].describe(world.settings.penetration_tolerance)}")
    err = propagator.plane_error(q0)
    if err > 10 * propagator.tolerance:
        raise InvalidStateError(f"{where}robot.start: the hand is not on the push plane with its paddle upright "
                                f"(off by {err:.3g}); start from a configuration on the plane")
    if isinstance(scene.goal, ObjectGoal):
        robot = world.robot
        target = (scene.goal.position[0], scene.goal.position[1], scene.push_plane_z)
        rng = np.random.default_rng(0)
        seeds = [q0] + [robot.random_configuration(rng) for _ in range(30)]
        for seed in seeds:
            _, ok = robot.inverse_kinematics(robot.end_effector, target, seed, axes=[(tuple(propagator.up_axis), (0, 0, 1))],
                                             max_iterations=100, tolerance=1e-4)
            if ok:
                return
        raise InvalidStateError(f"{where}goal.position: the goal region at [{scene.goal.position[0]:g}, {scene.goal.position[1]:g}] "
                                f"is out of the arm's reach on the push plane")


def make_propagator(scene: Scene, algorithm: str, settings: PlannerSettings):
    """Return ``(propagator, search_scene, to_search, from_search)`` for an algorithm.

    ``search_scene`` is the scene the algorithm searches (Static RRT: the goal object alone);
    ``to_search``/``from_search`` convert (M, 3) object poses between the two scenes.
    """
    if algorithm not in ("pc_rrt", "static_rrt", "ompl_rrt"):  # ompl_rrt (planner.peers): the full scene, as pc_rrt
        raise RearrangementError(f"unknown algorithm {algorithm!r} (pc_rrt, static_rrt, ompl_rrt)")
    search_scene = static_scene(scene) if algorithm == "static_rrt" else scene
    world = CollisionWorld(search_scene, settings=CollisionSettings(penetration_tolerance=settings.physics.penetration_tolerance))
    model = PushingModel(search_scene, world, settings.physics)
    propagator = Propagator(search_scene, model)
    if search_scene is scene:
        return propagator, search_scene, (lambda poses: poses), (lambda poses: poses)
    keep = [scene.object_index(n) for n in search_scene.object_names]

    def to_search(poses: np.ndarray) -> np.ndarray:
        return np.asarray(poses)[keep].copy()

    def from_search(poses: np.ndarray) -> np.ndarray:
        return _full_poses(scene, search_scene, poses)

    return propagator, search_scene, to_search, from_search


def plan_rrt(scene: Scene, *, algorithm: str = "pc_rrt", time_budget: float = 60.0, max_iterations: int | None = None,
             seed: int | None = 0, settings: PlannerSettings = PlannerSettings(),
             progress: Callable[[dict], None] | None = None, cancel: Cancel | None = None) -> PlanResult:
    """Plan with the kinodynamic RRT (``pc_rrt``) or its Static RRT baseline (``static_rrt``).

    Raises:
        InvalidStateError: the start state is invalid or the goal cannot be reached by the arm.
        RearrangementError: a budget is not positive, or the algorithm is unknown.
    """
    if not time_budget > 0:
        raise RearrangementError(f"the time budget must be positive, got {time_budget!r}")
    if max_iterations is not None and max_iterations <= 0:
        raise RearrangementError(f"the iteration budget must be positive, got {max_iterations!r}")
    if algorithm not in ("pc_rrt", "static_rrt"):  # make_propagator also knows ompl_rrt, which plan_rrt does not run
        raise RearrangementError(f"unknown algorithm {algorithm!r} (pc_rrt, static_rrt)")
    started = time.perf_counter()
    propagator, search_scene, _, _ = make_propagator(scene, algorithm, settings)
    world = propagator.model.world
    check_problem(search_scene, world, propagator)

    rng = np.random.default_rng(seed)
    q0, p0 = np.asarray(search_scene.robot.start, dtype=float), search_scene.start_poses()
    tree = Tree(len(q0), len(p0))
    tree.add(q0, p0, -1, None)
    result = PlanResult(False, "", 0.0, algorithm, seed, scene)
    weights = np.full(len(p0), settings.weight_object)
    if isinstance(search_scene.goal, ObjectGoal):
        weights[search_scene.object_index(search_scene.goal.object)] = settings.weight_goal_object
    best_goal = goal_distance(search_scene, q0, p0)
    if best_goal == 0.0:
        result.success, result.states = True, [PlanState(0.0, q0, p0, ())]
        return _finish(result, scene, search_scene, tree, 0, 0, started)

    sampler = _Sampler(search_scene, world, settings, rng)
    iterations = propagations = steps_total = 0
    last_report = started
    reported = 0  # tree nodes already streamed through ``progress``
    goal_node = -1

    def reached(step: PropagatedStep) -> bool:
        return goal_distance(search_scene, step.q, step.poses) == 0.0

    while True:
        now = time.perf_counter()
        if progress is not None and now - last_report >= settings.progress_interval:
            elapsed = now - started
            progress({"elapsed": elapsed, "iterations": iterations, "tree_size": tree.size, "propagations": propagations,
                      "propagations_per_second": propagations / max(elapsed, 1e-9), "best_goal_distance": best_goal,
                      "new_q": tree.q[reported:tree.size].copy(), "new_goal_xy": _goal_xy(search_scene, tree.poses[reported:tree.size])})
            reported = tree.size
            last_report = now
        if cancel is not None and cancel.is_set():
            result.reason = "cancelled"
            break
        if now - started >= time_budget:
            result.reason = "budget spent"
            break
        if max_iterations is not None and iterations >= max_iterations:
            result.reason = "iteration budget spent"
            break
        iterations += 1
        q_rand, p_rand = sampler.sample()
        near = int(np.argmin(tree.distances(q_rand, p_rand, weights, settings.weight_arm, settings.angle_scale)))
        best: tuple[float, Action, Propagation] | None = None
        for _ in range(settings.k):
            action = propagator.sample_action(rng, settings.actions)
            prop = propagator.propagate(tree.q[near], tree.poses[near], action, stop=reached)
            propagations += 1
            steps_total += len(prop.steps)
            if not prop.steps:
                continue
            if prop.stopped == "goal":
                best = (-1.0, action, prop)
                break
            final = prop.steps[-1]
            d = float(weighted_distance(final.q[None], final.poses[None], q_rand, p_rand, weights,
                                        settings.weight_arm, settings.angle_scale)[0])
            if best is None or d < best[0]:
                best = (d, action, prop)
        if best is None:
            continue
        _, action, prop = best
        applied = replace(action, duration=len(prop.steps) * propagator.dt)
        final = prop.steps[-1]
        node = tree.add(final.q, final.poses, near, (applied, prop.steps))
        best_goal = min(best_goal, goal_distance(search_scene, final.q, final.poses))
        if prop.stopped == "goal":
            goal_node = node
            result.success = True
            break

    if goal_node >= 0:
        _extract(result, tree, goal_node, propagator.dt)
    return _finish(result, scene, search_scene, tree, iterations, propagations, started, steps_total)


def _goal_xy(scene: Scene, poses: np.ndarray) -> np.ndarray | None:
    """The goal object's (N, 2) positions in the world from (N, M, 3) node poses; None without an object goal."""
    if not isinstance(scene.goal, ObjectGoal):
        return None
    return poses[:, scene.object_index(scene.goal.object), :2].copy()


def _extract(result: PlanResult, tree: Tree, node: int, dt: float) -> None:
    chain = []
    while node > 0:
        chain.append(node)
        node = int(tree.parent[node])
    chain.reverse()
    states = [PlanState(0.0, tree.q[0].copy(), tree.poses[0].copy(), ())]
    actions = []
    for n in chain:
        action, steps = tree.edges[n]  # type: ignore[misc]
        start = len(states) - 1
        for s in steps:
            states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
        actions.append(PlanAction(action, start, len(states) - 1))
    result.states, result.actions = states, actions


def _full_poses(scene: Scene, search_scene: Scene, poses: np.ndarray) -> np.ndarray:
    """Object poses of the full scene from those of the search scene (Static RRT keeps the rest fixed)."""
    if search_scene is scene:
        return poses
    full = scene.start_poses()
    for j, name in enumerate(search_scene.object_names):
        full[scene.object_index(name)] = poses[j]
    return full


def _finish(result: PlanResult, scene: Scene, search_scene: Scene, tree: Tree, iterations: int, propagations: int,
            started: float, steps_total: int = 0) -> PlanResult:
    result.plan_time = time.perf_counter() - started
    if search_scene is not scene:
        result.states = [replace(s, poses=_full_poses(scene, search_scene, s.poses)) for s in result.states]
    result.tree = {"q": tree.q[:tree.size].copy(), "poses": tree.poses[:tree.size].copy(), "parent": tree.parent[:tree.size].copy()}
    result.stats = {"iterations": iterations, "tree_size": tree.size, "propagations": propagations, "physics_steps": steps_total}
    result.stats.update(path_metrics(scene, result.states))
    return result


def path_metrics(scene: Scene, states: list[PlanState]) -> dict:
    """Manipulator path length (joint space, rad; end effector, m) and total object displacement (m)."""
    if len(states) < 2:
        return {"path_length_joint": 0.0, "path_length_hand": 0.0, "object_displacement": 0.0}
    from ..scene import build_robot

    robot = build_robot(scene)
    Q = np.array([s.q for s in states])
    P = np.array([s.poses for s in states])
    hand = np.array([robot.frame_pose(robot.end_effector, q)[:3, 3] for q in Q])
    return {
        "path_length_joint": float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum()),
        "path_length_hand": float(np.linalg.norm(np.diff(hand, axis=0), axis=1).sum()),
        "object_displacement": float(np.linalg.norm(np.diff(P[:, :, :2], axis=0), axis=2).sum()) if P.size else 0.0,
    }


register(PlannerInfo("pc_rrt", "PC-RRT", "the paper's planner: a kinodynamic RRT through the pushing physics (Alg. 1)",
                     color="#2ca02c"),
         lambda scene, **kw: plan_rrt(scene, algorithm="pc_rrt", **kw))
register(PlannerInfo("static_rrt", "Static RRT", "the paper's first baseline: PC-RRT with every object but the goal "
                     "object static", color="#9467bd"),
         lambda scene, **kw: plan_rrt(scene, algorithm="static_rrt", **kw))
