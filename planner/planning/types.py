"""The values planning passes around: states, plans, their statistics, progress reports, stop reasons.

Frames and units: configurations ``q`` are ``(nq,)`` joint positions (rad, or m for prismatic
joints); object poses are ``(M, 3)`` rows ``[x, y, θ]`` in the world (m, m, rad), in the scene's
object order; times are seconds from the start of a plan.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ..util import StrEnum

if TYPE_CHECKING:
    from ..scene import Scene
    from .settings import PlannerSettings
    from .propagation import Action

__all__ = ["State", "PlanState", "PlanAction", "PlanResult", "PlanStats", "ShortcutStats", "RobustnessStats", "SearchTree", "Progress",
           "ShortcutProgress", "StopReason", "Cancel", "RunRecord", "RUN_KEY"]


@dataclass(frozen=True)
class State:
    """A point of the state space X = C^R × SE(2)^M: ``q`` (nq,) and ``poses`` (M, 3) in the world."""

    q: np.ndarray
    poses: np.ndarray


@dataclass(frozen=True)
class PlanState:
    """One state of a plan: time (s), arm configuration (nq,), object poses (M, 3), contacts ``(link, object)``."""

    t: float
    q: np.ndarray
    poses: np.ndarray
    contacts: tuple[tuple[str, str], ...] = ()

    @property
    def state(self) -> State:
        """The state without its time and contacts."""
        return State(self.q, self.poses)


@dataclass(frozen=True)
class PlanAction:
    """An action of a plan and the state indices it spans (``start`` to ``end``, inclusive)."""

    action: Action
    start: int
    end: int


class StopReason(StrEnum):
    """Why a planner returned. The values are what plan files hold in ``reason``."""

    SOLVED = ""
    TIME_BUDGET = "budget spent"
    ITERATION_BUDGET = "iteration budget spent"
    CANCELLED = "cancelled"
    NO_SOLUTION = "no solution"
    """The planner ended without a solution for a reason of its own (the result's ``detail`` says which)."""

    def describe(self) -> str:
        """A short phrase for people (``"the time budget is spent"``)."""
        return _REASON_TEXT[self]


_REASON_TEXT = {StopReason.SOLVED: "solved", StopReason.TIME_BUDGET: "the time budget is spent",
                StopReason.ITERATION_BUDGET: "the iteration budget is spent", StopReason.CANCELLED: "cancelled",
                StopReason.NO_SOLUTION: "no solution"}


class Cancel(Protocol):
    """Anything with ``is_set()``: a ``threading.Event``, a ``multiprocessing.Event``."""

    def is_set(self) -> bool: ...


@dataclass(frozen=True)
class ShortcutStats:
    """What shortcutting did (Sec. IV): the path before it, and the tries."""

    path_length_joint_before: float
    path_length_hand_before: float
    object_displacement_before: float
    attempts: int
    accepted: int
    time: float

    def to_dict(self) -> dict[str, Any]:
        return {"path_length_joint_before": self.path_length_joint_before,
                "path_length_hand_before": self.path_length_hand_before,
                "object_displacement_before": self.object_displacement_before,
                "shortcut_attempts": self.attempts, "shortcuts_accepted": self.accepted, "shortcut_time": self.time}


@dataclass(frozen=True)
class RobustnessStats:
    """A plan's estimated chance of success under perturbation (:func:`planner.estimate_robustness`).

    ``successes`` of ``samples`` replays in the planner's own physics, each under one draw of
    ``perturbation`` (the ``--perturb`` text: friction, mass and start-pose spreads) from ``seed``,
    reached the goal region; ``estimate`` is their share and ``low``, ``high`` its 95% Wilson interval.
    """

    samples: int
    successes: int
    estimate: float
    low: float
    high: float
    perturbation: str
    seed: int | None = 0

    def to_dict(self) -> dict[str, Any]:
        return {f"robustness_{k}": getattr(self, k) for k in _ROBUSTNESS_FIELDS}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RobustnessStats | None:
        if not all(f"robustness_{k}" in d for k in _ROBUSTNESS_FIELDS):
            return None
        return cls(**{k: d[f"robustness_{k}"] for k in _ROBUSTNESS_FIELDS})


_ROBUSTNESS_FIELDS = ("samples", "successes", "estimate", "low", "high", "perturbation", "seed")
_ROBUSTNESS_KEYS = tuple(f"robustness_{k}" for k in _ROBUSTNESS_FIELDS)


@dataclass(frozen=True)
class RunRecord:
    """What marks a result as a recorded MuJoCo run of a plan, not a plan (:func:`planner.execution.executed_plan`).

    A run holds the states MuJoCo went through (every 50 ms of simulated time, timed in plan time) and no
    actions: it plays like a plan, but there is nothing to replay or shortcut. Its plan file holds this under
    ``stats.mujoco_run`` (:data:`RUN_KEY`); plan files of plans have no such key.

    Attributes:
        closed_loop: the run was watched and corrected (repairs, replans, retreats); else followed open-loop.
        goal_distance: m the goal object ended outside the goal region (0 inside).
        failure: why the run failed (:class:`~planner.execution.simulation.Failure`'s value); "" when it reached the goal.
        repairs: the closed loop's local repairs (0 open-loop).
        replans: the closed loop's replans (0 open-loop).
        retreats: the closed loop's retreats (0 open-loop).
        plan_states: states of the plan it executed.
        plan_actions: actions of the plan it executed.
    """

    closed_loop: bool = False
    goal_distance: float = 0.0
    failure: str = ""
    repairs: int = 0
    replans: int = 0
    retreats: int = 0
    plan_states: int = 0
    plan_actions: int = 0

    def describe(self) -> str:
        """How people are told what it is: ``"a closed-loop MuJoCo run"``."""
        return f"a{' closed' if self.closed_loop else 'n open'}-loop MuJoCo run"

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in _RUN_FIELDS}

    @classmethod
    def from_dict(cls, d: Any) -> RunRecord | None:
        """The record in a plan file's ``stats.mujoco_run`` (None unless it is an object; missing fields default)."""
        if not isinstance(d, dict):
            return None
        kinds = {"closed_loop": bool, "goal_distance": float, "failure": str}
        fields: dict[str, Any] = {}
        for k in _RUN_FIELDS:
            try:
                fields[k] = kinds.get(k, int)(d[k])
            except (KeyError, TypeError, ValueError):  # a field missing or malformed: its default (still a run)
                pass
        return cls(**fields)


_RUN_FIELDS = ("closed_loop", "goal_distance", "failure", "repairs", "replans", "retreats", "plan_states", "plan_actions")
RUN_KEY = "mujoco_run"
"""The key of a :class:`RunRecord` in a plan file's ``stats``: its presence marks the file as a MuJoCo run."""

_SHORTCUT_KEYS = ("path_length_joint_before", "path_length_hand_before", "object_displacement_before",
                  "shortcut_attempts", "shortcuts_accepted", "shortcut_time")


_COUNTER_KEYS = ("iterations", "tree_size", "propagations", "physics_steps", "path_length_joint", "path_length_hand",
                 "object_displacement")
""":class:`PlanStats` fields a plan file always holds, under their own names."""
_OPTIONAL_COUNTER_KEYS = ("sample_failures",)
""":class:`PlanStats` fields a plan file holds only when they are not zero."""


@dataclass(frozen=True)
class PlanStats:
    """A plan's statistics: the search's counters and the path's lengths.

    Attributes:
        iterations: search iterations (one extension each).
        tree_size: nodes in the search tree at the end.
        propagations: actions (or primitives) propagated.
        physics_steps: physics steps taken over the whole search.
        path_length_joint: the manipulator's path length in joint space (rad).
        path_length_hand: the end effector's path length in the world (m).
        object_displacement: total distance the objects' positions travelled (m).
        sample_failures: random states for which rejection sampling found no valid state within
            ``max_sample_attempts`` (the last, invalid, sample was used as the target then).
        planner: entries a planner adds of its own (OMPL's status and version), by name.
        shortcut: what shortcutting did, for a shortcut plan.
        robustness: its estimated chance of success under perturbation, when asked for.
        run: set on a recorded MuJoCo run (:class:`RunRecord`), which is not a plan: it has no actions.
    """

    iterations: int = 0
    tree_size: int = 0
    propagations: int = 0
    physics_steps: int = 0
    path_length_joint: float = 0.0
    path_length_hand: float = 0.0
    object_displacement: float = 0.0
    sample_failures: int = 0
    planner: dict[str, Any] = field(default_factory=dict)
    shortcut: ShortcutStats | None = None
    robustness: RobustnessStats | None = None
    run: RunRecord | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain values, as plan files hold them (``sample_failures`` only when there were any)."""
        out: dict[str, Any] = {k: getattr(self, k) for k in _COUNTER_KEYS}
        out.update({k: getattr(self, k) for k in _OPTIONAL_COUNTER_KEYS if getattr(self, k)})
        out.update(self.planner)
        if self.shortcut is not None:
            out.update(self.shortcut.to_dict())
        if self.robustness is not None:
            out.update(self.robustness.to_dict())
        if self.run is not None:
            out[RUN_KEY] = self.run.to_dict()
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlanStats:
        """The statistics in a plan file's ``stats`` (keys it does not know are kept in ``planner``)."""
        base = {k: d[k] for k in _COUNTER_KEYS + _OPTIONAL_COUNTER_KEYS if k in d}
        shortcut = None
        if all(k in d for k in _SHORTCUT_KEYS):
            shortcut = ShortcutStats(float(d["path_length_joint_before"]), float(d["path_length_hand_before"]),
                                     float(d["object_displacement_before"]), int(d["shortcut_attempts"]),
                                     int(d["shortcuts_accepted"]), float(d["shortcut_time"]))
        robustness = RobustnessStats.from_dict(d)
        run = RunRecord.from_dict(d.get(RUN_KEY))
        known = set(base) | (set(_SHORTCUT_KEYS) if shortcut else set()) | (set(_ROBUSTNESS_KEYS) if robustness else set())
        known |= {RUN_KEY} if run is not None else set()
        return cls(**base, planner={k: v for k, v in d.items() if k not in known}, shortcut=shortcut,
                   robustness=robustness, run=run)


@dataclass(frozen=True)
class SearchTree:
    """A planner's search tree, for drawing: ``q`` (N, nq), ``poses`` (N, M, 3), ``parent`` (N,) (-1: the root)."""

    q: np.ndarray
    poses: np.ndarray
    parent: np.ndarray

    def __len__(self) -> int:
        return len(self.parent)


@dataclass
class PlanResult:
    """What a planner returns.

    Attributes:
        success: whether the goal was reached.
        reason: why the planner returned (:attr:`StopReason.SOLVED` when it succeeded).
        plan_time: seconds spent planning.
        algorithm: the registered planner's name.
        seed: the random seed it ran with.
        scene: the scene planned in.
        states: the path, one state per physics step (the start first).
        actions: the actions along the path, with the states they span.
        stats: counters and path lengths.
        tree: the search tree, for drawing (None once dropped, and for planners without one).
        detail: what a :attr:`StopReason.NO_SOLUTION` means in this case.
        settings: the settings it was planned with (its physics above all: a plan replays and is
            shortcut under them); None for a result built by hand, or one whose physics this release lacks.
        written_by: the code that made it, ``<version>+<commit>`` (:func:`~planner.util.code_version`); None
            for a result built by hand and for plan files written before files named their writer.
        unavailable: why this release cannot compute the physics a loaded plan was made with (its file records
            physics settings this release does not have); empty when it can. Such a plan loads, draws and
            executes, but does not replay or shortcut.
        alternatives: other readings of a loaded file's settings, for a file whose record two releases wrote alike
            (their physics differing in round-off); :func:`~planner.planning.replay.check_replay` tries each.
    """

    success: bool
    reason: StopReason
    plan_time: float
    algorithm: str
    seed: int | None
    scene: Scene
    states: list[PlanState] = field(default_factory=list)
    actions: list[PlanAction] = field(default_factory=list)
    stats: PlanStats = field(default_factory=PlanStats)
    tree: SearchTree | None = None
    detail: str = ""
    settings: PlannerSettings | None = None
    written_by: str | None = None
    unavailable: str = ""
    alternatives: tuple[PlannerSettings, ...] = ()

    def why(self) -> str:
        """Why it was not solved, for people (the detail, else the reason's phrase)."""
        return self.detail or self.reason.describe()


def _shape(a: Any) -> str:
    return "None" if a is None else "x".join(map(str, np.shape(a)))


@dataclass(frozen=True)
class Progress:
    """A planner's progress report (about twice a second, and once more when its search ends).

    ``new_q`` (N, nq) and ``new_goal_xy`` (N, 2) are the tree nodes added since the last report:
    their configurations and the goal object's world positions (None: no object goal, or a
    planner that does not stream its tree); ``new_parents`` (N,) their parents' indices in the
    order nodes are streamed (-1: the root; None: a planner that does not stream its edges).
    """

    elapsed: float
    iterations: int
    tree_size: int
    propagations: int
    propagations_per_second: float
    best_goal_distance: float
    new_q: np.ndarray | None = None
    new_goal_xy: np.ndarray | None = None
    new_parents: np.ndarray | None = None

    def __str__(self) -> str:
        return (f"{self.elapsed:.1f} s · {self.iterations} iterations · {self.tree_size} nodes · "
                f"{self.propagations_per_second:.0f} propagations/s · goal {self.best_goal_distance * 100:.1f} cm away")

    def __repr__(self) -> str:
        return (f"Progress(elapsed={self.elapsed:.3f}, iterations={self.iterations}, tree_size={self.tree_size}, "
                f"propagations={self.propagations}, best_goal_distance={self.best_goal_distance:.4f}, "
                f"new_q={_shape(self.new_q)}, new_goal_xy={_shape(self.new_goal_xy)})")


@dataclass(frozen=True)
class ShortcutProgress:
    """The shortcutter's progress report: tries so far and the path length now (rad)."""

    elapsed: float
    attempts: int
    accepted: int
    path_length_joint: float

    def __str__(self) -> str:
        return (f"{self.elapsed:.1f} s · {self.attempts} attempts · {self.accepted} accepted · "
                f"path {self.path_length_joint:.2f} rad")
