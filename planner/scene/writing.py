"""Writing scenes: a :class:`~.types.Scene` as the plain values and the YAML text of a scene file.

:func:`scene_to_dict` gives what a scene file holds (plan files keep a scene this way, :func:`dump_scene` writes
it as YAML), :func:`save_scene` writes a file atomically. Every value written is a plain Python type (a shape or a
pressure as its string), so YAML and JSON write a scene the same wherever it came from. Units and frames are the
file format's (:mod:`.format`): SI units, world frame z up, angles in radians.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml

from ..errors import SceneError
from ..resources import static_dir
from ..util import atomic_write_text
from .format import FORMAT, STATIC_PREFIX, scene_argument, scene_from_dict
from .packages import PACKAGE_SCHEME
from .robot import RobotOptions
from .shapes import ShapeKind
from .types import MovableObject, ObjectGoal, Obstacle, Scene

__all__ = ["dump_scene", "portable_path", "save_scene", "scene_to_dict"]


def portable_path(path: Path) -> str:
    """``path`` as a file that may be moved or shared should name it: a shipped asset by its resource name
    (:data:`~.format.STATIC_PREFIX`), anything else by its absolute path."""
    resolved = Path(path).resolve()
    try:
        return STATIC_PREFIX + resolved.relative_to(static_dir().resolve()).as_posix()
    except ValueError:
        return str(resolved)


def _rel(path: Path, base_dir: Path | None, portable: bool = False) -> str:
    """``path`` as a scene file names it: :func:`portable_path` if ``portable``, else relative to ``base_dir``."""
    if portable:
        return portable_path(path)
    if base_dir is None:
        return str(path)
    try:
        return os.path.relpath(path, base_dir)
    except ValueError:  # another drive on Windows
        return str(path)


def _options_dict(options: RobotOptions, base_dir: Path | None, portable: bool) -> dict[str, Any]:
    """The robot options a scene gives, as its ``robot:`` section writes them (only those that are set)."""
    d: dict[str, Any] = {}
    if options.package_path:
        d["package_path"] = [_rel(p, base_dir, portable) for p in options.package_path]
    if options.locked_joints:
        d["locked_joints"] = {name: value for name, value in options.locked_joints}
    if options.srdf is not None:
        d["srdf"] = options.srdf if options.srdf.startswith(PACKAGE_SCHEME) else _rel(Path(options.srdf), base_dir,
                                                                                       portable)
    if options.disable_collisions:
        d["disable_collisions"] = [[a, b] for a, b in options.disable_collisions]
    pf = options.push_frame
    if pf is not None:
        d["push_frame"] = {"parent": pf.parent, "xyz": list(pf.xyz), "rpy": list(pf.rpy), "up": pf.up, "face": pf.face,
                           "name": pf.name}
        if pf.paddle is not None:
            d["push_frame"]["paddle"] = list(pf.paddle)
    return d


def _shape_dict(item: MovableObject | Obstacle, base_dir: Path | None, portable: bool) -> dict:
    """The name, shape and pose of an object or obstacle, as a scene file writes them."""
    d: dict[str, Any] = {"name": item.name, "shape": str(item.shape)}
    if item.shape == ShapeKind.MESH:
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
    A ``scene`` that is not a Scene is a :class:`TypeError`.
    """
    scene = scene_argument(scene, "scene_to_dict", paths=False)
    bd = None if base_dir is None else Path(base_dir).resolve()
    robot: dict[str, Any] = {}
    if scene.robot.model is not None:
        robot["model"] = scene.robot.model
    elif scene.robot.urdf_uri is not None:
        robot["urdf"] = scene.robot.urdf_uri
    else:
        assert scene.robot.urdf is not None
        robot["urdf"] = _rel(scene.robot.urdf, bd, portable)
    robot.update(end_effector=scene.robot.end_effector, base=list(scene.robot.base), start=list(scene.robot.start))
    robot.update(_options_dict(scene.robot.options, bd, portable))
    objects = []
    for o in scene.objects:
        d = _shape_dict(o, bd, portable)
        d.update(mass=o.mass, friction=o.friction, contact_friction=o.contact_friction, pressure=str(o.pressure), color=o.color)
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
    """A list in flow style (``[x, y, 0.0]``) when it holds no mapping or list, else in block style."""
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
        TypeError: ``scene`` is not a Scene.
        SceneError: the scene is invalid, or the folder cannot be written.
    """
    scene = scene_argument(scene, "save_scene", paths=False)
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
