"""Random states for the search: the arm within its joint limits or on the push plane, the objects anywhere on the table."""

from __future__ import annotations

import math

import numpy as np

from ..scene import ObjectGoal
from ..util import hypot, sin_cos
from .problem import PlanningProblem
from .settings import ArmSampling, SampleValidity
from .types import State

__all__ = ["StateSampler", "route_objects", "focus_object", "segment_distance"]

ROUTE_WIDTH = 0.15
"""An object whose centre starts within this distance (m) of the goal object's route (the segment from
where the goal object starts to the goal's centre) is near its route: target bias and object-centric
pushes focus on it."""

PROJECTION_ITERATIONS = 25
"""Damped least-squares iterations that take a seed onto the push plane."""

SEED_SPREAD = 0.4
"""Standard deviation (rad) of the random joint offsets of a push-plane sample's seed."""

POOL_SIZE = 64
"""Push-plane samples kept as seeds for the next ones."""

TARGET_RADIUS = 0.12
"""A target-biased sample puts the hand within this distance (m) of its focus object."""


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(distance, t)``: how far point ``p`` (2,) is from the segment ``a → b`` (m), and where its
    nearest point is along it (0 at ``a``, 1 at ``b``)."""
    ab = b - a
    length2 = float(ab @ ab)
    t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, float((p - a) @ ab) / length2))
    d = p - (a + t * ab)
    return hypot(d[0], d[1]), t


def route_objects(problem: PlanningProblem, width: float = ROUTE_WIDTH) -> list[int]:
    """Indices (search scene) of the objects other than the goal object that start near its route, nearest first."""
    scene, gi = problem.search_scene, problem.goal_index
    if gi is None or not isinstance(scene.goal, ObjectGoal):
        return []
    poses = scene.start_poses()
    a, b = poses[gi, :2], np.asarray(scene.goal.position, dtype=float)
    near = sorted((segment_distance(poses[i, :2], a, b)[0], i) for i in range(len(poses)) if i != gi)
    return [i for d, i in near if d <= width]


def focus_object(rng: np.random.Generator, goal_index: int, route: list[int]) -> int:
    """The object a target-biased sample or an object-centric push is about: the goal object half
    the time (always, when no object is near its route), else one of the route objects."""
    if not route or rng.uniform() < 0.5:
        return goal_index
    return route[int(rng.integers(len(route)))]


class StateSampler:
    """Valid random states of a problem's search scene, by rejection (the paper's Alg. 1, line 3).

    The settings (:class:`~.settings.PlannerSettings`) choose the distribution:

    * ``arm_sampling``: the arm uniform in its joint limits (the paper), or on the push plane
      (:attr:`~.settings.ArmSampling.PUSH_PLANE`: the hand over a uniform table point, paddle upright,
      the redundancy random: projected from an earlier such sample with random joint offsets);
    * ``goal_bias``: that share of samples puts the goal object uniformly inside the goal region;
    * ``target_bias``: that share puts the hand on the push plane within :data:`TARGET_RADIUS` of the
      goal object's or a route object's start (:func:`route_objects`), half of them the goal object's.

    Every other object is uniform over the table. ``sample_validity`` says what a draw must satisfy
    (:class:`~.settings.SampleValidity`: the whole state, or the arm alone). With every bias 0, joint-space
    sampling and whole-state validity the random draws are exactly the paper's (and those of plans
    made before these settings). When
    ``max_sample_attempts`` draws are all invalid (a crowded table), the last draw is returned anyway
    (distances to it still guide the search) and :attr:`failures` counts it: the plan's statistics
    report it as ``sample_failures``.
    """

    def __init__(self, problem: PlanningProblem, rng: np.random.Generator) -> None:
        self.problem, self.rng = problem, rng
        scene = problem.search_scene
        (x0, y0), (sx, sy) = scene.table.position, scene.table.size
        self.lo = np.array([x0 - sx / 2, y0 - sy / 2])
        self.hi = np.array([x0 + sx / 2, y0 + sy / 2])
        self.m = len(scene.objects)
        self.failures = 0
        self.ik_failures = 0
        self._start = scene.start_poses()
        self._route = route_objects(problem)
        self._pool = [np.asarray(scene.robot.start, dtype=float)]  # seeds of push-plane samples

    def _arm_on_plane(self, xy: np.ndarray) -> np.ndarray | None:
        """A configuration with the hand at ``xy`` on the push plane, paddle upright; None when none is found.

        The seed is an earlier push-plane sample (the start at first) with every joint moved by a
        random amount (:data:`SEED_SPREAD` rad, so the redundancy wanders), projected by the
        propagator's own damped least squares (:meth:`~.propagation.Propagator.project`). From a
        uniform random configuration instead, IK needs many more iterations and mostly fails.
        """
        problem, rng = self.problem, self.rng
        robot, prop = problem.robot, problem.propagator
        base = self._pool[int(rng.integers(len(self._pool)))]
        seed = np.clip(base + rng.normal(0.0, SEED_SPREAD, len(base)), robot.lower, robot.upper)
        q, ok = prop.project(seed, np.asarray(xy, dtype=float), iterations=PROJECTION_ITERATIONS)
        if not ok:
            self.ik_failures += 1
            return None
        if len(self._pool) < POOL_SIZE:
            self._pool.append(q)
        else:
            self._pool[int(rng.integers(POOL_SIZE))] = q
        return q

    def _focus_point(self) -> np.ndarray:
        """A point within :data:`TARGET_RADIUS` of the start of the goal object or a route object (:func:`focus_object`)."""
        rng = self.rng
        focus = self._start[focus_object(rng, self.problem.goal_index, self._route), :2]  # type: ignore[arg-type]
        r = TARGET_RADIUS * math.sqrt(rng.uniform())
        a = rng.uniform(-math.pi, math.pi)
        s, c = sin_cos(a)
        return focus + r * np.array([c, s])

    def _arm(self) -> np.ndarray | None:
        """The arm of one sample (None: its IK failed, the attempt is spent)."""
        rng, settings, robot = self.rng, self.problem.settings, self.problem.robot
        biased = (settings.target_bias > 0 and self.problem.goal_index is not None
                  and rng.uniform() < settings.target_bias)
        if settings.arm_sampling == ArmSampling.PUSH_PLANE:
            return self._arm_on_plane(self._focus_point() if biased else rng.uniform(self.lo, self.hi))
        if biased:
            return self._arm_on_plane(self._focus_point())
        return rng.uniform(robot.lower, robot.upper)

    def sample(self) -> State:
        """Return a random state, valid unless :attr:`failures` went up."""
        rng, problem = self.rng, self.problem
        robot, settings, goal_index = problem.robot, problem.settings, problem.goal_index
        q = poses = None
        for _ in range(settings.max_sample_attempts):
            q_arm = self._arm()
            if q_arm is None:
                continue
            q = q_arm
            poses = np.column_stack([rng.uniform(self.lo[0], self.hi[0], self.m), rng.uniform(self.lo[1], self.hi[1], self.m),
                                     rng.uniform(-np.pi, np.pi, self.m)]) if self.m else np.zeros((0, 3))
            if goal_index is not None and settings.goal_bias > 0 and rng.uniform() < settings.goal_bias:
                goal = problem.search_scene.goal
                r = goal.radius * math.sqrt(rng.uniform())  # type: ignore[union-attr]
                a = rng.uniform(-math.pi, math.pi)
                s, c = sin_cos(a)
                poses[goal_index, :2] = np.asarray(goal.position) + r * np.array([c, s])  # type: ignore[union-attr]
            # Objects anywhere over the table, the edge margin included: a sample is a direction for
            # the tree to grow in, not a state it must reach; the propagated states keep the margin.
            # Judged with the margin, samples would seldom pull objects towards the table's edge,
            # which pushes past an obstacle often must.
            if settings.sample_validity == SampleValidity.ARM:
                if problem.arm_is_valid(q):
                    return State(q, poses)
            elif problem.is_valid(q, poses, edge_margin=0.0):
                return State(q, poses)
        self.failures += 1
        if q is None or poses is None:  # not one arm found (every IK failed): a joint-space draw
            q = rng.uniform(robot.lower, robot.upper)
            poses = problem.search_scene.start_poses()
        return State(q, poses)
