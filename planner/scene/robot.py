"""The arm: a fixed-base serial manipulator loaded from URDF by Pinocchio and placed in the world.

A :class:`Robot` owns one Pinocchio model, its data and its collision and visual geometry
models. Every pose it returns is in the world frame: the base placement of the scene is
folded into the model once, at construction, so ``data.oMi`` / ``data.oMf`` are world poses.

Shipped robots live in ``static/robots/<name>/`` as a URDF plus a ``robot.yaml`` that gives
the defaults a scene may leave out (end-effector frame, base pose, ready configuration) and
the link pairs never checked for self-collision (like an SRDF's ``disable_collisions``).

Any URDF arm loads by configuration, with no edits to its files (:class:`RobotOptions`): the
folders its ``package://`` meshes are searched in, joints locked at fixed values (a gripper's
fingers), collision pairs read from an SRDF, and the push frame placed on a parent frame with
its axis convention (:class:`PushFrame`).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
import pinocchio as pin

from ..errors import MissingRobotFile, RobotModelError
from .description import (AXES, PushFrame, RobotDescription, RobotOptions, ServoGains, load_robot_description,
                          parse_robot_options, read_srdf_disabled_pairs, resolve_robot_path)
from .packages import package_search_path

__all__ = ["RobotDescription", "RobotOptions", "PushFrame", "ServoGains", "AXES", "Robot", "load_robot_description",
           "parse_robot_options", "base_transform",
           "read_srdf_disabled_pairs", "resolve_robot_path"]


def base_transform(base: Sequence[float]) -> np.ndarray:
    """Return the (4, 4) world-from-base transform of a base pose ``(x, y, z, yaw)``."""
    x, y, z, yaw = (float(v) for v in base)
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = (x, y, z)
    return T


@contextlib.contextmanager
def _silenced_stderr() -> Iterator[None]:
    """Keep C++ libraries (urdfdom, assimp) from printing to file descriptor 2 meanwhile."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real descriptor 2 (embedded interpreters)
        yield
        return
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _package_folders(urdf: Path, package_path: Sequence[Path]) -> list[str]:
    return [str(f) for f in dict.fromkeys([*package_path, urdf.parent, *package_search_path()])]


def _load_pinocchio_models(urdf: Path, package_path: Sequence[Path] = ()) -> tuple[pin.Model, pin.GeometryModel]:
    """The kinematic model and the collision geometry of a URDF (the visual geometry loads when first drawn)."""
    if not urdf.is_file():
        raise MissingRobotFile(urdf, "URDF file not found")
    folders = _package_folders(urdf, package_path)
    try:
        with _silenced_stderr():
            model = pin.buildModelFromUrdf(str(urdf))
            return model, pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION, None, folders)
    except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with multi-line text
        raise _load_error(urdf, exc, folders, "not a URDF Pinocchio can load") from None


def _load_error(urdf: Path, exc: Exception, folders: Sequence[str], what: str) -> RobotModelError:
    """The one-line error of a URDF Pinocchio could not load: a missing mesh names the folders searched."""
    first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    if "could not be found" in first:
        return MissingRobotFile(urdf, f"{first.rstrip('.')} (folders searched: {', '.join(folders)}; add the folder "
                                "that holds the package to robot.package_path or ROS_PACKAGE_PATH)")
    return RobotModelError(urdf, f"{what} ({first})")


def _locked_joint_ids(urdf: Path, model: pin.Model, locked: Sequence[tuple[str, float]]) -> tuple[list[int], np.ndarray]:
    """The joint indices of ``locked`` joints and the configuration of ``model`` that holds them at their values."""
    q = pin.neutral(model)
    ids = []
    for name, value in locked:
        if not model.existJointName(name):
            names = ", ".join(model.names[j] for j in range(1, model.njoints))
            raise RobotModelError(urdf, f"no joint named {name!r} to lock (joints: {names})", field="locked_joints")
        j = model.getJointId(name)
        if model.joints[j].nq != 1:
            raise RobotModelError(urdf, f"joint {name!r} has {model.joints[j].nq} coordinates; only one-coordinate "
                                  "joints can be locked", field="locked_joints")
        i = model.joints[j].idx_q
        lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        if not lo - 1e-9 <= value <= hi + 1e-9:
            raise RobotModelError(urdf, f"{name} = {value:g} is outside its limits [{lo:g}, {hi:g}]",
                                  field="locked_joints")
        q[i] = value
        ids.append(j)
    return ids, q


PADDLE = "paddle"
"""The geometry name of a push frame's paddle (on its parent link)."""


def _add_paddle(model: pin.Model, geometry: pin.GeometryModel, push_frame: PushFrame) -> None:
    """Add the push frame's paddle, a box, to ``geometry`` on the push frame's parent link (``model`` holds the frame)."""
    import coal

    assert push_frame.paddle is not None
    frame = model.frames[model.getFrameId(push_frame.name)]
    box = pin.GeometryObject(PADDLE, frame.parentJoint, model.getFrameId(push_frame.parent), frame.placement,
                             coal.Box(*push_frame.paddle))
    box.meshColor = np.array([0.25, 0.25, 0.28, 1.0])
    geometry.addGeometryObject(box)


def _add_push_frame(urdf: Path, model: pin.Model, push_frame: PushFrame) -> None:
    """Add the push frame to ``model`` as an operational frame on its parent frame."""
    if not model.existFrame(push_frame.parent):
        names = ", ".join(f.name for f in model.frames if f.type == pin.FrameType.BODY)
        raise RobotModelError(urdf, f"no frame named {push_frame.parent!r} (links: {names})", field="push_frame.parent")
    if model.existFrame(push_frame.name):
        raise RobotModelError(urdf, f"the URDF already has a frame named {push_frame.name!r}; name the push frame "
                              "otherwise", field="push_frame.name")
    pid = model.getFrameId(push_frame.parent)
    parent = model.frames[pid]
    local = pin.SE3(pin.rpy.rpyToMatrix(*push_frame.rpy), np.asarray(push_frame.xyz, dtype=float))
    model.addFrame(pin.Frame(push_frame.name, parent.parentJoint, pid, parent.placement * local,
                             pin.FrameType.OP_FRAME))


class Robot:
    """A fixed-base arm in the world, with Pinocchio kinematics and its collision geometry.

    The configuration ``q`` is a numpy array ``(nq,)`` of joint positions (radians for
    revolute joints, metres for prismatic ones), in the order of :attr:`joint_names`.
    Only revolute and prismatic joints are supported, so ``nq == nv``.

    Invariant: after :meth:`forward` the Pinocchio data holds the world placements of
    every joint (``data.oMi``) and frame (``data.oMf``) for the configuration passed.
    """

    def __init__(
        self,
        urdf: str | Path,
        *,
        base: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
        end_effector: str | None = None,
        name: str | None = None,
        ready: Sequence[float] | None = None,
        disable_collisions: Sequence[tuple[str, str]] = (),
        options: RobotOptions = RobotOptions(),
        servo: ServoGains | None = None,
    ) -> None:
        self.options = options
        self.servo: ServoGains = servo or ServoGains()
        """The gains of the position servos MuJoCo drives each joint with."""
        self.urdf = resolve_robot_path(urdf, options.package_path).resolve()
        full_model, collision_model = _load_pinocchio_models(self.urdf, options.package_path)
        self._full_model = pin.Model(full_model)   # untouched: the visual geometry is built on it later
        self._locked = _locked_joint_ids(self.urdf, full_model, options.locked_joints)
        model = full_model
        if self._locked[0]:
            model, collision_model = pin.buildReducedModel(full_model, collision_model, *self._locked)
        if options.push_frame is not None:
            _add_push_frame(self.urdf, model, options.push_frame)
            if options.push_frame.paddle is not None:
                _add_paddle(model, collision_model, options.push_frame)
        if model.nq != model.nv or model.nq == 0:
            raise RobotModelError(
                self.urdf, "only revolute and prismatic joints are supported (a continuous or floating joint was found)"
            )
        self.name = name or model.name or self.urdf.stem
        self.T_world_base = base_transform(base)
        self.base = tuple(float(v) for v in base)
        _place_base(model, [collision_model], self.T_world_base)
        self.model: pin.Model = model
        self.data: pin.Data = model.createData()
        self.collision_model: pin.GeometryModel = collision_model
        self._visual_model: pin.GeometryModel | None = None

        self.nq: int = model.nq
        self.joint_names: tuple[str, ...] = tuple(model.names[j] for j in range(1, model.njoints))
        self.lower: np.ndarray = np.array(model.lowerPositionLimit, dtype=float)
        self.upper: np.ndarray = np.array(model.upperPositionLimit, dtype=float)
        self.link_names: tuple[str, ...] = tuple(
            f.name for f in model.frames if f.type == pin.FrameType.BODY and f.name != "universe"
        )

        if end_effector is None:
            end_effector = options.push_frame.name if options.push_frame is not None else self._default_end_effector()
        self.end_effector = self._frame_id_checked(end_effector, field_name="end_effector")
        self.end_effector_name: str = end_effector
        pf = options.push_frame if options.push_frame is not None and options.push_frame.name == end_effector else None
        self.push_up_axis: tuple[float, float, float] = AXES[pf.up] if pf else AXES["+x"]
        """The end effector's local axis held along world +z while pushing."""
        self.push_face_axis: tuple[float, float, float] = AXES[pf.face] if pf else AXES["+y"]
        """The end effector's local axis normal to its pushing face (a paddle's thin axis)."""

        self.ready: np.ndarray = self._ready_configuration(ready)
        srdf_pairs: tuple[tuple[str, str], ...] = ()
        if options.srdf is not None:
            srdf_pairs = read_srdf_disabled_pairs(resolve_robot_path(options.srdf, options.package_path))
        self.disable_collisions: tuple[tuple[str, str], ...] = tuple(
            dict.fromkeys((*disable_collisions, *options.disable_collisions, *srdf_pairs)))
        for a, b in self.disable_collisions:
            for link in (a, b):
                if link not in self.link_names:
                    where = "srdf" if (a, b) in srdf_pairs else "disable_collisions"
                    raise RobotModelError(self.urdf, f"no link named {link!r}", field=where)

    @property
    def visual_model(self) -> pin.GeometryModel:
        """The URDF's visual geometry, on the same joints as :attr:`collision_model` (loaded when first asked for:
        visual meshes can take a second to read)."""
        if self._visual_model is None:
            folders = _package_folders(self.urdf, self.options.package_path)
            try:
                with _silenced_stderr():
                    visual = pin.buildGeomFromUrdf(self._full_model, str(self.urdf), pin.GeometryType.VISUAL, None,
                                                   folders)
            except Exception as exc:  # Pinocchio's ValueError/RuntimeError: a missing mesh, an unreadable file
                raise _load_error(self.urdf, exc, folders, "its visual geometry cannot be loaded") from None
            if self._locked[0]:
                _, visual = pin.buildReducedModel(self._full_model, visual, *self._locked)
            pf = self.options.push_frame
            if pf is not None and pf.paddle is not None:
                _add_paddle(self.model, visual, pf)
            _place_base(self.model, [visual], self.T_world_base, frames=False)
            self._visual_model = visual
        return self._visual_model

    # ------------------------------------------------------------------ construction helpers
    @classmethod
    def from_description(
        cls, description: RobotDescription, *, base: Sequence[float] | None = None, end_effector: str | None = None,
        options: RobotOptions | None = None,
    ) -> "Robot":
        """Return the robot of a description, with the base and end effector optionally overridden and ``options``
        put on top of the description's."""
        robot = cls(
            description.urdf,
            base=description.base if base is None else base,
            end_effector=end_effector or description.end_effector,
            name=description.name,
            ready=description.ready,
            options=description.options if options is None else description.options.merged(options),
            servo=description.servo,
        )
        limits = description.joint_speed_limits
        if limits is not None:
            if len(limits) != robot.nq:
                raise RobotModelError(description.source or robot.urdf, f"needs {robot.nq} speeds, one per joint, got "
                                      f"{len(limits)}", field="joint_speed_limits")
            robot.model.velocityLimit = np.asarray(limits, dtype=float)
        return robot

    @classmethod
    def shipped(cls, name: str, **overrides: object) -> "Robot":
        """Return the shipped robot ``name`` (``static/robots/<name>/``)."""
        return cls.from_description(load_robot_description(name), **overrides)  # type: ignore[arg-type]

    def _default_end_effector(self) -> str:
        # The body frame that is deepest in the kinematic tree: the tip of a serial arm.
        best, best_depth = None, -1
        for f in self.model.frames:
            if f.type != pin.FrameType.BODY:
                continue
            depth, j = 0, f.parentJoint
            while j > 0:
                depth, j = depth + 1, self.model.parents[j]
            if depth >= best_depth:
                best, best_depth = f.name, depth
        assert best is not None
        return best

    def _frame_id_checked(self, frame: str, field_name: str) -> int:
        if not isinstance(frame, str) or not self.model.existFrame(frame):
            raise RobotModelError(
                self.urdf, f"no frame named {frame!r} (links: {', '.join(self.link_names)})", field=field_name
            )
        return int(self.model.getFrameId(frame))

    def _ready_configuration(self, ready: Sequence[float] | None) -> np.ndarray:
        if ready is None:
            return np.clip(np.zeros(self.nq), self.lower, self.upper)
        q = np.asarray(ready, dtype=float)
        if q.shape != (self.nq,):
            raise RobotModelError(self.urdf, f"ready configuration needs {self.nq} joints, got {len(q)}")
        return q

    # ------------------------------------------------------------------ queries
    def frame_id(self, frame: str | int) -> int:
        """Return the Pinocchio frame index of a frame given by name or index."""
        if isinstance(frame, (int, np.integer)):
            return int(frame)
        return self._frame_id_checked(frame, field_name="frame")

    def check_configuration(self, q: Sequence[float], *, tolerance: float = 1e-9) -> str | None:
        """Return why ``q`` is not a configuration of this robot, or ``None`` if it is."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            return f"needs {self.nq} joint values, got {q.size}"
        if not np.all(np.isfinite(q)):
            return "joint values must be finite numbers"
        for i, (v, lo, hi) in enumerate(zip(q, self.lower, self.upper)):
            if v < lo - tolerance or v > hi + tolerance:
                return f"joint {self.joint_names[i]} = {v:g} is outside its limits [{lo:g}, {hi:g}]"
        return None

    def forward(self, q: Sequence[float]) -> None:
        """Run forward kinematics for ``q`` (any array-like of nq joints) and update every frame placement (world frame)."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))

    def frame_pose(self, frame: str | int, q: Sequence[float] | None = None) -> np.ndarray:
        """Return the (4, 4) world pose of a frame; runs :meth:`forward` first when ``q`` is given."""
        if q is not None:
            self.forward(q)
        return self.data.oMf[self.frame_id(frame)].homogeneous.copy()

    def frame_jacobian(self, frame: str | int, q: Sequence[float]) -> np.ndarray:
        """Return the (6, nq) Jacobian of a frame's origin, linear rows first, in world-aligned axes.

        Row block ``[:3]`` maps joint velocities to the frame origin's linear velocity in the
        world frame, ``[3:]`` to its angular velocity in the world frame.
        """
        return pin.computeFrameJacobian(self.model, self.data, np.asarray(q, dtype=float), self.frame_id(frame),
                                        pin.LOCAL_WORLD_ALIGNED)

    def self_collision_pairs(self) -> list[tuple[int, int]]:
        """Index pairs ``(i, j)``, ``i < j``, of :attr:`collision_model` geometries checked against each other: on
        different, non-adjacent bodies (joints), of different links, and not a disabled pair."""
        geometries = self.collision_model.geometryObjects
        joints = [g.parentJoint for g in geometries]
        links = [self.model.frames[g.parentFrame].name for g in geometries]
        parents = list(self.model.parents)
        disabled = {frozenset(p) for p in self.disable_collisions}
        pairs = []
        for i in range(len(links)):
            for j in range(i + 1, len(links)):
                ji, jj = joints[i], joints[j]
                if ji == jj or parents[ji] == jj or parents[jj] == ji:
                    continue
                if links[i] == links[j] or frozenset((links[i], links[j])) in disabled:
                    continue
                pairs.append((i, j))
        return pairs

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """Return a configuration drawn uniformly within the joint limits."""
        return rng.uniform(self.lower, self.upper)

    def reach_upright(self, point: Sequence[float], seeds: Sequence[np.ndarray], *,
                      up_axis: Sequence[float] | None = None, accept=None, max_iterations: int = 100,
                      tolerance: float = 1e-4) -> np.ndarray | None:
        """The first IK solution, trying ``seeds`` in order, with the end effector's origin at a world ``point`` and its
        ``up_axis`` (default :attr:`push_up_axis`) along world +z that ``accept(q)`` takes (default: any); None if
        no seed gives one."""
        axes = [(tuple(self.push_up_axis if up_axis is None else up_axis), (0.0, 0.0, 1.0))]
        for seed in seeds:
            q, ok = self.inverse_kinematics(self.end_effector, point, seed, axes=axes, max_iterations=max_iterations,
                                            tolerance=tolerance)
            if ok and (accept is None or accept(q)):
                return q
        return None

    def inverse_kinematics(
        self,
        frame: str | int,
        position: Sequence[float],
        q0: np.ndarray,
        *,
        axes: Sequence[tuple[Sequence[float], Sequence[float]]] = (),
        tolerance: float = 1e-5,
        max_iterations: int = 200,
        damping: float = 1e-3,
    ) -> tuple[np.ndarray, bool]:
        """Return ``(q, converged)``: joints that put ``frame``'s origin at a world ``position``.

        Damped least squares from ``q0``, clipped to the joint limits at every step. With
        ``axis=(a_local, d_world)`` the frame's local axis ``a_local`` is also turned onto the
        world direction ``d_world`` (e.g. hold a hand upright, leave its yaw free).
        """
        fid = self.frame_id(frame)
        target = np.asarray(position, dtype=float)
        q = np.clip(np.asarray(q0, dtype=float).copy(), self.lower, self.upper)
        pairs = [(np.asarray(a, dtype=float), np.asarray(d, dtype=float) / np.linalg.norm(d)) for a, d in axes]
        for _ in range(max_iterations):
            self.forward(q)
            M = self.data.oMf[fid]
            err = [target - M.translation]
            J = pin.computeFrameJacobian(self.model, self.data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            rows = [J[:3]]
            for a_local, d_world in pairs:
                a_world = M.rotation @ a_local
                err.append(d_world - a_world)
                # d(R a)/dt = ω × (R a) = -[R a]_x ω
                rows.append(-pin.skew(a_world) @ J[3:])
            e = np.concatenate(err)
            if np.linalg.norm(e) < tolerance:
                return q, True
            A = np.vstack(rows)
            dq = A.T @ np.linalg.solve(A @ A.T + damping * np.eye(A.shape[0]), e)
            q = np.clip(q + dq, self.lower, self.upper)
        self.forward(q)
        return q, False


def _place_base(model: pin.Model, geometry: Sequence[pin.GeometryModel], T: np.ndarray, *, frames: bool = True) -> None:
    """Fold the world-from-base transform into everything attached to the model's root (with ``frames=False`` only
    into the ``geometry`` models: the kinematic model already holds it)."""
    M = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
    if frames:
        for j in range(1, model.njoints):
            if model.parents[j] == 0:
                model.jointPlacements[j] = M * model.jointPlacements[j]
        for f in model.frames:
            if f.parentJoint == 0 and f.name != "universe":
                f.placement = M * f.placement
    for geometry_model in geometry:
        for g in geometry_model.geometryObjects:
            if g.parentJoint == 0:
                g.placement = M * g.placement
