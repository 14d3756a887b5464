"""The scene and plan lists follow the folders on disk: files added, removed or renamed there show up by themselves.

A :class:`FolderWatch` thread reads the two folders' listings (names only: a folder listing and a ``stat`` per file)
every :data:`POLL_SECONDS`, and at once when a browser connects (a page reload is a new client). Only when a listing
differs from what the *Scene* and *Saved plan* dropdowns show (and on a connection) does it queue
:meth:`FileLists.refresh` behind the user's events (the :class:`~workbench.ui.Ui`'s sequencer, under the app's lock),
which sets the dropdowns' options, and only those that changed: unchanged folders send the browsers nothing.

Polling, not inotify: two small folders cost nothing to list, it needs no dependency, and it also sees changes that
inotify misses (network and container mounts, an editor that replaces a file by renaming another over it).

The selection is kept while its file exists. When the edited scene's own file goes (deleted or renamed on disk), the
scene stays in the editor with its edits; its name leaves the list, which holds only files *Load scene* can read, and
the scene status line says the file is gone and that *Save scene* writes it again. If its file comes back, the line
says nothing more and the file is selected again.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import viser

if TYPE_CHECKING:
    from .app import Workbench
    from .files import Workspace
    from .files_tab import FilesTab

__all__ = ["POLL_SECONDS", "FileLists", "FolderWatch", "scene_file", "show_plan_files", "show_scene_files"]

POLL_SECONDS = 2.0
"""How often the folders are listed (s); a browser that connects has them listed at once."""
NONE = "(none)"
"""The one option of a dropdown whose folder holds no file (a dropdown needs an option)."""


class FolderWatch:
    """On a daemon thread, every ``interval`` s: call ``on_change(listing())`` if it differs from ``shown()``, what
    the GUI shows (and after every :meth:`poke`, whether it differs or not).

    Comparing with what is shown, not with the listing seen last, heals whatever shows a list without the watch (a
    save that lists the folder itself, a refresh that listed a moment later than the watch did).

    The thread ends on :meth:`close`, or by itself as soon as ``alive()`` is false (the server stopped). A listing
    that raises :class:`OSError` (a folder being moved) is skipped: the next look tries again.
    """

    def __init__(self, listing: Callable[[], Any], shown: Callable[[], Any], on_change: Callable[[Any], None], *,
                 interval: float = POLL_SECONDS, alive: Callable[[], bool] = lambda: True,
                 name: str = "workbench-folder-watch") -> None:
        self.interval = interval
        self._listing, self._shown, self._on_change, self._alive = listing, shown, on_change, alive
        self._wake, self._stop = threading.Event(), threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True, name=name)
        self._thread.start()

    @property
    def running(self) -> bool:
        return self._thread.is_alive()

    def poke(self) -> None:
        """Look now, and report the listing even if the GUI shows it already."""
        self._wake.set()

    def close(self, timeout: float = 5.0) -> None:
        """Stop the thread (waiting until it is gone, unless called from it)."""
        self._stop.set()
        self._wake.set()
        if threading.current_thread() is not self._thread and self._thread.is_alive():
            self._thread.join(timeout)

    def _loop(self) -> None:
        delay = 0.0   # the first look at once
        while not self._stop.is_set():
            poked = self._wake.wait(delay)
            self._wake.clear()
            delay = self.interval
            if self._stop.is_set() or not self._alive():
                return
            try:
                now = self._listing()
                if poked or now != self._shown():
                    self._on_change(now)
            except OSError:
                continue
            except Exception:  # noqa: BLE001 - a bug must not end the watch; say what happened
                import traceback

                traceback.print_exc()


def scene_file(workspace: Workspace, path: str | Path | None) -> str | None:
    """The name of the scene file ``path`` if it is one of the scenes folder (None: no file, or a file elsewhere).

    The editor keeps no scene's source (it parses each edit anew), so the Scene tab says which file is edited: the
    file *Load scene* read or *Save scene* wrote, None for a random scene or a plan's, and for the first scene the
    file named after it (``<name>.yaml``) in the folder it came from, as scenes are saved.
    """
    if path is None:
        return None
    path = Path(path).resolve()
    return path.name if path.parent == workspace.scenes and path.is_file() else None


def _show(dropdown: Any, names: Sequence[str], keep: Sequence[str | None]) -> None:
    """Make ``names`` the dropdown's options (``(none)`` if empty) if they are not; select the first of ``keep``
    that is among them, else the first name."""
    options = tuple(names) or (NONE,)
    if tuple(dropdown.options) != options:
        dropdown.options = options   # viser selects options[0] if the value is not among them
    value = next((k for k in keep if k in options), options[0])
    if dropdown.value != value:
        dropdown.value = value


def _names(dropdown: Any) -> tuple[str, ...]:
    return tuple(o for o in dropdown.options if o != NONE)


def show_scene_files(tab: Any, names: Sequence[str], select: str | None = None) -> None:
    """Show ``names`` in the Scene tab's *Scene* dropdown (a :class:`~workbench.scene_tab.SceneTab`), selecting
    ``select``, else the edited scene's file if it is back, else the name selected now, else the edited scene's file;
    say in the status line if that file is gone.

    Call under the app's lock.
    """
    back = tab.edited_file if tab.file_gone and tab.edited_file in names else None
    _show(tab.scene_file, names, (select, back, tab.scene_file.value, tab.edited_file))
    gone = tab.edited_file is not None and tab.edited_file not in names
    if gone != tab.file_gone:
        tab.file_gone = gone
        tab.write_status()


def show_plan_files(tab: Any, names: Sequence[str], select: str | None = None) -> None:
    """Show ``names`` in the Files tab's *Saved plan* dropdown, selecting ``select``, else the name selected now.

    Call under the app's lock.
    """
    _show(tab.plan_file, names, (select, tab.plan_file.value))


class FileLists:
    """Keeps the *Scene* and *Saved plan* dropdowns of ``app`` showing the files of its workspace's folders.

    Made by the Files tab ``files`` (the Scene tab exists by then). :meth:`close` stops it; it also stops by itself
    once the server has stopped.
    """

    def __init__(self, app: Workbench, files: FilesTab, interval: float | None = None) -> None:
        self.app, self.files = app, files
        loop = app.server.get_event_loop()
        self.watch = FolderWatch(app.workspace.listings, self.shown, lambda _: self._queue(),
                                 interval=POLL_SECONDS if interval is None else interval,
                                 alive=lambda: loop.is_running() and not loop.is_closed())

        async def connected(client: viser.ClientHandle) -> None:   # a new page, or a reloaded one
            self.watch.poke()

        app.server.on_client_connect(connected)

    def _queue(self) -> None:
        """Refresh the dropdowns after the user events received so far, one refresh for a burst of changes."""
        ui = self.app.ui
        ui.sequencer.submit(lambda: ui.run(self.refresh), key=("file lists",), skippable=True)

    def shown(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The scene and plan file names the dropdowns show, as :meth:`Workspace.listings` gives them.

        Read without the lock, from the watch's thread: a dropdown's options are one tuple, replaced whole.
        """
        return _names(self.app.scene_tab.scene_file), _names(self.files.plan_file)

    def refresh(self) -> None:
        """Show the folders' files now (call under the app's lock)."""
        try:
            scenes, plans = self.app.workspace.listings()
        except OSError:
            return   # a folder being moved: the next look tries again
        with self.app.server.atomic():
            show_scene_files(self.app.scene_tab, scenes)
            show_plan_files(self.files, plans)

    def close(self) -> None:
        self.watch.close()
