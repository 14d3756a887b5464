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

import enum
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from ..collision import CollisionBackend, CollisionWorld, PatchEnds
from ..errors import InvalidStateError, PhysicsUnavailable, RearrangementError
from ..physics import ContactNormals, Engine, PhysicsSettings, Pseudoinverse, PushingModel, QuasistaticSolve
from ..scene import ObjectGoal, Obstacle, RobotGoal, Scene
from ..util import StrEnum, hypot, sin_cos
from .analysis import PathMetrics, path_metrics
from .metric import Metric
from .propagation import ActionBounds, Propagator
from .types import PlanResult, PlanState, State

__all__ = ["PlannerSettings", "PlanningProblem", "static_scene", "settings_to_dict", "settings_from_dict",
           "PAPER_SETTINGS", "LEGACY_SETTINGS", "DEFAULT_GOAL_MARGIN", "ArmSampling", "SampleValidity",
           "experiment_settings", "settings_with", "check_search_settings"]


class ArmSampling(StrEnum):
    """Where the search's random states put the arm."""

    JOINT_SPACE = "joint_space"
    """Uniform in the joint limits (the paper's Alg. 1, line 3): most samples are off the push plane,
    where no action can take the arm."""
    PUSH_PLANE = "push_plane"
    """On the manifold the actions move on: the hand over a uniform table point on the push plane, its
    paddle upright, the redundancy random (an earlier such sample, its joints moved at random,
    projected onto the manifold)."""


class SampleValidity(StrEnum):
    """What a random state of the search must satisfy to be kept (rejection sampling)."""

    STATE = "state"
    """The whole state is valid (the paper's Alg. 1, line 3): the arm within its limits and clear of
    everything, every object on the table, nothing penetrating anything. Drawn again until it is, so
    the draws needed grow steeply with the objects: about 5 a sample with 7 objects, 50 with 12."""
    ARM = "arm"
    """Only the arm is valid: within its joint limits and clear of the table, the obstacles and
    itself. The objects are uniform over the table as drawn, overlapping each other or the arm: a
    sample is a direction for the tree to grow in, not a state it reaches."""


@dataclass(frozen=True)
class PlannerSettings:
    """Named settings of planning, with the paper's values where it gives them.

    Attributes:
        k: control samples per extension (the paper: 3).
        weight_arm: ``w_q`` of the distance metric (per radian).
        weight_object: ``w_i`` of each object but the goal object (per metre).
        weight_goal_object: ``w_G``, higher: the planner prefers moving the goal object.
        angle_scale: metres per radian of an object's turn in the metric.
        goal_bias: probability of sampling the goal object inside the goal region (0: the paper).
        target_bias: probability of a sample with the hand near the goal object or an object near
            its route (the straight line from where it starts to the goal), on the push plane (0: the paper).
        arm_sampling: where random states put the arm (:class:`ArmSampling`; the paper: joint space).
        object_pushes: probability that an extension is an object-centric push instead of ``k``
            random actions: the hand moves on the push plane to a point behind an object, then pushes
            it along a direction (the goal object towards the goal, an object near its route away
            from it), both as ordinary actions through the same physics (0: the paper).
        actions: bounds that actions are drawn from.
        physics: the pushing physics' settings.
        sample_validity: what a random state must satisfy (:class:`SampleValidity`; the paper: the whole state).
        max_sample_attempts: rejection-sampling attempts for one valid random state.
        progress_interval: seconds between progress reports (0.4: at least twice a second).
        goal_margin: metres; the search runs until the goal object is inside the goal region
            shrunk by this much (radius − margin), so that a plan does not end on the region's
            edge, where any model error misses it. Success is still judged at the full radius.
            ``None`` (the default): :data:`DEFAULT_GOAL_MARGIN` of the goal's radius (of an arm
            goal's tolerance), 3 cm for the usual 10 cm region. That default was chosen in MuJoCo
            (``benchmarks/goal_margin.py``, 10 cm regions): 3 cm took open-loop success from 1 of 8
            attempted plans to 4 of 8 (perturbed: 6 to 12 of 32 trials) at the cost of one more
            unsolved search in 8; 5 cm did no better per attempt. 0 is the paper's
            (:data:`PAPER_SETTINGS`): the search stops as soon as the centre enters the region.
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
    goal_margin: float | None = None
    target_bias: float = 0.0
    arm_sampling: ArmSampling = ArmSampling.JOINT_SPACE
    object_pushes: float = 0.0
    sample_validity: SampleValidity = SampleValidity.STATE


DEFAULT_GOAL_MARGIN = 0.3
"""The default goal margin as a share of the goal region's radius (see ``PlannerSettings.goal_margin``)."""

PAPER_SETTINGS = PlannerSettings(goal_margin=0.0, physics=PhysicsSettings(edge_margin=0.0))
"""The paper's settings, for reproducing its experiment (``rearrange bench``): no goal margin, and an
object anywhere over the table is on it (no edge margin)."""

def experiment_settings(settings: PlannerSettings) -> PlannerSettings:
    """A planner's own settings under the paper's experiment's conditions (``rearrange bench``): no goal
    margin, and an object anywhere over the table is on it, as in :data:`PAPER_SETTINGS` (which this
    gives for the paper's own defaults). The planner's search settings (k, biases, pushes) are kept."""
    return replace(settings, goal_margin=PAPER_SETTINGS.goal_margin,
                   physics=replace(settings.physics, edge_margin=PAPER_SETTINGS.physics.edge_margin))


LEGACY_SETTINGS = PlannerSettings(goal_margin=0.0, physics=PhysicsSettings(
    contact_normals=ContactNormals.COLLISION, joint_speed_limits=False, collision_backend=CollisionBackend.FCL,
    edge_margin=0.0, pseudoinverse=Pseudoinverse.SVD, engine=Engine.REFERENCE, patch_ends=PatchEnds.FIRST,
    corner_snap=0.0, quasistatic_solve=QuasistaticSolve.NUMPY, portable_math=False, coal_touch=False, epa_repair=False))
"""The settings of plans whose file records none: written before the collision settings existed, with python-fcl and its
contact normals, no joint speed limits, the reference engine with numpy's quasistatic solve and libm's
elementary functions, and every other setting at its default then
(the defaults now)."""


def settings_to_dict(settings: PlannerSettings) -> dict[str, Any]:
    """The settings as plain values (plan files record them, so a plan replays under its own physics)."""
    return asdict(settings)


def settings_from_dict(data: Any, where: str = "settings") -> PlannerSettings:
    """The settings of :func:`settings_to_dict`'s values; keys left out take their defaults.

    Raises:
        ValueError: ``where.key: ...`` for an unknown key or a value of the wrong kind.
    """

    def build(cls, raw: Any, at: str):
        if not isinstance(raw, dict):
            raise ValueError(f"{at}: needs a mapping of settings, got {raw!r}")
        known = {f.name: f for f in fields(cls)}
        values: dict[str, Any] = {}
        for key, value in raw.items():
            if key not in known:
                raise ValueError(f"{at}.{key}: unknown setting (known: {', '.join(known)})")
            default = getattr(cls(), key)
            if isinstance(default, (ActionBounds, PhysicsSettings)):
                values[key] = build(type(default), value, f"{at}.{key}")
            elif isinstance(default, enum.Enum):
                kind = type(default)
                try:
                    values[key] = kind(value)
                except ValueError:
                    raise ValueError(f"{at}.{key}: needs one of {', '.join(c.value for c in kind)}, "
                                     f"got {value!r}") from None
            elif key == "tipping_safety_of":   # (object name, factor) pairs
                if not (isinstance(value, (list, tuple)) and all(
                        isinstance(v, (list, tuple)) and len(v) == 2 and isinstance(v[0], str)
                        and isinstance(v[1], (int, float)) and not isinstance(v[1], bool) for v in value)):
                    raise ValueError(f"{at}.{key}: needs a list of [object name, factor] pairs, got {value!r}")
                values[key] = tuple((str(n), float(f)) for n, f in value)
            elif isinstance(default, tuple):
                if (not isinstance(value, (list, tuple)) or len(value) != len(default)
                        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
                    raise ValueError(f"{at}.{key}: needs a list of {len(default)} numbers, got {value!r}")
                values[key] = tuple(float(v) for v in value)
            elif isinstance(default, bool) or default is None:
                values[key] = value
            elif isinstance(default, (int, float)):
                if not isinstance(value, (int, float)) or isinstance(value, bool):
                    raise ValueError(f"{at}.{key}: needs a number, got {value!r}")
                values[key] = type(default)(value)
            else:
                values[key] = value
        return cls(**values)

    return build(PlannerSettings, data, where)


def check_search_settings(settings: PlannerSettings, where: str = "") -> None:
    """Refuse search settings no search can use: a bias or push rate outside [0, 1], k below 1, action
    durations that are not ``0 < min <= max``.

    Raises:
        RearrangementError: ``<where>field: needs ..., got <value>`` (``where`` prefixes the field,
            e.g. ``"--variant no_pushes: "``).
    """
    for name in ("goal_bias", "target_bias", "object_pushes"):
        value = getattr(settings, name)
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and 0.0 <= value <= 1.0):
            raise RearrangementError(f"{where}{name}: needs a probability in [0, 1], got {value!r}")
    if not (isinstance(settings.k, int) and not isinstance(settings.k, bool) and settings.k >= 1):
        raise RearrangementError(f"{where}k: needs a whole number >= 1, got {settings.k!r}")
    lo, hi = settings.actions.duration
    if not (0.0 < lo <= hi and math.isfinite(hi)):
        raise RearrangementError(f"{where}actions.duration: needs 0 < min <= max seconds, got {settings.actions.duration!r}")


def is_safety_factor(value: Any) -> bool:
    """Whether ``value`` is a tipping safety factor: a finite number >= 1 (``physics.tipping_safety``)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value >= 1.0


def _check_tipping_safety(physics: PhysicsSettings, scene: Scene) -> None:
    """Refuse a tipping safety factor below 1, and an object's own factor for an object the scene lacks."""
    if not is_safety_factor(physics.tipping_safety):
        raise RearrangementError(f"physics.tipping_safety: needs a number >= 1 (1: the tipping condition itself), "
                                 f"got {physics.tipping_safety!r}")
    for pair in physics.tipping_safety_of:
        if not (isinstance(pair, tuple) and len(pair) == 2 and pair[0] in scene.object_names and is_safety_factor(pair[1])):
            raise RearrangementError(f"physics.tipping_safety_of: needs (object name, factor >= 1) pairs naming objects "
                                     f"of the scene ({', '.join(scene.object_names)}), got {pair!r}")


def _top_level_items(text: str) -> list[str]:
    """``text`` split at the commas outside brackets: ``"k=1,actions.duration=[0.25,3]"`` gives two items."""
    items, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch in "[(":
            depth += 1
        elif ch in "])":
            depth = max(0, depth - 1)
        elif ch == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    return items


def settings_with(settings: PlannerSettings, changes: str, where: str = "--set") -> PlannerSettings:
    """The settings with ``field=value,...`` applied (a command line's form of :func:`dataclasses.replace`).

    A value is read as JSON (``0``, ``0.2``, ``true``, ``null``, ``[0.25,3.0]``) or else taken as text (an
    enum's value: ``arm_sampling=push_plane``); a nested field is dotted (``physics.edge_margin=0.01``,
    ``actions.duration=[0.25,3.0]``). An empty
    ``changes`` returns ``settings`` unchanged.

    Raises:
        RearrangementError: one line naming ``where``, the field and the value, for an item without
            ``=``, an unknown field, a value of the wrong kind, or search settings that
            :func:`check_search_settings` refuses.
    """
    import json

    values = settings_to_dict(settings)
    for item in (i.strip() for i in _top_level_items(changes)):
        if not item:
            continue
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise RearrangementError(f"{where}: needs field=value, got {item!r}")
        try:
            value: Any = json.loads(text)
        except json.JSONDecodeError:
            value = text.strip()
        *parents, leaf = key.split(".")
        target = values
        for part in parents:
            if not isinstance(target.get(part), dict):
                raise RearrangementError(f"{where} {key}: unknown setting {part!r}")
            target = target[part]
        if leaf not in target:
            raise RearrangementError(f"{where} {key}: unknown setting (known: {', '.join(target)})")
        target[leaf] = value
    try:
        changed = settings_from_dict(values, where=where)
    except (TypeError, ValueError) as exc:
        raise RearrangementError(str(exc).replace(f"{where}.", f"{where} ", 1)) from None
    check_search_settings(changed, f"{where} ")
    return changed


def static_scene(scene: Scene, portable_math: bool = True) -> Scene:
    """Return the scene with every object but the goal object made a static obstacle (Static RRT)."""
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

    def __init__(self, scene: Scene, settings: PlannerSettings = PlannerSettings(), *, static_objects: bool = False) -> None:
        self.scene = scene
        self.settings = settings
        self.static_objects = static_objects
        edge = settings.physics.edge_margin
        half = min(scene.table.size) / 2
        if not 0.0 <= edge < half:
            raise RearrangementError(f"edge_margin: needs a number >= 0 and below half the table's smaller side "
                                     f"({half:g}), got {edge!r}")
        _check_tipping_safety(settings.physics, scene)
        check_search_settings(settings)
        self.search_scene = static_scene(scene, settings.physics.portable_math) if static_objects else scene
        search = self.search_scene
        self.world = CollisionWorld(search, settings=settings.physics.collision)
        self.robot = self.world.robot
        self.physics = PushingModel(search, self.world, settings.physics)
        self.propagator = Propagator(search, self.physics)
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
            robot = self.robot
            target = (scene.goal.position[0], scene.goal.position[1], scene.push_plane_z)
            rng = np.random.default_rng(0)
            seeds = [q0] + [robot.random_configuration(rng) for _ in range(30)]
            for seed in seeds:
                _, ok = robot.inverse_kinematics(robot.end_effector, target, seed,
                                                 axes=[(tuple(propagator.up_axis), (0, 0, 1))], max_iterations=100,
                                                 tolerance=1e-4)
                if ok:
                    return
            raise InvalidStateError(scene.source, "goal.position", f"the goal region at [{scene.goal.position[0]:g}, "
                                    f"{scene.goal.position[1]:g}] is out of the arm's reach on the push plane")

    def path_metrics(self, states: list[PlanState]) -> PathMetrics:
        """Path lengths of states of the scene (not the search scene): :func:`~.analysis.path_metrics`."""
        return path_metrics(self.robot, states)
