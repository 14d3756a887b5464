"""The workbench's HTML export plays a plan from disk, with no server, in a real browser."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from chromium import ACTION_TIMEOUT_MS, CHROMIUM, LAUNCH_ARGS, needs_chromium, one_browser_at_a_time

import planner
from workbench.recording import export_recording

DATA = Path(__file__).parent / "data"
pytestmark = one_browser_at_a_time


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    assert plan.success
    path = tmp_path_factory.mktemp("export") / "first_push_plan.html"
    path.write_text(export_recording(plan), encoding="utf-8")
    return path


def test_the_export_is_one_self_contained_page(recording: Path) -> None:
    html = recording.read_text(encoding="utf-8")
    assert html.lstrip().lower().startswith("<!doctype html>")
    assert not re.findall(r"<script[^>]*\bsrc=\"(?!data:)", html), "the page loads scripts from elsewhere"
    assert "ws://" not in html
    # The plan's panel: statistics, legend, the contact timeline with its link rows.
    assert "id='plan-panel'" in html and "manipulator path (joints)" in html and "(goal object)" in html
    assert 'class="contact-timeline"' in html and 'class="row-label"' in html and 'class="bar goal"' in html


@needs_chromium
def test_the_export_plays_from_file_in_chromium(recording: Path, tmp_path: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=LAUNCH_ARGS)
        try:
            page = browser.new_page(viewport={"width": 960, "height": 600})
            page.set_default_timeout(ACTION_TIMEOUT_MS)
            page.goto(recording.as_uri())
            page.wait_for_function("() => window.__viserSceneTree && "
                                   "Object.keys(window.__viserSceneTree.getState()).includes('/robot/hand_0')",
                                   timeout=30000)
            nodes = page.evaluate("() => Object.keys(window.__viserSceneTree.getState())")
            # The timeline is on the page, names its rows, and its cursor follows the playback.
            labels = page.evaluate("() => Array.from(document.querySelectorAll('#plan-panel svg text.row-label'))"
                                   ".map(e => e.textContent)")
            assert "hand" in labels
            cursor = "() => parseFloat(document.querySelector('#plan-panel line.cursor').dataset.t)"
            page.wait_for_function(f"() => ({cursor})() > 0.5", timeout=30000)
            page.screenshot(path=str(tmp_path / "export.png"))
        finally:
            browser.close()
    assert {"/scene/table", "/scene/objects/target", "/scene/objects/can", "/scene/goal", "/robot/link5_0"} <= set(nodes)
