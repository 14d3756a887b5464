"""One worker thread that runs the app's reactions to user events in the order the events arrived.

viser runs plain ``def`` callbacks on a thread pool, in any order; ``async def`` callbacks run on
its event loop, in message order, but must never block it. The workbench's callbacks are
``async def`` functions that only capture what the message said (a gizmo's pose, a field's value)
and hand it to a :class:`Sequencer`, which runs the slow part (validation, drawing) on its own
thread, one at a time, in that order.

An item may be *superseded*: a gizmo's intermediate drag update is skipped when a later item
with the same key already waits, so a slow check never makes a drag lag behind the mouse. The
last item of a key always runs.
"""

from __future__ import annotations

import collections
import threading
from collections.abc import Callable, Hashable

__all__ = ["Sequencer"]


class Sequencer:
    """Run submitted calls one at a time, in submission order, on one daemon thread."""

    def __init__(self, name: str = "workbench-events") -> None:
        self._items: collections.deque[tuple[Hashable | None, bool, Callable[[], None]]] = collections.deque()
        self._changed = threading.Condition()
        self._running = False
        self._closed = False
        self._thread = threading.Thread(target=self._loop, daemon=True, name=name)
        self._thread.start()

    def submit(self, fn: Callable[[], None], *, key: Hashable | None = None, skippable: bool = False) -> None:
        """Queue ``fn``; if ``skippable``, it is dropped when a later item with the same ``key`` is queued before it runs."""
        with self._changed:
            if self._closed:
                return
            self._items.append((key, skippable, fn))
            self._changed.notify_all()

    def pending(self, key: Hashable) -> bool:
        """Whether an item with ``key`` waits to run (so what the running item would show is already stale)."""
        with self._changed:
            return any(k == key for k, _, _ in self._items)

    def join(self, timeout: float | None = None) -> bool:
        """Wait until every queued item has run; return whether that happened within ``timeout``."""
        with self._changed:
            return self._changed.wait_for(lambda: not self._items and not self._running, timeout)

    def close(self) -> None:
        """Drop what waits and stop the thread (after the item that runs now)."""
        with self._changed:
            self._closed = True
            self._items.clear()
            self._changed.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout=5)

    def _next(self) -> Callable[[], None] | None:
        """The next item to run (superseded ones dropped), or None when closed. Call with the condition held."""
        while True:
            self._changed.wait_for(lambda: self._items or self._closed)
            if self._closed:
                return None
            key, skippable, fn = self._items.popleft()
            if skippable and key is not None and any(k == key for k, _, _ in self._items):
                continue
            return fn

    def _loop(self) -> None:
        while True:
            with self._changed:
                fn = self._next()
                if fn is None:
                    self._changed.notify_all()
                    return
                self._running = True
            try:
                fn()  # the caller's function reports its own errors; a bug must not stop the thread
            except Exception:  # noqa: BLE001
                import traceback

                traceback.print_exc()
            finally:
                with self._changed:
                    self._running = False
                    self._changed.notify_all()
