"""Planner labels and figure colours, read from the planner registry.

Results may name a planner this install does not register (an optional extra missing, or one
removed since): it keeps its name as its label and gets a spare colour.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ...planning.registry import PlannerInfo

__all__ = ["colors", "label"]

_SPARE_COLORS = ["#d62728", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"]


def _registered(algorithm: str) -> PlannerInfo | None:
    """The registry's entry for a planner, or None (results may name a planner this install lacks)."""
    from ...planning.registry import planners

    return next((p for p in planners() if p.name == algorithm), None)


def label(algorithm: str) -> str:
    """The planner's label for people (the registry's), or its name if it is not registered."""
    info = _registered(algorithm)
    return info.label if info is not None else algorithm


def colors(algorithms: Sequence[str]) -> dict[str, str]:
    """Each planner's figure colour (``"#rrggbb"``): the registry's, or the next spare one if it is not registered."""
    spare = iter(_SPARE_COLORS * 3)
    return {a: (info.color if (info := _registered(a)) is not None else next(spare)) for a in algorithms}
