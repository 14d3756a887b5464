"""The planning problem: a scene made ready to plan in, built once and shared.

:class:`PlanningProblem` holds everything a planner, the shortcutter, replay, the plan
metrics, the benchmark and MuJoCo execution need from a scene: the robot (Pinocchio), the
collision world, the pushing physics, the propagator on the push plane, the metric, the goal
test, and the scene that is searched (for Static RRT, the scene with every object but the goal
object made a static obstacle). Nothing else builds these from a scene.

>>> problem = PlanningProblem(load_scene("scenes/high_clutter.yaml"))       # doctest: +SKIP
>>> problem.check_start()                                                   # doctest: +SKIP
>>> problem.goal_distance(problem.start)                                    # doctest: +SKIP
0.43...
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from os import PathLike

import numpy as np

from ..collision import CollisionWorld
from ..errors import InvalidStateError, PhysicsUnavailable, RearrangementError
from ..physics import PushingModel
from ..scene import ObjectGoal, Obstacle, RobotGoal, Scene
from ..scene.format import scene_argument
from ..util import hypot, sin_cos
from .analysis import PathMetrics, path_metrics
from .metric import Metric
from .propagation import Propagator
from .settings import DEFAULT_GOAL_MARGIN, PlannerSettings, check_search_settings, check_tipping_safety
from .types import PlanResult, PlanState, State

__all__ = ["PlanningProblem", "static_scene"]


def static_scene(scene: Scene | str | PathLike, portable_math: bool = True) -> Scene:
    """Return the scene (a Scene, or a scene file's path) with every object but the goal object made a static
    obstacle (Static RRT)."""
    scene = scene_argument(scene, "static_scene")
    if not isinstance(scene.goal, ObjectGoal):
        return replace(scene, objects=(), obstacles=scene.obstacles + tuple(_as_obstacle(scene, o, portable_math) for o in scene.objects))
    keep = tuple(o for o in scene.objects if o.name == scene.goal.object)
    fixed = tuple(_as_obstacle(scene, o, portable_math) for o in scene.objects if o.name != scene.goal.object)
    return replace(scene, objects=keep, obstacles=scene.obstacles + fixed)


def _as_obstacle(scene: Scene, obj, portable_math: bool) -> Obstacle:
    g = obj.geometry()
    x, y, th = obj.pose
    s, c = sin_cos(th, portable_math)
    bx, by, bz = g.box_center
    return Obstacle(name=obj.name, shape=obj.shape, size=obj.size, mesh=obj.mesh, scale=obj.scale, color=obj.color,
                    pose=(x + c * bx - s * by, y + s * bx + c * by, scene.table.height + bz, th))


class PlanningProblem:
    """One scene and one set of settings, ready to plan in (see the module docstring).

    Attributes:
        scene: the scene as given; plans are reported in it (all its objects).
        settings: the planner settings the parts were built with.
        static_objects: whether every object but the goal object is a static obstacle.
        search_scene: the scene that is searched (``scene`` itself unless ``static_objects``).
        world: the collision world of ``search_scene``.
        robot: the arm (Pinocchio), placed at the scene's base pose; the world's own.
        physics: the quasistatic pushing model of ``search_scene``.
        propagator: actions on the push plane through ``physics`` (Alg. 2).
        metric: the weighted metric of the search, objects in ``search_scene`` order.
        goal_index: the goal object's index in ``search_scene``, or None for an arm goal.

    States inside the search (the start, tree nodes) hold the objects of ``search_scene``;
    :meth:`to_scene` and :meth:`to_search` convert (M, 3) poses between the two scenes.
    """

    def __init__(self, scene: Scene | str | PathLike, settings: PlannerSettings = PlannerSettings(), *,
                 static_objects: bool = False) -> None:
        scene = scene_argument(scene, "PlanningProblem")   # a scene file's path is loaded; another type, a TypeError
        self.scene = scene
        self.settings = settings
        self.static_objects = static_objects
        edge = settings.physics.edge_margin
        half = min(scene.table.size) / 2
        if not 0.0 <= edge < half:
            raise RearrangementError(f"edge_margin: needs a number >= 0 and below half the table's smaller side "
                                     f"({half:g}), got {edge!r}")
        check_tipping_safety(settings.physics, scene)
        check_search_settings(settings)
        self.search_scene = static_scene(scene, settings.physics.portable_math) if static_objects else scene
        search = self.search_scene
        self.world = CollisionWorld(search, settings=settings.physics.collision)
        self.robot = self.world.robot
        self.physics = PushingModel(search, self.world, settings.physics)
        self.propagator = Propagator(search, self.physics)
        _load_library()
        goal = search.goal
        self.goal_index: int | None = search.object_index(goal.object) if isinstance(goal, ObjectGoal) else None
        size = goal.radius if isinstance(goal, ObjectGoal) else goal.tolerance
        margin = DEFAULT_GOAL_MARGIN * size if settings.goal_margin is None else settings.goal_margin
        if not 0.0 <= margin < size:
            bound = "radius" if isinstance(goal, ObjectGoal) else "tolerance"
            raise RearrangementError(f"goal_margin: needs a number >= 0 and below the goal's {bound} "
                                     f"({size:g}), got {settings.goal_margin!r}")
        self.goal_margin = float(margin)
        """The goal margin in use (m, or rad for an arm goal)."""
        from ..engine import Goal

        if isinstance(goal, ObjectGoal):
            self.goal_test = Goal(self.goal_index, (float(goal.position[0]), float(goal.position[1])), goal.radius - margin,
                                  portable_math=settings.physics.portable_math)
        else:
            self.goal_test = Goal(None, (0.0, 0.0), goal.tolerance - margin, tuple(float(v) for v in goal.configuration),
                                  portable_math=settings.physics.portable_math)
        """The planning goal as a test the propagation evaluates after each step (:meth:`reached`'s)."""
        weights = np.full(len(search.objects), settings.weight_object)
        if self.goal_index is not None:
            weights[self.goal_index] = settings.weight_goal_object
        self.metric = Metric(settings.weight_arm, weights, settings.angle_scale)
        self._keep = [scene.object_index(n) for n in search.object_names]
        engine = self.physics.engine
        self.is_valid: Callable[..., bool] = engine.is_valid if engine is not None else self.world.is_valid
        """``is_valid(q, poses, *, edge_margin=None)``: whether a state of ``search_scene`` is in the free
        state space, by the physics' engine (the compiled engine's check, cross-checked against the
        collision world's; or the collision world's own)."""
        self.arm_is_valid: Callable[[np.ndarray], bool] = engine.arm_is_valid if engine is not None \
            else self.world.arm_is_valid
        """``arm_is_valid(q)``: whether the arm alone is valid at ``q`` (limits, table, obstacles, itself)."""

    @classmethod
    def for_algorithm(cls, scene: Scene, algorithm: str, settings: PlannerSettings | None = None) -> PlanningProblem:
        """The problem a registered planner searches in ``scene`` (Static RRT's has the other objects static),
        under ``settings`` (default: the planner's own)."""
        from .registry import planner_info

        info = planner_info(algorithm)
        return cls(scene, settings if settings is not None else info.default_settings(), static_objects=info.static_objects)

    @classmethod
    def for_plan(cls, plan: PlanResult, scene: Scene | None = None) -> PlanningProblem:
        """The problem ``plan`` was made in, under its own settings, in ``scene`` (default: the plan's).

        Raises:
            PhysicsUnavailable: the plan was made with physics this release does not have.
        """
        if plan.unavailable:
            raise PhysicsUnavailable(plan.unavailable)
        return cls.for_algorithm(plan.scene if scene is None else scene, plan.algorithm, plan.settings)

    # ------------------------------------------------------------------ states
    @property
    def start(self) -> State:
        """The start state of the search (a fresh copy)."""
        return State(np.asarray(self.search_scene.robot.start, dtype=float), self.search_scene.start_poses())

    def to_search(self, poses: np.ndarray) -> np.ndarray:
        """(M, 3) poses of the scene → those of the search scene (Static RRT keeps the goal object's)."""
        if self.search_scene is self.scene:
            return poses
        return np.asarray(poses)[self._keep].copy()

    def to_scene(self, poses: np.ndarray) -> np.ndarray:
        """Poses of the search scene → (M, 3) poses of the scene (the static objects where they start)."""
        if self.search_scene is self.scene:
            return poses
        full = self.scene.start_poses()
        for j, i in enumerate(self._keep):
            full[i] = poses[j]
        return full

    # ------------------------------------------------------------------ the goal
    def goal_distance(self, q: np.ndarray, poses: np.ndarray) -> float:
        """Return how far a search state is from the planning goal (0 inside it): m, or rad for an arm goal.

        The planning goal is the goal region shrunk by ``settings.goal_margin``.
        """
        goal, margin = self.search_scene.goal, self.goal_margin
        if isinstance(goal, ObjectGoal):
            d = poses[self.goal_index, :2] - np.asarray(goal.position)
            return max(0.0, hypot(d[0], d[1]) - (goal.radius - margin))
        assert isinstance(goal, RobotGoal)
        return max(0.0, float(np.linalg.norm(np.asarray(q) - np.asarray(goal.configuration))) - (goal.tolerance - margin))

    def reached(self, q: np.ndarray, poses: np.ndarray) -> bool:
        """Whether a search state is in the goal region (shrunk by the goal margin): :attr:`goal_test`."""
        return self.goal_test.reached(q, poses)

    def goal_xy(self, poses: np.ndarray) -> np.ndarray | None:
        """The goal object's (N, 2) world positions from (N, M, 3) search poses; None without an object goal."""
        if self.goal_index is None:
            return None
        return poses[:, self.goal_index, :2].copy()

    # ------------------------------------------------------------------ checks and metrics
    def check_start(self) -> None:
        """Raise :class:`InvalidStateError` for a start state or goal the planner cannot use.

        The start must be in the free state space, the hand on the push plane with its paddle
        upright, and an object goal's centre within the arm's reach on the push plane.
        """
        scene, world, propagator = self.search_scene, self.world, self.propagator
        q0, p0 = np.asarray(scene.robot.start), scene.start_poses()
        v = world.violations(q0, p0)
        if v:
            raise InvalidStateError(scene.source, "robot.start", "the start state is invalid: "
                                    f"{v[0].describe(world.settings.penetration_tolerance)}")
        err = propagator.plane_error(q0)
        if err > 10 * propagator.tolerance:
            raise InvalidStateError(scene.source, "robot.start", "the hand is not on the push plane with its paddle "
                                    f"upright (off by {err:.3g}); start from a configuration on the plane")
        if isinstance(scene.goal, ObjectGoal):
            self._check_goal_reach(q0)

    def _check_goal_reach(self, q0: np.ndarray) -> None:
        """Raise :class:`InvalidStateError` unless the hand reaches, on the push plane and upright, the object goal's
        centre and the far edge of its region (the point farthest from the arm's base)."""
        scene, robot, propagator = self.search_scene, self.robot, self.propagator
        goal = scene.goal
        centre = np.asarray(goal.position, dtype=float)
        away = centre - np.asarray(robot.base[:2], dtype=float)
        edge = centre + goal.radius * away / max(float(np.linalg.norm(away)), 1e-9)
        rng = np.random.default_rng(0)
        seeds = [q0] + [robot.random_configuration(rng) for _ in range(30)]
        for what, xy in (("the goal region", centre), ("the goal region's far edge", edge)):
            target = (float(xy[0]), float(xy[1]), scene.push_plane_z)
            if robot.reach_upright(target, seeds, up_axis=propagator.up_axis) is None:
                raise InvalidStateError(scene.source, "goal.position", f"{what} at [{xy[0]:.3g}, {xy[1]:.3g}] is out "
                                        "of the arm's reach on the push plane")

    def path_metrics(self, states: list[PlanState]) -> PathMetrics:
        """Path lengths of states of the scene (not the search scene): :func:`~.analysis.path_metrics`."""
        return path_metrics(self.robot, states)


def _load_library() -> None:
    """Build (once per machine) and load the compiled library now, before any search's clock starts: the search's
    nearest-neighbour index runs in it whichever physics engine is chosen."""
    from ..engine.native import NativeUnavailable, library

    try:
        library()
    except NativeUnavailable:  # the index falls back to a scan, and says nothing here
        pass
