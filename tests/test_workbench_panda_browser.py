"""The Franka Panda in the workbench, in Chromium: a shipped Panda scene loads with the arm drawn, plans, and the
drawn arm follows the Time box (needs the extra 'arms'; skipped, with the reason, without it)."""

from __future__ import annotations

from pathlib import Path

import pytest
from chromium import labelled, needs_chromium, one_browser_at_a_time, wait, workbench_page

from conftest import ARMS_INSTALLED, ARMS_MISSING, ROOT, served

pytestmark = [needs_chromium, one_browser_at_a_time, pytest.mark.skipif(not ARMS_INSTALLED, reason=ARMS_MISSING)]

SCENE = ROOT / "scenes" / "panda" / "low_clutter.yaml"
POSITION = """(name) => { const m = window.__viserMutable, pose = m === undefined ? undefined : m.nodePoseData[name];
                          return pose === undefined || pose.position == null ? null : Array.from(pose.position); }"""


def test_a_panda_scene_loads_plans_and_scrubs_in_chromium(tmp_path: Path):
    from playwright.sync_api import expect

    with served(SCENE, tmp_path) as app, workbench_page(app, tmp_path) as page:
        forearm = next(f"/robot/{g.name}" for g in app.view._model.geometryObjects
                       if app.view.robot.model.frames[g.parentFrame].name == "panda_link5")
        page.wait_for_function(f"() => window.__viserSceneTree.getState()[{forearm!r}] !== undefined", timeout=30_000)
        page.get_by_role("tab", name="Plan", exact=True).click()
        page.get_by_role("button", name="Plan", exact=True).click()
        expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=60_000)
        wait(lambda: app.playback is not None and not app.player.time_slider.disabled, 30, "the plan in the player")

        page.get_by_role("tab", name="Player", exact=True).click()
        box = labelled(page, "Time")
        digits = int(app.player.time_slider.precision)
        box.fill(f"{0:.{digits}f}")
        wait(lambda: float(app.player.time_slider.value) == 0.0, 30, "the server's Time at 0")
        page.wait_for_function(f"() => ({POSITION})({forearm!r}) !== null", timeout=30_000)
        start = page.evaluate(POSITION, forearm)
        end = round(float(app.playback.duration), digits)
        box.fill(f"{end:.{digits}f}")
        wait(lambda: abs(float(app.player.time_slider.value) - end) < 1e-6, 30, "the server's Time at the end")
        page.wait_for_function(f"""() => {{ const p = ({POSITION})({forearm!r}), s = {start};
                                   return p !== null && Math.hypot(p[0] - s[0], p[1] - s[1], p[2] - s[2]) > 0.01; }}""",
                               timeout=30_000)
        page.screenshot(path=str(tmp_path / "panda.png"))
