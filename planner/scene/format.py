"""Scenes: the robot, the table, movable objects, static obstacles and the goal.

The file format is YAML, ``format: rearrangement-scene/1``; SI units, world frame z up,
angles in radians. A scene file users write by hand::

    format: rearrangement-scene/1
    name: high_clutter
    robot:
      model: wam7              # a robot shipped in static/robots/, by name; or instead
      # urdf: arm.urdf         # any URDF, path relative to the scene file
      end_effector: hand       # frame held on the push plane (default: the model's)
      base: [x, y, z, yaw]     # base pose in the world (default: the model's)
      start: [q1, ..., qn]     # start configuration (default: the model's ready one)
    table: {position: [x, y], size: [sx, sy], height: 0.74}   # top surface at z = height
    push_height: 0.08          # height of the push plane above the table top
    objects:                   # movable objects standing on the table
      - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [x, y, theta]}
      - {name: can, shape: cylinder, size: [0.033, 0.12], pose: [x, y, 0]}   # [radius, height]
      - {name: bowl, shape: mesh, mesh: ../static/meshes/bowl.stl, scale: 1.0, pose: [x, y, 0]}  # or static:meshes/bowl.stl
    obstacles:                 # static, optional; pose [x, y, z, yaw] of the shape's centre
      - {name: shelf, shape: box, size: [0.3, 0.3, 0.4], pose: [x, y, z, yaw]}
    goal: {object: target, position: [x, y], radius: 0.1}   # or {robot: [q1..qn], tolerance: 0.05}

Per object, optional with defaults: ``mass`` (kg, :data:`DEFAULT_MASS`), ``friction``
(object–table Coulomb coefficient, :data:`DEFAULT_FRICTION`), ``contact_friction``
(robot–object, :data:`DEFAULT_CONTACT_FRICTION`), ``pressure`` (support pressure
distribution for the limit surface: ``uniform``, ``rim`` or ``corners``), ``color``
(``"#rrggbb"``, from a fixed palette by index).

:func:`load_scene` validates everything and raises :class:`~planner.errors.SceneError`
with a one-line message naming the file, the field path and the bad value.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Sequence, Union

import numpy as np
import yaml

from ..errors import RobotModelError, SceneError
from ..resources import robots_dir, shipped_robot_names, static_dir
from ..util import atomic_write_text
from .robot import Robot, RobotDescription, load_robot_description
from .footprint import Footprint, FootprintError
from .shapes import MeshLoadError, ShapeGeometry, shape_geometry

__all__ = [
    "FORMAT",
    "DEFAULT_MASS",
    "DEFAULT_FRICTION",
    "DEFAULT_CONTACT_FRICTION",
    "DEFAULT_PUSH_HEIGHT",
    "PALETTE",
    "RobotSpec",
    "Table",
    "MovableObject",
    "Obstacle",
    "ObjectGoal",
    "RobotGoal",
    "Goal",
    "Scene",
    "load_scene",
    "save_scene",
    "scene_from_dict",
    "scene_to_dict",
    "build_robot",
    "joint_names",
    "is_hex_color",
    "parse_yaml",
]

FORMAT = "rearrangement-scene/1"
DEFAULT_MASS = 0.5
"""Default object mass in kg."""
DEFAULT_FRICTION = 0.4
"""Default object–table Coulomb friction coefficient."""
DEFAULT_CONTACT_FRICTION = 0.3
"""Default robot–object Coulomb friction coefficient."""
DEFAULT_PUSH_HEIGHT = 0.08
"""Default height of the push plane above the table top, in metres (the paper's 8 cm)."""
DEFAULT_GOAL_RADIUS = 0.1
DEFAULT_GOAL_TOLERANCE = 0.05
PRESSURES = ("uniform", "rim", "corners")
SHAPES = ("box", "cylinder", "mesh")
PALETTE = ("#2ca02c", "#1f77b4", "#d62728", "#7f7f7f", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf")
"""Default object colours, by index (matplotlib's tab10, goal-green first as in the paper)."""
_HEX = re.compile(r"^#[0-9a-fA-F]{6}$")


def is_hex_color(value: Any) -> bool:
    """Whether ``value`` is a colour as scene files write it: ``"#rrggbb"``."""
    return isinstance(value, str) and bool(_HEX.match(value))


@dataclass(frozen=True)
class RobotSpec:
    """The arm of a scene. Exactly one of ``model`` (a shipped robot) and ``urdf`` is set."""

    model: str | None
    urdf: Path | None
    end_effector: str
    base: tuple[float, float, float, float]
    start: tuple[float, ...]


@dataclass(frozen=True)
class Table:
    """The table: an axis-aligned rectangle in the world, top surface at z = ``height``."""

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
    """A movable object standing on the table. ``pose`` is ``(x, y, θ)`` in the world."""

    name: str
    shape: str
    size: tuple[float, ...] | None
    pose: tuple[float, float, float]
    mass: float = DEFAULT_MASS
    friction: float = DEFAULT_FRICTION
    contact_friction: float = DEFAULT_CONTACT_FRICTION
    pressure: str = "uniform"
    color: str = PALETTE[0]
    mesh: Path | None = None
    scale: float = 1.0

    def geometry(self) -> ShapeGeometry:
        """Return the object's geometry in its own frame (origin on the table top)."""
        return shape_geometry(self.shape, self.size, self.mesh, self.scale)


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle. ``pose`` is ``(x, y, z, yaw)`` of the shape's centre in the world."""

    name: str
    shape: str
    size: tuple[float, ...] | None
    pose: tuple[float, float, float, float]
    color: str = "#8f7f6f"
    mesh: Path | None = None
    scale: float = 1.0

    def geometry(self) -> ShapeGeometry:
        """Return the obstacle's geometry in its own frame (origin at its centre)."""
        return shape_geometry(self.shape, self.size, self.mesh, self.scale, centred=True)


@dataclass(frozen=True)
class ObjectGoal:
    """Goal: the centre of ``object`` inside the disc of ``radius`` about ``position``."""

    object: str
    position: tuple[float, float]
    radius: float = DEFAULT_GOAL_RADIUS


@dataclass(frozen=True)
class RobotGoal:
    """Goal: the arm within ``tolerance`` (Euclidean, joint space) of ``configuration``."""

    configuration: tuple[float, ...]
    tolerance: float = DEFAULT_GOAL_TOLERANCE


Goal = Union[ObjectGoal, RobotGoal]


@dataclass(frozen=True)
class Scene:
    """A whole rearrangement problem, as in a scene file (see the module docstring).

    ``source`` is the file it was loaded from; it takes no part in equality.
    """

    name: str
    robot: RobotSpec
    table: Table
    objects: tuple[MovableObject, ...]
    goal: Goal
    push_height: float = DEFAULT_PUSH_HEIGHT
    obstacles: tuple[Obstacle, ...] = ()
    source: Path | None = field(default=None, compare=False)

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

    def with_object_poses(self, poses: np.ndarray) -> "Scene":
        """Return a copy with the movable objects moved to ``poses`` (M, 3)."""
        poses = np.asarray(poses, dtype=float)
        return replace(self, objects=tuple(replace(o, pose=tuple(map(float, p))) for o, p in zip(self.objects, poses)))


# --------------------------------------------------------------------------- parsing helpers
class _Reader:
    """Reads values out of parsed YAML, raising SceneError with the file and field path."""

    def __init__(self, source: Path | None) -> None:
        self.source = source

    def fail(self, where: str, message: str) -> SceneError:
        return SceneError(self.source, where, message)

    def mapping(self, value: Any, where: str, allowed: Iterable[str], required: Iterable[str] = ()) -> dict:
        if not isinstance(value, dict):
            raise self.fail(where, f"needs a mapping, got {_show(value)}")
        allowed = tuple(allowed)
        for key in value:
            if key not in allowed:
                raise self.fail(_join(where, str(key)), f"unknown key (allowed: {', '.join(allowed)})")
        for key in required:
            if key not in value:
                raise self.fail(_join(where, key), "missing")
        return value

    def number(self, value: Any, where: str, *, positive: bool = False, nonnegative: bool = False) -> float:
        if not _is_number(value):
            raise self.fail(where, f"needs a number, got {_show(value)}")
        v = float(value)
        if positive and v <= 0:
            raise self.fail(where, f"needs a positive number, got {_show(value)}")
        if nonnegative and v < 0:
            raise self.fail(where, f"needs a number ≥ 0, got {_show(value)}")
        return v

    def vector(self, value: Any, where: str, n: int | None, what: str, *, positive: bool = False) -> tuple[float, ...]:
        ok = isinstance(value, list) and (n is None or len(value) == n) and all(_is_number(v) for v in value)
        if ok and positive:
            ok = all(float(v) > 0 for v in value)
        if not ok:
            raise self.fail(where, f"{what}, got {_show(value)}")
        return tuple(float(v) for v in value)

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where, f"needs a non-empty string, got {_show(value)}")
        return value

    def choice(self, value: Any, where: str, options: Sequence[str]) -> str:
        if value not in options:
            raise self.fail(where, f"needs one of {', '.join(options)}, got {_show(value)}")
        return value

    def path(self, value: Any, where: str, base_dir: Path) -> Path:
        text = self.string(value, where)
        if text.startswith(STATIC_PREFIX):  # a shipped asset by its resource name
            return (static_dir() / text[len(STATIC_PREFIX):]).resolve()
        p = Path(text).expanduser()
        return (p if p.is_absolute() else base_dir / p).resolve()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _show(value: Any) -> str:
    """Show a YAML value the way a user wrote it: lists and numbers plainly."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


# --------------------------------------------------------------------------- robots
@lru_cache(maxsize=16)
def _validation_robot(urdf: str, mtime: float, end_effector: str | None) -> Robot:
    return Robot(urdf, end_effector=end_effector)


def _robot_for_checks(urdf: Path, end_effector: str | None) -> Robot:
    return _validation_robot(str(urdf), urdf.stat().st_mtime if urdf.is_file() else 0.0, end_effector)


def joint_names(spec: RobotSpec) -> tuple[str, ...]:
    """The arm's joint names, in configuration order (read once per URDF file, not per call)."""
    urdf = load_robot_description(spec.model).urdf if spec.model is not None else spec.urdf
    assert urdf is not None
    return _robot_for_checks(urdf, None).joint_names


def build_robot(scene: Scene) -> Robot:
    """Return a new :class:`~planner.scene.robot.Robot` for the scene's arm, placed at its base pose."""
    spec = scene.robot
    if spec.model is not None:
        description = load_robot_description(spec.model)
        return Robot.from_description(description, base=spec.base, end_effector=spec.end_effector)
    assert spec.urdf is not None
    return Robot(spec.urdf, base=spec.base, end_effector=spec.end_effector)


def _parse_robot(r: _Reader, raw: Any, base_dir: Path) -> tuple[RobotSpec, Robot]:
    raw = r.mapping(raw, "robot", ("model", "urdf", "end_effector", "base", "start"))
    if ("model" in raw) == ("urdf" in raw):
        raise r.fail("robot", "needs exactly one of 'model' (a shipped robot) or 'urdf' (a file)")
    description: RobotDescription | None = None
    if "model" in raw:
        model = r.string(raw["model"], "robot.model")
        if model not in shipped_robot_names():
            known = ", ".join(shipped_robot_names())
            raise r.fail("robot.model", f"no shipped robot called {_show(model)} (shipped: {known}; see {robots_dir()})")
        description = load_robot_description(model)
        urdf = description.urdf
        default_ee, default_base = description.end_effector, description.base
    else:
        model = None
        urdf = r.path(raw["urdf"], "robot.urdf", base_dir)
        if not urdf.is_file():
            raise r.fail("robot.urdf", f"file not found: {urdf}")
        default_ee, default_base = None, (0.0, 0.0, 0.0, 0.0)
    end_effector = raw.get("end_effector", default_ee)
    if end_effector is not None:
        end_effector = r.string(end_effector, "robot.end_effector")
    try:
        robot = _robot_for_checks(urdf, None)
    except RobotModelError as exc:
        raise r.fail("robot.urdf" if model is None else "robot.model", f"{urdf.name}: {exc.reason}") from None
    if end_effector is None:
        end_effector = robot.end_effector_name
    elif not robot.model.existFrame(end_effector):
        raise r.fail("robot.end_effector", f"no frame named {_show(end_effector)} in {urdf.name} (links: {', '.join(robot.link_names)})")
    base = r.vector(raw.get("base", list(default_base)), "robot.base", 4, "needs 4 numbers [x, y, z, yaw]")
    if "start" in raw:
        start = r.vector(raw["start"], "robot.start", None, f"needs {robot.nq} joint values (radians)")
        where = "robot.start"
    else:
        start = tuple(description.ready) if description is not None and description.ready else tuple(robot.ready)
        where = "robot.start (the model's ready configuration)"
    why = robot.check_configuration(start)
    if why is not None:
        raise r.fail(where, f"{why}, got {_show(list(start))}")
    return RobotSpec(model=model, urdf=None if model else urdf, end_effector=end_effector, base=base, start=start), robot


# --------------------------------------------------------------------------- the scene
_TOP_KEYS = ("format", "name", "robot", "table", "push_height", "objects", "obstacles", "goal")
_OBJECT_KEYS = ("name", "shape", "size", "mesh", "scale", "pose", "mass", "friction", "contact_friction", "pressure", "color")
_OBSTACLE_KEYS = ("name", "shape", "size", "mesh", "scale", "pose", "color")


def _parse_shape(r: _Reader, raw: dict, where: str, base_dir: Path) -> tuple[str, tuple[float, ...] | None, Path | None, float, ShapeGeometry]:
    shape = r.choice(raw.get("shape"), f"{where}.shape", SHAPES)
    size: tuple[float, ...] | None = None
    mesh: Path | None = None
    scale = 1.0
    if shape == "mesh":
        if "size" in raw:
            raise r.fail(f"{where}.size", "a mesh takes 'scale', not 'size'")
        if "mesh" not in raw:
            raise r.fail(f"{where}.mesh", "missing (a mesh object needs the path of its mesh file)")
        mesh = r.path(raw["mesh"], f"{where}.mesh", base_dir)
        scale = r.number(raw.get("scale", 1.0), f"{where}.scale", positive=True)
    else:
        for key in ("mesh", "scale"):
            if key in raw:
                raise r.fail(f"{where}.{key}", f"only a mesh takes {key!r}, this is a {shape}")
        if shape == "box":
            size = r.vector(raw.get("size"), f"{where}.size", 3, "a box needs 3 positive numbers", positive=True)
        else:
            size = r.vector(raw.get("size"), f"{where}.size", 2, "a cylinder needs 2 positive numbers [radius, height]", positive=True)
    try:
        geometry = shape_geometry(shape, size, mesh, scale)
    except MeshLoadError as exc:
        raise r.fail(f"{where}.mesh", f"{exc}: {mesh}") from None
    return shape, size, mesh, scale, geometry


def _named_item(r: _Reader, item: Any, where: str, keys: Sequence[str], seen: dict[str, str]) -> tuple[dict, str]:
    """An object's or obstacle's mapping and its name, unique among both (``seen``: name -> where)."""
    o = r.mapping(item, where, keys, required=("name", "shape", "pose"))
    name = r.string(o["name"], f"{where}.name")
    if name in seen:
        raise r.fail(f"{where}.name", f"duplicate name {_show(name)} (also {seen[name]})")
    seen[name] = where
    return o, name


def _parse_color(r: _Reader, value: Any, where: str) -> str:
    if not is_hex_color(value):
        raise r.fail(where, f"needs a colour \"#rrggbb\", got {_show(value)}")
    return value.lower()


def _footprint_world(geometry: ShapeGeometry, pose: Sequence[float]) -> np.ndarray:
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    return geometry.footprint @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def scene_from_dict(data: Any, *, source: str | Path | None = None, base_dir: str | Path | None = None) -> Scene:
    """Return the scene described by parsed YAML ``data``, validated.

    Args:
        data: the mapping read from a scene file.
        source: the file's name, for error messages and :attr:`Scene.source`.
        base_dir: folder that relative paths (URDF, meshes) start from; by default the
            folder of ``source``, else the current directory.

    Raises:
        SceneError: with the file, the field path and the bad value.
    """
    src = None if source is None else Path(source)
    base = Path(base_dir) if base_dir is not None else (src.parent if src is not None else Path.cwd())
    r = _Reader(src)
    if data is None:
        raise r.fail(None, "the file is empty (expected a scene mapping with 'format: rearrangement-scene/1')")
    raw = r.mapping(data, "", _TOP_KEYS, required=("format",))
    if raw["format"] != FORMAT:
        raise r.fail("format", f"needs {FORMAT!r}, got {_show(raw['format'])} (a scene of another format version)")
    for key in ("robot", "table", "objects", "goal"):
        if key not in raw:
            raise r.fail(key, "missing")
    name = r.string(raw.get("name", src.stem if src else "scene"), "name")

    robot_spec, robot = _parse_robot(r, raw["robot"], base)

    t = r.mapping(raw["table"], "table", ("position", "size", "height"), required=("position", "size", "height"))
    table = Table(
        position=r.vector(t["position"], "table.position", 2, "needs 2 numbers [x, y]"),  # type: ignore[arg-type]
        size=r.vector(t["size"], "table.size", 2, "needs 2 positive numbers [sx, sy]", positive=True),  # type: ignore[arg-type]
        height=r.number(t["height"], "table.height", positive=True),
    )
    push_height = r.number(raw.get("push_height", DEFAULT_PUSH_HEIGHT), "push_height", positive=True)

    if not isinstance(raw["objects"], list):
        raise r.fail("objects", f"needs a list of objects, got {_show(raw['objects'])}")
    objects: list[MovableObject] = []
    seen: dict[str, str] = {}
    for i, item in enumerate(raw["objects"]):
        where = f"objects[{i}]"
        o, oname = _named_item(r, item, where, _OBJECT_KEYS, seen)
        shape, size, mesh, scale, geometry = _parse_shape(r, o, where, base)
        try:  # a pushed object needs a footprint with a normal everywhere on its outline
            Footprint.of(shape, geometry.footprint, size[0] if shape == "cylinder" else 0.0)  # type: ignore[index]
        except FootprintError as exc:
            raise r.fail(f"{where}.{'mesh' if shape == 'mesh' else 'size'}", f"cannot be pushed: {exc}") from None
        pose = r.vector(o["pose"], f"{where}.pose", 3, "needs 3 numbers [x, y, theta]")
        outline = _footprint_world(geometry, pose)
        if not np.all(table.contains(outline)):
            raise r.fail(f"{where}.pose", f"the object's footprint leaves the table, got {_show(list(pose))}")
        objects.append(MovableObject(
            name=oname, shape=shape, size=size, pose=pose,  # type: ignore[arg-type]
            mass=r.number(o.get("mass", DEFAULT_MASS), f"{where}.mass", positive=True),
            friction=r.number(o.get("friction", DEFAULT_FRICTION), f"{where}.friction", nonnegative=True),
            contact_friction=r.number(o.get("contact_friction", DEFAULT_CONTACT_FRICTION), f"{where}.contact_friction", nonnegative=True),
            pressure=r.choice(o.get("pressure", "uniform"), f"{where}.pressure", PRESSURES),
            color=_parse_color(r, o.get("color", PALETTE[i % len(PALETTE)]), f"{where}.color"),
            mesh=mesh, scale=scale,
        ))

    obstacles: list[Obstacle] = []
    raw_obstacles = raw.get("obstacles", []) or []
    if not isinstance(raw_obstacles, list):
        raise r.fail("obstacles", f"needs a list of obstacles, got {_show(raw_obstacles)}")
    for i, item in enumerate(raw_obstacles):
        where = f"obstacles[{i}]"
        o, oname = _named_item(r, item, where, _OBSTACLE_KEYS, seen)
        shape, size, mesh, scale, _ = _parse_shape(r, o, where, base)
        obstacles.append(Obstacle(
            name=oname, shape=shape, size=size, mesh=mesh, scale=scale,
            pose=r.vector(o["pose"], f"{where}.pose", 4, "needs 4 numbers [x, y, z, yaw]"),  # type: ignore[arg-type]
            color=_parse_color(r, o.get("color", "#8f7f6f"), f"{where}.color"),
        ))

    goal = _parse_goal(r, raw["goal"], objects, table, robot)
    return Scene(name=name, robot=robot_spec, table=table, objects=tuple(objects), goal=goal,
                 push_height=push_height, obstacles=tuple(obstacles), source=src)


def _parse_goal(r: _Reader, raw: Any, objects: list[MovableObject], table: Table, robot: Robot) -> Goal:
    if isinstance(raw, dict) and "robot" in raw:
        g = r.mapping(raw, "goal", ("robot", "tolerance"))
        q = r.vector(g["robot"], "goal.robot", None, f"needs {robot.nq} joint values (radians)")
        why = robot.check_configuration(q)
        if why is not None:
            raise r.fail("goal.robot", f"{why}, got {_show(list(q))}")
        return RobotGoal(configuration=q, tolerance=r.number(g.get("tolerance", DEFAULT_GOAL_TOLERANCE), "goal.tolerance", positive=True))
    g = r.mapping(raw, "goal", ("object", "position", "radius"), required=("object", "position"))
    obj = r.string(g["object"], "goal.object")
    names = [o.name for o in objects]
    if obj not in names:
        raise r.fail("goal.object", f"no movable object called {_show(obj)} (objects: {', '.join(names) or 'none'})")
    position = r.vector(g["position"], "goal.position", 2, "needs 2 numbers [x, y]")
    if not table.contains(np.array(position)):
        raise r.fail("goal.position", f"the goal's centre is off the table, got {_show(list(position))}")
    radius = r.number(g.get("radius", DEFAULT_GOAL_RADIUS), "goal.radius", positive=True)
    return ObjectGoal(object=obj, position=position, radius=radius)  # type: ignore[arg-type]


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a mapping that holds the same key twice (YAML keeps the last silently).

    The whole document is checked before anything is built, so the first duplicate in the file is the one named.
    """

    def construct_document(self, node: yaml.Node) -> Any:
        duplicates: list[tuple[int, str, int]] = []
        stack = [node]
        while stack:
            n = stack.pop()
            if isinstance(n, yaml.MappingNode):
                seen: dict[str, int] = {}
                for key_node, value_node in n.value:
                    if isinstance(key_node, yaml.ScalarNode):
                        line = key_node.start_mark.line + 1
                        if key_node.value in seen:
                            duplicates.append((line, key_node.value, seen[key_node.value]))
                        else:
                            seen[key_node.value] = line
                    stack.append(value_node)
            elif isinstance(n, yaml.SequenceNode):
                stack.extend(n.value)
        if duplicates:
            line, key, first = min(duplicates)
            raise _DuplicateKey(key, line, first)
        return super().construct_document(node)


class _DuplicateKey(Exception):
    def __init__(self, key: Any, line: int, first: int) -> None:
        super().__init__(key)
        self.key, self.line, self.first = key, line, first


def parse_yaml(text: str, source: str | Path | None = None) -> Any:
    """Parse YAML text as scene files are read: safe types only, duplicate keys refused.

    Raises:
        SceneError: ``FILE: line L, column C: YAML syntax error: ...`` or
            ``FILE: line L: duplicate key 'pose' (first on line K)``.
    """
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except _DuplicateKey as dup:
        raise SceneError(source, f"line {dup.line}", f"duplicate key {_show(dup.key)} (first on line {dup.first})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or "invalid YAML"
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else None
        raise SceneError(source, where, f"YAML syntax error: {problem}") from None


def load_scene(path: str | Path) -> Scene:
    """Return the scene in the YAML file ``path``, validated.

    Raises:
        SceneError: the file is missing, not YAML, or any field is invalid. The message is one
            line: ``FILE: FIELD: what is wrong, got VALUE``.
    """
    p = Path(path)
    if not p.exists():
        raise SceneError(p, None, "no such file")
    if p.is_dir():
        raise SceneError(p, None, "is a folder, not a scene file")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(p, None, f"cannot read the file ({type(exc).__name__})") from None
    return scene_from_dict(parse_yaml(text, p), source=p)


# --------------------------------------------------------------------------- writing
STATIC_PREFIX = "static:"
"""How a path names a shipped asset by its resource name: ``static:meshes/bowl.stl`` is that file of the package's
``static/`` folder, wherever the package and the file that names it are."""


def portable_path(path: Path) -> str:
    """``path`` as a file that may be moved or shared should name it: a shipped asset by its resource name
    (:data:`STATIC_PREFIX`), anything else by its absolute path."""
    resolved = Path(path).resolve()
    try:
        return STATIC_PREFIX + resolved.relative_to(static_dir().resolve()).as_posix()
    except ValueError:
        return str(resolved)


def _rel(path: Path, base_dir: Path | None, portable: bool = False) -> str:
    if portable:
        return portable_path(path)
    if base_dir is None:
        return str(path)
    try:
        return os.path.relpath(path, base_dir)
    except ValueError:  # another drive on Windows
        return str(path)


def _shape_dict(item: MovableObject | Obstacle, base_dir: Path | None, portable: bool) -> dict:
    d: dict[str, Any] = {"name": item.name, "shape": item.shape}
    if item.shape == "mesh":
        assert item.mesh is not None
        d["mesh"] = _rel(item.mesh, base_dir, portable)
        d["scale"] = item.scale
    else:
        d["size"] = list(item.size or ())
    d["pose"] = list(item.pose)
    return d


def scene_to_dict(scene: Scene, base_dir: str | Path | None = None, *, portable: bool = False) -> dict:
    """Return the scene as plain values, as in a scene file; paths relative to ``base_dir`` if given.

    With ``portable``, files are named so that the document loads wherever it is moved (a plan file):
    shipped assets by resource name, others by absolute path (:func:`portable_path`); ``base_dir`` is unused.
    """
    bd = None if base_dir is None else Path(base_dir).resolve()
    robot: dict[str, Any] = {}
    if scene.robot.model is not None:
        robot["model"] = scene.robot.model
    else:
        assert scene.robot.urdf is not None
        robot["urdf"] = _rel(scene.robot.urdf, bd, portable)
    robot.update(end_effector=scene.robot.end_effector, base=list(scene.robot.base), start=list(scene.robot.start))
    objects = []
    for o in scene.objects:
        d = _shape_dict(o, bd, portable)
        d.update(mass=o.mass, friction=o.friction, contact_friction=o.contact_friction, pressure=o.pressure, color=o.color)
        objects.append(d)
    obstacles = []
    for o in scene.obstacles:
        d = _shape_dict(o, bd, portable)
        d["color"] = o.color
        obstacles.append(d)
    if isinstance(scene.goal, ObjectGoal):
        goal: dict[str, Any] = {"object": scene.goal.object, "position": list(scene.goal.position), "radius": scene.goal.radius}
    else:
        goal = {"robot": list(scene.goal.configuration), "tolerance": scene.goal.tolerance}
    out: dict[str, Any] = {
        "format": FORMAT,
        "name": scene.name,
        "robot": robot,
        "table": {"position": list(scene.table.position), "size": list(scene.table.size), "height": scene.table.height},
        "push_height": scene.push_height,
        "objects": objects,
    }
    if obstacles:
        out["obstacles"] = obstacles
    out["goal"] = goal
    return out


class _SceneDumper(yaml.SafeDumper):
    """Block style for mappings, flow style for lists of numbers: readable by hand."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(not isinstance(v, (dict, list)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_SceneDumper.add_representer(list, _represent_list)


def dump_scene(scene: Scene, base_dir: str | Path | None = None) -> str:
    """Return the scene as YAML text (paths relative to ``base_dir`` if given)."""
    return yaml.dump(scene_to_dict(scene, base_dir), Dumper=_SceneDumper, sort_keys=False, allow_unicode=True, width=100)


def save_scene(scene: Scene, path: str | Path) -> Path:
    """Write the scene to ``path`` atomically and return the path.

    The text is validated by parsing it back before anything is written; the file is written
    to a temporary file in the same folder, then renamed over ``path``, so a reader never sees
    a half-written scene and a failure leaves the old file as it was.

    Raises:
        SceneError: the scene is invalid, or the folder cannot be written.
    """
    p = Path(path)
    folder = p.parent.resolve()
    if not folder.is_dir():
        raise SceneError(p, None, f"folder does not exist: {folder}")
    text = dump_scene(scene, folder)
    scene_from_dict(yaml.safe_load(text), source=p, base_dir=folder)  # never write what cannot be read back
    try:
        atomic_write_text(p, text)
    except OSError as exc:
        raise SceneError(p, None, f"cannot write the file ({exc.strerror or type(exc).__name__})") from None
    return p
