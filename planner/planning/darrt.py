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

import enum
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..collision import ContactKind
from ..scene import Robot
from ..scene.link_shapes import LinkShape, PrimitiveKind, link_shape
from ..scene.shapes import load_mesh
from ..util import sin_cos, wrap_angle
from .problem import PlanningProblem
from .registry import PlannerInfo, register
from .search import Search
from .settings import DarrtSettings
from .types import PlanResult, PlanState, StopReason

__all__ = ["DarrtSettings", "plan_darrt", "rrt_connect"]


@dataclass
class _Node:
    q: np.ndarray
    poses: np.ndarray
    parent: int
    edge: list[PlanState] = field(default_factory=list)   # states after the parent's, up to this node


class _Stop(Exception):
    """The budget is spent or the search was cancelled (``reason`` says which)."""

    def __init__(self, reason: StopReason) -> None:
        super().__init__(reason)
        self.reason = reason


class Extension(enum.Enum):
    """How one RRT-Connect extension of the transit planner ended."""

    TRAPPED = "trapped"     # the segment towards the sample collides: nothing added
    ADVANCED = "advanced"   # a step towards it added
    REACHED = "reached"     # the sample itself added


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

    def extend(tree, q: np.ndarray) -> tuple[Extension, int]:
        nodes, parents = tree
        i = nearest(nodes, q)
        d = q - nodes[i]
        dist = float(np.linalg.norm(d))
        new = q if dist <= step else nodes[i] + d * (step / dist)
        if not segment_ok(nodes[i], new):
            return Extension.TRAPPED, -1
        nodes.append(new)
        parents.append(i)
        return (Extension.REACHED if dist <= step else Extension.ADVANCED), len(nodes) - 1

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
        if status is not Extension.TRAPPED:
            target = trees[a][0][i]
            while True:
                status2, j = extend(trees[b], target)
                if status2 is not Extension.ADVANCED:
                    break
            if status2 is Extension.REACHED:
                pa, pb = path_of(trees[a], i), path_of(trees[b], j)
                path = pa + pb[::-1][1:]
                return path if a == 0 else path[::-1]
        a, b = b, a
    return None


def _support(shape: LinkShape, u: np.ndarray, vertices: np.ndarray | None) -> float:
    """The largest ``u · p`` over the points ``p`` of a shape in its own frame (cylinders and capsules along z)."""
    if shape.kind is PrimitiveKind.SPHERE:
        return shape.radius
    if shape.kind is PrimitiveKind.BOX:
        return float(np.abs(u) @ np.asarray(shape.half_extents))
    if shape.kind is PrimitiveKind.CYLINDER:
        return abs(u[2]) * shape.half_length + shape.radius * math.hypot(u[0], u[1])
    if shape.kind is PrimitiveKind.CAPSULE:
        return abs(u[2]) * shape.half_length + shape.radius
    return float((vertices @ u).max()) if vertices is not None and len(vertices) else 0.0


def hand_half_thickness(robot: Robot, face_local: tuple[float, float, float]) -> float:
    """How far the hand's collision geometry reaches from the end-effector frame along its face normal ``face_local``
    (either way, the larger; m): the geometry of the frame's link and of the links fixed to it."""
    model = robot.model
    ee = model.frames[robot.end_effector]
    own = ee.name if ee.type == pin.FrameType.BODY else model.frames[ee.parentFrame].name
    links = {own} | {f.name for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == ee.parentJoint
                     and model.frames[f.parentFrame].name == own}
    face = np.asarray(face_local, dtype=float)
    M_ee = ee.placement                      # the end-effector frame in its joint's frame
    reach = 0.0
    for g in robot.collision_model.geometryObjects:
        if g.parentJoint != ee.parentJoint or model.frames[g.parentFrame].name not in links:
            continue
        shape = link_shape(g)
        if shape is None:
            continue
        vertices = None
        if shape.kind is PrimitiveKind.MESH:
            vertices = load_mesh(shape.mesh_path).vertices * np.asarray(shape.mesh_scale)
        M = M_ee.inverse() * g.placement      # the geometry in the end-effector frame
        for sign in (1.0, -1.0):
            u = M.rotation.T @ (sign * face)
            reach = max(reach, sign * float(face @ M.translation) + _support(shape, u, vertices))
    return reach


class _Darrt:
    """One DARRT search: the tree of primitives and the primitives themselves."""

    def __init__(self, problem: PlanningProblem, search: Search, settings: DarrtSettings) -> None:
        self.problem, self.search, self.settings = problem, search, settings
        scene = problem.scene
        self.scene, self.world, self.robot, self.rng = scene, problem.world, problem.robot, search.rng
        self.deadline = search.started + search.budget.seconds
        self.goal_index = problem.goal_index
        self.footprints = [o.geometry().footprint for o in scene.objects]
        self.up_local = tuple(problem.propagator.up_axis)
        self.face_local = tuple(problem.propagator.face_axis)   # the paddle's face normal in the hand frame
        self.hand_half = hand_half_thickness(self.robot, self.face_local)
        """How far the hand reaches along its face normal from its frame (the WAM's paddle: 0.02 m, half its 4 cm)."""
        start = problem.start
        self.nodes = [_Node(start.q, start.poses, -1)]
        # every node's arm and object poses in arrays (grown by doubling), for the nearest-node scans
        self._node_q = np.empty((64, len(start.q)))
        self._node_poses = np.empty((64,) + start.poses.shape)
        self._node_q[0], self._node_poses[0] = start.q, start.poses
        search.tree_size = 1

    # ------------------------------------------------------------------ bookkeeping
    def should_stop(self) -> None:
        """Report progress when due; raise :class:`_Stop` when cancelled or out of time."""
        self.search.tree_size = len(self.nodes)
        reason = self.search.interrupted()
        if reason is not None:
            raise _Stop(reason)

    def add(self, parent: int, qs: list[np.ndarray], poses_seq: list[np.ndarray], contacts: list[tuple]) -> int:
        edge = [PlanState(0.0, q, p, c) for q, p, c in zip(qs, poses_seq, contacts)]
        self.nodes.append(_Node(qs[-1], poses_seq[-1], parent, edge))
        n = len(self.nodes)
        if n > len(self._node_q):
            self._node_q = np.concatenate([self._node_q, np.empty_like(self._node_q)])
            self._node_poses = np.concatenate([self._node_poses, np.empty_like(self._node_poses)])
        self._node_q[n - 1], self._node_poses[n - 1] = qs[-1], poses_seq[-1]
        self.search.physics_steps += len(edge)
        self.search.tree_size = len(self.nodes)
        return len(self.nodes) - 1

    def path_to(self, node: int) -> list[PlanState]:
        chain = []
        while node > 0:
            chain.append(node)
            node = self.nodes[node].parent
        states = [PlanState(0.0, self.nodes[0].q.copy(), self.nodes[0].poses.copy(), ())]
        for k in reversed(chain):
            for s in self.nodes[k].edge:
                states.append(PlanState(states[-1].t + self.settings.state_dt, s.q, s.poses, s.contacts))
        return states

    # ------------------------------------------------------------------ transit
    def joint_segment(self, a: np.ndarray, b: np.ndarray, poses: np.ndarray) -> list[np.ndarray] | None:
        """The states of a straight joint-space line, or None if one collides (Transit)."""
        n = max(1, int(math.ceil(np.abs(b - a).max() / self.settings.joint_step)))
        out = []
        for i in range(1, n + 1):
            q = a + (b - a) * (i / n)
            if not self.problem.is_valid(q, poses):
                return None
            out.append(q)
        return out

    def transit_states(self, path: list[np.ndarray]) -> list[np.ndarray]:
        qs: list[np.ndarray] = []
        for a, b in zip(path[:-1], path[1:]):
            n = max(1, int(math.ceil(np.abs(b - a).max() / self.settings.joint_step)))
            qs.extend(a + (b - a) * (i / n) for i in range(1, n + 1))
        return qs

    def rrt_transit(self, parent: int, q_goal: np.ndarray) -> tuple[list[np.ndarray], np.ndarray] | None:
        """RRTTransit: an RRT-Connect path from the node's arm configuration to ``q_goal`` (capped)."""
        node = self.nodes[parent]
        cap = min(self.deadline, time.perf_counter() + self.settings.rrt_transit_cap)
        poses = node.poses
        path = rrt_connect(node.q, q_goal, lambda q: self.problem.is_valid(q, poses), self.robot, self.rng, cap,
                           self.settings.connect_step, self.settings.joint_step, self.should_stop)
        self.search.propagations += 1
        if path is None:
            return None
        return self.transit_states(path), node.poses

    # ------------------------------------------------------------------ push
    def support(self, i: int, theta: float, d: np.ndarray) -> float:
        """Extent of object i's footprint (at heading theta) along world direction d from its centre."""
        s, c = sin_cos(theta)
        pts = self.footprints[i] @ np.array([[c, s], [-s, c]])
        return float((pts @ d).max())

    def hand_target(self, i: int, pose: np.ndarray, d: np.ndarray) -> np.ndarray:
        r = self.support(i, pose[2], -d)
        centre = pose[:2] - d * (r + self.hand_half + self.settings.standoff)
        return np.array([centre[0], centre[1], self.scene.push_plane_z])

    def cage(self, node: _Node, i: int, d: np.ndarray) -> np.ndarray | None:
        """An arm configuration with the paddle behind object i, facing the push direction d."""
        robot = self.robot
        target = self.hand_target(i, node.poses[i], d)
        face = (d[0], d[1], 0.0)
        for attempt in range(4):
            seed_q = node.q if attempt == 0 else robot.random_configuration(self.rng)
            for sign in (1.0, -1.0):
                q, ok = robot.inverse_kinematics(robot.end_effector, target, seed_q,
                                                 axes=[(self.up_local, (0, 0, 1)),
                                                       (tuple(sign * v for v in self.face_local), face)],
                                                 max_iterations=100, tolerance=1e-4)
                if ok and self.problem.is_valid(q, node.poses):
                    return q
        return None

    def push(self, parent: int, i: int, q0: np.ndarray, p_goal: np.ndarray, d: np.ndarray) -> int | None:
        """Push object i rigidly with the hand from its pose to p_goal; returns the new node (or None)."""
        robot, scene, settings, problem = self.robot, self.scene, self.settings, self.problem
        poses = self.nodes[parent].poses.copy()
        start = poses[i].copy()
        dtheta = wrap_angle(float(p_goal[2] - start[2]))
        length = float(np.linalg.norm(p_goal[:2] - start[:2]))
        n = max(1, int(math.ceil(max(length / settings.push_step, abs(dtheta) / settings.push_turn_step))))
        hand0 = self.hand_target(i, start, d)
        offset = hand0[:2] - start[:2]
        qs, seq, contacts = [], [], []
        q = q0
        self.search.propagations += 1
        for k in range(1, n + 1):
            self.should_stop()
            s = k / n
            pose = np.array([start[0] + (p_goal[0] - start[0]) * s, start[1] + (p_goal[1] - start[1]) * s,
                             wrap_angle(start[2] + dtheta * s)])
            a = dtheta * s
            sn, c = sin_cos(a)
            rot = np.array([[c, -sn], [sn, c]])
            target = np.array([*(pose[:2] + rot @ offset), scene.push_plane_z])
            face = rot @ d
            q_new = None
            for sign in (1.0, -1.0):
                cand, ok = robot.inverse_kinematics(robot.end_effector, target, q,
                                                    axes=[(self.up_local, (0, 0, 1)),
                                                          (tuple(sign * v for v in self.face_local), (face[0], face[1], 0.0))],
                                                    max_iterations=30, tolerance=1e-4)
                if ok and np.abs(cand - q).max() < 0.3:
                    q_new = cand
                    break
            if q_new is None:
                break
            new_poses = poses.copy()
            new_poses[i] = pose
            bad = [v for v in self.world.violations(q_new, new_poses)
                   if not (v.kind == ContactKind.LINK_OBJECT and v.b == scene.objects[i].name)]
            if bad:
                break
            q, poses = q_new, new_poses
            qs.append(q)
            seq.append(poses)
            contacts.append(((robot.end_effector_name, scene.objects[i].name),))
            if i == self.goal_index and problem.reached(q, poses):
                break
        if not qs:
            return None
        node = self.add(parent, qs, seq, contacts)
        self.search.best_goal_distance = min(self.search.best_goal_distance, problem.goal_distance(q, poses))
        return node

    # ------------------------------------------------------------------ the search
    def iterate(self) -> int:
        """One DARRT iteration; returns the node that reached the goal, or -1."""
        rng, robot, nodes, scene = self.rng, self.robot, self.nodes, self.scene
        choice = int(rng.integers(3))
        if choice == 0:  # a new arm configuration: Transit, else RRTTransit
            q_rand = robot.random_configuration(rng)
            near = int(np.argmin(np.linalg.norm(self._node_q[:len(nodes)] - q_rand, axis=1)))
            if not self.problem.is_valid(q_rand, nodes[near].poses):
                return -1
            qs = self.joint_segment(nodes[near].q, q_rand, nodes[near].poses)
            self.search.propagations += 1
            if qs is None:
                found = self.rrt_transit(near, q_rand)
                if found is None:
                    return -1
                qs = found[0]
            poses = nodes[near].poses
            self.add(near, qs, [poses] * len(qs), [()] * len(qs))
            return -1
        m, goal_index = len(scene.objects), self.goal_index
        (cx, cy), (sx, sy) = scene.table.position, scene.table.size
        others = [j for j in range(m) if j != goal_index]
        i = goal_index if choice == 1 or not others else int(rng.choice(others))
        p_rand = np.array([rng.uniform(cx - sx / 2, cx + sx / 2), rng.uniform(cy - sy / 2, cy + sy / 2),
                           rng.uniform(-math.pi, math.pi)])
        angle_scale = self.problem.settings.angle_scale
        at = self._node_poses[:len(nodes), i]
        dists = np.linalg.norm(at[:, :2] - p_rand[:2], axis=1) + angle_scale * np.abs(wrap_angle(at[:, 2] - p_rand[2]))
        near = int(np.argmin(dists))
        delta = p_rand[:2] - nodes[near].poses[i, :2]
        if np.linalg.norm(delta) < 1e-6:
            return -1
        d = delta / np.linalg.norm(delta)
        q_cage = self.cage(nodes[near], i, d)
        if q_cage is None:
            return -1
        reach = self.rrt_transit(near, q_cage)
        if reach is None:
            return -1
        qs, poses = reach
        via = self.add(near, qs, [poses] * len(qs), [()] * len(qs)) if len(qs) else near
        node = self.push(via, i, q_cage, p_rand, d)
        if node is not None and self.problem.reached(nodes[node].q, nodes[node].poses):
            return node
        return -1


def plan_darrt(problem: PlanningProblem, search: Search, settings: DarrtSettings = DarrtSettings()) -> PlanResult:
    """Plan with DARRT's primitives (see the module docstring) in ``problem``, within ``search``'s budget."""
    darrt = _Darrt(problem, search, settings)
    goal_node = -1
    try:
        while goal_node < 0:
            darrt.should_stop()
            reason = search.exhausted()
            if reason is not None:
                break
            search.iterations += 1
            goal_node = darrt.iterate()
        else:
            reason = StopReason.SOLVED
    except _Stop as stop:
        reason = stop.reason
    states = darrt.path_to(goal_node) if goal_node >= 0 else []
    return search.finish(reason=reason, states=states)


register(PlannerInfo("darrt", "DARRT", "the paper's second baseline: an RRT over rigid, caged pushes and transit moves "
                     "(Barry et al. 2012)", replays=False, shortcuts=False, object_goals_only=True, in_paper=True, color="#1f77b4"),
         plan_darrt)
