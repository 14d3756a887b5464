"""A plan's scene in MuJoCo, stepped by its caller: the model, the servos' reference trajectory, a run's record.

:class:`Simulation` builds the model (:func:`~.mjcf.build_mjcf`) under one perturbation draw and steps it
towards the servos' references; :class:`Reference` is the trajectory being followed (a plan's joint path,
stretched by the execution's slowdown); :class:`Run` is what a run recorded, whichever loop stepped it
(:mod:`.open_loop`, :mod:`.closed_loop`). ``mujoco`` is an optional extra
(``pip install 'whole-arm-rearrangement[mujoco]'``). SI units; times are simulated seconds unless said.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RearrangementError
from ..planning.types import PlanResult, PlanState
from ..scene import ObjectGoal, Robot, Scene
from ..util import StrEnum
from .mjcf import build_mjcf
from .settings import ExecutionSettings

__all__ = [
    "Failure",
    "PerturbationDraw",
    "Reference",
    "Run",
    "Simulation",
    "check_executable",
    "hold",
    "interpolate",
    "named_pairs",
    "reference_at",
    "require_mujoco",
    "sampled_paths",
]


def require_mujoco():
    """Import and return ``mujoco``, or raise a one-line error telling how to install it."""
    try:
        import mujoco
    except ImportError:
        raise RearrangementError("executing in MuJoCo needs the mujoco package: "
                                 "pip install 'whole-arm-rearrangement[mujoco]'") from None
    return mujoco


@dataclass(frozen=True)
class PerturbationDraw:
    """One trial's draw of a :class:`Perturbation`, per object: friction and mass scales, start offsets (M, 3) m."""

    friction: np.ndarray
    mass: np.ndarray
    offset: np.ndarray

    def to_dict(self) -> dict:
        return {"friction_scale": self.friction.tolist(), "mass_scale": self.mass.tolist(),
                "pose_offset": self.offset[:, :2].tolist()}


def _yaw(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def reference_at(T: np.ndarray, Q: np.ndarray, t: float, blend: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The servos' references at t (s): Q (K, n) linearly interpolated over T (K,), and its velocity.

    The velocity is the slope of the segment (``blend = 0``), or with ``blend > 0`` the centred
    difference over ``blend`` seconds, continuous (:attr:`ExecutionSettings.velocity_blend`). The path
    holds its ends: the velocity is zero outside [T[0], T[-1]] (``blend = 0``), or further than
    ``blend / 2`` outside them (``blend > 0``: it ramps down to zero there)."""
    q = interpolate(T, Q, t)
    if blend > 0.0:
        h = 0.5 * blend
        return q, (interpolate(T, Q, t + h) - interpolate(T, Q, t - h)) / blend
    i = int(np.searchsorted(T, t, side="right"))
    if i <= 0 or i >= len(T):
        return q, np.zeros(Q.shape[1])
    return q, (Q[i] - Q[i - 1]) / (T[i] - T[i - 1])


def interpolate(T: np.ndarray, Q: np.ndarray, t: float) -> np.ndarray:
    """Q (K, n) linearly interpolated over T (K,) at t, held at its ends outside them."""
    i = int(np.searchsorted(T, t, side="right"))
    if i <= 0:
        return Q[0]
    if i >= len(T):
        return Q[-1]
    w = (t - T[i - 1]) / (T[i] - T[i - 1])
    return Q[i - 1] + w * (Q[i] - Q[i - 1])


def hold(data, q: np.ndarray) -> None:
    """Set a model's controls (from :func:`build_mjcf`) to hold the arm still at ``q``."""
    data.ctrl[:len(q)] = q
    data.ctrl[len(q):] = 0.0


class Reference:
    """The trajectory the servos follow: ``plan``'s joint path from ``base`` s of simulated time on, its timing
    stretched by ``slowdown``. ``T`` (K,) are its states' simulated times from ``base``, ``Q`` (K, n) their
    configurations (rad)."""

    def __init__(self, plan: PlanResult, base: float, slowdown: float) -> None:
        self.plan, self.base = plan, base
        self.T = np.array([s.t for s in plan.states], dtype=float) * slowdown
        self.Q = np.array([s.q for s in plan.states], dtype=float)

    @property
    def end(self) -> float:
        """s of simulated time at which the path ends."""
        return self.base + float(self.T[-1])

    def at(self, t: float, blend: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The servos' references at simulated time ``t`` (s): :func:`reference_at` of the path."""
        return reference_at(self.T, self.Q, t - self.base, blend)


class Simulation:
    """A plan's scene in MuJoCo under one perturbation draw, stepped by its caller (open or closed loop).

    The arm starts at ``q0`` with its servos holding it there; :meth:`step` advances one timestep with
    the servos' references; :meth:`poses` are the objects' (M, 3) world poses (x, y, heading), ``t``
    the simulated time (s).
    """

    def __init__(self, scene: Scene, robot: Robot, draw: PerturbationDraw, settings: ExecutionSettings,
                 q0: np.ndarray) -> None:
        mujoco = require_mujoco()
        self._mj = mujoco
        self.settings = settings
        start = scene.start_poses() + draw.offset
        xml, joints = build_mjcf(scene, robot, poses=start, mass_scales=draw.mass, friction_scales=draw.friction,
                                 settings=settings)
        try:
            self.model = mujoco.MjModel.from_xml_string(xml)
        except ValueError as exc:
            raise RearrangementError(f"MuJoCo cannot load the scene {scene.name!r}: {str(exc).splitlines()[0]}") from None
        self.data = mujoco.MjData(self.model)
        self.qadr = np.array([self.model.jnt_qposadr[self.model.joint(j).id] for j in joints])
        self.nq = len(joints)
        self.data.qpos[self.qadr] = q0
        hold(self.data, np.asarray(q0, dtype=float))
        mujoco.mj_forward(self.model, self.data)
        self.bodies = [self.model.body(f"obj_{o.name}").id for o in scene.objects]
        self.steps = 0
        # Who a geom belongs to, for the contacts: an arm link (its name) or an object (its name).
        self._owner: dict[int, str] = {}
        self._links: set[str] = set()
        for g in robot.collision_model.geometryObjects:
            gid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, f"arm_{g.name}")
            if gid >= 0:
                self._owner[gid] = robot.model.frames[g.parentFrame].name
                self._links.add(self._owner[gid])
        object_body = {b: o.name for b, o in zip(self.bodies, scene.objects)}
        for gid in range(self.model.ngeom):
            name = object_body.get(int(self.model.geom_bodyid[gid]))
            if name is not None:
                self._owner[gid] = name

    @property
    def t(self) -> float:
        return self.steps * self.settings.timestep

    def step(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> float:
        """One timestep towards the references; returns the arm's largest joint error from ``q_ref`` after it (rad)."""
        data = self.data
        data.ctrl[:self.nq] = q_ref
        if self.settings.velocity_feedforward:
            data.ctrl[self.nq:] = qd_ref
        self._mj.mj_step(self.model, data)
        self.steps += 1
        return float(np.abs(data.qpos[self.qadr] - q_ref).max())

    def poses(self) -> np.ndarray:
        """The objects' (M, 3) world poses: x, y (m) and heading (rad)."""
        return np.array([[*self.data.xpos[b, :2], _yaw(self.data.xquat[b])] for b in self.bodies])

    def heights(self) -> np.ndarray:
        """The objects' (M,) origin heights (m, world z): below the table top once one has fallen."""
        return self.data.xpos[self.bodies, 2].copy()

    def tilts(self) -> np.ndarray:
        """The objects' (M,) tilts (rad): the angle between each body's z axis and the world's (0 upright)."""
        zz = self.data.xmat[self.bodies, 8]   # the z-z entry of each body's rotation matrix
        return np.arccos(np.clip(zz, -1.0, 1.0))

    def contacts(self) -> tuple[tuple[str, str], ...]:
        """The pairs in contact now, as a plan's states name them: (link, object) and (object, object), sorted."""
        data = self.data
        return named_pairs(self._owner, self._links,
                           ((int(data.contact[i].geom1), int(data.contact[i].geom2)) for i in range(data.ncon)))

    def sample(self, slowdown: float) -> PlanState:
        """The simulation now as a plan state: plan time (s, the simulated time over ``slowdown``), the arm's
        configuration, the objects' world poses (M, 3) and the contacts."""
        return PlanState(self.t / slowdown, self.q(), self.poses(), self.contacts())

    def q(self) -> np.ndarray:
        """The arm's joint positions (rad)."""
        return self.data.qpos[self.qadr].copy()


def named_pairs(owner: dict, links: set[str], geometry_pairs) -> tuple[tuple[str, str], ...]:
    """The pairs in contact as a plan's states name them, (link, object) and (object, object), sorted, from a
    simulator's touching geometry pairs; ``owner`` names each geometry's arm link or object, ``links`` the links."""
    pairs = set()
    for ga, gb in geometry_pairs:
        a, b = owner.get(ga), owner.get(gb)
        if a is None or b is None or a == b or (a in links and b in links):
            continue
        if b in links or (a not in links and b < a):
            a, b = b, a
        pairs.add((a, b))
    return tuple(sorted(pairs))


class Failure(StrEnum):
    """Why a trial failed (``TrialResult.failure``; None when it succeeded)."""

    MISSED = "missed"
    """the run ended with the goal object outside the goal region"""
    FELL_OFF = "fell-off"
    """an object fell off the table: the closed loop ends the trial there"""
    TOPPLED = "toppled"
    """an object toppled over (lies on its side or upside down): the closed loop ends the trial there"""
    NO_PLAN = "no-plan"
    """a closed-loop replan found no plan within the bounds (or was cancelled): the trial ends there"""


@dataclass
class Run:
    """What one run of a plan in MuJoCo recorded, before it is judged.

    ``trajectory``: the run every 50 ms of simulated time as plan states (their ``t`` in plan time, simulated
    over the slowdown); ``tracking`` (S,): the arm's largest joint error from its reference after each step
    (rad); ``final_poses`` (M, 3): the objects' world poses at the end; ``planned_final`` (M, 3): where the
    plan executed has them at its end (the plan given, even when a closed loop followed corrections of it);
    ``failure``: set when the run ended early (:attr:`Failure.FELL_OFF`, :attr:`Failure.TOPPLED`,
    :attr:`Failure.NO_PLAN`), with ``detail`` saying why.
    """

    trajectory: list[PlanState]
    tracking: np.ndarray
    final_poses: np.ndarray
    planned_final: np.ndarray
    failure: Failure | None = None
    detail: str = ""


def check_executable(plan: PlanResult) -> None:
    """Refuse, in one line, a plan that no execution can judge: no states, or a goal that is not an object's."""
    if not plan.states:
        raise RearrangementError("the plan has no states to execute")
    if not isinstance(plan.scene.goal, ObjectGoal):
        raise RearrangementError("execution judges object goals only (the goal names an object and a region)")


def sampled_paths(trajectory: list[PlanState]) -> np.ndarray | None:
    """The objects' (M, K, 2) positions at a run's samples after its first (its start): ``TrialResult.paths``."""
    if len(trajectory) < 2:
        return None
    return np.transpose(np.array([s.poses for s in trajectory[1:]], dtype=float)[:, :, :2], (1, 0, 2))
