"""Every setting of planning, with its default and unit: the searches, their actions, the presets.

:class:`PlannerSettings` is what a plan records and replays under (its ``physics`` is the pushing
model's :class:`~planner.physics.PhysicsSettings`, defined beside the physics it configures, and
re-exported here); :class:`ActionBounds` the actions a search draws; :class:`DarrtSettings` the
DARRT baseline's primitives. :data:`PAPER_SETTINGS` and :data:`PUSH_RRT_SETTINGS` are the named
presets; :data:`DEFAULT_TIME_BUDGET` and :data:`DEFAULT_SHORTCUT_BUDGET` the budgets every entry point
(the API, the command line, the workbench) starts from, and :func:`default_workers` the worker count. :func:`settings_with` applies a command line's
``--set field=value,...``. Units: metres, radians, seconds.
"""

from __future__ import annotations

import enum
import functools
import math
import os
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from ..collision import CollisionSettings
from ..errors import RearrangementError
from ..physics import PhysicsSettings, SupportLoad
from ..scene import Scene
from ..util import StrEnum

__all__ = ["DEFAULT_GOAL_MARGIN", "DEFAULT_SHORTCUT_BUDGET", "DEFAULT_TIME_BUDGET", "WORKERS_VARIABLE", "default_workers", "PAPER_SETTINGS", "PUSH_RRT_SETTINGS", "ROBUST_PUSH_RRT_SETTINGS",
           "ActionBounds", "ArmSampling", "CollisionSettings", "DarrtSettings", "PhysicsSettings", "PlannerSettings",
           "SampleValidity", "check_search_settings", "check_tipping_safety", "experiment_settings", "is_safety_factor",
           "settings_from_dict", "settings_to_dict", "settings_with"]

DEFAULT_TIME_BUDGET = 60.0
"""s: the time budget of one plan unless told otherwise (``planner.plan``, ``rearrange plan``, the workbench)."""

DEFAULT_SHORTCUT_BUDGET = 15.0
"""s: the time budget of one shortcut unless told otherwise (``planner.shortcut``, ``rearrange shortcut``, the
workbench)."""

WORKERS_VARIABLE = "REARRANGE_WORKERS"
"""The environment variable that sets the default worker count of ``planner.plan`` and ``rearrange plan``."""


def default_workers() -> int:
    """How many searches ``planner.plan`` and ``rearrange plan`` race when not told: ``REARRANGE_WORKERS`` if set,
    else one per core this process may use, except 1 in a script whose top-level code is not under
    ``if __name__ == "__main__":`` (worker processes are spawned, and would run that code again) and in a
    daemonic process (a search worker itself: it may not start processes).

    Raises:
        RearrangementError: ``REARRANGE_WORKERS`` is set to anything but a whole number >= 1.
    """
    text = os.environ.get(WORKERS_VARIABLE, "").strip()
    if text:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise RearrangementError(f"{WORKERS_VARIABLE}: needs a whole number >= 1, got {text!r}")
        return value
    import multiprocessing

    if multiprocessing.current_process().daemon or not _main_is_guarded():
        return 1
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _main_is_guarded() -> bool:
    """Whether spawning workers is safe for this process's ``__main__``: it has no source file (an interpreter,
    ``python -c``, a notebook), or its file has an ``if __name__ == "__main__":`` block at top level."""
    import sys

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if not path or getattr(main, "__spec__", None) is not None:  # no file, or run as a module (-m, console scripts)
        return True
    return _file_is_guarded(str(path))


@functools.lru_cache(maxsize=8)
def _file_is_guarded(path: str) -> bool:
    """Whether a script has an ``if __name__ == "__main__":`` block at top level (read once per process)."""
    import ast

    try:
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    except (OSError, SyntaxError, UnicodeDecodeError):
        return False
    for node in tree.body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Compare) and len(node.test.comparators) == 1:
            names = {ast.unparse(node.test.left), ast.unparse(node.test.comparators[0])}
            if names == {"__name__", "'__main__'"}:
                return True
    return False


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
class ActionBounds:
    """The bounds actions are sampled from, uniformly.

    Attributes:
        max_speed: m/s: the largest end-effector speed in the plane; ``(v_x, v_y)`` is drawn uniformly from the
            disc of this radius. With the default physics step (0.05 s) it moves the hand at most the physics
            ``step_length`` (5 mm) per step.
        max_yaw_rate: rad/s: the largest yaw rate of the hand; 0 holds the hand's yaw.
        duration: s: the ``(min, max)`` duration of an action.
        nullspace: rad/s per joint: the scale of the nullspace coefficient.
    """

    max_speed: float = 0.1
    max_yaw_rate: float = 0.0
    duration: tuple[float, float] = (0.25, 1.5)
    nullspace: float = 0.5
@dataclass(frozen=True)
class PlannerSettings:
    """Named settings of planning, with the paper's values where it gives them. Plan files record them by field, in
    this order.

    Attributes:
        k: control samples per extension (the paper: 3).
        weight_arm: ``w_q`` of the distance metric, per radian.
        weight_object: ``w_i`` of each object but the goal object, per metre.
        weight_goal_object: ``w_G``, per metre: higher, so that the planner prefers moving the goal object.
        angle_scale: m per radian of an object's turn in the metric.
        goal_bias: probability of sampling the goal object inside the goal region (0: the paper).
        actions: the bounds actions are drawn from.
        physics: the pushing physics' settings.
        max_sample_attempts: rejection-sampling attempts for one valid random state.
        progress_interval: s between progress reports (0.4: at least twice a second).
        goal_margin: m: the search runs until the goal object is inside the goal region shrunk by this much (radius
            − margin), so that a plan does not end on the region's edge, where any model error misses it; success
            is still judged at the full radius. None: :data:`DEFAULT_GOAL_MARGIN` of the goal's radius (of an arm
            goal's tolerance), 3 cm for the usual 10 cm region, chosen by execution in MuJoCo
            (``benchmarks/goal_margin.py``). 0: the paper's (:data:`PAPER_SETTINGS`), the search stops as soon as
            the centre enters the region.
        target_bias: probability of a sample with the hand near the goal object or an object near its route (the
            straight line from where it starts to the goal), on the push plane (0: the paper).
        arm_sampling: where random states put the arm (the paper: joint space).
        object_pushes: probability that an extension is an object-centric push instead of ``k`` random actions: the
            hand moves on the push plane to a point behind an object, then pushes it along a direction (the goal
            object towards the goal, an object near its route away from it), both as ordinary actions through the
            same physics (0: the paper).
        sample_validity: what a random state must satisfy (the paper: the whole state).
        robust_models: physics models sampled for the robust goal test (:mod:`.robust`); 0: none, the first path
            to the goal is the plan (the paper, ``push_rrt``).
        robust_accept: the share of the models a path must reach the goal in to be the plan.
        robust_patience: after the first path to the goal, how much longer (a multiple of its iterations) the
            search looks for one robust enough before it returns the most robust found.
        robust_friction: the models' relative spread of every object's friction coefficients (0.2: ± 20 %).
        robust_pose: m, the models' spread of every object's start position along x and along y.
        robust_spread: m; above 0, an extension that moves the goal object is rolled out in every model from its
            parent's state, and refused when one leaves the goal object farther than this from where the nominal
            model does (0: extensions are not checked).
        robust_spread_models: how many of the models (the first ones drawn) that extension check rolls out in;
            0: all ``robust_models`` of them. The goal test always uses all of them.
        robust_spread_all: with ``robust_spread``, check every extension that moves any object, and every object's
            landing in it (False: only the extensions that move the goal object, and only its landing).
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
    robust_models: int = 0
    robust_accept: float = 0.8
    robust_patience: float = 1.0
    robust_friction: float = 0.2
    robust_pose: float = 0.005
    robust_spread: float = 0.0
    robust_spread_models: int = 0
    robust_spread_all: bool = False
DEFAULT_GOAL_MARGIN = 0.3
"""The default goal margin as a share of the goal region's radius (:attr:`PlannerSettings.goal_margin`)."""

PAPER_SETTINGS = PlannerSettings(goal_margin=0.0, physics=PhysicsSettings(edge_margin=0.0))
"""The paper's settings, for reproducing its experiment (``rearrange bench``): no goal margin, and an
object anywhere over the table is on it (no edge margin)."""

def experiment_settings(settings: PlannerSettings) -> PlannerSettings:
    """A planner's own settings under the paper's experiment's conditions (``rearrange bench``): no goal
    margin, and an object anywhere over the table is on it, as in :data:`PAPER_SETTINGS` (which this
    gives for the paper's own defaults). The planner's search settings (k, biases, pushes) are kept."""
    return replace(settings, goal_margin=PAPER_SETTINGS.goal_margin,
                   physics=replace(settings.physics, edge_margin=PAPER_SETTINGS.physics.edge_margin))


PUSH_RRT_SETTINGS = PlannerSettings(k=1, goal_bias=0.2, target_bias=0.2, arm_sampling=ArmSampling.JOINT_SPACE,
                                    object_pushes=0.3, sample_validity=SampleValidity.ARM)
"""``push_rrt``'s settings, chosen by measurement on the shipped and generated scenes (``benchmarks/planning.py``;
the figures are in the docs' benchmark pages): one action per extension, goal and target bias 0.2, object-centric
pushes in 3 extensions of 10, the arm sampled in joint space, and samples that need only their arm valid."""

ROBUST_PUSH_RRT_SETTINGS = replace(PUSH_RRT_SETTINGS, physics=replace(PUSH_RRT_SETTINGS.physics,
                                                                      support_load=SupportLoad.PUSH_MOMENT),
                                   robust_models=16, robust_spread=0.01)
"""``robust_push_rrt``'s settings (:mod:`.robust`): ``push_rrt``'s on the push-moment contact model
(``physics.support_load``), whose pushes of the goal object must land within 1 cm of each other in 16 sampled
physics models, and whose path must reach the goal in 80 % of them (``benchmarks/robust_planning.py``)."""


@dataclass(frozen=True)
class DarrtSettings:
    """The DARRT baseline's primitive resolutions and caps (SI units)."""

    rrt_transit_cap: float = 15.0      # s, the paper's cap for one RRTTransit
    joint_step: float = 0.03           # rad, the collision-check resolution along joint-space segments
    connect_step: float = 0.25         # rad, the RRT-Connect extension length
    push_step: float = 0.005           # m, the resolution of a push (one state per step, like a physics step)
    push_turn_step: float = 0.05       # rad, the largest heading change per push step
    standoff: float = 0.004            # m, the gap between the paddle and the object when caging it
    state_dt: float = 0.05             # s, the time between consecutive states of the output plan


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
    for name in ("robust_accept", "robust_friction"):
        value = getattr(settings, name)
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and 0.0 <= value <= 1.0):
            raise RearrangementError(f"{where}{name}: needs a number in [0, 1], got {value!r}")
    for name in ("robust_patience", "robust_pose", "robust_spread"):
        value = getattr(settings, name)
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value >= 0):
            raise RearrangementError(f"{where}{name}: needs a number >= 0, got {value!r}")
    if not isinstance(settings.robust_spread_all, bool):
        raise RearrangementError(f"{where}robust_spread_all: needs true or false, got {settings.robust_spread_all!r}")
    for name in ("robust_models", "robust_spread_models"):
        value = getattr(settings, name)
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
            raise RearrangementError(f"{where}{name}: needs a whole number >= 0, got {value!r}")
    lo, hi = settings.actions.duration
    if not (0.0 < lo <= hi and math.isfinite(hi)):
        raise RearrangementError(f"{where}actions.duration: needs 0 < min <= max seconds, got {settings.actions.duration!r}")


def is_safety_factor(value: Any) -> bool:
    """Whether ``value`` is a tipping safety factor: a finite number >= 1 (``physics.tipping_safety``)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value >= 1.0


def check_tipping_safety(physics: PhysicsSettings, scene: Scene) -> None:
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
