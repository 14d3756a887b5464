"""What the site's hooks (``settings_tables``, ``api_exports``) share: the ``planner`` package as Griffe sees it,
and the replacing of their markers.

Loaded statically (no import), with the :mod:`rst_docstrings` extension the API pages use, so that a table's
descriptions read like the API's; loaded again only when a file under ``planner/`` has changed since
(``mkdocs serve`` rebuilds on every save).
"""

from __future__ import annotations

import importlib.util
import re
import sys
from collections.abc import Callable
from pathlib import Path

import griffe

ROOT = Path(__file__).resolve().parents[2]
_cache: dict[str, object] = {}


def _extension():
    spec = importlib.util.spec_from_file_location("rst_docstrings", Path(__file__).with_name("rst_docstrings.py"))
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("rst_docstrings", module)
    spec.loader.exec_module(module)
    return module.RstDocstrings()


def tree() -> griffe.Module:
    """The ``planner`` package, its docstrings in Markdown."""
    stamp = max(p.stat().st_mtime_ns for p in (ROOT / "planner").rglob("*.py"))
    if _cache.get("stamp") != stamp:
        _cache["extension"] = extension = _extension()
        _cache["tree"] = griffe.load("planner", search_paths=[str(ROOT)], docstring_parser="google",
                                     extensions=griffe.load_extensions(extension))
        _cache["stamp"] = stamp
    return _cache["tree"]


def markdown(text: str, obj: griffe.Object) -> str:
    """reStructuredText ``text`` (a source comment, say) as Markdown, its names resolved from ``obj``."""
    root = tree()
    return _cache["extension"].markdown(text, obj, root)


def lookup(path: str) -> griffe.Object:
    """The object at a dotted ``path`` under ``planner`` (aliases followed); KeyError if there is none."""
    obj = tree()
    for name in path.split(".")[1:]:
        obj = obj.members[name]
        if obj.is_alias:
            obj = obj.final_target
    return obj


FENCE = re.compile(r"^[ \t]*(`{3,}|~{3,})")


def replace_markers(markdown: str, marker: re.Pattern, table: Callable[[str], str]) -> str:
    """``markdown`` with each line that is ``marker`` alone replaced by ``table(its argument)``; lines in fenced
    code blocks are left alone (a page may show a marker as an example)."""
    out, fence = [], None
    for line in markdown.splitlines(keepends=True):
        if match := FENCE.match(line):
            if fence is None:
                fence = match.group(1)
            elif match.group(1).startswith(fence):
                fence = None
        elif fence is None and (found := marker.fullmatch(line.strip())):
            line = table(found.group(1)) + "\n"
        out.append(line)
    return "".join(out)
