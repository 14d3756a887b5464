"""The workbench in a real browser: Debian's Chromium driven by Playwright (never ``playwright install``).

Plan, scrub to a contact, check the colour the browser holds for the hand, shortcut. The app runs
in-process on a free port with ``tests/data/first_push.yaml``; a screenshot lands in tmp_path
(``workbench.png``, or ``failure.png`` when the test fails).
"""

from __future__ import annotations

from pathlib import Path

from chromium import labelled as _labelled
from chromium import needs_chromium, one_browser_at_a_time, workbench_page
from chromium import wait as _wait

from workbench.view import CONTACT_RGB

SCENE = Path(__file__).resolve().parent / "data" / "first_push.yaml"
HAND_MESH = "/robot/hand_0"

pytestmark = [needs_chromium, one_browser_at_a_time]


def _node_color(page, name: str):
    return page.evaluate(
        """(name) => {
            const tree = window.__viserSceneTree;
            const node = tree === undefined ? undefined : tree.getState()[name];
            return node === undefined ? null : Array.from(node.message.props.color);
        }""", name)


def test_plan_scrub_to_contact_and_shortcut_in_chromium(app, tmp_path: Path):
    from playwright.sync_api import expect

    with workbench_page(app, tmp_path, 960, 600) as page:
        page.wait_for_function(f"() => window.__viserSceneTree.getState()[{HAND_MESH!r}] !== undefined",
                               timeout=30_000)
        assert _node_color(page, HAND_MESH) != list(CONTACT_RGB)

        # Plan.
        page.get_by_role("tab", name="Plan", exact=True).click()
        page.get_by_role("button", name="Plan", exact=True).click()
        expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=60_000)
        _wait(lambda: app.playback is not None and not app.player.time_slider.disabled, 10, "the plan in the player")

        # Scrub to a time where the hand touches the target, through the number box beside the slider.
        pb, digits = app.playback, int(app.player.time_slider.precision)
        times = [round(float(pb.times[i]), digits) for i in range(len(pb)) if "hand" in pb.frame(i).links]
        times = [t for t in times if "hand" in pb.frame(pb.index_at(t)).links]
        assert times, "the test scene's plan should have the hand touching the target"
        t = times[0]
        page.get_by_role("tab", name="Player", exact=True).click()
        box = _labelled(page, "Time")
        expect(box).to_have_count(1)
        expect(box).to_be_enabled()
        box.fill(f"{t:.{digits}f}")
        _wait(lambda: abs(float(app.player.time_slider.value) - t) < 1e-9, 10, f"the server's Time slider at {t}")
        page.wait_for_function(
            """([name, rgb]) => {
                const node = window.__viserSceneTree.getState()[name];
                return node !== undefined && rgb.every((c, i) => node.message.props.color[i] === c);
            }""", arg=[HAND_MESH, list(CONTACT_RGB)], timeout=10_000)
        assert _node_color(page, HAND_MESH) == list(CONTACT_RGB)
        assert app.view.link_color("hand") == CONTACT_RGB

        # Shortcut for 2 s.
        budget = _labelled(page, "Shortcut budget (s)")
        expect(budget).to_have_count(1)
        budget.fill("2")
        _wait(lambda: float(app.player.shortcut_budget.value) == 2.0, 10, "the server's shortcut budget at 2 s")
        page.get_by_role("button", name="Shortcut", exact=True).click()
        expect(page.get_by_text("Shortcut done")).to_be_visible(timeout=60_000)
        _wait(lambda: len(app.events) >= 2, 10, "the shortcut's final message handled")
        assert app.events == [("plan:done", True), ("shortcut:done", True)]
        page.screenshot(path=str(tmp_path / "workbench.png"))
