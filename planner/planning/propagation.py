r"""Constrained propagation on the push plane: the paper's Algorithm 2 (ConstrainedProp).

An action is an end-effector velocity in the push plane ``a = (v_x, v_y)`` (m/s) with an
optional yaw rate ``ω_z`` (rad/s), a duration ``d`` (s), and a nullspace coefficient ``z`` that
fixes how the arm's redundancy (the elbow) moves while it is applied. Each physics step of
length ``Δt``:

.. math:: q_{new} = \mathrm{Project}\big(q + Δt\,(J^\dagger(q)\,\dot x + (I - J^\dagger J)\,z)\big)

with ``J`` the hand's 6×7 Jacobian and ``ẋ = (v_x, v_y, 0, 0, 0, ω_z)``. ``Project`` brings the
hand back onto the plane ``push_height`` above the table with its paddle upright (its local
``up_axis`` along world z), within ``projection_tolerance``, keeping the joints in their limits.
The physics of :mod:`planner.physics` then moves the objects; propagation stops at the first
invalid state (or failed projection) and returns what it reached and the time applied. With the
compiled engine (``PhysicsSettings.engine``, the default) a whole action runs in one call
(:meth:`planner.engine.CompiledEngine.propagate`); with the reference engine, step by step here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..physics import PhysicsSettings, Pseudoinverse, PushingModel
from ..scene import Scene
from ..util import StrEnum, sin_cos
from .settings import ActionBounds

_RCOND = 1e-4
"""Singular values of the hand Jacobian below this fraction of the largest are dropped from its pseudoinverse."""

__all__ = ["Action", "ActionBounds", "Propagation", "PropagationEnd", "Propagator", "PropagatedStep"]


@dataclass(frozen=True)
class Action:
    """One control: hand velocity in the plane, yaw rate, duration and nullspace coefficient."""

    velocity: tuple[float, float]
    yaw_rate: float
    duration: float
    nullspace: tuple[float, ...]

    def to_dict(self) -> dict:
        """Plain values for plan files."""
        return {"velocity": list(self.velocity), "yaw_rate": self.yaw_rate, "duration": self.duration,
                "nullspace": list(self.nullspace)}

    @classmethod
    def from_dict(cls, d: dict) -> "Action":
        return cls(tuple(float(v) for v in d["velocity"]), float(d.get("yaw_rate", 0.0)), float(d["duration"]),  # type: ignore[arg-type]
                   tuple(float(v) for v in d["nullspace"]))


@dataclass(frozen=True)
class PropagatedStep:
    """The state after one physics step."""

    q: np.ndarray
    poses: np.ndarray
    contacts: tuple[tuple[str, str], ...]


class PropagationEnd(StrEnum):
    """Why a propagation ended."""

    COMPLETED = "completed"
    """The action ran for its whole duration."""
    GOAL = "goal"
    """The ``stop`` test held after a step (the goal was reached)."""
    PROJECTION_FAILED = "projection onto the push plane failed"
    """The next configuration could not be brought onto the push plane (out of reach, a joint limit)."""
    TOO_FAST = "a joint would exceed its velocity limit"
    """The next configuration is on the plane, but a joint would move faster than the arm can
    (``PhysicsSettings.joint_speed_limits``; near singularities the pseudoinverse asks for that)."""
    INVALID = "invalid"
    """The next physics step was invalid (``reason`` says why: a collision, a jam, ...)."""


@dataclass
class Propagation:
    """What one action reached: the states after each physics step, and why it ended (``end``, ``reason``)."""

    steps: list[PropagatedStep] = field(default_factory=list)
    time: float = 0.0
    end: PropagationEnd = PropagationEnd.COMPLETED
    reason: str = ""

    @property
    def final(self) -> PropagatedStep | None:
        return self.steps[-1] if self.steps else None


class Propagator:
    """Applies actions on the push plane through the pushing physics (Alg. 2)."""

    def __init__(self, scene: Scene, model: PushingModel | None = None, *,
                 up_axis: tuple[float, float, float] | None = None, face_axis: tuple[float, float, float] | None = None,
                 projection_tolerance: float = 1e-4,
                 settings: PhysicsSettings = PhysicsSettings()) -> None:
        self.scene = scene
        self.model = model if model is not None else PushingModel(scene, settings=settings)
        self.settings = self.model.settings
        self.robot = self.model.robot
        self.plane_z = scene.push_plane_z
        self.up_axis = np.asarray(self.robot.push_up_axis if up_axis is None else up_axis, dtype=float)
        """The hand frame's local axis held along world +z (the robot's push frame convention unless given)."""
        self.face_axis = np.asarray(self.robot.push_face_axis if face_axis is None else face_axis, dtype=float)
        """The hand frame's local axis normal to its pushing face."""
        self.tolerance = float(projection_tolerance)
        self.dt = self.settings.step_duration
        self._data = self.robot.model.createData()
        self._fid = self.robot.end_effector
        self._svd = self.settings.pseudoinverse == Pseudoinverse.SVD
        limits = np.asarray(self.robot.model.velocityLimit, dtype=float)
        usable = self.settings.joint_speed_limits and bool(np.all(np.isfinite(limits) & (limits > 0)))
        self.max_joint_step: np.ndarray | None = limits * self.dt if usable else None
        """Largest joint motion in one physics step (rad or m), from the URDF's velocity limits; None: no limit."""
        self.engine = self.model.engine
        """The compiled engine that propagates actions (the physics model's), or None: this class does, step by step."""
        self.plane = None
        if self.engine is not None:
            from ..engine import PushPlane

            self.plane = PushPlane(self.dt, self.plane_z, tuple(float(v) for v in self.up_axis), _RCOND, self.tolerance,
                                   self.max_joint_step)

    # ------------------------------------------------------------------ kinematics
    def hand_pose(self, q: np.ndarray) -> pin.SE3:
        """Return the hand frame's world placement at ``q`` (its own Pinocchio data: no shared state)."""
        pin.framesForwardKinematics(self.robot.model, self._data, np.asarray(q, dtype=float))
        return self._data.oMf[self._fid]

    def hand_xy(self, q: np.ndarray) -> np.ndarray:
        """The hand frame's world position on the table's plane (2,) at ``q`` (m): from the compiled engine's
        kinematics when there is one (the same bits on every CPU), else Pinocchio's."""
        if self.engine is not None:
            return self.engine.hand_position(np.asarray(q, dtype=float))[:2]
        return self.hand_pose(q).translation[:2].copy()

    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        return pin.computeFrameJacobian(self.robot.model, self._data, q, self._fid, pin.LOCAL_WORLD_ALIGNED)

    def plane_error(self, q: np.ndarray) -> float:
        """Return how far ``q`` is from the constraint manifold (m for height, rad-ish for tilt)."""
        M = self.hand_pose(q)
        up = M.rotation @ self.up_axis
        return float(max(abs(M.translation[2] - self.plane_z), np.linalg.norm(up - np.array([0.0, 0.0, 1.0]))))

    def project(self, q: np.ndarray, target_xy: np.ndarray, iterations: int = 8) -> tuple[np.ndarray, bool]:
        """Return ``(q', ok)``: ``q`` moved onto the manifold with the hand at ``target_xy``.

        Gauss–Newton on the hand's position (x, y from the target, z on the plane) and its
        up-axis, damped, from ``q``; joints clipped to their limits.
        """
        if self.engine is not None:
            return self.engine.project(self.plane, np.asarray(q, dtype=float), target_xy, iterations)
        lower, upper = self.robot.lower, self.robot.upper
        target = np.array([target_xy[0], target_xy[1], self.plane_z])
        ez = np.array([0.0, 0.0, 1.0])
        for _ in range(iterations):
            M = self.hand_pose(q)
            up = M.rotation @ self.up_axis
            e = np.concatenate([target - M.translation, ez - up])
            if np.abs(e).max() < self.tolerance:
                return q, True
            J = self._jacobian(q)
            A = np.vstack([J[:3], -pin.skew(up) @ J[3:]])
            dq = A.T @ np.linalg.solve(A @ A.T + 1e-6 * np.eye(6), e)
            q = np.clip(q + dq, lower, upper)
        M = self.hand_pose(q)
        up = M.rotation @ self.up_axis
        ok = np.abs(np.concatenate([target - M.translation, ez - up])).max() < self.tolerance
        return q, bool(ok)

    def place_hand(self, q: np.ndarray, target_xy: np.ndarray, *, step: float = 0.02) -> tuple[np.ndarray, bool]:
        """Return ``(q', ok)``: the hand moved on the push plane to ``target_xy`` from ``q``.

        Walks the hand there in straight steps of at most ``step`` metres, projecting onto the
        manifold at each (so far targets do not jump to another IK branch). When a step fails
        (out of reach), returns the last configuration that was on the manifold and ``False``.
        """
        q = np.asarray(q, dtype=float)
        start = self.hand_xy(q)
        q, ok = self.project(q, start, iterations=30)
        if not ok:
            return q, False
        target = np.asarray(target_xy, dtype=float)
        n = max(1, int(np.ceil(np.linalg.norm(target - start) / step)))
        for i in range(1, n + 1):
            q_next, ok = self.project(q, start + (target - start) * i / n, iterations=30)
            if not ok:
                return q, False
            q = q_next
        return q, True

    def place_paddle(self, q: np.ndarray, target_xy: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, bool]:
        """Return ``(q', ok)``: the hand at ``target_xy`` on the push plane, paddle upright, its face towards ``direction``.

        ``direction`` (2,) is a world direction on the table (a push direction); the paddle pushes
        with either face (its local ``face_axis`` is its thin axis), whichever is reachable from
        ``q``. Walks the hand there first (:meth:`place_hand`), then turns it by damped least squares.
        """
        q, ok = self.place_hand(q, target_xy)
        if not ok:
            return q, False
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        target = (float(target_xy[0]), float(target_xy[1]), self.plane_z)
        robot = self.robot
        for sign in (1.0, -1.0):
            face = tuple(float(sign * v) for v in d) + (0.0,)
            q_turned, ok = robot.inverse_kinematics(robot.end_effector, target, q, axes=[(tuple(self.up_axis), (0, 0, 1)),
                                                    (tuple(self.face_axis), face)], max_iterations=300, tolerance=1e-6)
            if ok:
                return q_turned, True
        return q, False

    # ------------------------------------------------------------------ actions
    def sample_action(self, rng: np.random.Generator, bounds: ActionBounds) -> Action:
        """Return an action drawn uniformly within ``bounds``."""
        radius = bounds.max_speed * np.sqrt(rng.uniform())
        angle = rng.uniform(-np.pi, np.pi)
        s, c = sin_cos(angle)
        v = radius * np.array([c, s])
        yaw = float(rng.uniform(-bounds.max_yaw_rate, bounds.max_yaw_rate)) if bounds.max_yaw_rate > 0 else 0.0
        d = float(rng.uniform(*bounds.duration))
        z = rng.uniform(-bounds.nullspace, bounds.nullspace, self.robot.nq)
        return Action((float(v[0]), float(v[1])), yaw, d, tuple(float(x) for x in z))

    def steps_of(self, action: Action) -> int:
        """Return the number of physics steps an action spans."""
        return max(1, int(round(action.duration / self.dt)))

    def joint_velocity(self, q: np.ndarray, action: Action) -> np.ndarray:
        """Alg. 2, line 5: ``q̇ = J⁺ẋ + (I − J⁺J) z`` (7,) in rad/s at ``q``, for the action's hand velocity and nullspace term."""
        J = self._jacobian(q)
        xdot = np.array([action.velocity[0], action.velocity[1], 0.0, 0.0, 0.0, action.yaw_rate])
        z = np.asarray(action.nullspace)
        if self._svd:
            J_pinv = np.linalg.pinv(J, rcond=_RCOND)
            null = np.eye(self.robot.nq) - J_pinv @ J
            return J_pinv @ xdot + null @ z
        # the same q̇ = z + J⁺(ẋ − J z), J⁺ from the eigen-decomposition of J Jᵀ (Pseudoinverse.EIGH)
        lam, U = np.linalg.eigh(J @ J.T)
        keep = lam > _RCOND * _RCOND * lam[-1]
        y = np.divide(U.T @ (xdot - J @ z), lam, out=np.zeros(len(lam)), where=keep)
        return z + J.T @ (U @ y)

    def next_configuration(self, q: np.ndarray, action: Action) -> tuple[np.ndarray, bool]:
        """One step of Alg. 2, lines 5–6: the predicted configuration, projected onto the manifold."""
        if self.engine is not None:
            q_new, ok = self.engine.next_configuration(self.plane, q, action.velocity, action.yaw_rate, action.nullspace)
            if ok and self.too_fast(np.asarray(q, dtype=float), q_new):
                return q_new, False
            return q_new, ok
        M = self.hand_pose(q)
        target = M.translation[:2] + self.dt * np.asarray(action.velocity)
        qdot = self.joint_velocity(q, action)
        q_pred = np.clip(q + self.dt * qdot, self.robot.lower, self.robot.upper)
        q_new, ok = self.project(q_pred, target)
        if ok and self.too_fast(q, q_new):
            return q_new, False
        return q_new, ok

    def too_fast(self, q: np.ndarray, q_new: np.ndarray) -> bool:
        """Whether going from ``q`` to ``q_new`` in one physics step moves a joint faster than its velocity limit."""
        return self.max_joint_step is not None and bool(np.any(np.abs(q_new - q) > self.max_joint_step))

    def propagate(self, q: np.ndarray, poses: np.ndarray, action: Action, *, stop=None) -> Propagation:
        """Apply ``action`` from ``(q, poses)``: Alg. 2. ``stop(step) -> bool`` ends it early (goal reached).

        ``stop`` may be a :class:`planner.engine.Goal` (a problem's :attr:`~.problem.PlanningProblem.goal_test`):
        the compiled engine then tests it after each step itself. Any other callable is tested on the steps
        the engine returns, which are cut after the first that meets it: the same steps either way.
        """
        if self.engine is not None:
            return self._propagate_compiled(q, poses, action, stop)
        out = Propagation()
        q = np.asarray(q, dtype=float)
        for _ in range(self.steps_of(action)):
            q_new, ok = self.next_configuration(q, action)
            if not ok:
                out.end = PropagationEnd.TOO_FAST if self.too_fast(q, q_new) else PropagationEnd.PROJECTION_FAILED
                break
            result = self.model.step(q, q_new, poses)
            if not result.valid:
                out.end, out.reason = PropagationEnd.INVALID, result.reason
                break
            q, poses = q_new, result.poses
            step = PropagatedStep(q, poses, result.contacts)
            out.steps.append(step)
            out.time += self.dt
            if stop is not None and stop(step):
                out.end = PropagationEnd.GOAL
                break
        return out

    def _propagate_compiled(self, q: np.ndarray, poses: np.ndarray, action: Action, stop) -> Propagation:
        from ..engine import End, Goal

        goal = stop if isinstance(stop, Goal) else None
        roll = self.engine.propagate(self.plane, q, poses, action.velocity, action.yaw_rate, action.nullspace,
                                     self.steps_of(action), goal)
        out = Propagation()
        qs, ps, contacts = roll.q, roll.poses, roll.contacts
        steps = out.steps
        for k in range(len(qs)):
            step = PropagatedStep(qs[k], ps[k], contacts[k])
            steps.append(step)
            if goal is None and stop is not None and stop(step):
                out.end = PropagationEnd.GOAL
                out.time = len(steps) * self.dt
                return out
        out.time = len(steps) * self.dt
        if roll.end == End.GOAL:
            out.end = PropagationEnd.GOAL
        elif roll.end == End.PROJECTION_FAILED:
            out.end = PropagationEnd.PROJECTION_FAILED
        elif roll.end == End.TOO_FAST:
            out.end = PropagationEnd.TOO_FAST
        elif roll.end == End.INVALID:
            out.end, out.reason = PropagationEnd.INVALID, roll.reason
        return out
