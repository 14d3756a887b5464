"""The workbench's HTML export plays a plan from disk, with no server, in a real browser."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import planner
from workbench.recording import export_recording

DATA = Path(__file__).parent / "data"
CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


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


@pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium is not installed (./run-tests installs it as root)")
def test_the_export_plays_from_file_in_chromium(recording: Path, tmp_path: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 960, "height": 600})
            page.goto(recording.as_uri())
            page.wait_for_function("() => window.__viserSceneTree && "
                                   "Object.keys(window.__viserSceneTree.getState()).includes('/robot/hand_0')",
                                   timeout=30000)
            nodes = page.evaluate("() => Object.keys(window.__viserSceneTree.getState())")
            page.screenshot(path=str(tmp_path / "export.png"))
        finally:
            browser.close()
    assert {"/scene/table", "/scene/objects/target", "/scene/objects/can", "/scene/goal", "/robot/link5_0"} <= set(nodes)
