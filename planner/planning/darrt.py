"""The DARRT baseline as the paper implements it (Sec. V-A1; Barry, Kaelbling, Lozano-Pérez 2012).

A tree over the same state space (arm configuration and object poses), grown with three
primitives instead of physics:

* **Transit**: the arm moves in a straight line in joint space, free of collision with everything.
* **RRTTransit**: the arm moves along a path found by RRT-Connect in joint space (capped at
  15 s), free of collision with everything.
* **Push**: the object is caged in the hand and moves rigidly with it along a straight line from
  its pose to a sampled pose (position and heading interpolated); the arm follows with the hand
  on the push plane, paddle upright. Collisions count with the table, obstacles and the other
  objects, not with the pushed one.

Each iteration samples, with equal probability, a new arm configuration (then Transit, or
RRTTransit if the straight line collides), a new pose for the goal object, or a new pose for
one other movable object (then RRTTransit to a caging configuration behind the object, and
Push). The search ends when a push leaves the goal object in the goal region.

The RRT-Connect inside RRTTransit is our own short implementation on our collision checker
(the paper used its own too); OMPL is an optional peer, not a dependency of the baselines.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..collision import CollisionSettings, CollisionWorld
from ..errors import RearrangementError
from .propagation import Propagator
from ..registry import PlannerInfo, register
from .rrt import Cancel, PlannerSettings, PlanResult, PlanState, check_problem, goal_distance, path_metrics
from ..scene import ObjectGoal, Scene

__all__ = ["DarrtSettings", "plan_darrt", "rrt_connect"]


@dataclass(frozen=True)
class DarrtSettings:
    """Primitive resolutions and caps (SI units)."""

    rrt_transit_cap: float = 15.0      # s, the paper's cap for one RRTTransit
    joint_step: float = 0.03           # rad, collision-check resolution along joint-space segments
    connect_step: float = 0.25         # rad, RRT-Connect extension length
    push_step: float = 0.005           # m, resolution of a push (one state per step, like a physics step)
    push_turn_step: float = 0.05       # rad, largest heading change per push step
    standoff: float = 0.004            # m, gap between the paddle and the object when caging it
    state_dt: float = 0.05             # s, time between consecutive states of the output plan


@dataclass
class _Node:
    q: np.ndarray
    poses: np.ndarray
    parent: int
    edge: list[PlanState] = field(default_factory=list)   # states after the parent's, up to this node


class _Stop(Exception):
    """The budget is spent or the search was cancelled."""


def rrt_connect(q_start: np.ndarray, q_goal: np.ndarray, valid: Callable[[np.ndarray], bool], robot, rng: np.random.Generator,
                deadline: float, step: float, resolution: float, should_stop: Callable[[], None]) -> list[np.ndarray] | None:
    """A joint-space path from ``q_start`` to ``q_goal`` (both valid) by RRT-Connect, or None by ``deadline``."""

    def segment_ok(a: np.ndarray, b: np.ndarray) -> bool:
        n = max(1, int(math.ceil(np.abs(b - a).max() / resolution)))
        return all(valid(a + (b - a) * (i / n)) for i in range(1, n + 1))

    trees = [([np.asarray(q_start, float)], [-1]), ([np.asarray(q_goal, float)], [-1])]
    if segment_ok(trees[0][0][0], trees[1][0][0]):
        return [trees[0][0][0], trees[1][0][0]]

    def nearest(nodes: list[np.ndarray], q: np.ndarray) -> int:
        return int(np.argmin(np.linalg.norm(np.asarray(nodes) - q, axis=1)))

    def extend(tree, q: np.ndarray) -> tuple[str, int]:
        nodes, parents = tree
        i = nearest(nodes, q)
        d = q - nodes[i]
        dist = float(np.linalg.norm(d))
        new = q if dist <= step else nodes[i] + d * (step / dist)
        if not segment_ok(nodes[i], new):
            return "trapped", -1
        nodes.append(new)
        parents.append(i)
        return ("reached" if dist <= step else "advanced"), len(nodes) - 1

    def path_of(tree, i: int) -> list[np.ndarray]:
        nodes, parents = tree
        out = []
        while i >= 0:
            out.append(nodes[i])
            i = parents[i]
        return out[::-1]

    a, b = 0, 1
    while time.perf_counter() < deadline:
        should_stop()
        q_rand = robot.random_configuration(rng)
        status, i = extend(trees[a], q_rand)
        if status != "trapped":
            target = trees[a][0][i]
            while True:
                status2, j = extend(trees[b], target)
                if status2 != "advanced":
                    break
            if status2 == "reached":
                pa, pb = path_of(trees[a], i), path_of(trees[b], j)
                path = pa + pb[::-1][1:]
                return path if a == 0 else path[::-1]
        a, b = b, a
    return None


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def plan_darrt(scene: Scene, *, time_budget: float = 60.0, max_iterations: int | None = None, seed: int | None = 0,
               settings: PlannerSettings = PlannerSettings(), darrt: DarrtSettings = DarrtSettings(),
               progress: Callable[[dict], None] | None = None, cancel: Cancel | None = None) -> PlanResult:
    """Plan with DARRT's primitives (see the module docstring); same result type as :func:`planner.rrt.plan_rrt`."""
    if not time_budget > 0:
        raise RearrangementError(f"the time budget must be positive, got {time_budget!r}")
    if not isinstance(scene.goal, ObjectGoal):
        raise RearrangementError("darrt plans for object goals only (the goal names an object and a region)")
    started = time.perf_counter()
    deadline = started + time_budget
    world = CollisionWorld(scene, settings=CollisionSettings(penetration_tolerance=settings.physics.penetration_tolerance))
    propagator = Propagator(scene, settings=settings.physics)
    check_problem(scene, world, propagator)
    robot = world.robot
    rng = np.random.default_rng(seed)
    goal_index = scene.object_index(scene.goal.object)
    m = len(scene.objects)
    (cx, cy), (sx, sy) = scene.table.position, scene.table.size
    footprints = [o.geometry().footprint for o in scene.objects]
    up_local = tuple(propagator.up_axis)
    face_local = (0.0, 1.0, 0.0)   # the paddle's face normal in the hand frame (its thin axis)
    hand_half = 0.02               # half the paddle's thickness along its face normal

    nodes = [_Node(np.asarray(scene.robot.start, float), scene.start_poses(), -1)]
    result = PlanResult(False, "", 0.0, "darrt", seed, scene)
    counters = {"iterations": 0, "primitives": 0, "steps": 0}
    best = [goal_distance(scene, nodes[0].q, nodes[0].poses)]
    last_report = [started]

    def should_stop() -> None:
        now = time.perf_counter()
        if progress is not None and now - last_report[0] >= settings.progress_interval:
            elapsed = now - started
            progress({"elapsed": elapsed, "iterations": counters["iterations"], "tree_size": len(nodes),
                      "propagations": counters["primitives"],
                      "propagations_per_second": counters["primitives"] / max(elapsed, 1e-9),
                      "best_goal_distance": best[0]})
            last_report[0] = now
        if cancel is not None and cancel.is_set():
            result.reason = "cancelled"
            raise _Stop
        if now >= deadline:
            result.reason = "budget spent"
            raise _Stop

    def arm_valid(poses: np.ndarray) -> Callable[[np.ndarray], bool]:
        return lambda q: world.is_valid(q, poses)

    def joint_segment(a: np.ndarray, b: np.ndarray, poses: np.ndarray) -> list[np.ndarray] | None:
        n = max(1, int(math.ceil(np.abs(b - a).max() / darrt.joint_step)))
        out = []
        for i in range(1, n + 1):
            q = a + (b - a) * (i / n)
            if not world.is_valid(q, poses):
                return None
            out.append(q)
        return out

    def transit_states(path: list[np.ndarray], poses: np.ndarray) -> list[np.ndarray]:
        qs: list[np.ndarray] = []
        for a, b in zip(path[:-1], path[1:]):
            n = max(1, int(math.ceil(np.abs(b - a).max() / darrt.joint_step)))
            qs.extend(a + (b - a) * (i / n) for i in range(1, n + 1))
        return qs

    def add(parent: int, qs: list[np.ndarray], poses_seq: list[np.ndarray], contacts: list[tuple]) -> int:
        edge = [PlanState(0.0, q, p, c) for q, p, c in zip(qs, poses_seq, contacts)]
        nodes.append(_Node(qs[-1], poses_seq[-1], parent, edge))
        counters["steps"] += len(edge)
        return len(nodes) - 1

    def rrt_transit(parent: int, q_goal: np.ndarray) -> tuple[list[np.ndarray], np.ndarray] | None:
        node = nodes[parent]
        cap = min(deadline, time.perf_counter() + darrt.rrt_transit_cap)
        path = rrt_connect(node.q, q_goal, arm_valid(node.poses), robot, rng, cap, darrt.connect_step, darrt.joint_step,
                           should_stop)
        counters["primitives"] += 1
        if path is None:
            return None
        return transit_states(path, node.poses), node.poses

    def support(i: int, theta: float, d: np.ndarray) -> float:
        """Extent of object i's footprint (at heading theta) along world direction d from its centre."""
        c, s = math.cos(theta), math.sin(theta)
        pts = footprints[i] @ np.array([[c, s], [-s, c]])
        return float((pts @ d).max())

    def hand_target(i: int, pose: np.ndarray, d: np.ndarray) -> np.ndarray:
        r = support(i, pose[2], -d)
        centre = pose[:2] - d * (r + hand_half + darrt.standoff)
        return np.array([centre[0], centre[1], scene.push_plane_z])

    def cage(node: _Node, i: int, d: np.ndarray) -> np.ndarray | None:
        """An arm configuration with the paddle behind object i, facing the push direction d."""
        target = hand_target(i, node.poses[i], d)
        face = (d[0], d[1], 0.0)
        for attempt in range(4):
            seed_q = node.q if attempt == 0 else robot.random_configuration(rng)
            for sign in (1.0, -1.0):
                q, ok = robot.inverse_kinematics(robot.end_effector, target, seed_q,
                                                 axes=[(up_local, (0, 0, 1)), (tuple(sign * v for v in face_local), face)],
                                                 max_iterations=100, tolerance=1e-4)
                if ok and world.is_valid(q, node.poses):
                    return q
        return None

    def push(parent: int, i: int, q0: np.ndarray, p_goal: np.ndarray, d: np.ndarray) -> int | None:
        """Push object i rigidly with the hand from its pose to p_goal; returns the new node (or None)."""
        poses = nodes[parent].poses.copy()
        start = poses[i].copy()
        dtheta = _wrap(float(p_goal[2] - start[2]))
        length = float(np.linalg.norm(p_goal[:2] - start[:2]))
        n = max(1, int(math.ceil(max(length / darrt.push_step, abs(dtheta) / darrt.push_turn_step))))
        hand0 = hand_target(i, start, d)
        offset = hand0[:2] - start[:2]
        qs, seq, contacts = [], [], []
        q = q0
        counters["primitives"] += 1
        for k in range(1, n + 1):
            should_stop()
            s = k / n
            pose = np.array([start[0] + (p_goal[0] - start[0]) * s, start[1] + (p_goal[1] - start[1]) * s,
                             _wrap(start[2] + dtheta * s)])
            a = dtheta * s
            c, sn = math.cos(a), math.sin(a)
            rot = np.array([[c, -sn], [sn, c]])
            target = np.array([*(pose[:2] + rot @ offset), scene.push_plane_z])
            face = rot @ d
            q_new = None
            for sign in (1.0, -1.0):
                cand, ok = robot.inverse_kinematics(robot.end_effector, target, q,
                                                    axes=[(up_local, (0, 0, 1)),
                                                          (tuple(sign * v for v in face_local), (face[0], face[1], 0.0))],
                                                    max_iterations=30, tolerance=1e-4)
                if ok and np.abs(cand - q).max() < 0.3:
                    q_new = cand
                    break
            if q_new is None:
                break
            new_poses = poses.copy()
            new_poses[i] = pose
            bad = [v for v in world.violations(q_new, new_poses)
                   if not (v.kind == "link-object" and v.b == scene.objects[i].name)]
            if bad:
                break
            q, poses = q_new, new_poses
            qs.append(q)
            seq.append(poses)
            contacts.append(((robot.end_effector_name, scene.objects[i].name),))
            if i == goal_index and goal_distance(scene, q, poses) == 0.0:
                break
        if not qs:
            return None
        node = add(parent, qs, seq, contacts)
        best[0] = min(best[0], goal_distance(scene, q, poses))
        return node

    goal_node = -1
    try:
        while goal_node < 0:
            should_stop()
            if max_iterations is not None and counters["iterations"] >= max_iterations:
                result.reason = "iteration budget spent"
                break
            counters["iterations"] += 1
            choice = int(rng.integers(3))
            if choice == 0:  # a new arm configuration: Transit, else RRTTransit
                q_rand = robot.random_configuration(rng)
                near = int(np.argmin([np.linalg.norm(n.q - q_rand) for n in nodes]))
                if not world.is_valid(q_rand, nodes[near].poses):
                    continue
                qs = joint_segment(nodes[near].q, q_rand, nodes[near].poses)
                counters["primitives"] += 1
                if qs is None:
                    found = rrt_transit(near, q_rand)
                    if found is None:
                        continue
                    qs = found[0]
                poses = nodes[near].poses
                add(near, qs, [poses] * len(qs), [()] * len(qs))
                continue
            others = [j for j in range(m) if j != goal_index]
            i = goal_index if choice == 1 or not others else int(rng.choice(others))
            p_rand = np.array([rng.uniform(cx - sx / 2, cx + sx / 2), rng.uniform(cy - sy / 2, cy + sy / 2),
                               rng.uniform(-math.pi, math.pi)])
            dists = [np.linalg.norm(n.poses[i, :2] - p_rand[:2]) + settings.angle_scale * abs(_wrap(n.poses[i, 2] - p_rand[2]))
                     for n in nodes]
            near = int(np.argmin(dists))
            delta = p_rand[:2] - nodes[near].poses[i, :2]
            if np.linalg.norm(delta) < 1e-6:
                continue
            d = delta / np.linalg.norm(delta)
            q_cage = cage(nodes[near], i, d)
            if q_cage is None:
                continue
            reach = rrt_transit(near, q_cage)
            if reach is None:
                continue
            qs, poses = reach
            via = add(near, qs, [poses] * len(qs), [()] * len(qs)) if len(qs) else near
            node = push(via, i, q_cage, p_rand, d)
            if node is not None and goal_distance(scene, nodes[node].q, nodes[node].poses) == 0.0:
                goal_node = node
                result.success = True
    except _Stop:
        pass

    if goal_node >= 0:
        chain = []
        k = goal_node
        while k > 0:
            chain.append(k)
            k = nodes[k].parent
        states = [PlanState(0.0, nodes[0].q.copy(), nodes[0].poses.copy(), ())]
        for k in reversed(chain):
            for s in nodes[k].edge:
                states.append(PlanState(states[-1].t + darrt.state_dt, s.q, s.poses, s.contacts))
        result.states = states
    result.plan_time = time.perf_counter() - started
    result.stats = {"iterations": counters["iterations"], "tree_size": len(nodes), "propagations": counters["primitives"],
                    "physics_steps": counters["steps"]}
    result.stats.update(path_metrics(scene, result.states))
    return result


register(PlannerInfo("darrt", "DARRT", "the paper's second baseline: an RRT over rigid, caged pushes and transit moves "
                     "(Barry et al. 2012)", replays=False, shortcuts=False, color="#1f77b4"), plan_darrt)
