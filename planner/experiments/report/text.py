"""Numbers as the report writes them, shared by the summary, the figures and the Markdown."""

from __future__ import annotations

import math
from typing import Any

from .load import is_number

__all__ = ["general", "p_is", "p_value", "percent"]


def general(x: Any) -> str:
    """A number in ``{:g}`` form; anything else (None, a string) as ``str`` gives it."""
    return f"{x:g}" if is_number(x) else str(x)


def p_value(p: float | None) -> str:
    """A p-value to four decimals, ``< 0.0001`` below that, ``–`` if missing."""
    if p is None or not math.isfinite(p):
        return "–"
    return "< 0.0001" if p < 1e-4 else f"{p:.4f}"


def p_is(p: float | None) -> str:
    """``p = 0.0123`` or ``p < 0.0001``."""
    text = p_value(p)
    return f"p {text}" if text.startswith("<") else f"p = {text}"


def percent(x: float | None, digits: int = 1, signed: bool = False) -> str:
    """A fraction as a percentage (``0.123`` → ``12.3%``, ``+12.3%`` if signed), ``–`` if missing."""
    if x is None or not math.isfinite(x):
        return "–"
    return f"{100 * x:{'+' if signed else ''}.{digits}f}%"
