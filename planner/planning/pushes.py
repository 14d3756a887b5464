"""Object-centric pushes: actions that bring the hand behind an object and push it (the paper's Sec. VI).

The paper's Discussion notes that primitives can join its action set. A push here is a short
sequence of ordinary :class:`~.propagation.Action` s on the push plane, so it is propagated through
the same quasistatic physics as any random action (nothing is caged or rigid) and replays bit for
bit from a plan file:

1. approach: the hand moves in a straight line (through one side waypoint when the line would pass
   through the object) to a point ``standoff`` behind the object's centre against the push direction;
2. push: the hand moves along the push direction for a sampled duration.

Directions: the goal object towards the goal region's centre; an object near the goal object's route
(:func:`~.sampling.route_objects`) away from the route, to the side it is on; each with Gaussian noise.
All distances in metres, world frame; durations in seconds at the bounds' ``max_speed``.
"""

from __future__ import annotations

import math

import numpy as np

from ..scene import ObjectGoal
from ..util import atan2, hypot, sin_cos
from .problem import PlanningProblem
from .propagation import Action
from .settings import ActionBounds
from .sampling import focus_object, route_objects, segment_distance

__all__ = ["ObjectPushes"]

CLEARANCE = 0.035
"""Gap (m) between an object's bounding circle and the hand's centre at the pre-push point (the
paddle is 2 cm thick: about 2.5 cm of free travel before it touches)."""

GOAL_NOISE = math.radians(15.0)
"""Standard deviation of the push direction about the line to the goal (rad)."""

CLEAR_NOISE = math.radians(30.0)
"""Standard deviation of the push direction about the route's normal, for objects near the route (rad)."""

MAX_APPROACH = 6.0
"""Longest approach (s); farther objects are not approached in one push."""


class ObjectPushes:
    """Draws object-centric pushes for one problem (see the module docstring)."""

    def __init__(self, problem: PlanningProblem) -> None:
        self.problem = problem
        scene = problem.search_scene
        self.radius = np.array([max(hypot(x, y) for x, y in o.geometry().footprint) for o in scene.objects])
        self.route = route_objects(problem)
        self.goal = np.asarray(scene.goal.position, dtype=float) if isinstance(scene.goal, ObjectGoal) else None

    def direction(self, rng: np.random.Generator, i: int, poses: np.ndarray) -> np.ndarray:
        """A unit push direction (2,) for object ``i`` at ``poses`` (M, 3)."""
        gi = self.problem.goal_index
        p = poses[i, :2]
        if i == gi and self.goal is not None:
            d = self.goal - p
            base, noise = atan2(d[1], d[0]), GOAL_NOISE
        else:
            g = poses[gi, :2]
            route = self.goal - g
            normal = np.array([-route[1], route[0]])
            if float(normal @ (p - g)) < 0.0:
                normal = -normal
            base, noise = atan2(normal[1], normal[0]), CLEAR_NOISE
        angle = base + noise * rng.standard_normal()
        s, c = sin_cos(angle)
        return np.array([c, s])

    def actions(self, rng: np.random.Generator, q: np.ndarray, poses: np.ndarray, bounds: ActionBounds) -> list[Action]:
        """The approach and push actions from state ``(q, poses)``; empty when no push is possible from it."""
        if self.problem.goal_index is None:
            return []
        i = focus_object(rng, self.problem.goal_index, self.route)
        prop = self.problem.propagator
        d = self.direction(rng, i, poses)
        centre = poses[i, :2]
        standoff = self.radius[i] + CLEARANCE
        pre = centre - standoff * d
        hand = prop.hand_xy(q)
        speed = bounds.max_speed
        zero = (0.0,) * prop.robot.nq
        legs = [pre]
        # A straight approach that passes through the object would push it backwards: go round its side.
        passing, t = segment_distance(centre, hand, pre)
        if passing < standoff and t < 1.0:
            side = np.array([-d[1], d[0]])
            if float(side @ (hand - centre)) < 0.0:
                side = -side
            legs = [centre + (standoff + 0.03) * side, pre]
        out: list[Action] = []
        total = 0.0
        at = hand
        for point in legs:
            step = point - at
            dist = hypot(step[0], step[1])
            if dist > 1e-3:
                duration = dist / speed
                total += duration
                v = step / duration
                out.append(Action((float(v[0]), float(v[1])), 0.0, duration, zero))
            at = point
        if total > MAX_APPROACH:
            return []
        lo, hi = bounds.duration
        push = float(rng.uniform(lo, hi))
        if i == self.problem.goal_index and self.goal is not None:
            # no farther than the goal's centre (plus a little: the region's edge is where it counts)
            push = min(push, (hypot(*(self.goal - centre)) + 0.02) / speed)
        push = max(push, prop.dt)
        out.append(Action((float(speed * d[0]), float(speed * d[1])), 0.0, push, zero))
        return out
