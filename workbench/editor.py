"""Scene editing behind the workbench's controls, as plain Python (no viser).

:class:`SceneEditor` holds the scene being edited as a scene-file mapping and applies the
edits a user makes: it clamps every value it receives (a browser's gizmo limits are no
guarantee), keeps names unique, and re-validates after each edit with the planner's own scene
parser, collision checker and start checks (:func:`planner.check_start`: the hand on the push
plane, the goal within reach), so what the workbench calls valid is exactly what the planner
accepts. An invalid edit is kept (the user sees it in red with the reason) but cannot be
planned from.

The start checks cost up to ~0.15 s (inverse kinematics for the goal's reach), too much for
every message of a drag: inside :meth:`SceneEditor.quick` an edit runs only the parser and the
collision checker and leaves the validity *unchecked* (never ok); :meth:`SceneEditor.check`
(the end of the drag, Plan) finishes it.

The workbench rounds what it is sent with :func:`rounded` before it edits (and the editor rounds
the joints it solves for when the hand is dragged), so saved files hold ``0.72``, not
``0.7200000000000001``; the editor's own methods store what they are given.
"""

from __future__ import annotations

import contextlib
import copy
import json
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from planner import (
    PALETTE,
    PRESSURES,
    CollisionWorld,
    ContactKind,
    InvalidStateError,
    Propagator,
    RearrangementError,
    Scene,
    SceneError,
    build_robot,
    check_start,
    is_hex_color,
    scene_from_dict,
    scene_to_dict,
    wrap_angle,
)
from planner.scene import ShapeKind

__all__ = ["DECIMALS", "DEFAULT_SIZES", "EditError", "SceneEditor", "Validity", "rounded", "scene_key"]

DEFAULT_SIZES = {ShapeKind.BOX: [0.08, 0.08, 0.15], ShapeKind.CYLINDER: [0.04, 0.15]}
"""Sizes of new objects: box ``[sx, sy, sz]``, cylinder ``[radius, height]`` (m)."""
DECIMALS = {"length": 4, "angle": 3, "joint": 5, "property": 4}
"""Decimals values set in the GUI are stored with: lengths 0.1 mm, object angles 1 mrad, masses and
frictions 1e-4. Joints keep 1e-5 rad: rounded to 1e-3 rad, a hand placed on the push plane ends up to
1.5 mm off it, beyond the planner's tolerance of 1 mm (measured over 40 placements of the wam7)."""
_MIN_SIZE, _MAX_SIZE = 0.005, 1.0
_ARM_FIRST = (ContactKind.LINK_OBJECT, ContactKind.LINK_TABLE, ContactKind.LINK_OBSTACLE, ContactKind.LINK_LINK)
"""Penetrations whose first body is a link of the arm."""
_OBJECT_FIELD = re.compile(r"objects\[(\d+)\]")


def rounded(value: float, quantity: str) -> float:
    """``value`` rounded to the stored precision of ``quantity`` (a key of :data:`DECIMALS`); -0.0 becomes 0.0."""
    return float(round(float(value), DECIMALS[quantity])) + 0.0


def scene_key(scene: Scene) -> str:
    """What a plan's scene and the edited one are compared by (a stale plan): the scene as a file holds it, its name
    left out (saving renames the scene, and changes nothing planned)."""
    d = scene_to_dict(scene, portable=True)
    d.pop("name", None)
    return json.dumps(d, sort_keys=True, default=str)


class EditError(RearrangementError):
    """An edit the workbench refuses (an unknown object, a duplicate name, a bad number)."""


@dataclass(frozen=True)
class Validity:
    """Whether the edited scene can be planned from; if not, why, and which parts to show in red.

    ``checked`` is False while the planner's start checks have not run on the current edit
    (during a drag): ``ok`` is then False too, with no ``reason``.
    """

    ok: bool
    reason: str = ""
    objects: frozenset[str] = field(default_factory=frozenset)
    links: frozenset[str] = field(default_factory=frozenset)
    goal: bool = False
    checked: bool = True




def _finite(value: Any, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise EditError(f"{what}: needs a number, got {value!r}") from None
    if not math.isfinite(v):
        raise EditError(f"{what}: needs a finite number, got {value!r}")
    return v


class SceneEditor:
    """The scene being edited, its validity, and every edit the workbench offers.

    ``data`` is the scene as a scene-file mapping (paths relative to ``base_dir``); ``scene`` the
    last version that parsed (None if the current one does not); ``validity`` is kept current
    after every edit; ``modified`` tells whether ``data`` differs from what was loaded or saved.
    """

    def __init__(self, scene: Scene, base_dir: str | Path | None = None) -> None:
        self.base_dir = Path(base_dir) if base_dir is not None else (scene.source.parent if scene.source else Path.cwd())
        self._world_key: str | None = None
        self._world: CollisionWorld | None = None
        self._propagator_key: str | None = None
        self._propagator: Propagator | None = None
        self._start_key: str | None = None   # the data the planner's start checks last ran on...
        self._start_refusal: InvalidStateError | None = None   # ...and what they said (None: accepted)
        self._quick = 0
        self.load(scene)

    # ------------------------------------------------------------------ whole scenes
    def load(self, scene: Scene) -> None:
        """Replace the edited scene."""
        self.data: dict = scene_to_dict(scene, self.base_dir)
        self._deleted: list[tuple[int, dict, str | None]] = []   # deleted objects (index, data, goal object before)
        self.scene: Scene | None = scene
        self._last_drawable: Scene = scene
        self.robot = build_robot(scene)
        self._saved = self._key()
        self.revalidate()

    @property
    def modified(self) -> bool:
        """Whether the edited scene differs from the one loaded or last saved."""
        return self._key() != self._saved

    def mark_saved(self, name: str) -> None:
        """The edited scene was saved as ``name``: it is the scene's name now, and nothing is unsaved."""
        self.data["name"] = name
        if self.scene is not None:
            self.scene = replace(self.scene, name=name)
        self._saved = self._key()

    def current(self) -> Scene:
        """Return the edited scene, or raise :class:`EditError` with the reason it cannot be used."""
        if not self.check().ok or self.scene is None:
            raise EditError(self.validity.reason)
        return self.scene

    def _key(self) -> str:
        return json.dumps(self.data, sort_keys=True, default=str)

    @property
    def name(self) -> str:
        return str(self.data.get("name", "scene"))

    @property
    def object_names(self) -> list[str]:
        return [o["name"] for o in self.data["objects"]]

    @property
    def goal_object(self) -> str | None:
        return self.data["goal"].get("object")

    @property
    def start(self) -> np.ndarray:
        """The arm's start configuration (nq,)."""
        return np.asarray(self.data["robot"]["start"], dtype=float)

    def object(self, name: str) -> dict:
        """The mapping of the movable object ``name`` (a live reference; edit through the methods)."""
        for o in self.data["objects"]:
            if o["name"] == name:
                return o
        raise EditError(f"no movable object called {name!r} (objects: {', '.join(self.object_names) or 'none'})")

    def poses(self) -> np.ndarray:
        """(M, 3) object poses [x, y, θ] in the world, as edited."""
        return np.array([o["pose"] for o in self.data["objects"]], dtype=float).reshape(-1, 3)

    # ------------------------------------------------------------------ placing things
    def _clamp_xy(self, x: float, y: float) -> tuple[float, float]:
        t = self.data["table"]
        cx, cy = t["position"]
        hx, hy = t["size"][0] / 2, t["size"][1] / 2
        return float(np.clip(x, cx - hx, cx + hx)), float(np.clip(y, cy - hy, cy + hy))

    def move_object(self, name: str, x: float, y: float, theta: float) -> tuple[float, float, float]:
        """Move an object; its centre is clamped onto the table and θ wrapped to [-π, π). Returns the pose."""
        o = self.object(name)
        cx, cy = self._clamp_xy(_finite(x, f"{name}.x"), _finite(y, f"{name}.y"))
        o["pose"] = [cx, cy, wrap_angle(_finite(theta, f"{name}.theta"))]
        self.revalidate()
        return tuple(o["pose"])  # type: ignore[return-value]

    def move_goal(self, x: float, y: float) -> tuple[float, float]:
        """Move the goal region's centre (clamped onto the table). Returns it."""
        self._object_goal()["position"] = list(self._clamp_xy(_finite(x, "goal.x"), _finite(y, "goal.y")))
        self.revalidate()
        return tuple(self.data["goal"]["position"])  # type: ignore[return-value]

    def set_goal_radius(self, radius: float) -> float:
        """Set the goal region's radius, clamped to [1 cm, the table's larger side]."""
        r = _finite(radius, "goal.radius")
        self._object_goal()["radius"] = float(np.clip(r, 0.01, max(self.data["table"]["size"])))
        self.revalidate()
        return self.data["goal"]["radius"]

    def set_goal_object(self, name: str) -> None:
        """Make ``name`` the object that must reach the goal region."""
        self.object(name)
        self._object_goal()["object"] = name
        self.revalidate()

    def _object_goal(self) -> dict:
        goal = self.data["goal"]
        if "object" not in goal:
            raise EditError("this scene's goal is an arm configuration, not an object in a region")
        return goal

    # ------------------------------------------------------------------ the arm
    def set_joint(self, index: int, value: float) -> float:
        """Set one joint of the start configuration, clamped to its limits. Returns the value."""
        if not 0 <= int(index) < self.robot.nq:
            raise EditError(f"joint index {index} out of range (the arm has {self.robot.nq} joints)")
        v = float(np.clip(_finite(value, f"joint {index}"), self.robot.lower[index], self.robot.upper[index]))
        self.data["robot"]["start"][int(index)] = v
        self.revalidate()
        return v

    def set_start(self, q: np.ndarray) -> np.ndarray:
        """Set the whole start configuration, clamped to the joint limits."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nq,) or not np.all(np.isfinite(q)):
            raise EditError(f"start configuration: needs {self.robot.nq} finite joint values, got {q.tolist()!r}")
        self.data["robot"]["start"] = np.clip(q, self.robot.lower, self.robot.upper).tolist()
        self.revalidate()
        return self.start

    def hand_position(self) -> np.ndarray:
        """World position (3,) of the end effector at the start configuration."""
        return self.robot.frame_pose(self.robot.end_effector, self.start)[:3, 3].copy()

    def drag_hand(self, x: float, y: float) -> bool:
        """Move the hand on the push plane towards (x, y), paddle upright, with the planner's projection.

        Returns whether the hand got there; if not, it stops at the reachable point nearest the
        path (the arm never leaves the plane). The joints are stored rounded (:data:`DECIMALS`).
        """
        propagator = self._propagator_for()
        q, ok = propagator.place_hand(self.start, np.array([_finite(x, "hand.x"), _finite(y, "hand.y")]))
        self.set_start(np.array([rounded(v, "joint") for v in q]))
        return ok

    def _propagator_for(self) -> Propagator:
        key = json.dumps([self.data["robot"], self.data["table"], self.data.get("push_height")], sort_keys=True, default=str)
        if self._propagator is None or key != self._propagator_key:
            # Only the arm, the table and the plane matter for placing the hand: parse those alone,
            # so the hand can be moved while some object is still misplaced.
            probe = {**self.data, "objects": [], "obstacles": [], "goal": {"robot": self.data["robot"]["start"]}}
            try:
                self._propagator = Propagator(self._parse(probe))
            except SceneError as exc:
                raise EditError(f"cannot place the hand: {exc}") from None
            self._propagator_key = key
        return self._propagator

    # ------------------------------------------------------------------ objects
    def _unique_name(self, stem: str) -> str:
        taken = set(self.object_names) | {o["name"] for o in self.data.get("obstacles", []) or []} | set(self.robot.link_names)
        i = 1
        while f"{stem}{i}" in taken:
            i += 1
        return f"{stem}{i}"

    def add_object(self, shape: str) -> str:
        """Add a box or a cylinder at the first free spot on the table (row by row); return its name."""
        if shape not in DEFAULT_SIZES:
            raise EditError(f"shape: needs one of {', '.join(DEFAULT_SIZES)}, got {shape!r}")
        name = self._unique_name(shape)
        colour = PALETTE[len(self.data["objects"]) % len(PALETTE)]
        item = {"name": name, "shape": str(shape), "size": list(DEFAULT_SIZES[shape]), "pose": [0.0, 0.0, 0.0], "color": colour}
        self.data["objects"].append(item)
        t = self.data["table"]
        (cx, cy), (sx, sy) = t["position"], t["size"]
        spots = [(x, y) for y in np.linspace(cy + sy / 2 - 0.08, cy - sy / 2 + 0.08, 7)
                 for x in np.linspace(cx + sx / 2 - 0.08, cx - sx / 2 + 0.08, 5)]
        with self.quick():  # collisions decide the spot; the start checks run once, at the end
            for x, y in spots:
                item["pose"] = [rounded(x, "length"), rounded(y, "length"), 0.0]
                if name not in self.revalidate().objects:
                    break
            else:
                item["pose"] = [float(cx), float(cy), 0.0]
                self.revalidate()
        self.check()
        return name

    def delete_object(self, name: str) -> None:
        """Delete a movable object; if it was the goal object, the first remaining object takes its place."""
        self.object(name)
        if len(self.data["objects"]) == 1:
            raise EditError(f"cannot delete {name!r}: a scene needs at least one movable object (the goal object)")
        index = self.object_names.index(name)
        self._deleted.append((index, copy.deepcopy(self.object(name)), self.data["goal"].get("object")))
        self.data["objects"] = [o for o in self.data["objects"] if o["name"] != name]
        if self.data["goal"].get("object") == name:
            self.data["goal"]["object"] = self.data["objects"][0]["name"]
        self.revalidate()

    @property
    def last_deleted(self) -> str | None:
        """The name of the object :meth:`undo_delete` would bring back, or None."""
        return self._deleted[-1][1]["name"] if self._deleted else None

    def undo_delete(self) -> str:
        """Bring back the last deleted object where it was (and as the goal object, if it was); return its name."""
        if not self._deleted:
            raise EditError("nothing to undo: no object has been deleted from this scene")
        index, data, goal = self._deleted[-1]
        if data["name"] in set(self.object_names) | {x["name"] for x in self.data.get("obstacles", []) or []}:
            raise EditError(f"cannot bring back {data['name']!r}: another object has its name now; rename that one first")
        self._deleted.pop()
        self.data["objects"].insert(min(index, len(self.data["objects"])), data)
        if goal == data["name"] and "object" in self.data["goal"]:
            self.data["goal"]["object"] = data["name"]
        self.revalidate()
        return data["name"]

    def rename_object(self, name: str, new: str) -> str:
        """Rename a movable object (and the goal, if it names it). Returns the new name."""
        o = self.object(name)
        new = str(new).strip()
        if not new or not re.match(r"^[A-Za-z0-9_\-]{1,40}$", new):
            raise EditError(f"name {new!r}: use 1-40 letters, digits, '_' or '-'")
        if new == name:
            return new
        taken = set(self.object_names) | {x["name"] for x in self.data.get("obstacles", []) or []}
        if new in taken:
            raise EditError(f"name {new!r}: another object already has it")
        if new in self.robot.link_names:
            raise EditError(f"name {new!r}: the arm has a link of that name; choose another")
        o["name"] = new
        if self.data["goal"].get("object") == name:
            self.data["goal"]["object"] = new
        self.revalidate()
        return new

    def resize_object(self, name: str, size: list[float]) -> list[float]:
        """Set a box's [sx, sy, sz] or a cylinder's [radius, height] (m), each clamped to [5 mm, 1 m]."""
        o = self.object(name)
        if o["shape"] not in DEFAULT_SIZES:
            raise EditError(f"{name}: a {o['shape']} object cannot be resized here (edit its scene file)")
        want = len(DEFAULT_SIZES[o["shape"]])
        values = [_finite(v, f"{name}.size") for v in size]
        if len(values) != want:
            raise EditError(f"{name}.size: needs {want} numbers, got {size!r}")
        o["size"] = [float(np.clip(v, _MIN_SIZE, _MAX_SIZE)) for v in values]
        self.revalidate()
        return o["size"]

    def set_property(self, name: str, key: str, value: Any) -> Any:
        """Set an object's ``mass`` (kg, > 0), ``friction``/``contact_friction`` (≥ 0), ``pressure`` or ``color``."""
        o = self.object(name)
        if key == "mass":
            v: Any = _finite(value, f"{name}.mass")
            if v <= 0:
                raise EditError(f"{name}.mass: needs a positive number (kg), got {value!r}")
        elif key in ("friction", "contact_friction"):
            v = _finite(value, f"{name}.{key}")
            if v < 0:
                raise EditError(f"{name}.{key}: needs a number >= 0, got {value!r}")
        elif key == "pressure":
            if value not in PRESSURES:
                raise EditError(f"{name}.pressure: needs one of {', '.join(PRESSURES)}, got {value!r}")
            v = value
        elif key == "color":
            v = str(value)
            if not is_hex_color(v):
                raise EditError(f"{name}.color: needs '#rrggbb', got {value!r}")
        else:
            raise EditError(f"unknown object property {key!r}")
        o[key] = v
        self.revalidate()
        return v

    def display_scene(self) -> Scene:
        """A scene to draw the current edit with, even when it is invalid.

        An object whose footprint overhangs the table makes the scene invalid, but must still be
        drawn (in red): parse a copy on a table large enough to hold everything, then put the
        real table back. Falls back to the last scene that parsed.
        """
        if self.scene is not None:
            return self.scene
        relaxed = copy.deepcopy(self.data)
        relaxed["table"]["size"] = [max(self.data["table"]["size"]) * 20] * 2
        try:
            scene = self._parse(relaxed)
        except SceneError:
            return self._last_drawable
        t = self.data["table"]
        return replace(scene, table=replace(scene.table, size=tuple(float(v) for v in t["size"])))

    # ------------------------------------------------------------------ validation
    def _parse(self, data: dict) -> Scene:
        return scene_from_dict(copy.deepcopy(data), source=None, base_dir=self.base_dir)

    @contextlib.contextmanager
    def quick(self) -> Iterator[None]:
        """Within: edits run only the parser and the collision checker (a drag's updates); see :meth:`check`."""
        self._quick += 1
        try:
            yield
        finally:
            self._quick -= 1

    def revalidate(self) -> Validity:
        """Re-check the edited scene: the scene rules, collisions at the start state, then the planner's start checks."""
        try:
            scene = self._parse(self.data)
        except SceneError as exc:
            self.scene = None
            names = frozenset(self.object_names[int(i)] for i in _OBJECT_FIELD.findall(exc.field or "")
                              if int(i) < len(self.object_names))
            reason = f"{', '.join(sorted(names))}: {exc}" if names else str(exc)
            self.validity = Validity(False, reason, names, goal=(exc.field or "").startswith("goal"))
            return self.validity
        self.scene = self._last_drawable = scene
        world = self._world_for(scene)
        violations = world.violations(np.asarray(scene.robot.start), scene.start_poses())
        if violations:
            objects = {n for v in violations for n in (v.a, v.b) if n in scene.object_names}
            links = {v.a for v in violations if v.kind in _ARM_FIRST}
            links |= {v.b for v in violations if v.kind == ContactKind.LINK_LINK}
            reason = "; ".join(v.describe(world.settings.penetration_tolerance) for v in violations[:3])
            if len(violations) > 3:
                reason += f"; and {len(violations) - 3} more"
            self.validity = Validity(False, f"invalid start: {reason}", frozenset(objects), frozenset(links))
            return self.validity
        self.validity = Validity(False, checked=False)
        return self.validity if self._quick else self.check()

    def check(self) -> Validity:
        """Finish the validity of the current edit: run the planner's start checks if they have not run on it."""
        if self.validity.checked:
            return self.validity
        assert self.scene is not None
        key = self._key()
        if key != self._start_key:
            try:
                check_start(self.scene)
                self._start_refusal = None
            except InvalidStateError as exc:
                self._start_refusal = exc
            self._start_key = key
        refusal = self._start_refusal
        if refusal is None:
            self.validity = Validity(True)
        else:
            on_start = refusal.field == "robot.start"
            hand = frozenset({self.robot.end_effector} & set(self.robot.link_names)) if on_start else frozenset()
            self.validity = Validity(False, f"invalid start: {refusal}", links=hand, goal=refusal.field == "goal.position")
        return self.validity

    def _world_for(self, scene: Scene) -> CollisionWorld:
        """A collision world for the scene's shapes, rebuilt only when shapes (not poses) change."""
        shapes = {k: v for k, v in self.data.items() if k not in ("goal", "name")}
        shapes = {**shapes, "robot": {k: v for k, v in self.data["robot"].items() if k != "start"},
                  "objects": [{k: v for k, v in o.items() if k not in ("pose", "mass", "friction", "contact_friction", "color",
                                                                          "pressure")} for o in self.data["objects"]]}
        key = json.dumps(shapes, sort_keys=True, default=str)
        if self._world is None or key != self._world_key:
            self._world = CollisionWorld(scene)
            self._world_key = key
        return self._world
