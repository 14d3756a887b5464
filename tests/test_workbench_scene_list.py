"""The Scene tab's *Scene* list and the Files tab's *Saved plan* list show what is on disk (workbench/folder_watch.py).

Files added, removed or renamed in the scenes and plans folders show up while a page is open (a poll of the
folders' listings) and when a page connects or reloads (a new client). Protocol-level tests use the ``app`` and
``client`` fixtures (tests/conftest.py, tests/viser_protocol.py: scenes and plans in tmp_path); two tests drive
Debian's Chromium (tests/chromium.py; never ``playwright install``).
"""

from __future__ import annotations

import shutil
import threading
import time
from pathlib import Path

import pytest
from chromium import needs_chromium, one_browser_at_a_time, workbench_page
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_scene_status as _scene_status
from viser_protocol import ViserClient

from workbench import folder_watch
from workbench.folder_watch import FolderWatch

SCENE = Path(__file__).resolve().parent / "data" / "first_push.yaml"
SEEN_WITHIN = 2 * folder_watch.POLL_SECONDS + 4.0
"""Seconds a change on disk may take to reach an open page: two polls and some slack for a loaded machine."""
DROPDOWN = "GuiDropdownMessage"


def _options(client: ViserClient, label: str) -> tuple[str, ...]:
    return tuple(client.element(client.uuid(label, DROPDOWN))["props"]["options"])


def _shows(client: ViserClient, label: str, options: tuple[str, ...], value: str | None = None) -> bool:
    return _options(client, label) == options and (value is None or client.value(label) == value)


def _wait_shows(client: ViserClient, label: str, options: tuple[str, ...], value: str | None = None,
                timeout: float = SEEN_WITHIN) -> None:
    client.wait_for(lambda: _shows(client, label, options, value), timeout,
                    f"{label!r} showing {options}{f' with {value!r} selected' if value else ''} "
                    f"(it shows {_options(client, label)}, {client.value(label)!r})")


@pytest.fixture
def slow_poll(monkeypatch):
    """Folders listed once an hour (ask for it before ``app``): only a connecting page can explain a fresh list."""
    monkeypatch.setattr(folder_watch, "POLL_SECONDS", 3600.0)


# ---------------------------------------------------------------------- the poll, while a page is open
def test_a_scene_file_added_removed_or_renamed_on_disk_shows_without_a_reload(app, client):
    scenes = app.workspace.scenes
    assert _shows(client, "Scene", ("first_push.yaml",), "first_push.yaml")
    shutil.copy(SCENE, scenes / "added.yaml")
    _wait_shows(client, "Scene", ("added.yaml", "first_push.yaml"), "first_push.yaml")   # the selection is kept

    client.set_value("Scene", "added.yaml")
    client.wait_for(lambda: app.scene_tab.scene_file.value == "added.yaml", UI_TIMEOUT, "added.yaml selected")
    (scenes / "added.yaml").rename(scenes / "renamed.yaml")   # the selected file goes: the edited scene's is chosen
    _wait_shows(client, "Scene", ("first_push.yaml", "renamed.yaml"), "first_push.yaml")

    (scenes / "renamed.yaml").unlink()
    _wait_shows(client, "Scene", ("first_push.yaml",), "first_push.yaml")
    assert "gone" not in client.markdown(_scene_status(client))


def test_a_plan_file_added_or_removed_on_disk_shows_without_a_reload(app, client):
    plans = app.workspace.plans
    assert _shows(client, "Saved plan", ("(none)",))
    (plans / "b_plan.json").write_text("{}")
    _wait_shows(client, "Saved plan", ("b_plan.json",), "b_plan.json")
    (plans / "a_plan.json").write_text("{}")
    (plans / "notes.txt").write_text("not a plan")
    _wait_shows(client, "Saved plan", ("a_plan.json", "b_plan.json"), "b_plan.json")   # the selection is kept
    (plans / "b_plan.json").unlink()
    _wait_shows(client, "Saved plan", ("a_plan.json",), "a_plan.json")
    (plans / "a_plan.json").unlink()
    _wait_shows(client, "Saved plan", ("(none)",), "(none)")


def test_the_lists_are_sent_only_when_the_folders_change(app, client):
    uuid = client.uuid("Scene", DROPDOWN)
    time.sleep(2 * folder_watch.POLL_SECONDS + 0.5)   # a few polls of unchanged folders
    with client.lock:
        before = len(client.received)
    time.sleep(2 * folder_watch.POLL_SECONDS + 0.5)
    with client.lock:
        assert client.received[before:] == [], "polls of unchanged folders sent messages"
    assert client.element(uuid)["props"]["options"] == ["first_push.yaml"]


# ---------------------------------------------------------------------- a page that connects or reloads
def test_a_page_that_connects_sees_the_files_on_disk_at_once(slow_poll, app, client):
    assert app.files.lists.watch.interval == 3600.0
    time.sleep(0.5)   # the refresh this client's own connection asked for, done before the file comes
    assert app.ui.settle(UI_TIMEOUT)
    shutil.copy(SCENE, app.workspace.scenes / "added.yaml")
    (app.workspace.plans / "added_plan.json").write_text("{}")
    time.sleep(0.5)
    assert _shows(client, "Scene", ("first_push.yaml",)), "the slow poll should not have seen the file yet"
    with ViserClient(app.server.get_port()) as reloaded:   # a page reload is a new client
        _wait_shows(reloaded, "Scene", ("added.yaml", "first_push.yaml"), "first_push.yaml", timeout=UI_TIMEOUT)
        _wait_shows(reloaded, "Saved plan", ("added_plan.json",), "added_plan.json", timeout=UI_TIMEOUT)
    _wait_shows(client, "Scene", ("added.yaml", "first_push.yaml"), timeout=UI_TIMEOUT)   # every page, the same list


# ---------------------------------------------------------------------- the edited scene's file goes
def test_the_edited_scenes_file_removed_on_disk_keeps_the_edits_and_says_so(app, client):
    status = _scene_status(client)
    client.set_value("Mass (kg)", 0.75)
    client.wait_for(lambda: app.editor.modified, UI_TIMEOUT, "the edit applied")
    (app.workspace.scenes / "first_push.yaml").unlink()
    client.wait_for(lambda: "`first_push.yaml` is gone" in client.markdown(status), SEEN_WITHIN,
                    "the status line saying the scene's file is gone")
    assert client.markdown(status).startswith("Scene **valid**.")
    _wait_shows(client, "Scene", ("(none)",), "(none)")   # the list holds only files Load scene can read
    assert app.editor.modified and app.editor.object(app.editor.object_names[0])["mass"] == 0.75
    client.click("Load scene")   # nothing to load: one line that says so, and the edits stay
    note = client.wait_for(lambda: next((n for n in client.notifications if "no scene file '(none)' in the scenes "
                                         "folder" in str(n.get("body", ""))), None), UI_TIMEOUT, "the refusal")
    assert note is not None and app.editor.modified

    client.click("Save scene")   # the file back, as it is edited now
    client.wait_for(lambda: (app.workspace.scenes / "first_push.yaml").is_file(), UI_TIMEOUT, "the scene saved")
    client.wait_for(lambda: "gone" not in client.markdown(status), UI_TIMEOUT, "the status line without the note")
    _wait_shows(client, "Scene", ("first_push.yaml",), "first_push.yaml", timeout=UI_TIMEOUT)
    assert not app.editor.modified


def test_the_edited_scenes_file_put_back_on_disk_clears_the_note_and_is_selected_again(app, client):
    status = _scene_status(client)
    path = app.workspace.scenes / "first_push.yaml"
    shutil.copy(SCENE, path.with_name("a_first.yaml"))
    _wait_shows(client, "Scene", ("a_first.yaml", "first_push.yaml"), "first_push.yaml")
    path.rename(path.with_name("elsewhere.yaml"))
    client.wait_for(lambda: "`first_push.yaml` is gone" in client.markdown(status), SEEN_WITHIN, "the note")
    _wait_shows(client, "Scene", ("a_first.yaml", "elsewhere.yaml"), "a_first.yaml")
    path.with_name("elsewhere.yaml").rename(path)
    client.wait_for(lambda: client.markdown(status) == "Scene **valid**.", SEEN_WITHIN, "the note gone")
    _wait_shows(client, "Scene", ("a_first.yaml", "first_push.yaml"), "first_push.yaml")


def test_the_note_names_the_file_load_scene_read_and_a_random_scene_has_none(app, client):
    status = _scene_status(client)
    shutil.copy(SCENE, app.workspace.scenes / "other.yaml")
    _wait_shows(client, "Scene", ("first_push.yaml", "other.yaml"))
    client.set_value("Scene", "other.yaml")
    client.click("Load scene")
    client.wait_for(lambda: app.scene_tab.edited_file == "other.yaml", UI_TIMEOUT, "other.yaml loaded")
    (app.workspace.scenes / "other.yaml").unlink()
    client.wait_for(lambda: "`other.yaml` is gone" in client.markdown(status), SEEN_WITHIN, "the note on other.yaml")
    _wait_shows(client, "Scene", ("first_push.yaml",), "first_push.yaml")
    client.click("New random scene")   # not a file of the folder: nothing is gone
    client.wait_for(lambda: app.editor.name.startswith("random_") and "gone" not in client.markdown(status),
                    UI_TIMEOUT, "the random scene, without the note")
    assert app.scene_tab.edited_file is None


# ---------------------------------------------------------------------- the watch's lifetime
def test_the_watch_reports_what_differs_from_the_shown_list_and_stops_when_told_or_when_not_alive():
    listing, shown, seen, alive = ["a"], [("a",)], [], threading.Event()
    alive.set()

    def show(now):
        seen.append(now)
        shown[0] = now

    def wait_seen(n):
        deadline = time.monotonic() + 5
        while len(seen) < n and time.monotonic() < deadline:
            time.sleep(0.01)

    watch = FolderWatch(lambda: tuple(listing), lambda: shown[0], show, interval=0.05, alive=alive.is_set)
    try:
        time.sleep(0.3)
        assert seen == [], "a listing the GUI shows already is not reported"
        listing.append("b")
        wait_seen(1)
        time.sleep(0.3)
        assert seen == [("a", "b")], "a change is reported once"
        shown[0] = ("a", "b", "c")   # something else showed a list (a save), and the file went since
        wait_seen(2)
        watch.poke()   # a page connected: reported though nothing differs
        wait_seen(3)
        assert seen == [("a", "b"), ("a", "b"), ("a", "b")]
        alive.clear()   # the server stopped
        watch._thread.join(5)
        assert not watch.running
    finally:
        watch.close()

    watch = FolderWatch(lambda: (), lambda: (), lambda _: None, interval=3600.0)
    watch.close(timeout=5)
    assert not watch.running


def test_the_watch_survives_a_folder_that_cannot_be_listed():
    calls = []

    def listing():
        calls.append(1)
        if len(calls) < 3:
            raise FileNotFoundError("moved away")
        return ("back",)

    seen: list = []
    watch = FolderWatch(listing, lambda: (), seen.append, interval=0.05)
    try:
        deadline = time.monotonic() + 5
        while not seen and time.monotonic() < deadline:
            time.sleep(0.01)
        assert seen == [("back",)]
    finally:
        watch.close()


def test_the_watch_stops_when_the_app_closes_and_when_the_server_stops(app, tmp_path):
    app.files.close()   # what Workbench.close() calls
    assert not app.files.lists.watch.running

    from workbench.app import free_port, serve

    other = serve(app.workspace.scenes / "first_push.yaml", port=free_port(), scenes=app.workspace.scenes,
                  plans=tmp_path / "other_plans", block=False)
    watch = other.files.lists.watch
    try:
        assert watch.running
        other.server.stop()   # without close(): the watch sees the server gone
        watch._thread.join(folder_watch.POLL_SECONDS + 5)
        assert not watch.running
    finally:
        other.close()


# ---------------------------------------------------------------------- in Chromium
def _scene_options_in_the_page(page) -> list[str]:
    """Open the Scene dropdown, read its options, close it (a click on a page still settling may not open it: again)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    box = page.locator("xpath=//label[normalize-space(.)='Scene']/ancestor::div[.//input][1]//input").first
    options = page.get_by_role("option")
    try:
        for _ in range(10):
            box.click()
            try:
                options.first.wait_for(timeout=2_000)
                return [t.strip() for t in options.all_inner_texts()]
            except PlaywrightTimeout:
                page.keyboard.press("Escape")
                box.evaluate("(e) => e.blur()")
        raise AssertionError("the Scene dropdown did not open")
    finally:
        page.keyboard.press("Escape")
        box.evaluate("(e) => e.blur()")


def _wait_for_option(page, name: str, timeout: float) -> list[str]:
    deadline = time.monotonic() + timeout
    while True:
        shown = _scene_options_in_the_page(page)
        if name in shown or time.monotonic() > deadline:
            return shown
        page.wait_for_timeout(300)


@needs_chromium
@one_browser_at_a_time
def test_a_scene_file_added_while_the_page_is_open_shows_in_chromium(app, tmp_path: Path):
    with workbench_page(app, tmp_path) as page:
        assert _scene_options_in_the_page(page) == ["first_push.yaml"]
        shutil.copy(SCENE, app.workspace.scenes / "added_in_chromium.yaml")
        shown = _wait_for_option(page, "added_in_chromium.yaml", SEEN_WITHIN)
        assert shown == ["added_in_chromium.yaml", "first_push.yaml"], shown


@needs_chromium
@one_browser_at_a_time
def test_a_page_reload_shows_the_scene_files_on_disk_in_chromium(slow_poll, app, tmp_path: Path):
    with workbench_page(app, tmp_path) as page:
        assert _scene_options_in_the_page(page) == ["first_push.yaml"]
        shutil.copy(SCENE, app.workspace.scenes / "added_before_reload.yaml")
        page.wait_for_timeout(500)
        assert _scene_options_in_the_page(page) == ["first_push.yaml"], "the slow poll should not see it"
        page.reload()
        page.wait_for_function("() => window.__viserSceneTree !== undefined"
                               " && !document.body.innerText.includes('Connecting...')", timeout=30_000)
        shown = _wait_for_option(page, "added_before_reload.yaml", 10.0)
        assert shown == ["added_before_reload.yaml", "first_push.yaml"], shown
