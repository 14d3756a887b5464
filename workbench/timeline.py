"""The contact timeline (the paper's Fig. 2, top) as an SVG the Player shows and the HTML recording embeds.

One row per arm link that touches an object in any plan of the scene (the same rows, in the arm's
order, for a plan before and after shortcutting, and for an executed run); a bar where the link
touches an object, in the object's colour, outlined when the object is the goal object; hovering a
bar shows the link, the object and the interval (an SVG ``<title>``). A vertical cursor marks the
time shown; a closed-loop run's corrections (▲ repair, ◆ replan, ▼ retreat) sit above the rows, and
the time an executed run parts from its plan is a dashed line. Plain Python, no viser: a string in,
a string out, so the workbench, the recording and the tests share it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from html import escape

from planner import ContactInterval

__all__ = ["MARK_SYMBOLS", "MERGED_NOTE", "MERGE_GAP_STEPS", "Mark", "link_rows", "merge_gaps", "tick_step",
           "timeline_svg"]

MERGE_GAP_STEPS = 5
"""In a MuJoCo run's timeline, a pair's contacts less than this many recorded states apart are one bar. MuJoCo's
contacts flicker: an open-loop run of the shipped high_clutter scene's plan (seed 0) had 104 contact intervals, 84 of
them 1-4 states (25-100 ms of plan time, about a pixel of the timeline) after the same pair's previous one; merged,
20 bars remain. Planned trajectories are drawn as they are."""
MERGED_NOTE = (f"MuJoCo run: a link's contacts with an object less than {MERGE_GAP_STEPS} recorded steps apart "
               "are drawn as one bar (its contacts flicker).")
"""The timeline's legend says so when it shows a run."""

MARK_SYMBOLS = {"repair": ("▲", "#2ca02c"), "replan": ("◆", "#d62728"), "retreat": ("▼", "#ff7f0e"),
                "no-plan": ("✕", "#7f7f7f")}
"""A closed-loop correction's symbol and colour on the timeline, by its kind."""

_LEFT, _RIGHT, _TOP, _ROW, _BOTTOM = 58, 10, 18, 15, 24   # px of the drawing (it scales to the panel's width)


@dataclass(frozen=True)
class Mark:
    """Something that happened at ``t`` s of the shown trajectory: a correction (``kind`` a key of
    :data:`MARK_SYMBOLS`), or ``"diverged"`` (an executed run parts from its plan there)."""

    t: float
    kind: str
    detail: str = ""


def link_rows(link_names: Sequence[str], interval_sets: Iterable[Sequence[ContactInterval]]) -> list[str]:
    """The timeline's rows: the links (of ``link_names``, in that order: the arm's) that touch something in any
    of the interval sets (one per plan of the scene)."""
    touching = {c.a for intervals in interval_sets for c in intervals}
    return [n for n in link_names if n in touching]


def merge_gaps(intervals: Iterable[ContactInterval], steps: int = MERGE_GAP_STEPS) -> list[ContactInterval]:
    """``intervals`` with each pair's intervals joined where fewer than ``steps`` states separate them (a gap of
    ``steps - 1`` states or less), sorted as :func:`planner.contact_intervals` sorts them."""
    out: list[ContactInterval] = []
    last: dict[tuple[str, str], int] = {}   # pair -> index in out of its latest interval
    for c in sorted(intervals, key=lambda c: (c.start, c.a, c.b)):
        k = last.get((c.a, c.b))
        if k is not None and c.start - out[k].end - 1 < steps:
            prev = out[k]
            if c.end > prev.end:
                out[k] = ContactInterval(prev.a, prev.b, prev.start, c.end, prev.t_start, c.t_end)
            continue
        last[(c.a, c.b)] = len(out)
        out.append(c)
    return out


def tick_step(duration: float, most: int = 8) -> float:
    """A readable step (s) between time ticks: 1, 2 or 5 times a power of ten, at most ``most`` ticks."""
    if not duration > 0:
        return 1.0
    raw = duration / most
    power = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * power >= raw:
            return m * power
    return 10.0 * power


def _fmt(t: float) -> str:
    return f"{t:.2f}".rstrip("0").rstrip(".") if abs(t) < 100 else f"{t:.0f}"


def timeline_svg(intervals: Sequence[ContactInterval], rows: Sequence[str], duration: float, current: float,
                 colors: dict[str, str], goal_object: str | None = None, marks: Sequence[Mark] = (),
                 width: int = 330) -> str:
    """The timeline of one trajectory as an SVG element (a string).

    ``intervals``: its link–object contacts (others are left out); ``rows``: the link rows (:func:`link_rows`);
    ``duration``: its length (s); ``current``: the time shown (s), where the cursor is; ``colors``: object
    name → ``#rrggbb``; ``goal_object``: whose pushes are outlined; ``marks``: corrections and divergence.
    """
    rows = list(rows)
    height = _TOP + _ROW * max(1, len(rows)) + _BOTTOM
    span = max(float(duration), 1e-6)
    inner = width - _LEFT - _RIGHT

    def x(t: float) -> float:
        return _LEFT + inner * min(max(t, 0.0), span) / span

    out = [(f'<svg class="contact-timeline" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" '
            f'width="100%" style="font: 10px sans-serif; display: block" data-duration="{span:.6g}" '
            f'data-left="{_LEFT}" data-inner="{inner}">')]
    bottom = _TOP + _ROW * max(1, len(rows))
    step = tick_step(span)
    k = 0
    while k * step <= span + 1e-9:
        tx = x(k * step)
        out.append(f'<line x1="{tx:.1f}" y1="{_TOP - 2}" x2="{tx:.1f}" y2="{bottom}" stroke="#e3e3e3"/>'
                   f'<text class="tick" x="{tx:.1f}" y="{bottom + 11}" text-anchor="middle" fill="#555">'
                   f'{_fmt(k * step)}</text>')
        k += 1
    out.append(f'<text x="{_LEFT + inner / 2:.1f}" y="{bottom + 22}" text-anchor="middle" fill="#555">time (s)</text>')
    for r, name in enumerate(rows):
        y = _TOP + _ROW * r
        out.append(f'<text class="row-label" x="{_LEFT - 4}" y="{y + _ROW / 2 + 3.5:.1f}" text-anchor="end" '
                   f'fill="#333">{escape(name)}</text>')
    if not rows:
        out.append(f'<text x="{_LEFT + inner / 2:.1f}" y="{_TOP + 10}" text-anchor="middle" fill="#888">'
                   'no link touches an object</text>')
    index = {name: r for r, name in enumerate(rows)}
    for c in intervals:
        r = index.get(c.a)
        if r is None:
            continue
        x0, x1 = x(c.t_start), x(c.t_end)
        goal = c.b == goal_object
        fill = colors.get(c.b, "#444444")
        style = 'stroke="#111" stroke-width="1.2" fill-opacity="0.95"' if goal else 'fill-opacity="0.6"'
        title = f"{c.a} → {c.b}: {_fmt(c.t_start)}–{_fmt(c.t_end)} s" + (" (the goal object)" if goal else "")
        out.append(f'<rect class="bar{" goal" if goal else ""}" data-link="{escape(c.a)}" data-object="{escape(c.b)}" '
                   f'x="{x0:.1f}" y="{_TOP + _ROW * r + 2}" width="{max(x1 - x0, 1.5):.1f}" height="{_ROW - 4}" '
                   f'fill="{escape(fill)}" {style}><title>{escape(title)}</title></rect>')
    for m in marks:
        mx = x(m.t)
        if m.kind == "diverged":
            out.append(f'<line class="mark diverged" x1="{mx:.1f}" y1="{_TOP - 6}" x2="{mx:.1f}" y2="{bottom}" '
                       f'stroke="#7b3294" stroke-width="1.2" stroke-dasharray="3 2"><title>'
                       f'{escape(m.detail or "the run parts from its plan")} at {_fmt(m.t)} s</title></line>')
            continue
        symbol, colour = MARK_SYMBOLS.get(m.kind, ("●", "#444"))
        out.append(f'<text class="mark {escape(m.kind)}" x="{mx:.1f}" y="{_TOP - 5}" text-anchor="middle" '
                   f'fill="{colour}">{symbol}<title>{escape(m.kind)} at {_fmt(m.t)} s'
                   f'{": " + escape(m.detail) if m.detail else ""}</title></text>')
    cx = x(current)
    out.append(f'<line class="cursor" data-t="{current:.4f}" x1="{cx:.1f}" y1="{_TOP - 8}" x2="{cx:.1f}" '
               f'y2="{bottom}" stroke="#000" stroke-width="1.5"/>'
               f'<text class="cursor-label" x="{min(cx + 3, width - 2):.1f}" y="9" fill="#000" '
               f'text-anchor="{"end" if cx > width - 40 else "start"}">{_fmt(current)} s</text>')
    out.append("</svg>")
    return "".join(out)
