"""Shared by the benchmarks: a one-line description of the machine, the commit, and median timing."""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Callable


def describe() -> str:
    from planner.experiments.bench import cpu_name

    return f"{cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()} {platform.release()}"


def plan_path(folder: Path | str, name: str) -> Path:
    """The plan file ``name`` (without suffix) in ``folder``: ``name.json.gz`` where results/ keeps it compressed,
    else ``name.json`` (also where a new one is written)."""
    packed = Path(folder) / f"{name}.json.gz"
    return packed if packed.exists() else Path(folder) / f"{name}.json"


def plan_stem(path: Path) -> str:
    """A plan file's name without ``.json`` or ``.json.gz``."""
    return path.name.removesuffix(".gz").removesuffix(".json")


def commit() -> str:
    """The checkout's short commit hash, with "+changes" when tracked files differ from it."""
    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True,
                              check=False).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return "unknown"
    return (head or "unknown") + ("+changes" if dirty else "")


def median_seconds(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls (the machines are shared and noisy)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
