"""A start configuration for an arm that names none: the hand on the push plane over the table, found by IK.

A scene must start with the hand on the push plane, its up axis vertical, and the arm touching
nothing. A shipped robot gives a ready configuration that does so; an arm of one's own may give
none, and then :func:`find_start_configuration` looks for one. Its collision test is Pinocchio's
geometry placement and coal's ``collide`` on the robot's own collision geometry, the table as a box
and each object as its bounding cylinder (a search for a start, conservative about objects; the
planner's own check of the start, :meth:`planner.PlanningProblem.check_start`, is the exact one).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .robot import Robot
from .types import Scene

__all__ = ["find_start_configuration"]

_SEEDS = 16          # IK starts tried per target point, beyond the ready configuration and the midpoint
_GRID = 3            # target points per side of the table's grid


def _targets(scene: Scene, base_xy: np.ndarray) -> list[tuple[float, float, float]]:
    """Points on the push plane over the table, 5 cm inside its edges, nearest the arm's base first."""
    t = scene.table
    half = np.asarray(t.size) / 2 - 0.05
    xs = np.linspace(t.position[0] - half[0], t.position[0] + half[0], _GRID)
    ys = np.linspace(t.position[1] - half[1], t.position[1] + half[1], _GRID)
    points = np.array([(x, y) for x in xs for y in ys])
    order = np.argsort(np.linalg.norm(points - base_xy, axis=1), kind="stable")
    z = scene.push_plane_z
    return [(float(points[i, 0]), float(points[i, 1]), z) for i in order]


class _StartCheck:
    """Whether a configuration of ``robot`` collides with itself, the table or an object's bounding cylinder."""

    def __init__(self, scene: Scene, robot: Robot) -> None:
        import coal

        self.coal = coal
        self.robot = robot
        self.geometry = robot.collision_model
        self.geometry_data = pin.GeometryData(self.geometry)
        self.data = robot.model.createData()
        self.pairs = robot.self_collision_pairs()
        t = scene.table
        statics = [(coal.Box(t.size[0], t.size[1], t.height),
                    coal.Transform3s(np.eye(3), np.array([t.position[0], t.position[1], t.height / 2])))]
        for o in scene.objects:
            g = o.geometry()
            radius = float(np.max(np.linalg.norm(g.footprint, axis=1)))   # about the pose's origin
            x, y, _ = o.pose
            statics.append((coal.Cylinder(radius, g.height),
                            coal.Transform3s(np.eye(3), np.array([x, y, t.height + g.height / 2]))))
        self.statics = statics

    def _collide(self, a, ta, b, tb) -> bool:
        request, result = self.coal.CollisionRequest(), self.coal.CollisionResult()
        return self.coal.collide(a, ta, b, tb, request, result) > 0

    def __call__(self, q: np.ndarray) -> bool:
        pin.forwardKinematics(self.robot.model, self.data, q)
        pin.updateGeometryPlacements(self.robot.model, self.data, self.geometry, self.geometry_data)
        objects = self.geometry.geometryObjects
        placed = [self.coal.Transform3s(M.rotation, M.translation) for M in self.geometry_data.oMg]
        for i, j in self.pairs:
            if self._collide(objects[i].geometry, placed[i], objects[j].geometry, placed[j]):
                return True
        return any(self._collide(g.geometry, placed[k], shape, where)
                   for k, g in enumerate(objects) for shape, where in self.statics)


def find_start_configuration(scene: Scene) -> tuple[float, ...] | None:
    """A configuration with the scene arm's end effector on the push plane over the table, its up axis along world
    +z, inside the joint limits and in collision with nothing (its links, the table, the objects); None if none is
    found.

    Target points are tried nearest the arm's base first; of the solutions at the first point that has any, the one
    that moves the hand most freely on the plane is returned (the largest product of the singular values of the
    hand's planar Jacobian, times the joints' distance from their limits). Deterministic: the IK seeds are the
    ready configuration, the joint-range midpoint, then draws of a generator seeded 0.
    """
    from .format import build_robot

    robot = build_robot(scene)
    collides = _StartCheck(scene, robot)
    rng = np.random.default_rng(0)
    seeds = [robot.ready, (robot.lower + robot.upper) / 2] + [robot.random_configuration(rng) for _ in range(_SEEDS)]
    base_xy = np.asarray(robot.base[:2], dtype=float)
    for target in _targets(scene, base_xy):
        found = []
        for seed in seeds:
            q, ok = robot.inverse_kinematics(robot.end_effector, target, seed,
                                             axes=[(robot.push_up_axis, (0.0, 0.0, 1.0))], max_iterations=200,
                                             tolerance=1e-7)
            if ok and not collides(q):
                found.append(q)
        if found:
            best = max(found, key=lambda q: _freedom(robot, q))
            return tuple(float(v) for v in best)
    return None


def _freedom(robot: Robot, q: np.ndarray) -> float:
    """How freely the hand moves on the plane at ``q``: planar manipulability times the joints' limit margin."""
    J = robot.frame_jacobian(robot.end_effector, q)[:2]
    manipulability = float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))
    span = np.maximum(robot.upper - robot.lower, 1e-9)
    margin = float(np.min(np.minimum(q - robot.lower, robot.upper - q) / span))
    return manipulability * max(margin, 0.0)
