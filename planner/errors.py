"""The project's own exception types.

Every error a user can cause (a bad scene file, an unknown robot, an invalid start state)
is raised as a :class:`RearrangementError` subclass whose message is one line naming the
file, the field and the bad value. The command line prints that line and exits with 2.

They are Python's too: every one is a :class:`ValueError` (a bad scene, plan file, setting or
argument), and a file that does not exist is also a :class:`FileNotFoundError`
(:class:`MissingSceneFile`, :class:`MissingPlanFile`, :class:`MissingRobotFile`), whose ``errno``
is ``ENOENT`` and ``filename`` the path; ``str()`` stays the one line. An argument of the wrong
type is a plain :class:`TypeError` naming the parameter and the type it needs.
"""

from __future__ import annotations

import errno
from pathlib import Path

__all__ = ["RearrangementError", "SceneError", "RobotModelError", "InvalidStateError", "PhysicsUnavailable",
           "MissingSceneFile", "MissingRobotFile"]


class RearrangementError(ValueError):
    """Base class of every error this package raises for a user's mistake: a :class:`ValueError`."""


class _NotFound(FileNotFoundError):
    """Mixed into an error about a file that does not exist: a :class:`FileNotFoundError` too, whose ``str()`` is
    the error's own one line (not OSError's ``[Errno 2] ...``), with ``errno`` ENOENT and ``filename`` set."""

    def _not_found(self, filename: str | Path | None) -> None:
        self.errno = errno.ENOENT
        self.filename = None if filename is None else str(filename)

    def __str__(self) -> str:
        return Exception.__str__(self)


class PhysicsUnavailable(RearrangementError):
    """A plan made with physics this release does not have: it loads, but cannot be replayed or shortcut."""


def _where(source: str | Path | None, field: str | None) -> str:
    parts = [str(p) for p in (source, field) if p not in (None, "")]
    return ": ".join(parts)


class _LocatedError(RearrangementError):
    """An error about one field of one file: ``FILE: FIELD: what is wrong``.

    ``source``, ``field`` and ``reason`` are kept as attributes so callers (the workbench) can
    point at the field.
    """

    def __init__(self, source: str | Path | None, field: str | None, message: str) -> None:
        self.source = None if source is None else str(source)
        self.field = field
        self.reason = message
        where = _where(source, field)
        super().__init__(f"{where}: {message}" if where else message)

    def __reduce__(self):
        # Rebuilt from its three parts, not from ``args`` (its one message): else it cannot cross a process boundary
        # (a worker's SceneError left a multiprocessing pool's result thread dead and its caller waiting forever).
        return _rebuild_located, (type(self), self.source, self.field, self.reason, getattr(self, "filename", None))


def _rebuild_located(cls: type, source: str | None, field: str | None, reason: str, filename: str | None = None
                     ) -> _LocatedError:
    """A :class:`_LocatedError` subclass ``cls`` from its parts, whatever the order of its own ``__init__``."""
    # An OSError's own __new__ (a subclass with its own __init__ leaves the arguments to it): ``cls.__new__`` would
    # find ValueError's, which Python refuses for an OSError.
    error = (FileNotFoundError.__new__ if issubclass(cls, OSError) else cls.__new__)(cls)
    _LocatedError.__init__(error, source, field, reason)
    if isinstance(error, _NotFound):
        error._not_found(filename)
    return error


class SceneError(_LocatedError):
    """A scene file or scene value is malformed: ``FILE: FIELD: what is wrong, got VALUE``."""


class RobotModelError(_LocatedError):
    """A robot model (URDF, frame name, joint vector) cannot be used."""

    def __init__(self, source: str | Path | None, message: str, field: str | None = None) -> None:
        super().__init__(source, field, message)


class InvalidStateError(_LocatedError):
    """A start the planner cannot use: the state is not in the free state space, the hand is off the
    push plane, or the goal is out of reach. ``field`` is ``robot.start`` or ``goal.position``."""


class MissingSceneFile(SceneError, _NotFound):
    """A scene file (or a file it names, a mesh) that does not exist: a :class:`SceneError` and a
    :class:`FileNotFoundError`."""

    def __init__(self, source: str | Path | None, field: str | None, message: str, filename: str | Path | None = None
                 ) -> None:
        super().__init__(source, field, message)
        self._not_found(source if filename is None else filename)


class MissingRobotFile(RobotModelError, _NotFound):
    """A URDF file that does not exist: a :class:`RobotModelError` and a :class:`FileNotFoundError`."""

    def __init__(self, source: str | Path | None, message: str, field: str | None = None) -> None:
        super().__init__(source, message, field)
        self._not_found(source)
