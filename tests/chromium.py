"""Driving the workbench in Debian's Chromium with Playwright (never ``playwright install``): shared by the browser tests.

:func:`workbench_page` opens the app's page in headless Chromium (software WebGL) and waits until viser's
client is connected; on an exception inside it the page is photographed into ``failure.png``.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
               "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]

needs_chromium = pytest.mark.skipif(not CHROMIUM.exists(), reason=f"{CHROMIUM} is absent (apt-get install -y chromium)")
# Every browser test runs on one pytest-xdist worker, one after another: two software-rendering Chromiums at once on
# two cores starve each other past Playwright's time-outs (see conftest.pytest_collection_modifyitems).
one_browser_at_a_time = pytest.mark.xdist_group("chromium")
# Playwright's time-out for each action (click, screenshot) on a page: generous, for a loaded machine.
ACTION_TIMEOUT_MS = 90_000
# viser's page sends every GUI input's changes through one sender throttled to 50 ms that keeps only the latest
# message: a second input changed within 50 ms of another replaces the first one's change, which the server then never
# hears of. A person cannot edit two fields that fast; Playwright can, so a test pauses this long after each edit.
GUI_THROTTLE_PAUSE_MS = 120


def wait(predicate, timeout: float, what: str) -> None:
    """Poll ``predicate`` (server side) until true; fail naming ``what`` after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


def labelled(page, label: str, kind: str = "input[not(@type='hidden')]"):
    """The ``kind`` elements in the GUI row labelled ``label`` (default: its visible inputs; a slider's row:
    the number box beside it)."""
    return page.locator(f"xpath=//label[normalize-space(.)='{label}']/ancestor::div[.//{kind}][1]//{kind}")


@contextlib.contextmanager
def workbench_page(app, tmp_path: Path, width: int = 1280, height: int = 760, **page_options) -> Iterator:
    """A Chromium page on ``app``'s address, connected, the workbench's page script running (the number-field guard);
    ``failure.png`` in ``tmp_path`` if the body raises."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=LAUNCH_ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": width, "height": height}, **page_options)
            page.set_default_timeout(ACTION_TIMEOUT_MS)
            try:
                page.goto(f"http://127.0.0.1:{app.server.get_port()}")
                page.wait_for_function("() => window.__viserSceneTree !== undefined && window.__wbNumberGuard"
                                       " && !document.body.innerText.includes('Connecting...')", timeout=30_000)
                yield page
            except BaseException:
                page.screenshot(path=str(tmp_path / "failure.png"))
                raise
        finally:
            browser.close()


def still_screenshot(page):
    """A screenshot, as an (H, W, 3) int array, once the view stands still (two in a row alike: the scene fades in,
    the camera glides); AssertionError if it does not within about 6 s."""
    import io

    import numpy as np
    from PIL import Image

    last = None
    for _ in range(40):
        page.wait_for_timeout(150)
        now = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)
        if last is not None and np.abs(now - last).max() <= 2:
            return now
        last = now
    raise AssertionError("the view did not stand still for two screenshots in a row")
