"""The report's entry point: a results folder in, figures, ``summary.json`` and ``README.md`` out."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ...errors import RearrangementError
from .figures import draw_figures, figure_class
from .load import load_results
from .markdown import readme
from .summary import summary_of

__all__ = ["make_report"]


def make_report(results_dir: str | Path, out_dir: str | Path) -> Path:
    """Write the figures, ``summary.json`` and ``README.md`` for a results folder into ``out_dir``.

    Returns the path of ``out_dir/README.md``. Raises :class:`RearrangementError` with a one-line
    message if the folder has no config.json, no finished trials, or malformed records, or if
    matplotlib is not installed.
    """
    res = load_results(results_dir)
    figure = figure_class()
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RearrangementError(f"{out}: cannot create the report folder ({e.strerror})") from None
    summary = summary_of(res)
    figures = draw_figures(summary, res, figure, out)
    summary["figures"] = [f for f in figures.values() if f]
    (out / "summary.json").write_text(json.dumps(_nan_to_none(summary), indent=1, allow_nan=False) + "\n",
                                      encoding="utf-8")
    path = out / "README.md"
    path.write_text(readme(summary, figures), encoding="utf-8")
    return path


def _nan_to_none(x: Any) -> Any:
    """``x`` with every NaN or infinite float, however deeply nested, replaced by None (JSON's null)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _nan_to_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_nan_to_none(v) for v in x]
    return x
