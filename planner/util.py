"""Small helpers every module shares: atomic file writes, angle wrapping, string-valued enums, the code's version.

One of each, so that a fix reaches every caller.
"""

from __future__ import annotations

import enum
import math
import os
import tempfile
import threading
import time
from pathlib import Path
from typing import overload

import numpy as np

__all__ = ["atomic_write_text", "wrap_angle", "StrEnum", "exit_with_parent", "code_version"]


def atomic_write_text(path: str | Path, text: str, *, fsync: bool = True) -> Path:
    """Write ``text`` to ``path`` atomically: a temporary file in the same folder, renamed over it.

    A reader never sees a half-written file, and a failure (a full disk, an interrupt) leaves the
    old file as it was. Raises ``OSError`` from the file system (callers turn it into their own
    one-line error); the temporary file is removed on any failure.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


@overload
def wrap_angle(theta: float) -> float: ...
@overload
def wrap_angle(theta: np.ndarray, out: np.ndarray | None = None) -> np.ndarray: ...


def wrap_angle(theta, out=None):
    """Return ``theta`` (rad) wrapped to [-π, π): ``(θ + π) mod 2π − π``, for a float or an array.

    A float already in [-π, π) comes back unchanged (the formula would move it by a rounding
    error: 0.3 to 0.2999999999999998). With an array and ``out`` (which may be ``theta`` itself)
    the formula is applied in place to every element, allocating nothing: the metric wraps (N, M)
    heading differences this way on every query.
    """
    if isinstance(theta, np.ndarray):
        if out is None:
            out = np.empty_like(theta)
        np.add(theta, np.pi, out=out)
        np.mod(out, 2 * np.pi, out=out)
        out -= np.pi
        return out
    theta = float(theta)
    if -math.pi <= theta < math.pi:
        return theta
    return (theta + math.pi) % (2 * math.pi) - math.pi


class StrEnum(str, enum.Enum):
    """An enum whose members are their string values: in f-strings, ``str()`` and JSON alike.

    (``enum.StrEnum`` needs Python 3.11; this package supports 3.10.)
    """

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


def exit_with_parent(interval: float = 0.2, parent: int | None = None) -> None:
    """Make this (child) process exit soon after the process that started it is gone.

    A worker started by ``rearrange bench`` or the workbench calls this first: if its parent is
    killed (SIGTERM from a service manager, SIGKILL, a crash), the worker notices within
    ``interval`` seconds that it has been re-parented and exits at once, instead of computing
    on, unseen, until its budget runs out. Polling ``os.getppid()`` works for any way the
    parent ends and any thread it started the child from. ``parent``: the process id to outlive
    (default: the parent now). A pool's initializer must pass it (``initargs=(0.2, os.getpid())``):
    a spawned worker runs its initializer only after its imports, and a parent killed meanwhile
    has already handed the worker to init, whose pid the default would then watch for ever.
    """
    parent = os.getppid() if parent is None else parent

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(143)  # as if terminated: nothing of the parent's is left to report to

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


_CODE_VERSION: str | None = None


def code_version() -> str:
    """``<package version>+<git commit>`` of the running code (``+unknown`` outside a checkout, ``.dirty`` with
    uncommitted changes under ``planner/``): what trial records and plan files name as their writer."""
    global _CODE_VERSION
    if _CODE_VERSION is None:
        import subprocess

        from . import __version__

        try:
            root = Path(__file__).resolve().parent.parent

            def git(*args: str) -> str:
                return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10).stdout.strip()

            ours = git("rev-parse", "--show-toplevel") == str(root)   # not a repository the package is installed in
            commit = git("rev-parse", "--short=12", "HEAD") if ours else ""
            dirty = git("status", "--porcelain", "--", "planner") if ours else ""
        except (OSError, subprocess.SubprocessError):
            commit, dirty = "", ""
        _CODE_VERSION = f"{__version__}+{commit or 'unknown'}{'.dirty' if dirty else ''}"
    return _CODE_VERSION
