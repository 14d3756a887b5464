"""Where ``package://NAME/...`` URIs of robot descriptions point: the folders that hold ROS-style packages.

A URDF names its meshes, and a scene may name its URDF, as ``package://NAME/rest``: the file
``rest`` inside the package ``NAME``. The package is looked for in a folder ``D/NAME`` for each
folder ``D`` of the search path, in this order:

1. the folders the scene or robot file lists (``robot.package_path``);
2. the folders of the ``ROS_PACKAGE_PATH`` environment variable;
3. ``share/`` of each prefix in ``AMENT_PREFIX_PATH`` (a sourced ROS 2 workspace);
4. ``cmeel.prefix/share/`` of each ``sys.path`` folder: robot packages installed from PyPI with
   cmeel, such as ``example-robot-data`` (``pip install example-robot-data``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Iterable, Sequence

__all__ = ["PACKAGE_SCHEME", "package_search_path", "resolve_package_uri", "PackageNotFound"]

PACKAGE_SCHEME = "package://"


class PackageNotFound(FileNotFoundError):
    """A ``package://`` URI whose package is in none of the search folders; the message lists them."""


def _env_folders(variable: str, suffix: str = "") -> list[Path]:
    value = os.environ.get(variable, "")
    return [Path(p) / suffix if suffix else Path(p) for p in value.split(os.pathsep) if p]


def package_search_path(extra: Sequence[str | os.PathLike] = ()) -> tuple[Path, ...]:
    """The folders searched for ``package://`` packages, ``extra`` first, existing folders only, without repeats."""
    candidates: list[Path] = [Path(p) for p in extra]
    candidates += _env_folders("ROS_PACKAGE_PATH")
    candidates += _env_folders("AMENT_PREFIX_PATH", "share")
    candidates += [Path(p) / "cmeel.prefix" / "share" for p in sys.path if p]
    seen: set[Path] = set()
    folders: list[Path] = []
    for c in candidates:
        try:
            r = c.expanduser().resolve()
        except OSError:
            continue
        if r not in seen and r.is_dir():
            seen.add(r)
            folders.append(r)
    return tuple(folders)


def _describe(folders: Iterable[Path]) -> str:
    shown = [str(f) for f in folders]
    return ", ".join(shown) if shown else "no folders"


def resolve_package_uri(uri: str, folders: Sequence[Path]) -> Path:
    """The file a ``package://NAME/rest`` URI names, found in ``folders`` (see :func:`package_search_path`).

    Raises:
        PackageNotFound: no folder holds ``NAME/rest``; the message names the package, the folders
            searched and how to add one.
    """
    if not uri.startswith(PACKAGE_SCHEME):
        raise ValueError(f"not a package:// URI: {uri!r}")
    rest = uri[len(PACKAGE_SCHEME):]
    package = rest.split("/", 1)[0]
    for folder in folders:
        candidate = folder / rest
        if candidate.exists():
            return candidate.resolve()
    hint = " (it is the extra 'arms': pip install 'whole-arm-rearrangement[arms]', or pip install example-robot-data)" \
        if package == "example-robot-data" else ""
    raise PackageNotFound(f"{uri}: package {package!r} is in none of the folders searched ({_describe(folders)}); "
                          f"add the folder that holds it to robot.package_path or ROS_PACKAGE_PATH{hint}")
