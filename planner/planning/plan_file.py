"""Plan files: JSON, ``format: rearrangement-plan/1``.

Fields: ``format``, ``scene`` (the whole scene, as in a scene file; paths relative to the plan
file), ``algorithm``, ``seed``, ``success``, ``plan_time``, ``joint_names``, ``object_names``,
``states`` (one per physics step: ``{t, q, objects: [[x, y, θ], …], contacts: [[link, object], …]}``),
``actions`` (``{velocity, yaw_rate, duration, nullspace, start, end}``: the state indices each
action spans), ``stats`` and ``settings`` (the planner settings, physics included, that the plan
was made with: it replays and is shortcut under them; a file without them was written before
they were recorded and replays under :data:`LEGACY_SETTINGS`). Floats are written with full precision (``repr``), so a loaded plan
replays to the last bit. Saving is atomic; loading rejects a malformed file with one line.
"""

from __future__ import annotations

import gzip
import json
import math
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from ..collision import CollisionBackend, PatchEnds
from ..errors import PhysicsUnavailable, RearrangementError, _NotFound
from ..physics import ContactNormals, Engine, PhysicsSettings, Pseudoinverse, QuasistaticSolve
from ..scene import Scene, joint_names, scene_from_dict, scene_to_dict
from ..util import atomic_write_bytes, code_version
from .propagation import Action
from .settings import PlannerSettings, settings_from_dict, settings_to_dict
from .types import PlanAction, PlanResult, PlanState, PlanStats, StopReason

__all__ = ["LEGACY_SETTINGS", "PLAN_FORMAT", "PlanFileError", "MissingPlanFile", "save_plan", "load_plan", "plan_to_dict", "plan_from_dict"]

PLAN_FORMAT = "rearrangement-plan/1"


class PlanFileError(RearrangementError):
    """A plan file is missing, not JSON, of another format, or malformed (a :class:`ValueError`)."""


class MissingPlanFile(PlanFileError, _NotFound):
    """A plan file that does not exist: a :class:`PlanFileError` and a :class:`FileNotFoundError`."""

    def __init__(self, message: str, filename: str | Path) -> None:
        super().__init__(message)
        self._not_found(filename)

    def __reduce__(self):
        return type(self), (self.args[0], self.filename)


def plan_to_dict(plan: PlanResult) -> dict:
    """Return the plan as plain values (the JSON document; its scene names files so that it loads wherever it is moved).

    Raises:
        PhysicsUnavailable: a loaded plan whose physics this release lacks (its settings would be lost).
    """
    if plan.unavailable:
        raise PhysicsUnavailable(f"not saved: {plan.unavailable}")
    return {
        "format": PLAN_FORMAT,
        "scene": scene_to_dict(plan.scene, portable=True),  # loads wherever the plan file is moved
        "algorithm": plan.algorithm,
        "seed": plan.seed,
        "success": bool(plan.success),
        "reason": plan.detail or plan.reason.value,
        "plan_time": float(plan.plan_time),
        "joint_names": list(joint_names(plan.scene.robot)),
        "object_names": list(plan.scene.object_names),
        "states": [{"t": float(s.t), "q": np.asarray(s.q, float).tolist(), "objects": np.asarray(s.poses, float).tolist(),
                    "contacts": [list(c) for c in s.contacts]} for s in plan.states],
        "actions": [dict(a.action.to_dict(), start=a.start, end=a.end) for a in plan.actions],
        "stats": {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in plan.stats.to_dict().items()},
        **({"settings": settings_to_dict(plan.settings)} if plan.settings is not None else {}),
        **({"written_by": plan.written_by} if plan.written_by is not None else {}),
    }


def save_plan(plan: PlanResult, path: str | Path, *, fsync: bool = False) -> Path:
    """Write the plan to ``path`` as JSON, atomically (gzip-compressed when ``path`` ends in ``.gz``, with no time
    stamp, so the same plan gives the same bytes); return the path. ``fsync``: on disk before it returns."""
    p = Path(path)
    folder = p.parent.resolve()
    if not folder.is_dir():
        raise PlanFileError(f"{p}: folder does not exist: {folder}")
    text = json.dumps(plan_to_dict(plan), indent=1)
    data = gzip.compress(text.encode("utf-8"), mtime=0) if p.suffix == ".gz" else text.encode("utf-8")
    try:
        atomic_write_bytes(p, data, fsync=fsync)
    except OSError as exc:
        raise PlanFileError(f"{p}: cannot write the file ({exc.strerror or type(exc).__name__})") from None
    return p


def _fail(path: Path, field: str, message: str) -> PlanFileError:
    return PlanFileError(f"{path}: {field}: {message}")


def _numbers(path: Path, field: str, value: Any, n: int | None) -> list[float]:
    ok = isinstance(value, list) and (n is None or len(value) == n) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    if not ok:
        want = f"{n} numbers" if n is not None else "a list of numbers"
        shown = json.dumps(value)
        raise _fail(path, field, f"needs {want}, got {shown if len(shown) < 80 else shown[:77] + '...'}")
    return [float(v) for v in value]


# ---------------------------------------------------------------------- reading older files
# What a file that does not record a setting was made with: the migration from each earlier state of the physics
# to today's settings. A file recording no settings at all (the first format) takes LEGACY_SETTINGS; a file recording
# some takes, for each setting it lacks, the value of _PHYSICS_BEFORE, with the exceptions _readings names.

LEGACY_SETTINGS = PlannerSettings(goal_margin=0.0, physics=PhysicsSettings(
    contact_normals=ContactNormals.COLLISION, joint_speed_limits=False, collision_backend=CollisionBackend.FCL,
    edge_margin=0.0, pseudoinverse=Pseudoinverse.SVD, engine=Engine.REFERENCE, patch_ends=PatchEnds.FIRST,
    corner_snap=0.0, quasistatic_solve=QuasistaticSolve.NUMPY, portable_math=False, coal_touch=False, epa_repair=False))
"""The settings of plans whose file records none: made before the collision settings existed, with python-fcl and its
contact normals, no joint speed limits, the reference engine with numpy's quasistatic solve and libm's elementary
functions, and every other setting at its default (the defaults now)."""

_PHYSICS_BEFORE = {"collision_backend": "fcl", "edge_margin": 0.0, "pseudoinverse": "svd", "tipping": False,
                   "tipping_safety": 1.0, "tipping_safety_of": [], "tipping_model": "links",
                   "resting_overlaps": False, "engine": "reference", "patch_ends": "first",
                   "corner_snap": 0.0, "quasistatic_solve": "compiled",
                   "portable_math": False, "coal_touch": False, "epa_repair": False}
"""Physics settings added after plan files began to record settings, with the value that a file
recording none of them was made under (python-fcl; an object anywhere over the table; numpy's SVD
pseudoinverse; the reference engine; a patch's first point at each end; corners that keep any pusher's normal;
the compiled quasistatic kernels, or numpy's solve for a file older than them (:func:`_readings`); libm's
elementary functions; the engine's cores touching within 1e-15 m; EPA as it was)."""


def _readings(recorded: dict) -> list[dict]:
    """A file's recorded ``physics`` completed with what it was made under (:data:`_PHYSICS_BEFORE`), one reading
    or, for a file two releases wrote alike, two in the order to try them.

    Three settings arrived after the code they name:

    * the quasistatic solve became a setting long after the compiled kernels replaced numpy's: a file that
      records no ``resting_overlaps`` is older than the kernels (numpy's); one that records it but not
      ``tipping_safety`` was written in the three hours around them, and is read with numpy's, then the kernels';
    * patch ends became a setting after the compiled engine, which took their mean from the start: a file
      made on it that records no ``patch_ends`` was made with the mean (the reference took the first);
    * the compiled engine's cores have touched within 1e-9 m since ``corner_snap`` was added (a file that records it
      touched so), and within 1e-15 m before.
    """
    before = {k: v for k, v in _PHYSICS_BEFORE.items() if k not in recorded}
    window = "quasistatic_solve" in before and "resting_overlaps" in recorded and "tipping_safety" not in recorded
    if "quasistatic_solve" in before and ("resting_overlaps" not in recorded or window):
        before["quasistatic_solve"] = "numpy"
    if "patch_ends" in before and recorded.get("engine") == "compiled":
        before["patch_ends"] = "mean"
    if "coal_touch" in before and "corner_snap" in recorded:
        before["coal_touch"] = True
    first = {**recorded, **before}
    return [first, {**first, "quasistatic_solve": "compiled"}] if window else [first]


def plan_from_dict(data: Any, path: Path) -> PlanResult:
    """Return the plan in a parsed JSON document, validated."""
    if not isinstance(data, dict):
        raise _fail(path, "format", "the file is not a plan (expected a JSON object)")
    if data.get("format") != PLAN_FORMAT:
        raise _fail(path, "format", f"needs {PLAN_FORMAT!r}, got {json.dumps(data.get('format'))}")
    for key in ("scene", "states", "actions", "algorithm", "success"):
        if key not in data:
            raise _fail(path, key, "missing")
    scene: Scene = scene_from_dict(data["scene"], source=path, base_dir=path.parent)
    nq, m = len(scene.robot.start), len(scene.objects)
    if not isinstance(data["states"], list) or (data.get("success") and not data["states"]):
        raise _fail(path, "states", "needs a non-empty list of states (the plan says it succeeded)")
    states = []
    for i, s in enumerate(data["states"]):
        where = f"states[{i}]"
        if not isinstance(s, dict):
            raise _fail(path, where, "needs an object {t, q, objects, contacts}")
        t = _numbers(path, f"{where}.t", [s.get("t")], 1)[0]
        q = _numbers(path, f"{where}.q", s.get("q"), nq)
        objects = s.get("objects")
        if not isinstance(objects, list) or len(objects) != m:
            raise _fail(path, f"{where}.objects", f"needs {m} poses [x, y, theta]")
        poses = [_numbers(path, f"{where}.objects[{j}]", o, 3) for j, o in enumerate(objects)]
        contacts = s.get("contacts", [])
        if not (isinstance(contacts, list) and all(isinstance(c, list) and len(c) == 2 and all(isinstance(x, str) for x in c) for c in contacts)):
            raise _fail(path, f"{where}.contacts", "needs a list of [link, object] pairs")
        states.append(PlanState(t, np.array(q), np.array(poses, dtype=float).reshape(m, 3), tuple(tuple(c) for c in contacts)))
    actions = []
    for i, a in enumerate(data["actions"] if isinstance(data["actions"], list) else []):
        where = f"actions[{i}]"
        if not isinstance(a, dict):
            raise _fail(path, where, "needs an object")
        velocity = _numbers(path, f"{where}.velocity", a.get("velocity"), 2)
        duration = _numbers(path, f"{where}.duration", [a.get("duration")], 1)[0]
        if duration <= 0.0:
            raise _fail(path, f"{where}.duration", f"needs a positive duration (s), got {duration:g}")
        nullspace = _numbers(path, f"{where}.nullspace", a.get("nullspace"), nq)
        yaw = _numbers(path, f"{where}.yaw_rate", [a.get("yaw_rate", 0.0)], 1)[0]
        start, end = a.get("start"), a.get("end")
        if not (isinstance(start, int) and isinstance(end, int) and 0 <= start < end < len(states)):
            raise _fail(path, f"{where}.start", f"needs state indices 0 <= start < end < {len(states)}, got {start}, {end}")
        actions.append(PlanAction(Action((velocity[0], velocity[1]), yaw, duration, tuple(nullspace)), start, end))
    if not isinstance(data["actions"], list):
        raise _fail(path, "actions", "needs a list of actions")
    stats = data.get("stats", {})
    if not isinstance(stats, dict):
        raise _fail(path, "stats", "needs an object of statistics")
    text = str(data.get("reason", ""))
    known = {r.value: r for r in StopReason}
    reason, detail = (known[text], "") if text in known else (StopReason.NO_SOLUTION, text)
    written_by = data.get("written_by")
    if written_by is not None and not isinstance(written_by, str):
        raise _fail(path, "written_by", f"needs a string naming the code that wrote the plan, got {json.dumps(written_by)}")
    unavailable = _unavailable_physics(path, data.get("settings"), written_by)
    alternatives: list[dict] = []
    readings: tuple = ()
    if unavailable:
        settings = None
    elif "settings" in data:
        recorded = data["settings"]
        if isinstance(recorded, dict) and isinstance(recorded.get("physics"), dict):
            # physics settings added after files began to record them: what a file without them was made with
            first, *others = _readings(recorded["physics"])
            alternatives = [{**recorded, "physics": other} for other in others]
            recorded = {**recorded, "physics": first}
        try:
            settings = settings_from_dict(recorded)
            readings = tuple(settings_from_dict(a) for a in alternatives)
        except (ValueError, TypeError) as exc:
            raise _fail(path, "settings", str(exc).removeprefix("settings")) from None
    else:  # written before plan files recorded their settings: the physics of then
        settings = LEGACY_SETTINGS
    return PlanResult(bool(data["success"]), reason, float(data.get("plan_time", 0.0)), str(data["algorithm"]),
                      data.get("seed"), scene, states, actions, PlanStats.from_dict(stats), None, detail, settings,
                      written_by, unavailable, readings)


def _unavailable_physics(path: Path, recorded: Any, written_by: str | None) -> str:
    """Why this release cannot compute a file's physics: settings it records that this release does not have."""
    if not (isinstance(recorded, dict) and isinstance(recorded.get("physics"), dict)):
        return ""
    known = {f.name for f in fields(PhysicsSettings)}
    unknown = sorted(k for k in recorded["physics"] if k not in known)
    if not unknown:
        return ""
    return (f"{path}: written by rearrangement-planner {written_by or '(a release that did not name itself)'}, with physics "
            f"settings {code_version()} does not have ({', '.join('physics.' + k for k in unknown)}): its physics is "
            "not available here; the plan loads, but cannot be replayed or shortcut")


def load_plan(path: str | Path) -> PlanResult:
    """Return the plan in the JSON file ``path`` (gzip-compressed or not), validated (one-line :class:`PlanFileError` otherwise)."""
    p = Path(path)
    if not p.is_file():
        if not p.exists():
            raise MissingPlanFile(f"{p}: no such file", p)
        raise PlanFileError(f"{p}: is a folder, not a plan file")
    raw = p.read_bytes()
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as exc:
            raise PlanFileError(f"{p}: a damaged gzip file ({exc})") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise PlanFileError(f"{p}: not a text file") from None
    except json.JSONDecodeError as exc:
        raise PlanFileError(f"{p}: line {exc.lineno}, column {exc.colno}: not valid JSON ({exc.msg})") from None
    return plan_from_dict(data, p)
