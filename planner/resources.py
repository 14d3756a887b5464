"""Where the shipped data lives: robot models, meshes and scenes.

In a source checkout (or an editable install) the data is read from the repository's
top-level ``static/`` and ``scenes/`` folders. A wheel carries copies of both under
``planner/_data/`` (see ``pyproject.toml``), with the same relative layout, so a scene's
relative path to a shipped mesh (``../static/meshes/bowl.stl``) resolves in both.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["data_root", "static_dir", "scenes_dir", "robots_dir", "shipped_robot_names", "shipped_scenes"]

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_root() -> Path:
    """Return the folder that holds ``static/`` and ``scenes/``."""
    checkout = _PACKAGE_DIR.parent
    if (checkout / "static" / "robots").is_dir():
        return checkout
    return _PACKAGE_DIR / "_data"


def static_dir() -> Path:
    """Return the folder of shipped assets (robots, meshes)."""
    return data_root() / "static"


def scenes_dir() -> Path:
    """Return the folder of shipped scene files."""
    return data_root() / "scenes"


def robots_dir() -> Path:
    """Return the folder of shipped robot models, one sub-folder per robot."""
    return static_dir() / "robots"


def shipped_robot_names() -> list[str]:
    """Return the names of the shipped robot models (``static/robots/<name>/robot.yaml``)."""
    return sorted(p.parent.name for p in robots_dir().glob("*/robot.yaml"))


def shipped_scenes() -> list[Path]:
    """Return the shipped scene files, sorted by name."""
    return sorted(scenes_dir().glob("*.yaml"))
