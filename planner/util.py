"""Small helpers every module shares: atomic file writes, angle wrapping, string-valued enums, the code's version,
sin, cos, atan2 and hypot computed the same on every CPU, and child processes that end with their parent.

One of each, so that a fix reaches every caller.
"""

from __future__ import annotations

import enum
import math
import os
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Generic, TypeVar, overload

import numpy as np

if TYPE_CHECKING:
    from multiprocessing.connection import Connection
    from multiprocessing.synchronize import Event

__all__ = ["atomic_write_bytes", "atomic_write_text", "wrap_angle", "StrEnum", "exit_with_parent", "ChildProcess", "ParentLink", "wait_any",
           "stop_all", "code_version", "VERSION", "sin_cos", "atan2", "hypot"]


def atomic_write_bytes(path: str | Path, data: bytes, *, fsync: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically: a temporary file in the same folder, renamed over it.

    A reader never sees a half-written file, and a failure (a full disk, an interrupt) leaves the
    old file as it was. Raises ``OSError`` from the file system (callers turn it into their own
    one-line error); the temporary file is removed on any failure.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def atomic_write_text(path: str | Path, text: str, *, fsync: bool = True) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically, as :func:`atomic_write_bytes` does."""
    return atomic_write_bytes(path, text.encode("utf-8"), fsync=fsync)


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


class _StrEnumType(enum.EnumMeta):
    """The type of :class:`StrEnum`s: ``dir()`` of one lists its members and what it defines, not the hundred methods
    of ``str`` (which ``help()`` would print for each enum: 460 lines, nearly all of them ``str``'s)."""

    def __dir__(cls) -> list[str]:
        own = {name for klass in cls.__mro__ if klass not in (str, object) for name in vars(klass)}
        return sorted(name for name in super().__dir__() if name in own or not hasattr(str, name))


class StrEnum(str, enum.Enum, metaclass=_StrEnumType):
    """An enum whose members are their string values: in f-strings, ``str()`` and JSON alike.

    (``enum.StrEnum`` needs Python 3.11; this package supports 3.10.)
    """

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


def exit_with_parent(interval: float = 0.2, parent: int | None = None) -> None:
    """Make this (child) process exit soon after the process that started it is gone.

    Every :class:`ChildProcess` calls this first (and so can a pool's initializer): if its parent is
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


_Message = TypeVar("_Message")


class ParentLink:
    """A child's end of its :class:`ChildProcess`: the message channel to the parent and the parent's stop request.

    ``cancel`` is the Event the parent sets to ask the child to stop; a long computation polls it
    (``cancel.is_set()``), or hands it on as a planner's ``cancel``.
    """

    def __init__(self, connection: Connection, cancel: Event) -> None:
        self.connection = connection
        self.cancel = cancel

    def send(self, message: object) -> None:
        """Send ``message`` (picklable) to the parent; waits while the channel is full."""
        self.connection.send(message)

    def recv(self) -> Any:
        """The parent's next message, waiting for it; ``EOFError`` once the parent has closed the channel."""
        try:
            return self.connection.recv()
        except OSError:
            raise EOFError("the parent closed the channel") from None


def _child_main(target: Callable[..., object], args: tuple, connection: Connection, cancel: Event, parent: int,
                parent_poll: float) -> None:
    """A :class:`ChildProcess`'s first code in the child: watch the parent, then run ``target(link, *args)``."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C reaches the whole group: the parent ends us
    exit_with_parent(parent_poll, parent)
    try:
        target(ParentLink(connection, cancel), *args)
    finally:
        connection.close()


class ChildProcess(Generic[_Message]):
    """``target(link, *args)`` in a child process that ends with this one; the type parameter: what the child sends.

    The child is started with the "spawn" method (never fork: Pinocchio, coal and viser hold native
    state and threads that a forked copy would share), so ``target`` and ``args`` must be picklable
    (``target`` a module-level function). It gets a :class:`ParentLink`: a duplex channel to this
    process (:meth:`send`, :meth:`recv`) and the Event :meth:`cancel` sets. In the child, SIGINT is
    ignored (the parent decides how its children end) and :func:`exit_with_parent` watches this
    process every ``parent_poll`` seconds, so the child exits soon after this process ends in any
    way, SIGKILL included. ``daemon=False`` for a child that starts processes of its own (a daemon
    may not); multiprocessing terminates daemon children when this process exits normally.
    """

    def __init__(self, target: Callable[..., object], *args: object, name: str | None = None, daemon: bool = True,
                 parent_poll: float = 0.2) -> None:
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        self._connection, self._child_end = ctx.Pipe(duplex=True)
        self._cancel = ctx.Event()
        self._ended = False  # the channel has reached its end: only the process is left to wait for
        self._process = ctx.Process(target=_child_main, name=name, daemon=daemon,
                                    args=(target, args, self._child_end, self._cancel, os.getpid(), parent_poll))

    def start(self) -> ChildProcess[_Message]:
        """Start the child; return self."""
        self._process.start()
        self._child_end.close()  # the child holds its own copy: the channel ends with the child
        return self

    @property
    def pid(self) -> int | None:
        """The child's process id (None before :meth:`start`)."""
        return self._process.pid

    @property
    def name(self) -> str:
        """The child's name (``multiprocessing``'s, as process listings and logs show it)."""
        return self._process.name

    @name.setter
    def name(self, value: str) -> None:
        self._process.name = value

    @property
    def alive(self) -> bool:
        """Whether the child has started and not yet ended."""
        return self._process.pid is not None and self.exitcode is None

    @property
    def exitcode(self) -> int | None:
        """The child's exit code (negative: the signal that ended it), None while it runs.

        Safe from any thread: when two threads reap the child at once, ``multiprocessing`` gives the one whose
        ``waitpid`` comes second None (ECHILD) until the first has stored the code; a child whose end the
        process sentinel shows is waited for until its code is there.
        """
        if self._process.pid is None:
            return None
        code = self._process.exitcode
        if code is None and _sentinel_ready(self._process.sentinel, 0.0):
            deadline = time.monotonic() + 1.0
            while code is None and time.monotonic() < deadline:
                time.sleep(0.001)
                code = self._process.exitcode
        return code

    def send(self, message: object) -> None:
        """Send ``message`` (picklable) to the child. Raises ``OSError`` once the child has ended."""
        self._connection.send(message)

    def recv(self) -> _Message:
        """The child's next message, waiting for it; ``EOFError`` once the child has ended and all it sent was read."""
        try:
            return self._connection.recv()
        except (EOFError, OSError):
            self._ended = True
            raise EOFError(f"the child process ended (exit code {self.join(5.0)})") from None

    def cancel(self) -> None:
        """Ask the child to stop: set the Event it polls (:attr:`ParentLink.cancel`)."""
        self._cancel.set()

    def clear_cancel(self) -> None:
        """Take back :meth:`cancel`, for a child that serves another task after the cancelled one: call it before
        sending the next task, so that a cancel of that task, however soon, is never lost."""
        self._cancel.clear()

    @property
    def cancelled(self) -> bool:
        """Whether :meth:`cancel` was called."""
        return self._cancel.is_set()

    def join(self, timeout: float | None = None) -> int | None:
        """Wait up to ``timeout`` seconds for the child to end; return its exit code (None: still running)."""
        if self._process.pid is not None:
            _sentinel_ready(self._process.sentinel, timeout)
        return self.exitcode

    def kill(self, timeout: float | None = 5.0) -> int | None:
        """End the child at once (SIGKILL) and wait up to ``timeout`` seconds for it; return its exit code."""
        if self.alive:
            self._process.kill()
        return self.join(timeout)

    def stop(self, grace: float = 5.0, timeout: float = 5.0) -> int | None:
        """:func:`stop_all` for this child alone; return its exit code."""
        stop_all([self], grace, timeout)
        return self.exitcode


def _sentinel_ready(sentinel: int, timeout: float | None) -> bool:
    """Whether a process's sentinel shows it ended, waiting up to ``timeout`` seconds (None: until it does)."""
    from multiprocessing.connection import wait

    return bool(wait([sentinel], timeout))


def wait_any(children: Sequence[ChildProcess], timeout: float | None) -> list[ChildProcess]:
    """Those of ``children`` (in their order) with a message to read or that have ended; waits up to ``timeout`` s for one."""
    from multiprocessing.connection import wait

    owner: dict[Any, ChildProcess] = {}
    for child in children:
        if child.pid is None:
            continue
        if not child._ended:
            owner[child._connection] = child
        owner[child._process.sentinel] = child
    ready = {id(owner[r]) for r in wait(list(owner), timeout)} if owner else set()
    return [child for child in children if id(child) in ready]


def stop_all(children: Iterable[ChildProcess], grace: float = 5.0, timeout: float = 5.0) -> None:
    """End ``children``: cancel them all, wait up to ``grace`` seconds (together) for them to end by themselves,
    reading and dropping what they still send; then SIGTERM those left and, ``timeout`` seconds later, SIGKILL.

    Returns once every started child has ended, with its channel closed. The caller must not read
    the children's channels from another thread meanwhile.
    """
    started = [c for c in children if c.pid is not None]
    for child in started:
        child.cancel()
    deadline = time.monotonic() + grace
    while (left := [c for c in started if c.alive]) and (remaining := deadline - time.monotonic()) > 0:
        for child in wait_any(left, remaining):
            if not child._ended and child._connection.poll():
                try:
                    child._connection.recv()
                except (EOFError, OSError):
                    child._ended = True
    for child in started:
        if child.alive:
            child._process.terminate()
    deadline = time.monotonic() + timeout
    for child in started:
        if child.join(max(0.0, deadline - time.monotonic())) is None:
            child.kill(None)
    for child in started:
        child._connection.close()


VERSION = "0.1.0"
"""The package's version (``planner.__version__``; pyproject.toml's)."""

_CODE_VERSION: str | None = None


def code_version() -> str:
    """``<package version>+<git commit>`` of the running code (``+unknown`` outside a checkout, ``.dirty`` with
    uncommitted changes under ``planner/``): what trial records and plan files name as their writer."""
    global _CODE_VERSION
    if _CODE_VERSION is None:
        import subprocess

        try:
            root = Path(__file__).resolve().parent.parent

            def git(*args: str) -> str:
                return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10).stdout.strip()

            ours = git("rev-parse", "--show-toplevel") == str(root)   # not a repository the package is installed in
            commit = git("rev-parse", "--short=12", "HEAD") if ours else ""
            dirty = git("status", "--porcelain", "--", "planner") if ours else ""
        except (OSError, subprocess.SubprocessError):
            commit, dirty = "", ""
        _CODE_VERSION = f"{VERSION}+{commit or 'unknown'}{'.dirty' if dirty else ''}"
    return _CODE_VERSION


# sin, cos, atan2 and hypot from IEEE arithmetic alone: the compiled engine's (planner/engine/src/portable_math.hpp),
# operation for operation, so that Python and the engine agree to the bit, and both on every CPU (glibc's libm
# runs other code, with other last bits, on CPUs without FMA). tests/test_engine.py checks them against the engine.
_PIO2_A, _PIO2_B, _PIO2_C = float.fromhex("0x1.921fb54400000p+0"), float.fromhex("0x1.0b4611a600000p-34"), \
    float.fromhex("0x1.3198a2e037073p-69")
_TWO_OVER_PI, _PIO2 = float.fromhex("0x1.45f306dc9c883p-1"), float.fromhex("0x1.921fb54442d18p+0")
_SIN = tuple(float.fromhex(h) for h in (
    "-0x1.5555555555555p-3", "0x1.1111111111111p-7", "-0x1.a01a01a01a01ap-13", "0x1.71de3a556c734p-19",
    "-0x1.ae64567f544e4p-26", "0x1.6124613a86d09p-33", "-0x1.ae7f3e733b81fp-41", "0x1.952c77030ad4ap-49"))
_COS = tuple(float.fromhex(h) for h in (
    "-0x1.0000000000000p-1", "0x1.5555555555555p-5", "-0x1.6c16c16c16c17p-10", "0x1.a01a01a01a01ap-16",
    "-0x1.27e4fb7789f5cp-22", "0x1.1eed8eff8d898p-29", "-0x1.93974a8c07c9dp-37", "0x1.ae7f3e733b81fp-45",
    "-0x1.6827863b97d97p-53"))
_ATAN = tuple(float.fromhex(h) for h in (
    "-0x1.5555555555555p-2", "0x1.999999999999ap-3", "-0x1.2492492492492p-3", "0x1.c71c71c71c71cp-4",
    "-0x1.745d1745d1746p-4", "0x1.3b13b13b13b14p-4", "-0x1.1111111111111p-4", "0x1.e1e1e1e1e1e1ep-5",
    "-0x1.af286bca1af28p-5", "0x1.8618618618618p-5", "-0x1.642c8590b2164p-5", "0x1.47ae147ae147bp-5",
    "-0x1.2f684bda12f68p-5"))


def sin_cos(x: float, portable: bool = True) -> tuple[float, float]:
    """``(sin x, cos x)`` (x in rad), within 1.5 units in the last place, the same bits on every CPU
    (``portable=False``: libm's, for physics recorded before, ``PhysicsSettings.portable_math``)."""
    x = float(x)
    if not portable or not abs(x) < 1e5:   # far outside any angle planned with (and NaN)
        return math.sin(x), math.cos(x)
    t = x * _TWO_OVER_PI
    k = int(t + 0.5) if t >= 0 else int(t - 0.5)
    kd = float(k)
    r = ((x - kd * _PIO2_A) - kd * _PIO2_B) - kd * _PIO2_C
    r2 = r * r
    ps = _SIN[7]
    for c in _SIN[6::-1]:
        ps = c + r2 * ps
    pc = _COS[8]
    for c in _COS[7::-1]:
        pc = c + r2 * pc
    sr, cr = r + r * (r2 * ps), 1.0 + r2 * pc
    return ((sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr))[k & 3]


def _atan(x: float) -> float:
    if x != x:
        return x
    if x < 0:
        return -_atan(-x)
    inverted = x > 1.0
    t = 1.0 / x if inverted else x
    for _ in range(2):
        t = t / (1.0 + math.sqrt(1.0 + t * t))   # atan(t) = 2 atan(t / (1 + sqrt(1 + t^2)))
    t2 = t * t
    p = _ATAN[12]
    for c in _ATAN[11::-1]:
        p = c + t2 * p
    a = 4.0 * (t + t * (t2 * p))
    return _PIO2 - a if inverted else a


def atan2(y: float, x: float) -> float:
    """The angle of ``(x, y)`` in [-π, π] (rad), within a few units in the last place, the same bits on every CPU."""
    y, x = float(y), float(x)
    if x > 0.0:
        return _atan(y / x)
    if x < 0.0:
        return _atan(y / x) + (2.0 * _PIO2 if y >= 0.0 else -2.0 * _PIO2)
    return _PIO2 if y > 0.0 else (-_PIO2 if y < 0.0 else 0.0)


def hypot(x: float, y: float) -> float:
    """``sqrt(x² + y²)`` as the engine computes it (no guard against overflow: lengths of metres)."""
    x, y = float(x), float(y)
    return math.sqrt(x * x + y * y)
