"""What a scene is, as Python values: the arm, the table, the movable objects, the obstacles and the goal.

These are the dataclasses a scene file becomes (:mod:`.format` reads one, :mod:`.writing` writes one)
and their defaults. SI units: metres, kilograms, radians. Poses are in the world frame, z up: a movable
object's ``(x, y, θ)`` places its own frame (origin on the table top, below its reference point); an
obstacle's ``(x, y, z, yaw)`` places the centre of its shape.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..util import StrEnum
from .description import RobotOptions
from .shapes import ShapeGeometry, ShapeKind, shape_geometry

__all__ = [
    "DEFAULT_CONTACT_FRICTION",
    "DEFAULT_FRICTION",
    "DEFAULT_GOAL_RADIUS",
    "DEFAULT_GOAL_TOLERANCE",
    "DEFAULT_MASS",
    "DEFAULT_OBSTACLE_COLOR",
    "DEFAULT_PRESSURE",
    "DEFAULT_PUSH_HEIGHT",
    "PALETTE",
    "PRESSURES",
    "Goal",
    "MovableObject",
    "ObjectGoal",
    "Obstacle",
    "Pressure",
    "RobotGoal",
    "RobotSpec",
    "Scene",
    "Table",
]

DEFAULT_MASS = 0.5
"""Default object mass in kg."""
DEFAULT_FRICTION = 0.4
"""Default object–table Coulomb friction coefficient."""
DEFAULT_CONTACT_FRICTION = 0.3
"""Default robot–object Coulomb friction coefficient."""
DEFAULT_PUSH_HEIGHT = 0.08
"""Default height of the push plane above the table top, in metres (the paper's 8 cm)."""
DEFAULT_GOAL_RADIUS = 0.1
"""Default radius of an object goal's disc, in metres."""
DEFAULT_GOAL_TOLERANCE = 0.05
"""Default tolerance of an arm goal: a Euclidean distance in joint space (radians)."""
DEFAULT_OBSTACLE_COLOR = "#8f7f6f"
"""Default colour of a static obstacle."""
PALETTE = ("#2ca02c", "#1f77b4", "#d62728", "#7f7f7f", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf")
"""Default object colours, by index (matplotlib's tab10, goal-green first as in the paper)."""


class Pressure(StrEnum):
    """How an object's weight is spread over its footprint on the table: the support pressure its limit surface is
    built from. A scene file names it by value (``pressure: rim``)."""

    UNIFORM = "uniform"
    """Evenly over the whole footprint. The default."""
    RIM = "rim"
    """Along the footprint's outline only."""
    CORNERS = "corners"
    """At the footprint's vertices only; a cylinder's footprint has none, so it rests on its rim."""


PRESSURES = tuple(Pressure)
"""Every support pressure model, in a fixed order: error messages list them so, random draws index it."""
DEFAULT_PRESSURE = Pressure.UNIFORM
"""Default support pressure model of an object."""


@dataclass(frozen=True)
class RobotSpec:
    """The arm of a scene. Exactly one of ``model`` (a shipped robot) and ``urdf`` is set.

    ``base`` is ``(x, y, z, yaw)`` of the arm's base in the world (m, rad); ``start`` its start configuration
    (joint values, rad or m). ``options`` say how the URDF loads (on top of a shipped model's own), and
    ``urdf_uri`` is the ``package://`` URI the scene named ``urdf`` by, if it did.
    """

    model: str | None
    urdf: Path | None
    end_effector: str
    base: tuple[float, float, float, float]
    start: tuple[float, ...]
    options: RobotOptions = field(default=RobotOptions())
    urdf_uri: str | None = None


@dataclass(frozen=True)
class Table:
    """The table: an axis-aligned rectangle in the world, top surface at z = ``height``.

    ``position`` is its centre ``(x, y)`` and ``size`` its sides ``(sx, sy)``, in metres.
    """

    position: tuple[float, float]
    size: tuple[float, float]
    height: float

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Return whether world points ``(..., 2)`` lie on the table top (``margin`` inside its edges)."""
        xy = np.asarray(xy, dtype=float)
        half = np.asarray(self.size) / 2 - margin
        return np.all(np.abs(xy - np.asarray(self.position)) <= half + 1e-12, axis=-1)


@dataclass(frozen=True)
class MovableObject:
    """A movable object standing on the table. ``pose`` is ``(x, y, θ)`` in the world (m, rad).

    ``size`` is a box's ``(sx, sy, sz)`` or a cylinder's ``(radius, height)`` in metres, ``None`` for a mesh
    (``mesh``, a file, scaled by ``scale``). ``mass`` in kg; ``friction`` object–table and ``contact_friction``
    robot–object Coulomb coefficients. ``color`` ``"#rrggbb"``; None (not given): the one a scene file's object
    gets, :data:`PALETTE` by the object's index, set when the :class:`Scene` holding it is built.
    """

    name: str
    shape: ShapeKind
    size: tuple[float, ...] | None
    pose: tuple[float, float, float]
    mass: float = DEFAULT_MASS
    friction: float = DEFAULT_FRICTION
    contact_friction: float = DEFAULT_CONTACT_FRICTION
    pressure: Pressure = DEFAULT_PRESSURE
    color: str | None = None
    mesh: Path | None = None
    scale: float = 1.0

    def __post_init__(self) -> None:   # built from strings in Python too: hold the members
        object.__setattr__(self, "shape", ShapeKind(self.shape))
        object.__setattr__(self, "pressure", Pressure(self.pressure))

    def geometry(self) -> ShapeGeometry:
        """Return the object's geometry in its own frame (origin on the table top)."""
        return shape_geometry(self.shape, self.size, self.mesh, self.scale)


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle. ``pose`` is ``(x, y, z, yaw)`` of the shape's centre in the world (m, rad).

    ``size``, ``mesh`` and ``scale`` as for a :class:`MovableObject`.
    """

    name: str
    shape: ShapeKind
    size: tuple[float, ...] | None
    pose: tuple[float, float, float, float]
    color: str = DEFAULT_OBSTACLE_COLOR
    mesh: Path | None = None
    scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "shape", ShapeKind(self.shape))

    def geometry(self) -> ShapeGeometry:
        """Return the obstacle's geometry in its own frame (origin at its centre)."""
        return shape_geometry(self.shape, self.size, self.mesh, self.scale, centred=True)


@dataclass(frozen=True)
class ObjectGoal:
    """Goal: the centre of ``object`` inside the disc of ``radius`` (m) about ``position`` (world ``(x, y)``, m)."""

    object: str
    position: tuple[float, float]
    radius: float = DEFAULT_GOAL_RADIUS


@dataclass(frozen=True)
class RobotGoal:
    """Goal: the arm within ``tolerance`` (Euclidean, joint space) of ``configuration``."""

    configuration: tuple[float, ...]
    tolerance: float = DEFAULT_GOAL_TOLERANCE


Goal = ObjectGoal | RobotGoal
"""A scene's goal: an object's centre in a disc on the table, or the arm near a configuration."""


@dataclass(frozen=True)
class Scene:
    """A whole rearrangement problem, as in a scene file (see :mod:`planner.scene.format`).

    ``push_height`` is the push plane's height above the table top (m). ``source`` is the file it was loaded
    from; it takes no part in equality. An object without a colour (``color=None``) is given
    ``PALETTE[i % len(PALETTE)]`` by its index ``i``, as a scene file's is; a colour given is kept.
    """

    name: str
    robot: RobotSpec
    table: Table
    objects: tuple[MovableObject, ...]
    goal: Goal
    push_height: float = DEFAULT_PUSH_HEIGHT
    obstacles: tuple[Obstacle, ...] = ()
    source: Path | None = field(default=None, compare=False)

    def __post_init__(self) -> None:   # objects built in code without a colour: the scene files' palette
        if any(o.color is None for o in self.objects):
            object.__setattr__(self, "objects", tuple(
                o if o.color is not None else replace(o, color=PALETTE[i % len(PALETTE)])
                for i, o in enumerate(self.objects)))

    @property
    def object_names(self) -> tuple[str, ...]:
        """Names of the movable objects, in order."""
        return tuple(o.name for o in self.objects)

    def object_index(self, name: str) -> int:
        """Return the index of the movable object called ``name``."""
        return self.object_names.index(name)

    def start_poses(self) -> np.ndarray:
        """Return the (M, 3) start poses ``[x, y, θ]`` of the movable objects in the world."""
        return np.array([o.pose for o in self.objects], dtype=float).reshape(len(self.objects), 3)

    @property
    def push_plane_z(self) -> float:
        """World height of the push plane."""
        return self.table.height + self.push_height

    def with_object_poses(self, poses: np.ndarray) -> Scene:
        """Return a copy with the movable objects moved to ``poses`` (M, 3)."""
        poses = np.asarray(poses, dtype=float)
        return replace(self, objects=tuple(replace(o, pose=tuple(map(float, p))) for o, p in zip(self.objects, poses)))
