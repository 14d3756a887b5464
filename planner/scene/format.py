"""Scenes: the robot, the table, movable objects, static obstacles and the goal.

The file format is YAML, ``format: rearrangement-scene/1``; SI units, world frame z up,
angles in radians. A scene file users write by hand::

    format: rearrangement-scene/1
    name: high_clutter
    robot:
      model: wam7              # a robot shipped in static/robots/, by name; or instead
      # urdf: arm.urdf         # any URDF, path relative to the scene file, or package://PKG/...
      end_effector: hand       # frame held on the push plane (default: the model's)
      base: [x, y, z, yaw]     # base pose in the world (default: the model's)
      start: [q1, ..., qn]     # start configuration (default: the model's ready one, else found by IK)
      # package_path, locked_joints, srdf, disable_collisions, push_frame: see RobotOptions
    table: {position: [x, y], size: [sx, sy], height: 0.74}   # top surface at z = height
    push_height: 0.08          # height of the push plane above the table top
    objects:                   # movable objects standing on the table
      - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [x, y, theta]}
      - {name: can, shape: cylinder, size: [0.033, 0.12], pose: [x, y, 0]}   # [radius, height]
      - {name: bowl, shape: mesh, mesh: ../static/meshes/bowl.stl, scale: 1.0, pose: [x, y, 0]}  # or static:meshes/bowl.stl
    obstacles:                 # static, optional; pose [x, y, z, yaw] of the shape's centre
      - {name: shelf, shape: box, size: [0.3, 0.3, 0.4], pose: [x, y, z, yaw]}
    goal: {object: target, position: [x, y], radius: 0.1}   # or {robot: [q1..qn], tolerance: 0.05}

Per object, optional with defaults: ``mass`` (kg, :data:`~.types.DEFAULT_MASS`), ``friction``
(object–table Coulomb coefficient, :data:`~.types.DEFAULT_FRICTION`), ``contact_friction``
(robot–object, :data:`~.types.DEFAULT_CONTACT_FRICTION`), ``pressure`` (support pressure
distribution for the limit surface, a :class:`~.types.Pressure`: ``uniform``, ``rim`` or ``corners``),
``color`` (``"#rrggbb"``, from a fixed palette by index). ``shape`` is a :class:`~.shapes.ShapeKind`.

:func:`load_scene` validates everything and raises :class:`~planner.errors.SceneError`
with a one-line message naming the file, the field path and the bad value. This module reads
scene files into the dataclasses of :mod:`.types`; :mod:`.writing` writes them back.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissingRobotFile, MissingSceneFile, RobotModelError, SceneError
from ..resources import robots_dir, shipped_robot_names, static_dir
from .footprint import Footprint, FootprintError
from .packages import PACKAGE_SCHEME
from .description import (OPTION_KEYS, RobotDescription, RobotOptions, load_robot_description, parse_robot_options,
                          resolve_robot_path)
from .robot import Robot
from .shapes import SHAPES, MeshLoadError, ShapeGeometry, ShapeKind, shape_geometry
from .types import (
    DEFAULT_CONTACT_FRICTION,
    DEFAULT_FRICTION,
    DEFAULT_GOAL_RADIUS,
    DEFAULT_GOAL_TOLERANCE,
    DEFAULT_MASS,
    DEFAULT_OBSTACLE_COLOR,
    DEFAULT_PRESSURE,
    DEFAULT_PUSH_HEIGHT,
    PALETTE,
    PRESSURES,
    MovableObject,
    ObjectGoal,
    Obstacle,
    RobotGoal,
    RobotSpec,
    Scene,
    Table,
)
from .validation import FieldReader, parse_yaml, show_value

__all__ = ["FORMAT", "STATIC_PREFIX", "build_robot", "joint_names", "load_scene", "scene_argument", "scene_from_dict"]

FORMAT = "rearrangement-scene/1"
"""The ``format`` a scene file declares: this module reads that version."""
STATIC_PREFIX = "static:"
"""How a path names a shipped asset by its resource name: ``static:meshes/bowl.stl`` is that file of the package's
``static/`` folder, wherever the package and the file that names it are."""


def _read_path(r: FieldReader, value: Any, where: str, base_dir: Path) -> Path:
    """The file ``value`` names: a shipped asset by :data:`STATIC_PREFIX`, else a path from ``base_dir``."""
    text = r.string(value, where)
    if text.startswith(STATIC_PREFIX):  # a shipped asset by its resource name
        return (static_dir() / text[len(STATIC_PREFIX):]).resolve()
    p = Path(text).expanduser()
    return (p if p.is_absolute() else base_dir / p).resolve()


# --------------------------------------------------------------------------- robots
@lru_cache(maxsize=16)
def _validation_robot(urdf: str, mtime: float, end_effector: str | None, options: RobotOptions) -> Robot:
    """The arm of a URDF file, to check a scene's values against; one per file, modification time and options."""
    return Robot(urdf, end_effector=end_effector, options=options)


def _robot_for_checks(urdf: Path, end_effector: str | None, options: RobotOptions = RobotOptions()) -> Robot:
    return _validation_robot(str(urdf), urdf.stat().st_mtime if urdf.is_file() else 0.0, end_effector, options)


def _spec_options(spec: RobotSpec) -> tuple[Path, RobotOptions]:
    """The URDF file of a scene's arm and the options it loads with (a shipped model's own, the scene's on top)."""
    if spec.model is not None:
        description = load_robot_description(spec.model)
        return description.urdf, description.options.merged(spec.options)
    assert spec.urdf is not None
    return spec.urdf, spec.options


def joint_names(spec: RobotSpec) -> tuple[str, ...]:
    """The arm's joint names, in configuration order (read once per URDF file, not per call)."""
    urdf, options = _spec_options(spec)
    return _robot_for_checks(urdf, None, options).joint_names


def scene_argument(scene: Any, function: str, *, paths: bool = True) -> Scene:
    """``scene`` as the public function ``function`` takes it: a :class:`Scene` as it is, a scene file's path (str or
    :class:`os.PathLike`) loaded with :func:`load_scene` if ``paths`` (else named as such).

    Raises:
        TypeError: ``FUNCTION(scene=...): needs a planner.Scene ..., got TYPE``.
    """
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, (str, os.PathLike)):
        if paths:
            return load_scene(scene)
        raise TypeError(f"{function}(scene=...): needs a planner.Scene (a scene file: load it with planner.load_scene), "
                        f"got {type(scene).__name__}")
    wanted = "a planner.Scene or a scene file path" if paths else "a planner.Scene"
    raise TypeError(f"{function}(scene=...): needs {wanted}, got {type(scene).__name__}")


def build_robot(scene: Scene | str | os.PathLike) -> Robot:
    """Return a new :class:`~planner.scene.robot.Robot` for the scene's arm (a Scene, or a scene file's path), placed
    at its base pose."""
    scene = scene_argument(scene, "build_robot")
    spec = scene.robot
    if spec.model is not None:
        description = load_robot_description(spec.model)
        return Robot.from_description(description, base=spec.base, end_effector=spec.end_effector, options=spec.options)
    assert spec.urdf is not None
    return Robot(spec.urdf, base=spec.base, end_effector=spec.end_effector, options=spec.options)


_ROBOT_KEYS = ("model", "urdf", "end_effector", "base", "start", *OPTION_KEYS)


def _parse_robot(r: FieldReader, raw: Any, base_dir: Path) -> tuple[RobotSpec, Robot, bool]:
    """The scene's arm, a robot of it (at the origin) to check configurations with, and whether its start is still
    to be found (the scene gives none and the model has no ready configuration)."""
    raw = r.mapping(raw, "robot", _ROBOT_KEYS)
    if ("model" in raw) == ("urdf" in raw):
        raise r.fail("robot", "needs exactly one of 'model' (a shipped robot) or 'urdf' (a file)")
    try:
        own_options = parse_robot_options(raw, r.source, base_dir, prefix="robot.")
    except RobotModelError as exc:
        raise r.fail(exc.field, exc.reason) from None
    options = own_options
    description: RobotDescription | None = None
    urdf_uri: str | None = None
    if "model" in raw:
        model = r.string(raw["model"], "robot.model")
        if model not in shipped_robot_names():
            known = ", ".join(shipped_robot_names())
            raise r.fail("robot.model", f"no shipped robot called {show_value(model)} (shipped: {known}; see {robots_dir()})")
        try:
            description = load_robot_description(model)
        except MissingRobotFile as exc:   # a robot of an extra that is not installed
            raise MissingSceneFile(r.source, "robot.model", f"{show_value(model)}: {exc.reason}",
                                   filename=exc.source) from None
        urdf = description.urdf
        default_ee, default_base = description.end_effector, description.base
        options = description.options.merged(own_options)
    else:
        model = None
        text = r.string(raw["urdf"], "robot.urdf")
        if text.startswith(PACKAGE_SCHEME):
            urdf_uri = text
            try:
                urdf = resolve_robot_path(text, options.package_path)
            except MissingRobotFile as exc:
                raise MissingSceneFile(r.source, "robot.urdf", exc.reason, filename=text) from None
        else:
            urdf = _read_path(r, raw["urdf"], "robot.urdf", base_dir)
        if not urdf.is_file():
            raise MissingSceneFile(r.source, "robot.urdf", f"file not found: {urdf}", filename=urdf)
        default_ee, default_base = None, (0.0, 0.0, 0.0, 0.0)
    end_effector = raw.get("end_effector", default_ee)
    if end_effector is not None:
        end_effector = r.string(end_effector, "robot.end_effector")
    try:
        robot = _robot_for_checks(urdf, None, options)
    except RobotModelError as exc:
        option = exc.field is not None and exc.field.split(".")[0] in OPTION_KEYS
        where = f"robot.{exc.field}" if option else ("robot.urdf" if model is None else "robot.model")
        raise r.fail(where, f"{urdf.name}: {exc.reason}") from None
    if end_effector is None:
        end_effector = robot.end_effector_name
    elif not robot.model.existFrame(end_effector):
        raise r.fail("robot.end_effector", f"no frame named {show_value(end_effector)} in {urdf.name} (links: {', '.join(robot.link_names)})")
    base = r.vector(raw.get("base", list(default_base)), "robot.base", 4, "needs 4 numbers [x, y, z, yaw]")
    to_find = False
    if "start" in raw:
        start = r.vector(raw["start"], "robot.start", None, f"needs {robot.nq} joint values (radians)")
        where = "robot.start"
    elif description is not None and description.ready:
        start = tuple(description.ready)
        where = "robot.start (the model's ready configuration)"
    else:
        start, where, to_find = tuple(robot.ready), "robot.start", True
    why = robot.check_configuration(start)
    if why is not None:
        raise r.fail(where, f"{why}, got {show_value(list(start))}")
    spec = RobotSpec(model=model, urdf=None if model else urdf, end_effector=end_effector, base=base, start=start,
                     options=own_options, urdf_uri=urdf_uri)
    return spec, robot, to_find


# --------------------------------------------------------------------------- the scene
_TOP_KEYS = ("format", "name", "robot", "table", "push_height", "objects", "obstacles", "goal")
_OBJECT_KEYS = ("name", "shape", "size", "mesh", "scale", "pose", "mass", "friction", "contact_friction", "pressure", "color")
_OBSTACLE_KEYS = ("name", "shape", "size", "mesh", "scale", "pose", "color")


def _parse_shape(r: FieldReader, raw: dict, where: str,
                 base_dir: Path) -> tuple[ShapeKind, tuple[float, ...] | None, Path | None, float, ShapeGeometry]:
    """An object's or obstacle's shape: its kind, size (m), mesh file and scale, and its geometry."""
    shape = r.choice(raw.get("shape"), f"{where}.shape", SHAPES)
    size: tuple[float, ...] | None = None
    mesh: Path | None = None
    scale = 1.0
    if shape == ShapeKind.MESH:
        if "size" in raw:
            raise r.fail(f"{where}.size", "a mesh takes 'scale', not 'size'")
        if "mesh" not in raw:
            raise r.fail(f"{where}.mesh", "missing (a mesh object needs the path of its mesh file)")
        mesh = _read_path(r, raw["mesh"], f"{where}.mesh", base_dir)
        scale = r.number(raw.get("scale", 1.0), f"{where}.scale", positive=True)
    else:
        for key in ("mesh", "scale"):
            if key in raw:
                raise r.fail(f"{where}.{key}", f"only a mesh takes {key!r}, this is a {shape}")
        if shape == ShapeKind.BOX:
            size = r.vector(raw.get("size"), f"{where}.size", 3, "a box needs 3 positive numbers", positive=True)
        else:
            size = r.vector(raw.get("size"), f"{where}.size", 2, "a cylinder needs 2 positive numbers [radius, height]", positive=True)
    try:
        geometry = shape_geometry(shape, size, mesh, scale)
    except MeshLoadError as exc:
        if isinstance(exc, FileNotFoundError):
            raise MissingSceneFile(r.source, f"{where}.mesh", f"{exc}: {mesh}", filename=mesh) from None
        raise r.fail(f"{where}.mesh", f"{exc}: {mesh}") from None
    return shape, size, mesh, scale, geometry


def _named_item(r: FieldReader, item: Any, where: str, keys: Sequence[str], seen: dict[str, str]) -> tuple[dict, str]:
    """An object's or obstacle's mapping and its name, unique among both (``seen``: name -> where)."""
    o = r.mapping(item, where, keys, required=("name", "shape", "pose"))
    name = r.string(o["name"], f"{where}.name")
    if name in seen:
        raise r.fail(f"{where}.name", f"duplicate name {show_value(name)} (also {seen[name]})")
    seen[name] = where
    return o, name


def _footprint_world(geometry: ShapeGeometry, pose: Sequence[float]) -> np.ndarray:
    """The (N, 2) footprint polygon of a shape placed at ``pose`` ``(x, y, θ)``, in the world frame (m)."""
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
    r = FieldReader(src)
    if data is None:
        raise r.fail(None, "the file is empty (expected a scene mapping with 'format: rearrangement-scene/1')")
    raw = r.mapping(data, "", _TOP_KEYS, required=("format",))
    if raw["format"] != FORMAT:
        raise r.fail("format", f"needs {FORMAT!r}, got {show_value(raw['format'])} (a scene of another format version)")
    for key in ("robot", "table", "objects", "goal"):
        if key not in raw:
            raise r.fail(key, "missing")
    name = r.string(raw.get("name", src.stem if src else "scene"), "name")

    robot_spec, robot, find_start = _parse_robot(r, raw["robot"], base)

    t = r.mapping(raw["table"], "table", ("position", "size", "height"), required=("position", "size", "height"))
    table = Table(
        position=r.vector(t["position"], "table.position", 2, "needs 2 numbers [x, y]"),  # type: ignore[arg-type]
        size=r.vector(t["size"], "table.size", 2, "needs 2 positive numbers [sx, sy]", positive=True),  # type: ignore[arg-type]
        height=r.number(t["height"], "table.height", positive=True),
    )
    push_height = r.number(raw.get("push_height", DEFAULT_PUSH_HEIGHT), "push_height", positive=True)

    if not isinstance(raw["objects"], list):
        raise r.fail("objects", f"needs a list of objects, got {show_value(raw['objects'])}")
    seen: dict[str, str] = {}
    objects = [_parse_object(r, item, i, table, base, seen) for i, item in enumerate(raw["objects"])]
    raw_obstacles = raw.get("obstacles", []) or []
    if not isinstance(raw_obstacles, list):
        raise r.fail("obstacles", f"needs a list of obstacles, got {show_value(raw_obstacles)}")
    obstacles = [_parse_obstacle(r, item, i, base, seen) for i, item in enumerate(raw_obstacles)]

    goal = _parse_goal(r, raw["goal"], objects, table, robot)
    scene = Scene(name=name, robot=robot_spec, table=table, objects=tuple(objects), goal=goal,
                  push_height=push_height, obstacles=tuple(obstacles), source=src)
    if find_start:
        from .start import find_start_configuration

        q = find_start_configuration(scene)
        if q is None:
            raise r.fail("robot.start", "missing, and no start was found by inverse kinematics with the hand on the "
                         "push plane over the table, upright and touching nothing; give robot.start")
        scene = replace(scene, robot=replace(robot_spec, start=q))
    return scene


def _parse_object(r: FieldReader, item: Any, i: int, table: Table, base_dir: Path, seen: dict[str, str]) -> MovableObject:
    """The movable object ``objects[i]``: a shape that can be pushed, its footprint on the table."""
    where = f"objects[{i}]"
    o, oname = _named_item(r, item, where, _OBJECT_KEYS, seen)
    shape, size, mesh, scale, geometry = _parse_shape(r, o, where, base_dir)
    try:  # a pushed object needs a footprint with a normal everywhere on its outline
        Footprint.of(shape, geometry.footprint, size[0] if shape == ShapeKind.CYLINDER else 0.0)  # type: ignore[index]
    except FootprintError as exc:
        raise r.fail(f"{where}.{'mesh' if shape == ShapeKind.MESH else 'size'}", f"cannot be pushed: {exc}") from None
    pose = r.vector(o["pose"], f"{where}.pose", 3, "needs 3 numbers [x, y, theta]")
    outline = _footprint_world(geometry, pose)
    if not np.all(table.contains(outline)):
        raise r.fail(f"{where}.pose", f"the object's footprint leaves the table, got {show_value(list(pose))}")
    return MovableObject(
        name=oname, shape=shape, size=size, pose=pose,  # type: ignore[arg-type]
        mass=r.number(o.get("mass", DEFAULT_MASS), f"{where}.mass", positive=True),
        friction=r.number(o.get("friction", DEFAULT_FRICTION), f"{where}.friction", nonnegative=True),
        contact_friction=r.number(o.get("contact_friction", DEFAULT_CONTACT_FRICTION), f"{where}.contact_friction", nonnegative=True),
        pressure=r.choice(o.get("pressure", DEFAULT_PRESSURE), f"{where}.pressure", PRESSURES),
        color=r.color(o.get("color", PALETTE[i % len(PALETTE)]), f"{where}.color"),
        mesh=mesh, scale=scale,
    )


def _parse_obstacle(r: FieldReader, item: Any, i: int, base_dir: Path, seen: dict[str, str]) -> Obstacle:
    """The static obstacle ``obstacles[i]``."""
    where = f"obstacles[{i}]"
    o, oname = _named_item(r, item, where, _OBSTACLE_KEYS, seen)
    shape, size, mesh, scale, _ = _parse_shape(r, o, where, base_dir)
    return Obstacle(
        name=oname, shape=shape, size=size, mesh=mesh, scale=scale,
        pose=r.vector(o["pose"], f"{where}.pose", 4, "needs 4 numbers [x, y, z, yaw]"),  # type: ignore[arg-type]
        color=r.color(o.get("color", DEFAULT_OBSTACLE_COLOR), f"{where}.color"),
    )


def _parse_goal(r: FieldReader, raw: Any, objects: list[MovableObject], table: Table, robot: Robot) -> ObjectGoal | RobotGoal:
    """The goal: a disc on the table for one of ``objects``, or a configuration of ``robot``."""
    if isinstance(raw, dict) and "robot" in raw:
        g = r.mapping(raw, "goal", ("robot", "tolerance"))
        q = r.vector(g["robot"], "goal.robot", None, f"needs {robot.nq} joint values (radians)")
        why = robot.check_configuration(q)
        if why is not None:
            raise r.fail("goal.robot", f"{why}, got {show_value(list(q))}")
        return RobotGoal(configuration=q, tolerance=r.number(g.get("tolerance", DEFAULT_GOAL_TOLERANCE), "goal.tolerance", positive=True))
    g = r.mapping(raw, "goal", ("object", "position", "radius"), required=("object", "position"))
    obj = r.string(g["object"], "goal.object")
    names = [o.name for o in objects]
    if obj not in names:
        raise r.fail("goal.object", f"no movable object called {show_value(obj)} (objects: {', '.join(names) or 'none'})")
    position = r.vector(g["position"], "goal.position", 2, "needs 2 numbers [x, y]")
    if not table.contains(np.array(position)):
        raise r.fail("goal.position", f"the goal's centre is off the table, got {show_value(list(position))}")
    radius = r.number(g.get("radius", DEFAULT_GOAL_RADIUS), "goal.radius", positive=True)
    return ObjectGoal(object=obj, position=position, radius=radius)  # type: ignore[arg-type]


def load_scene(path: str | Path) -> Scene:
    """Return the scene in the YAML file ``path``, validated.

    Raises:
        SceneError: the file is missing, not YAML, or any field is invalid. The message is one
            line: ``FILE: FIELD: what is wrong, got VALUE``.
    """
    p = Path(path)
    if not p.exists():
        raise MissingSceneFile(p, None, "no such file")
    if p.is_dir():
        raise SceneError(p, None, "is a folder, not a scene file")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(p, None, f"cannot read the file ({type(exc).__name__})") from None
    return scene_from_dict(parse_yaml(text, p), source=p)


