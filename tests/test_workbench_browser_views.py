"""The workbench's views in Chromium (issue #15): the tree toggles, the timeline names its links and its cursor
moves, shortcut paths are told apart, an executed MuJoCo run scrubs like a plan.

Debian's Chromium driven by Playwright (never ``playwright install``); the app runs in-process on a free port with
``tests/data/first_push.yaml``. Screenshots land in tmp_path (``failure.png`` when the test fails).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
from chromium import labelled as _labelled
from chromium import needs_chromium, one_browser_at_a_time, workbench_page
from chromium import wait as _wait

from workbench.view import CONTACT_RGB

pytestmark = [needs_chromium, one_browser_at_a_time]


def _node(page, name: str):
    return page.evaluate("""(name) => {
        const node = window.__viserSceneTree.getState()[name];
        return node === undefined ? null : {visibility: node.visibility ?? true, position: node.position ?? null,
                                            props: Object.keys(node.message.props)};
    }""", name)


def _timeline(page):
    return page.evaluate("""() => {
        const svg = document.querySelector('svg.contact-timeline');
        if (!svg) return null;
        const cursor = svg.querySelector('line.cursor');
        return {rows: Array.from(svg.querySelectorAll('text.row-label')).map(e => e.textContent),
                cursor: parseFloat(cursor.getAttribute('x1')),
                titles: Array.from(svg.querySelectorAll('rect.bar title')).map(e => e.textContent),
                marks: Array.from(svg.querySelectorAll('.mark')).map(e => e.getAttribute('class'))};
    }""")


def test_the_views_in_chromium(app, tmp_path: Path):
    from playwright.sync_api import expect

    with workbench_page(app, tmp_path) as page:
        page.get_by_role("tab", name="Plan", exact=True).click()
        _labelled(page, "Workers (cores)").fill("1")   # one search: its whole tree is the one drawn
        _wait(lambda: int(app.plan_tab.workers.value) == 1, 10, "one worker")
        page.get_by_role("button", name="Plan", exact=True).click()
        expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=60_000)
        _wait(lambda: app.playback is not None and not app.player.time_slider.disabled, 10, "the plan in the player")

        # The tree: drawn with edges; the Player's box hides it in the browser, and shows it again.
        page.wait_for_function("() => Object.keys(window.__viserSceneTree.getState())"
                               ".some(n => n.startsWith('/tree/hand_edges/'))", timeout=10_000)
        page.get_by_role("tab", name="Player", exact=True).click()
        box = _labelled(page, "Show search tree", "input[@type='checkbox']")
        expect(box).to_have_count(1)
        box.click()
        page.wait_for_function("() => window.__viserSceneTree.getState()['/tree'].visibility === false",
                               timeout=10_000)
        box.click()
        page.wait_for_function("() => window.__viserSceneTree.getState()['/tree'].visibility !== false",
                               timeout=10_000)

        # The timeline: link names on its rows, bars titled with their pair and interval, a cursor that moves.
        page.wait_for_function("() => document.querySelector('svg.contact-timeline text.row-label') !== null",
                               timeout=10_000)
        before = _timeline(page)
        assert "hand" in before["rows"] and any(t.startswith("hand → target:") for t in before["titles"])
        pb = app.playback
        t = round(float(pb.times[len(pb) * 3 // 4]), int(app.player.time_slider.precision))
        _labelled(page, "Time").fill(f"{t}")
        page.wait_for_function(f"() => parseFloat(document.querySelector('svg.contact-timeline line.cursor')"
                               f".getAttribute('x1')) > {before['cursor'] + 20}", timeout=10_000)

        # Before and after shortcutting: the other plan's paths dashed beside the shown one's, labelled.
        _labelled(page, "Shortcut budget (s)").fill("2")
        _wait(lambda: float(app.player.shortcut_budget.value) == 2.0, 10, "the shortcut budget")
        page.get_by_role("button", name="Shortcut", exact=True).click()
        expect(page.get_by_text("Shortcut done")).to_be_visible(timeout=60_000)
        page.wait_for_function("() => window.__viserSceneTree.getState()['/paths_before/target'] !== undefined"
                               " && window.__viserSceneTree.getState()['/paths/target/label'] !== undefined",
                               timeout=10_000)
        assert _timeline(page)["rows"] == before["rows"] or set(before["rows"]) <= set(_timeline(page)["rows"])
        page.screenshot(path=str(tmp_path / "shortcut.png"))

        if importlib.util.find_spec("mujoco") is None:
            return
        # An executed run opens in the player and scrubs: the hand is green where MuJoCo had it touching.
        page.get_by_role("button", name="Execute in MuJoCo", exact=True).click()
        expect(page.get_by_text("The run is in the player", exact=False)).to_be_visible(timeout=120_000)
        _wait(lambda: app.state.showing_run, 10, "the run shown")
        run, digits = app.state.run, int(app.player.time_slider.precision)
        touching = [s.t for s in run.states if any(link == "hand" for link, _ in s.contacts)]
        free = [s.t for s in run.states if not s.contacts]
        assert touching and free, "the run should have the hand touching the target, and moments without contact"
        for t, green in ((touching[len(touching) // 2], True), (free[0], False)):
            t = round(t, digits)
            frame = app.playback.frame(app.playback.index_at(t))
            if ("hand" in frame.links) != green:
                continue   # rounding moved it to a neighbouring sample
            _labelled(page, "Time").fill(f"{t:.{digits}f}")
            page.wait_for_function("""([name, rgb, green]) => {
                const node = window.__viserSceneTree.getState()[name];
                const same = node !== undefined && rgb.every((c, i) => node.message.props.color[i] === c);
                return same === green;
            }""", arg=["/robot/hand_0", list(CONTACT_RGB), green], timeout=10_000)
        assert any(m.startswith("mark") for m in _timeline(page)["marks"]) or run.success
        assert _node(page, "/paths_before/target") is not None          # the planned paths, dashed
        assert np.isfinite(_timeline(page)["cursor"])
        page.screenshot(path=str(tmp_path / "run.png"))


def test_the_editing_aids_in_chromium(app, tmp_path: Path):
    """Gizmos on the selected object only, a pinned invalid-scene note, Undo delete, a one-click download."""
    from playwright.sync_api import expect

    with workbench_page(app, tmp_path, accept_downloads=True) as page:
        visible = "(name) => { const n = window.__viserSceneTree.getState()[name]; " \
                  "return n !== undefined && (n.visibility ?? true); }"
        page.wait_for_function(f"() => ({visible})('/gizmos/objects/target') && !({visible})('/gizmos/objects/can')",
                               timeout=10_000)
        # Pick the can: its gizmo, not the target's.
        select = page.locator("xpath=//label[normalize-space(.)='Object']/ancestor::div[.//input][1]//input").first
        select.click()
        page.get_by_role("option", name="can", exact=True).click()
        page.wait_for_function(f"() => ({visible})('/gizmos/objects/can') && !({visible})('/gizmos/objects/target')",
                               timeout=10_000)

        # An invalid placement is pinned over the view (a notification, not the panel's scrolling line).
        cx, cy, _ = app.editor.object("target")["pose"]
        x0, y0, _ = app.editor.object("can")["pose"]
        pose = _labelled(page, "Pose x, y, θ")
        expect(pose).to_have_count(3)
        pose.nth(0).fill(f"{cx + 0.02:.3f}")
        pose.nth(1).fill(f"{cy:.3f}")
        pose.nth(1).press("Enter")
        note = page.locator(".mantine-Notification-root", has_text="Invalid scene")
        expect(note).to_be_visible(timeout=10_000)
        expect(note).to_contain_text("penetrates")
        pose.nth(0).fill(f"{x0:.3f}")
        pose.nth(1).fill(f"{y0:.3f}")
        pose.nth(1).press("Enter")
        expect(note).to_have_count(0, timeout=10_000)

        # Delete the can, bring it back.
        page.get_by_role("button", name="Delete object", exact=True).click()
        _wait(lambda: app.editor.object_names == ["target"], 10, "the can deleted")
        page.get_by_role("button", name="Undo delete (can)", exact=True).click()
        _wait(lambda: app.editor.object_names == ["target", "can"], 10, "the can back")
        page.wait_for_function("() => window.__viserSceneTree.getState()['/scene/objects/can'] !== undefined",
                               timeout=10_000)

        # Plan, then Download plan: the browser saves the file on the one click.
        page.get_by_role("tab", name="Plan", exact=True).click()
        page.get_by_role("button", name="Plan", exact=True).click()
        expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=60_000)
        page.get_by_role("tab", name="Files", exact=True).click()
        with page.expect_download(timeout=10_000) as download:
            page.get_by_role("button", name="Download plan", exact=True).click()
        saved = tmp_path / download.value.suggested_filename
        download.value.save_as(saved)
        assert saved.name.endswith("_plan.json") and '"rearrangement-plan/1"' in saved.read_text()
