"""Planner labels and figure colours, read from the planner registry.

Results may name a planner this install does not register (an optional extra missing, or one
removed since): it keeps its name as its label and gets a spare colour, one that no registered planner
uses and no other unregistered planner in the same figures has.
"""

from __future__ import annotations

import colorsys
import itertools
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ...planning.registry import PlannerInfo

__all__ = ["colors", "label"]

# Candidates for planners the registry lacks, in the order they are handed out (matplotlib's tab10, then tab20's
# light shades): only those no registered planner uses are spare, and past them more are made (:func:`_made`).
_SPARE_COLORS = ("#d62728", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#1f77b4", "#ff7f0e", "#2ca02c",
                 "#9467bd", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2", "#c7c7c7",
                 "#dbdb8d", "#9edae5")


def _registered(algorithm: str) -> PlannerInfo | None:
    """The registry's entry for a planner, or None (results may name a planner this install lacks)."""
    from ...planning.registry import planners

    return next((p for p in planners() if p.name == algorithm), None)


def label(algorithm: str) -> str:
    """The planner's label for people (the registry's), or its name if it is not registered."""
    info = _registered(algorithm)
    return info.label if info is not None else algorithm


def colors(algorithms: Sequence[str]) -> dict[str, str]:
    """Each planner's figure colour (``"#rrggbb"``): the registry's, or, if it is not registered, the next spare one:
    a colour no registered planner uses (the registry as it is now) and no other unregistered planner here has."""
    from ...planning.registry import planners

    taken = {p.color.lower() for p in planners()}
    spare = (c for c in itertools.chain(_SPARE_COLORS, _made()) if c not in taken)
    out: dict[str, str] = {}
    for a in algorithms:
        if a not in out:
            info = _registered(a)
            out[a] = info.color if info is not None else next(spare)
    return out


def _made() -> Iterator[str]:
    """Colours past the candidates, none of them repeated: hues by the golden angle, at two lightnesses."""
    seen = set(_SPARE_COLORS)
    for i in itertools.count():
        r, g, b = colorsys.hls_to_rgb((i * 0.618033988749895) % 1.0, 0.45 if i % 2 else 0.6, 0.65)
        color = f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"
        if color not in seen:
            seen.add(color)
            yield color
