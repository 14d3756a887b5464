"""How the workbench listens to viser: user events in order, mistakes as notifications, questions as modals.

Every callback the app registers goes through :class:`Ui`. It is an ``async def`` that runs on
viser's event loop, in message order, and does nothing but capture what the message said (an
input's value, a gizmo's pose) before handing the work to one :class:`~workbench.sequencer.Sequencer`
thread. So events are handled one at a time, in the order the user made them, and a value the
app writes to a widget never comes back as a user event (those carry no client).

Gizmo poses are also *written* on the event loop (:meth:`Ui.place_gizmo`): a drag's pose is read
there, so a put-back can never interleave with a newer drag message and no pose is lost.
"""

from __future__ import annotations

import asyncio
import threading
import traceback
from collections.abc import Callable
from typing import Any

import viser

from planner import RearrangementError

from .sequencer import Sequencer

__all__ = ["Ui"]

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]
"""A gizmo pose: position (3,) and orientation (w, x, y, z), in the world."""


class Ui:
    """The app's side of viser's callbacks (one per :class:`~workbench.app.Workbench`).

    ``lock`` guards the app's state against the other threads that touch it (the job monitor, the
    player); ``on_refused`` runs after a user mistake was reported (the Scene tab shows the
    editor's values again).
    """

    def __init__(self, server: viser.ViserServer, lock: threading.RLock, on_refused: Callable[[], None]) -> None:
        self.server = server
        self.lock = lock
        self.on_refused = on_refused
        self.sequencer = Sequencer()
        self._loop: asyncio.AbstractEventLoop = server.get_event_loop()
        self._gizmos: dict[str, viser.TransformControlsHandle] = {}
        self._drag_count: dict[str, int] = {}   # drag messages seen per gizmo (event loop only)
        self._dragged: dict[str, Pose] = {}     # the pose of its last drag update (event loop only)

    # ------------------------------------------------------------------ running handlers
    def run(self, fn: Callable[[], None], client: viser.ClientHandle | None = None) -> None:
        """Run ``fn`` now, under the lock; a :class:`RearrangementError` becomes a notification to ``client``."""
        try:
            with self.lock:
                fn()
        except RearrangementError as exc:
            self.notify(client, "Not applied", str(exc), error=True)
            with self.lock:
                self.on_refused()
        except Exception as exc:  # a bug must not take the app down; say what happened
            traceback.print_exc()
            self.notify(client, "Internal error", f"{type(exc).__name__}: {exc}", error=True)

    def _later(self, fn: Callable[[], None], client: viser.ClientHandle | None, **kw: Any) -> None:
        self.sequencer.submit(lambda: self.run(fn, client), **kw)

    def _listen(self, register: Callable[[Any], Any], handler: Callable[[Any, viser.ClientHandle | None], None],
                value: Callable[[Any], Any]) -> None:
        """Register with ``register`` a callback that captures ``value(event)`` on the event loop and queues the handler."""
        async def heard(event: viser.GuiEvent) -> None:
            if event.client_id is None:  # the app set the value itself
                return
            captured, client = value(event), event.client
            self._later(lambda: handler(captured, client), client)

        register(heard)

    def on_change(self, handle: Any, fn: Callable[[Any, viser.ClientHandle | None], None]) -> None:
        """Call ``fn(value, client)`` in order when a user changes the input ``handle`` (never for the app's writes)."""
        self._listen(handle.on_update, fn, lambda event: event.target.value)

    def on_upload(self, handle: Any, fn: Callable[[Any, viser.ClientHandle | None], None]) -> None:
        """Call ``fn(file, client)`` in order when a user uploads a file (``file.name``, ``file.content``)."""
        self._listen(handle.on_upload, fn, lambda event: event.target.value)

    def on_click(self, button: Any, fn: Callable[[viser.ClientHandle | None], None]) -> None:
        """Call ``fn(client)`` in order when a user presses ``button``."""
        self._listen(button.on_click, lambda _, client: fn(client), lambda event: None)

    def on_choice(self, group: Any, fn: Callable[[str, viser.ClientHandle | None], None]) -> None:
        """Call ``fn(option, client)`` in order when a user presses one button of a button group."""
        self._listen(group.on_click, fn, lambda event: str(event.target.value))

    def settle(self, timeout: float | None = None) -> bool:
        """Wait until every user event received so far has been handled."""
        return self.sequencer.join(timeout)

    def close(self) -> None:
        """Stop handling user events (those still queued are dropped)."""
        self.sequencer.close()

    # ------------------------------------------------------------------ gizmos
    def add_gizmo(self, name: str, pose: Pose, on_drag: Callable[[str, Pose, int], None], **options: Any) -> None:
        """Add the transform-controls gizmo ``name`` at ``pose``; drags call ``on_drag(phase, pose, count)`` in order.

        ``phase`` is "update" (skipped when a later message of the same gizmo waits) or "end"
        (never skipped; its pose is that of the drag's last update). ``count`` numbers the
        gizmo's drag messages, for :meth:`place_gizmo`'s ``unless_dragged_after``.
        """
        self.remove_gizmo(name)
        handle = self.server.scene.add_transform_controls(name, position=pose[0], wxyz=pose[1], **options)

        async def dragged(event: viser.TransformControlsEvent) -> None:
            count = self._drag_count[name] = self._drag_count.get(name, 0) + 1
            if event.phase == "start":  # a new drag: an end without updates keeps the gizmo's pose, not an old drag's
                self._dragged.pop(name, None)
                return
            if event.phase == "update":
                self._dragged[name] = (tuple(float(v) for v in event.target.position),   # type: ignore[assignment]
                                       tuple(float(v) for v in event.target.wxyz))
            pose = self._dragged.get(name) or (tuple(float(v) for v in event.target.position),
                                               tuple(float(v) for v in event.target.wxyz))
            phase, client = str(event.phase), event.client
            self._later(lambda: on_drag(phase, pose, count), client, key=("drag", name), skippable=phase == "update")

        handle.on_update(dragged)
        self._gizmos[name] = handle

    def remove_gizmo(self, name: str) -> None:
        """Remove gizmo ``name`` (if there is one)."""
        handle = self._gizmos.pop(name, None)
        if handle is not None:
            handle.remove()

    def gizmo_names(self) -> list[str]:
        """The names of the gizmos added and not removed."""
        return list(self._gizmos)

    def place_gizmo(self, name: str, pose: Pose | None = None, *, visible: bool | None = None,
                    unless_dragged_after: int | None = None) -> None:
        """Move (and show or hide) gizmo ``name``, on the event loop.

        With ``unless_dragged_after=count``, nothing happens if a drag message newer than
        ``count`` has arrived: the user has moved it again, and that drag will place it.
        """
        def place() -> None:
            handle = self._gizmos.get(name)
            if handle is None or (unless_dragged_after is not None and self._drag_count.get(name, 0) != unless_dragged_after):
                return
            if pose is not None:
                handle.position, handle.wxyz = pose
            if visible is not None:
                handle.visible = visible

        self._loop.call_soon_threadsafe(place)

    # ------------------------------------------------------------------ telling and asking
    def notify(self, client: viser.ClientHandle | None, title: str, body: str, *, error: bool = False) -> None:
        """Show a notification to ``client`` (every client when None)."""
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(title, body, auto_close_seconds=6.0, color="red" if error else None)

    def confirm(self, client: viser.ClientHandle | None, title: str, body: str, yes: str, no: str,
                then: Callable[[], None], *, refuse: str) -> None:
        """Ask ``client`` in a modal; run ``then`` (in order, guarded) if it answers ``yes``.

        Without a client to ask (a script), raise :class:`RearrangementError` with ``refuse``.
        """
        if client is None:
            raise RearrangementError(refuse)
        with client.gui.add_modal(title) as modal:
            client.gui.add_markdown(body)
            yes_button = client.gui.add_button(yes, color="red")
            no_button = client.gui.add_button(no)

        def close() -> None:
            if not modal.closed:
                modal.close()

        def accept(_: Any) -> None:
            if not modal.closed:
                modal.close()
                then()

        self.on_click(yes_button, lambda c: accept(c))
        self.on_click(no_button, lambda c: close())

    def confirm_overwrite(self, client: viser.ClientHandle | None, filename: str, then: Callable[[], None]) -> None:
        """Ask before ``then`` overwrites the existing file ``filename``."""
        self.confirm(client, f"Overwrite {filename}?", f"`{filename}` exists. Replace it?", yes="Overwrite",
                     no="Keep the file", then=then, refuse=f"{filename} exists: confirm to overwrite it")


class PinnedNote:
    """A notification pinned on every tab of the workbench while something holds (the scene is invalid), updated
    in place, gone when it no longer holds: it stays in view while the panel scrolls."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self._lock = threading.Lock()
        self._note: tuple[str, str] | None = None
        self._handles: dict[int, Any] = {}
        server.on_client_connect(self._show_to)
        server.on_client_disconnect(lambda client: self._handles.pop(client.client_id, None))

    @property
    def text(self) -> tuple[str, str] | None:
        """``(title, body)`` shown now, or None."""
        return self._note

    def set(self, title: str, body: str) -> None:
        """Show (or update) the note on every tab."""
        with self._lock:
            if self._note == (title, body):
                return
            self._note = (title, body)
            for client in list(self.server.get_clients().values()):
                self._show_locked(client)

    def clear(self) -> None:
        """Remove the note from every tab."""
        with self._lock:
            self._note = None
            for handle in self._handles.values():
                handle.remove()
            self._handles.clear()

    def _show_to(self, client: viser.ClientHandle) -> None:
        with self._lock:
            if self._note is not None:
                self._show_locked(client)

    def _show_locked(self, client: viser.ClientHandle) -> None:
        title, body = self._note   # type: ignore[misc]
        handle = self._handles.get(client.client_id)
        if handle is None:
            self._handles[client.client_id] = client.add_notification(title, body, with_close_button=False,
                                                                      auto_close=False, color="red")
        else:
            handle.title, handle.body = title, body
