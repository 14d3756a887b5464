"""What a scene or a robot file says about an arm: its URDF, defaults, and how the URDF loads unedited.

:class:`RobotDescription` is a shipped robot's ``robot.yaml`` (``static/robots/<name>/``); :class:`RobotOptions`
the keys both a ``robot.yaml`` and a scene's ``robot:`` section may give so that any URDF loads as it is: the
folders its ``package://`` files are searched in (:mod:`.packages`), joints locked at fixed values, collision
pairs from an SRDF or listed, and the push frame (:class:`PushFrame`) with its axis convention.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml

from ..errors import MissingRobotFile, RobotModelError
from ..resources import robots_dir, shipped_robot_names
from .packages import PACKAGE_SCHEME, PackageNotFound, package_search_path, resolve_package_uri

__all__ = ["AXES", "OPTION_KEYS", "PushFrame", "RobotDescription", "RobotOptions", "ServoGains", "Workspace",
           "load_robot_description",
           "load_robot_file", "parse_robot_options", "read_srdf_disabled_pairs", "resolve_robot_path"]

OPTION_KEYS = ("package_path", "locked_joints", "srdf", "disable_collisions", "push_frame")
"""The keys of :class:`RobotOptions` in a scene's ``robot:`` section and in a ``robot.yaml``."""
_DESCRIPTION_KEYS = {"name", "urdf", "description", "end_effector", "base", "ready", "workspace", "servo",
                     "joint_speed_limits", *OPTION_KEYS}

AXES: dict[str, tuple[float, float, float]] = {
    "+x": (1.0, 0.0, 0.0), "-x": (-1.0, 0.0, 0.0), "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0), "+z": (0.0, 0.0, 1.0), "-z": (0.0, 0.0, -1.0),
}
"""A push frame's axis convention: the name of a local axis, signed, and its unit vector."""


@dataclass(frozen=True)
class PushFrame:
    """The frame the planner holds on the push plane, placed on a frame of the URDF.

    Attributes:
        parent: the URDF frame (link) it is fixed to.
        xyz: its origin in the parent frame (m).
        rpy: its orientation in the parent frame, roll-pitch-yaw (rad, URDF convention).
        up: the local axis held along world +z while pushing (``+x`` .. ``-z``).
        face: the local axis normal to the pushing face (a paddle's thin axis); orthogonal to ``up``.
        name: the new frame's name, the scene's ``end_effector``.
        paddle: the sides (m) of a box centred on the frame, along its local x, y, z axes, added to the
            collision and visual geometry of ``parent``: the pushing tool of an arm without a hand of its
            own (a flange). None: the arm pushes with its own links.
    """

    parent: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: str = "+x"
    face: str = "+y"
    name: str = "push_frame"
    paddle: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class RobotOptions:
    """How to load a URDF arm without editing its files; every field may be left empty.

    Attributes:
        package_path: folders searched first for ``package://`` packages (see :mod:`.packages`).
        locked_joints: ``(joint, value)`` pairs: joints fixed at a value (rad or m) and removed from
            the configuration, such as a gripper's fingers.
        srdf: an SRDF file (an absolute path or a ``package://`` URI) whose ``disable_collisions`` pairs are never checked for self-collision.
        disable_collisions: further link pairs never checked.
        push_frame: the frame held on the push plane, when it is not a frame of the URDF with
            local x up and local y normal to the pushing face.
    """

    package_path: tuple[Path, ...] = ()
    locked_joints: tuple[tuple[str, float], ...] = ()
    srdf: str | None = None
    disable_collisions: tuple[tuple[str, str], ...] = ()
    push_frame: PushFrame | None = None

    def merged(self, override: "RobotOptions") -> "RobotOptions":
        """These options with ``override``'s on top: its folders first, its locked values and push frame winning,
        the two lists of disabled pairs joined."""
        locked = dict(self.locked_joints)
        locked.update(override.locked_joints)
        return RobotOptions(
            package_path=override.package_path + tuple(p for p in self.package_path if p not in override.package_path),
            locked_joints=tuple(locked.items()),
            srdf=override.srdf or self.srdf,
            disable_collisions=self.disable_collisions + tuple(
                p for p in override.disable_collisions if p not in self.disable_collisions),
            push_frame=override.push_frame or self.push_frame,
        )


def read_srdf_disabled_pairs(srdf: Path) -> tuple[tuple[str, str], ...]:
    """The ``(link1, link2)`` pairs of an SRDF file's ``<disable_collisions>`` elements, in file order.

    Raises:
        MissingRobotFile: no such file.
        RobotModelError: not XML, or an element without both links.
    """
    if not srdf.is_file():
        raise MissingRobotFile(srdf, "SRDF file not found", field="srdf")
    try:
        root = ElementTree.parse(srdf).getroot()
    except ElementTree.ParseError as exc:
        raise RobotModelError(srdf, f"not an SRDF file ({exc})", field="srdf") from None
    pairs = []
    for element in root.iter("disable_collisions"):
        a, b = element.get("link1"), element.get("link2")
        if not a or not b:
            raise RobotModelError(srdf, f"a disable_collisions element needs link1 and link2, got {element.attrib}",
                                  field="srdf")
        pairs.append((a, b))
    return tuple(pairs)


@dataclass(frozen=True)
class Workspace:
    """Where a robot's generated scenes put the table and the goal: inside what its hand reaches on the push plane.

    Attributes:
        table_position: the table's centre ``(x, y)`` in the world (m).
        table_size: its sides ``(sx, sy)`` (m).
        table_height: its top's height (m).
        push_height: the push plane's height above the table top (m).
        goal: the goal region's centre ``(x, y)`` (m).
        goal_radius: its radius (m).
    """

    table_position: tuple[float, float]
    table_size: tuple[float, float]
    table_height: float
    push_height: float
    goal: tuple[float, float]
    goal_radius: float


def _workspace(raw: object, path: Path) -> Workspace | None:
    if raw is None:
        return None
    keys = {"table_position", "table_size", "table_height", "push_height", "goal", "goal_radius"}
    if not isinstance(raw, dict) or set(raw) != keys:
        raise RobotModelError(path, f"needs exactly the keys {sorted(keys)}, got {raw!r}", field="workspace")
    n = {k: _number_list(raw[k] if isinstance(raw[k], list) else [raw[k]], None, path, f"workspace.{k}") for k in keys}
    return Workspace(table_position=n["table_position"], table_size=n["table_size"],  # type: ignore[arg-type]
                     table_height=n["table_height"][0], push_height=n["push_height"][0], goal=n["goal"],  # type: ignore[arg-type]
                     goal_radius=n["goal_radius"][0])


@dataclass(frozen=True)
class ServoGains:
    """The position servos MuJoCo drives the arm's joints with (one per joint, the same for all).

    Attributes:
        kp: stiffness (N m / rad, or N / m for a prismatic joint).
        kv: damping (N m s / rad).
    """

    kp: float = 20000.0
    kv: float = 600.0


def _servo(raw: object, path: Path) -> ServoGains | None:
    if raw is None:
        return None
    if not isinstance(raw, dict) or set(raw) != {"kp", "kv"}:
        raise RobotModelError(path, f"needs kp and kv (N m/rad, N m s/rad), got {raw!r}", field="servo")
    kp, kv = (_number_list([raw[k]], 1, path, f"servo.{k}")[0] for k in ("kp", "kv"))
    if kp <= 0 or kv < 0:
        raise RobotModelError(path, f"needs kp > 0 and kv >= 0, got kp={kp:g}, kv={kv:g}", field="servo")
    return ServoGains(kp, kv)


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
        options: how its URDF loads (package folders, locked joints, disabled pairs, push frame).
        workspace: where its generated scenes put the table and goal, or None.
        servo: the servo gains MuJoCo runs the arm with, or None (:class:`ServoGains`' defaults).
        joint_speed_limits: each joint's speed limit (rad/s, m/s), in place of the URDF's, or None (the URDF's).
        source: the robot file it was read from, or None.
    """

    name: str
    urdf: Path
    end_effector: str | None = None
    base: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    ready: tuple[float, ...] | None = None
    options: RobotOptions = field(default=RobotOptions())
    workspace: Workspace | None = None
    servo: ServoGains | None = None
    joint_speed_limits: tuple[float, ...] | None = None
    source: Path | None = None

    @property
    def disable_collisions(self) -> tuple[tuple[str, str], ...]:
        """The link pairs the robot file lists as never checked (its SRDF's are read when the robot loads)."""
        return self.options.disable_collisions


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
        MissingRobotFile: its URDF is in a robot package that is not installed (the message names the extra).
    """
    path = robots_dir() / name / "robot.yaml"
    if not path.is_file():
        known = ", ".join(shipped_robot_names()) or "none"
        raise RobotModelError(None, f"unknown robot model {name!r} (shipped: {known})")
    return load_robot_file(path, name)


def load_robot_file(path: str | Path, name: str | None = None) -> RobotDescription:
    """Return the description a robot file (a ``robot.yaml``) gives; relative paths start from its folder and
    ``name`` (else the file's ``name:``, else its folder's name) names the robot.

    Raises:
        MissingRobotFile: no such file, or its URDF is in a robot package that is not installed.
        RobotModelError: the file is malformed (the message names the file and the field).
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise MissingRobotFile(path, "robot file not found")
    name = name or path.parent.name
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise RobotModelError(path, f"not YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(raw, dict):
        raise RobotModelError(path, "expected a mapping")
    unknown = set(raw) - _DESCRIPTION_KEYS
    if unknown:
        raise RobotModelError(path, f"unknown keys {sorted(unknown)}")
    options = parse_robot_options(raw, path, path.parent)
    text = str(raw.get("urdf", f"{name}.urdf"))
    if text.startswith(PACKAGE_SCHEME):   # a robot package's URDF, such as example-robot-data's
        try:
            urdf = resolve_robot_path(text, options.package_path)
        except MissingRobotFile as exc:
            raise MissingRobotFile(path, exc.reason, field="urdf") from None
    else:
        urdf = (path.parent / text).resolve()
    ready = raw.get("ready")
    limits = raw.get("joint_speed_limits")
    if limits is not None:
        limits = _number_list(limits, None, path, "joint_speed_limits")
        if min(limits, default=0.0) <= 0:
            raise RobotModelError(path, f"needs speeds > 0 (rad/s), got {list(limits)}", field="joint_speed_limits")
    return RobotDescription(
        name=str(raw.get("name", name)),
        urdf=urdf,
        end_effector=raw.get("end_effector"),
        base=_number_list(raw.get("base", [0, 0, 0, 0]), 4, path, "base"),  # type: ignore[arg-type]
        ready=None if ready is None else _number_list(ready, None, path, "ready"),
        options=options,
        workspace=_workspace(raw.get("workspace"), path),
        servo=_servo(raw.get("servo"), path),
        joint_speed_limits=limits,
        source=path,
    )


def _fail(source: Path | None, key: str, message: str) -> RobotModelError:
    return RobotModelError(source, message, field=key)


def _axis(value: object, source: Path | None, key: str) -> str:
    text = str(value).strip().lower() if isinstance(value, str) else None
    if text is not None and text in ("x", "y", "z"):
        text = "+" + text
    if text not in AXES:
        raise _fail(source, key, f"needs a local axis, one of {', '.join(AXES)}, got {value!r}")
    return text  # type: ignore[return-value]


def parse_robot_options(raw: dict, source: Path | None, base_dir: Path, prefix: str = "") -> RobotOptions:
    """The :class:`RobotOptions` keys of a robot file's or a scene's ``robot:`` mapping ``raw``.

    Relative paths start from ``base_dir``; ``prefix`` is put before field names in errors (``robot.``).

    Raises:
        RobotModelError: a value of the wrong kind, naming ``source`` and the field.
    """
    def where(key: str) -> str:
        return prefix + key

    folders = raw.get("package_path", []) or []
    if isinstance(folders, str):
        folders = [folders]
    if not (isinstance(folders, list) and all(isinstance(f, str) for f in folders)):
        raise _fail(source, where("package_path"), f"needs a list of folders, got {folders!r}")
    package_path = tuple((base_dir / Path(f).expanduser()).resolve() for f in folders)

    locked_raw = raw.get("locked_joints", {}) or {}
    if not isinstance(locked_raw, dict) or not all(
            isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for k, v in locked_raw.items()):
        raise _fail(source, where("locked_joints"), f"needs a mapping of joint name to value, got {locked_raw!r}")
    locked = tuple((str(k), float(v)) for k, v in locked_raw.items())

    srdf_raw = raw.get("srdf")
    if srdf_raw is not None and not isinstance(srdf_raw, str):
        raise _fail(source, where("srdf"), f"needs the path of an SRDF file, got {srdf_raw!r}")
    srdf = None if srdf_raw is None else _option_path(srdf_raw, base_dir)

    pairs = raw.get("disable_collisions", []) or []
    if not (isinstance(pairs, list) and all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p)
                                            for p in pairs)):
        raise _fail(source, where("disable_collisions"), f"needs a list of [link, link] pairs, got {pairs!r}")

    push_frame = None
    pf = raw.get("push_frame")
    if pf is not None:
        keys = {"parent", "xyz", "rpy", "up", "face", "name", "paddle"}
        if not isinstance(pf, dict) or "parent" not in pf or set(pf) - keys:
            raise _fail(source, where("push_frame"), f"needs a mapping with 'parent' and any of xyz, rpy, up, face, name, "
                        f"paddle, got {pf!r}")
        if not isinstance(pf["parent"], str):
            raise _fail(source, where("push_frame.parent"), f"needs a frame name, got {pf['parent']!r}")
        xyz = _number_list(pf.get("xyz", [0, 0, 0]), 3, source, where("push_frame.xyz"))  # type: ignore[arg-type]
        rpy = _number_list(pf.get("rpy", [0, 0, 0]), 3, source, where("push_frame.rpy"))  # type: ignore[arg-type]
        up = _axis(pf.get("up", "+x"), source, where("push_frame.up"))
        face = _axis(pf.get("face", "+y"), source, where("push_frame.face"))
        if abs(float(np.dot(AXES[up], AXES[face]))) > 0.5:
            raise _fail(source, where("push_frame.face"), f"must be orthogonal to up ({up}), got {face}")
        name = pf.get("name", "push_frame")
        if not isinstance(name, str) or not name:
            raise _fail(source, where("push_frame.name"), f"needs a frame name, got {name!r}")
        paddle = None
        if pf.get("paddle") is not None:
            paddle = _number_list(pf["paddle"], 3, source, where("push_frame.paddle"))
            if min(paddle) <= 0:
                raise _fail(source, where("push_frame.paddle"), f"needs three sides > 0 (m), got {list(paddle)}")
        push_frame = PushFrame(parent=pf["parent"], xyz=xyz, rpy=rpy, up=up, face=face, name=name,  # type: ignore[arg-type]
                               paddle=paddle)  # type: ignore[arg-type]
    return RobotOptions(package_path=package_path, locked_joints=locked, srdf=srdf,
                        disable_collisions=tuple((a, b) for a, b in pairs), push_frame=push_frame)


def _option_path(text: str, base_dir: Path) -> str:
    """A file an option names: a ``package://`` URI (kept unresolved until the robot loads), else the absolute path
    of a path from ``base_dir``."""
    if text.startswith(PACKAGE_SCHEME):
        return text
    return str((base_dir / Path(text).expanduser()).resolve())


def resolve_robot_path(path: Path | str, package_path: Sequence[Path]) -> Path:
    """``path`` itself, or the file a ``package://`` URI names (searched first in ``package_path``).

    Raises:
        MissingRobotFile: the package is in none of the folders searched (the message lists them).
    """
    text = str(path)
    if not text.startswith(PACKAGE_SCHEME):
        return Path(path)
    try:
        return resolve_package_uri(text, package_search_path(package_path))
    except PackageNotFound as exc:
        raise MissingRobotFile(None, str(exc)) from None
