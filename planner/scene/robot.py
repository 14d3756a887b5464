"""The arm: a fixed-base serial manipulator loaded from URDF by Pinocchio and placed in the world.

A :class:`Robot` owns one Pinocchio model, its data and its collision and visual geometry
models. Every pose it returns is in the world frame: the base placement of the scene is
folded into the model once, at construction, so ``data.oMi`` / ``data.oMf`` are world poses.

Shipped robots live in ``static/robots/<name>/`` as a URDF plus a ``robot.yaml`` that gives
the defaults a scene may leave out (end-effector frame, base pose, ready configuration) and
the link pairs never checked for self-collision (like an SRDF's ``disable_collisions``).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
import pinocchio as pin
import yaml

from ..errors import RobotModelError
from ..resources import robots_dir, shipped_robot_names
from ..util import StrEnum

__all__ = ["RobotDescription", "Robot", "load_robot_description", "base_transform", "PrimitiveKind", "LinkShape",
           "link_shape"]

_DESCRIPTION_KEYS = {"name", "urdf", "description", "end_effector", "base", "ready", "disable_collisions"}


@dataclass(frozen=True)
class RobotDescription:
    """What a scene needs to know about a robot before loading it.

    Attributes:
        name: the robot's name (``wam7``), or the URDF file's stem for a custom URDF.
        urdf: absolute path of the URDF file.
        end_effector: default frame held on the push plane.
        base: default base pose in the world, ``(x, y, z, yaw)``.
        ready: default start configuration, or ``None`` (then the joint-range midpoint
            clipped towards zero is used).
        disable_collisions: link pairs never checked for self-collision, beyond adjacent links.
    """

    name: str
    urdf: Path
    end_effector: str | None = None
    base: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    ready: tuple[float, ...] | None = None
    disable_collisions: tuple[tuple[str, str], ...] = field(default=())


def _number_list(value: object, n: int | None, source: Path, key: str) -> tuple[float, ...]:
    ok = isinstance(value, list) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
    )
    if not ok or (n is not None and len(value) != n):  # type: ignore[arg-type]
        want = f"{n} numbers" if n is not None else "a list of numbers"
        raise RobotModelError(source, f"needs {want}, got {value!r}", field=key)
    return tuple(float(v) for v in value)  # type: ignore[union-attr]


@lru_cache(maxsize=None)
def load_robot_description(name: str) -> RobotDescription:
    """Return the description of the shipped robot ``name`` (``static/robots/<name>/robot.yaml``).

    Raises:
        RobotModelError: no such robot, or its ``robot.yaml`` is malformed.
    """
    path = robots_dir() / name / "robot.yaml"
    if not path.is_file():
        known = ", ".join(shipped_robot_names()) or "none"
        raise RobotModelError(None, f"unknown robot model {name!r} (shipped: {known})")
    raw = yaml.safe_load(path.read_text())
    if not isinstance(raw, dict):
        raise RobotModelError(path, "expected a mapping")
    unknown = set(raw) - _DESCRIPTION_KEYS
    if unknown:
        raise RobotModelError(path, f"unknown keys {sorted(unknown)}")
    urdf = (path.parent / str(raw.get("urdf", f"{name}.urdf"))).resolve()
    pairs = raw.get("disable_collisions", []) or []
    if not (isinstance(pairs, list) and all(isinstance(p, list) and len(p) == 2 for p in pairs)):
        raise RobotModelError(path, f"needs a list of [link, link] pairs, got {pairs!r}", field="disable_collisions")
    ready = raw.get("ready")
    return RobotDescription(
        name=str(raw.get("name", name)),
        urdf=urdf,
        end_effector=raw.get("end_effector"),
        base=_number_list(raw.get("base", [0, 0, 0, 0]), 4, path, "base"),  # type: ignore[arg-type]
        ready=None if ready is None else _number_list(ready, None, path, "ready"),
        disable_collisions=tuple((str(a), str(b)) for a, b in pairs),
    )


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


def _load_pinocchio_models(urdf: Path) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
    if not urdf.is_file():
        raise RobotModelError(urdf, "URDF file not found")
    try:
        with _silenced_stderr():
            return pin.buildModelsFromUrdf(str(urdf), str(urdf.parent))
    except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with multi-line text
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(urdf, f"not a URDF Pinocchio can load ({first})") from None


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
    ) -> None:
        self.urdf = Path(urdf).resolve()
        model, collision_model, visual_model = _load_pinocchio_models(self.urdf)
        if model.nq != model.nv or model.nq == 0:
            raise RobotModelError(
                self.urdf, "only revolute and prismatic joints are supported (a continuous or floating joint was found)"
            )
        self.name = name or model.name or self.urdf.stem
        self.T_world_base = base_transform(base)
        self.base = tuple(float(v) for v in base)
        _place_base(model, collision_model, visual_model, self.T_world_base)
        self.model: pin.Model = model
        self.data: pin.Data = model.createData()
        self.collision_model: pin.GeometryModel = collision_model
        self.visual_model: pin.GeometryModel = visual_model

        self.nq: int = model.nq
        self.joint_names: tuple[str, ...] = tuple(model.names[j] for j in range(1, model.njoints))
        self.lower: np.ndarray = np.array(model.lowerPositionLimit, dtype=float)
        self.upper: np.ndarray = np.array(model.upperPositionLimit, dtype=float)
        self.link_names: tuple[str, ...] = tuple(
            f.name for f in model.frames if f.type == pin.FrameType.BODY and f.name != "universe"
        )

        if end_effector is None:
            end_effector = self._default_end_effector()
        self.end_effector = self._frame_id_checked(end_effector, field_name="end_effector")
        self.end_effector_name: str = end_effector

        self.ready: np.ndarray = self._ready_configuration(ready)
        self.disable_collisions: tuple[tuple[str, str], ...] = tuple(disable_collisions)
        for a, b in self.disable_collisions:
            for link in (a, b):
                if link not in self.link_names:
                    raise RobotModelError(self.urdf, f"no link named {link!r}", field="disable_collisions")

    # ------------------------------------------------------------------ construction helpers
    @classmethod
    def from_description(
        cls, description: RobotDescription, *, base: Sequence[float] | None = None, end_effector: str | None = None
    ) -> "Robot":
        """Return the robot of a description, with the base and end effector optionally overridden."""
        return cls(
            description.urdf,
            base=description.base if base is None else base,
            end_effector=end_effector or description.end_effector,
            name=description.name,
            ready=description.ready,
            disable_collisions=description.disable_collisions,
        )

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

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """Return a configuration drawn uniformly within the joint limits."""
        return rng.uniform(self.lower, self.upper)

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


class PrimitiveKind(StrEnum):
    """The kinds of solid a link's geometry is made of."""

    SPHERE = "sphere"
    CYLINDER = "cylinder"
    CAPSULE = "capsule"
    BOX = "box"
    MESH = "mesh"


@dataclass(frozen=True)
class LinkShape:
    """One geometry of an arm link as plain values, in its geometry frame (cylinders and capsules along z).

    Each consumer (collision, MuJoCo, the workbench's display) builds its own solid from this;
    only :func:`link_shape` knows Pinocchio's (coal's) geometry classes.

    Attributes:
        kind: the solid.
        radius: sphere, cylinder, capsule (m).
        half_length: half the height of a cylinder or a capsule's cylindrical part (m).
        half_extents: a box's half sides (m).
        mesh_path: a mesh's file; ``mesh_scale`` its (3,) scale.
    """

    kind: PrimitiveKind
    radius: float = 0.0
    half_length: float = 0.0
    half_extents: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mesh_path: str = ""
    mesh_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


def link_shape(geometry_object: pin.GeometryObject) -> LinkShape | None:
    """The plain description of a Pinocchio geometry object, or None for a kind this package does not use."""
    import coal

    g = geometry_object.geometry
    if isinstance(g, coal.Sphere):
        return LinkShape(PrimitiveKind.SPHERE, radius=float(g.radius))
    if isinstance(g, coal.Cylinder):
        return LinkShape(PrimitiveKind.CYLINDER, radius=float(g.radius), half_length=float(g.halfLength))
    if isinstance(g, coal.Capsule):
        return LinkShape(PrimitiveKind.CAPSULE, radius=float(g.radius), half_length=float(g.halfLength))
    if isinstance(g, coal.Box):
        return LinkShape(PrimitiveKind.BOX, half_extents=tuple(float(v) for v in g.halfSide))  # type: ignore[arg-type]
    if geometry_object.meshPath:
        return LinkShape(PrimitiveKind.MESH, mesh_path=str(geometry_object.meshPath),
                         mesh_scale=tuple(float(v) for v in np.asarray(geometry_object.meshScale)))  # type: ignore[arg-type]
    return None


def _place_base(model: pin.Model, collision: pin.GeometryModel, visual: pin.GeometryModel, T: np.ndarray) -> None:
    """Fold the world-from-base transform into everything attached to the model's root."""
    M = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
    for j in range(1, model.njoints):
        if model.parents[j] == 0:
            model.jointPlacements[j] = M * model.jointPlacements[j]
    for f in model.frames:
        if f.parentJoint == 0 and f.name != "universe":
            f.placement = M * f.placement
    for geometry_model in (collision, visual):
        for g in geometry_model.geometryObjects:
            if g.parentJoint == 0:
                g.placement = M * g.placement
