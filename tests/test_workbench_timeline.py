"""The contact timeline's SVG (workbench/timeline.py): rows, ticks, bars, the cursor, marks."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest

from planner import ContactInterval
from workbench.timeline import Mark, link_rows, tick_step, timeline_svg

LINKS = ("link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand")
NS = "{http://www.w3.org/2000/svg}"


def _iv(a, b, t0, t1):
    return ContactInterval(a, b, int(t0 * 20), int(t1 * 20), t0, t1)


def _parse(svg: str) -> ET.Element:
    return ET.fromstring(svg)   # well-formed XML, or this raises


def test_rows_are_the_links_touching_in_any_plan_in_the_arms_order():
    before = [_iv("hand", "target", 1, 2), _iv("link5", "can", 2, 3)]
    after = [_iv("hand", "target", 0.5, 1)]
    assert link_rows(LINKS, [after]) == ["hand"]
    assert link_rows(LINKS, [after, before]) == link_rows(LINKS, [before, after]) == ["link5", "hand"]


@pytest.mark.parametrize("duration, step", [(0.4, 0.05), (3.0, 0.5), (9.0, 2.0), (14.0, 2.0), (41.0, 10.0)])
def test_ticks_are_one_two_or_five_times_a_power_of_ten_and_at_most_eight(duration, step):
    assert tick_step(duration) == pytest.approx(step)
    assert duration / tick_step(duration) <= 8


def test_the_svg_names_its_rows_titles_its_bars_outlines_goal_pushes_and_moves_its_cursor():
    intervals = [_iv("hand", "target", 1.0, 2.5), _iv("link5", "can", 2.0, 3.0), _iv("can", "target", 2.0, 2.2)]
    rows = ["link5", "hand"]
    colors = {"target": "#2ca02c", "can": "#d62728"}
    a = _parse(timeline_svg(intervals, rows, 4.0, 1.0, colors, "target"))
    labels = [t.text for t in a.iter(f"{NS}text") if t.get("class") == "row-label"]
    assert labels == rows
    bars = [r for r in a.iter(f"{NS}rect") if "bar" in r.get("class", "")]
    assert len(bars) == 2                                            # object-object contacts have no row
    goal = [b for b in bars if "goal" in b.get("class")]
    assert [b.get("data-link") for b in goal] == ["hand"] and goal[0].get("stroke") == "#111"
    assert goal[0].find(f"{NS}title").text == "hand → target: 1–2.5 s (the goal object)"
    y = {b.get("data-link"): float(b.get("y")) for b in bars}
    assert y["link5"] < y["hand"]                                   # rows top to bottom in the given order
    ticks = [t.text for t in a.iter(f"{NS}text") if t.get("class") == "tick"]
    assert ticks == ["0", "0.5", "1", "1.5", "2", "2.5", "3", "3.5", "4"]
    cursor = lambda root: next(x for x in root.iter(f"{NS}line") if x.get("class") == "cursor")
    b = _parse(timeline_svg(intervals, rows, 4.0, 3.0, colors, "target"))
    x1, x3 = float(cursor(a).get("x1")), float(cursor(b).get("x1"))
    assert x3 > x1 and cursor(a).get("x1") == cursor(a).get("x2")   # vertical, and it moves with the time
    assert x1 == pytest.approx(float(goal[0].get("x")), abs=0.11)    # at 1 s, where the goal push starts


def test_marks_and_divergence_are_drawn_with_their_times():
    svg = timeline_svg([], [], 10.0, 0.0, {}, None,
                       [Mark(2.0, "repair"), Mark(3.0, "replan", "a new plan"), Mark(4.0, "retreat"),
                        Mark(5.0, "diverged", "target 2 cm off")])
    root = _parse(svg)
    kinds = [e.get("class") for e in root.iter() if (e.get("class") or "").startswith("mark")]
    assert kinds == ["mark repair", "mark replan", "mark retreat", "mark diverged"]
    assert "▲" in svg and "◆" in svg and "▼" in svg and "no link touches an object" in svg
    assert re.search(r"target 2 cm off at 5 s", svg)


def test_names_are_escaped():
    svg = timeline_svg([_iv("a<b", "x&y", 0, 1)], ["a<b"], 1.0, 0.5, {"x&y": "#123456"}, "x&y")
    root = _parse(svg)
    assert [t.text for t in root.iter(f"{NS}text") if t.get("class") == "row-label"] == ["a<b"]
