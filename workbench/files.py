"""The workbench's files: scenes in one folder, plans in another, and nothing else.

Every name the browser sends goes through :func:`check_name`, so a file is always a plain
name inside its folder (no separators, no ``..``, no hidden files). Uploaded plans are parsed
in memory; the meshes and robot models they refer to must lie inside the project's data
folders, so an uploaded file cannot make the server read anything else.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from planner import (
    PlanFileError,
    PlanResult,
    RearrangementError,
    Scene,
    data_root,
    load_plan,
    load_scene,
    plan_from_dict,
    save_plan,
    save_scene,
    scenes_dir,
)

__all__ = ["Workspace", "WorkspaceError", "check_name"]

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\- ]{0,79}$")
MAX_UPLOAD_BYTES = 50 * 1024 * 1024


class WorkspaceError(RearrangementError):
    """A file name the workbench refuses, or a file that exists and may not be overwritten."""


def check_name(name: str, suffix: str, what: str) -> str:
    """Return ``name`` with ``suffix`` (``.yaml``/``.json``) appended if absent; refuse path-like names."""
    raw = str(name).strip()
    raw = raw.removesuffix(suffix)
    if not raw or not _NAME.match(raw) or ".." in raw:
        raise WorkspaceError(f"{what} name {name!r}: use letters, digits, '_', '-', '.' and spaces only "
                             f"(no folders, no leading dot)")
    return raw + suffix


class Workspace:
    """The folders the workbench may read and write: ``scenes`` and ``plans``."""

    def __init__(self, scenes: str | Path | None = None, plans: str | Path | None = None) -> None:
        self.scenes = Path(scenes if scenes is not None else scenes_dir()).resolve()
        self.plans = Path(plans if plans is not None else self.scenes.parent / "plans").resolve()
        if not self.scenes.is_dir():
            raise WorkspaceError(f"{self.scenes}: the scenes folder does not exist")
        self.readable_roots = tuple({self.scenes, self.plans, data_root().resolve()})

    # ------------------------------------------------------------------ scenes
    def scene_names(self) -> list[str]:
        """Return the scene file names in the scenes folder, sorted."""
        return sorted(p.name for p in self.scenes.glob("*.yaml") if p.is_file())

    def scene_path(self, name: str) -> Path:
        """Return the path of the scene called ``name`` (checked) inside the scenes folder."""
        return self._inside(self.scenes, check_name(name, ".yaml", "scene"))

    def load_scene(self, name: str) -> Scene:
        """Load and validate a scene of the scenes folder."""
        return load_scene(self.scene_path(name))

    def save_scene(self, scene: Scene, name: str, *, overwrite: bool = False) -> Path:
        """Write ``scene`` as ``name`` into the scenes folder, atomically; refuse to overwrite unless told."""
        path = self.scene_path(name)
        if path.exists() and not overwrite:
            raise WorkspaceError(f"{path.name} exists: confirm to overwrite it")
        return save_scene(scene, path)

    # ------------------------------------------------------------------ plans
    def plan_names(self) -> list[str]:
        """Return the plan file names in the plans folder, sorted (none if it does not exist yet)."""
        return sorted(p.name for p in self.plans.glob("*.json") if p.is_file()) if self.plans.is_dir() else []

    def plan_path(self, name: str) -> Path:
        """Return the path of the plan called ``name`` (checked) inside the plans folder."""
        return self._inside(self.plans, check_name(name, ".json", "plan"))

    def load_plan(self, name: str) -> PlanResult:
        """Load and validate a plan of the plans folder."""
        path = self.plan_path(name)
        self._check_references(json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}, path)
        return load_plan(path)

    def save_plan(self, plan: PlanResult, name: str, *, overwrite: bool = False) -> Path:
        """Write a plan into the plans folder (created if needed), atomically."""
        path = self.plan_path(name)
        if path.exists() and not overwrite:
            raise WorkspaceError(f"{path.name} exists: confirm to overwrite it")
        self.plans.mkdir(parents=True, exist_ok=True)
        return save_plan(plan, path)

    def plan_from_upload(self, filename: str, content: bytes) -> PlanResult:
        """Parse an uploaded plan file in memory; its relative paths resolve from the plans folder."""
        shown = Path(str(filename)).name or "upload"
        if len(content) > MAX_UPLOAD_BYTES:
            raise PlanFileError(f"{shown}: larger than {MAX_UPLOAD_BYTES // 2**20} MiB")
        try:
            data = json.loads(content.decode("utf-8"))
        except UnicodeDecodeError:
            raise PlanFileError(f"{shown}: not a text file") from None
        except json.JSONDecodeError as exc:
            raise PlanFileError(f"{shown}: line {exc.lineno}, column {exc.colno}: not valid JSON ({exc.msg})") from None
        where = self.plans / shown
        self._check_references(data, where)
        return plan_from_dict(data, where)

    def listings(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The scene file names and the plan file names, as the dropdowns list them (cheap: for a poll)."""
        return tuple(self.scene_names()), tuple(self.plan_names())

    # ------------------------------------------------------------------ guards
    def _inside(self, folder: Path, filename: str) -> Path:
        path = (folder / filename).resolve()
        if path.parent != folder:
            raise WorkspaceError(f"{filename!r} is not inside {folder}")
        return path

    def _check_references(self, data: Any, where: Path) -> None:
        """Refuse a plan whose scene points at files (meshes, URDF) outside the project's folders."""
        scene = data.get("scene") if isinstance(data, dict) else None
        if not isinstance(scene, dict):
            return
        refs: list[tuple[str, Any]] = []
        robot = scene.get("robot")
        if isinstance(robot, dict) and "urdf" in robot:
            refs.append(("scene.robot.urdf", robot["urdf"]))
        for key in ("objects", "obstacles"):
            items = scene.get(key)
            for i, item in enumerate(items if isinstance(items, list) else []):
                if isinstance(item, dict) and "mesh" in item:
                    refs.append((f"scene.{key}[{i}].mesh", item["mesh"]))
        for field, value in refs:
            path = (where.parent / str(value)).resolve()
            if not any(path.is_relative_to(root) for root in self.readable_roots):
                raise PlanFileError(f"{where.name}: {field}: refers to a file outside the project's scenes, plans "
                                    f"and assets, got {value!r}")
