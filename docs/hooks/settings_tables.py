"""MkDocs hook: ``<!-- settings-table: planner.planning.settings.PlannerSettings -->`` on a line of its own in a page
(outside code blocks) becomes the table of that settings dataclass: every field, its type, its default, its unit and
what it does, generated from the code at build time (so it cannot fall behind it).

A field's description is the first of: its entry in the class's ``Attributes:`` section, its own docstring (the
string after the field), the comment on its line, the comment lines just above it. The unit is what the
description starts with (``m: ...``, ``rad/s, ...``, ``s of simulated time ...``, ``... (m) ...``), taken out of
the description when it stood alone before ``:`` or ``,``. A default that is a settings dataclass links to its
class. An unknown class, or a class that is not a dataclass, fails the build. The defaults are the imported
classes' (``mkdocs serve`` shows a changed default after a restart; descriptions follow every save).
"""

from __future__ import annotations

import dataclasses
import enum
import importlib
import io
import re
import sys
import tokenize
from pathlib import Path

from mkdocs.exceptions import PluginError

sys.path.insert(0, str(Path(__file__).parent))
import planner_tree

MARKER = re.compile(r"<!--\s*settings-table:\s*([\w.]+)\s*-->")

_UNIT = r"(?:N m s / rad|N m / rad|m/s²|m/s|rad/s|metres|seconds|radians|kg|rad|m|s|N)"
LEADING_UNIT = re.compile(rf"^(?P<unit>{_UNIT}(?: per (?:joint|radian))?)(?P<sep>[:,]\s+| (?=of |between |per |\())")
INLINE_UNIT = re.compile(rf"\((?P<unit>{_UNIT})[;),]")
PER_UNIT = re.compile(r",? per (?P<unit>metre|radian)\b")
WORDS = {"metres": "m", "seconds": "s", "radians": "rad", "m per radian": "m/rad", "metre": "1/m", "radian": "1/rad"}


def split_unit(description: str) -> tuple[str, str]:
    """``(unit, description)``: the unit the description states, and the description without a bare leading one."""
    if match := LEADING_UNIT.match(description):
        unit = WORDS.get(match["unit"], match["unit"])
        if match["sep"].strip():   # "m: an object ..." -> "an object ..."
            description = description[match.end():]
        return unit, description
    if match := INLINE_UNIT.search(description[:80]):
        return WORDS.get(match["unit"], match["unit"]), description
    if match := PER_UNIT.search(description[:60]):
        return WORDS[match["unit"]], description
    return "", description


def _comments(path: Path, lineno: int) -> str:
    """The comment on source line ``lineno`` of ``path``, else the comment lines right above it."""
    lines = path.read_text(encoding="utf-8").splitlines()
    line = lines[lineno - 1]
    for token in tokenize.generate_tokens(io.StringIO(line + "\n").readline):
        if token.type == tokenize.COMMENT:
            return token.string.lstrip("#").strip()
    above = []
    i = lineno - 2
    while i >= 0 and lines[i].strip().startswith("#"):
        above.insert(0, lines[i].strip().lstrip("#").strip())
        i -= 1
    return " ".join(above)


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _cell(text: str) -> str:
    """``text`` for a table cell: ``|`` outside code spans escaped (inside them, the table parser leaves it)."""
    parts = re.split(r"(`+[^`]*`+)", text)
    return "".join(part if part.startswith("`") else part.replace("|", "\\|") for part in parts)


def _default(field: dataclasses.Field, expression: str | None) -> str:
    if field.default is not dataclasses.MISSING:
        value = field.default
    elif field.default_factory is not dataclasses.MISSING:
        value = field.default_factory()
    else:
        return "(required)"
    if dataclasses.is_dataclass(value):
        cls = type(value)
        return f"[`{cls.__name__}()`][{cls.__module__}.{cls.__qualname__}]"
    if isinstance(value, enum.Enum):
        text = f"`{value.value}`"
    elif isinstance(value, float):
        text = f"`{value:.6g}`"
    else:
        text = f"`{value!r}`"
    literal = expression is None or re.fullmatch(r"[-+0-9.e()\[\], ]*|None|True|False|''|\"\"", expression)
    if not literal and not (isinstance(value, enum.Enum) and expression.endswith(value.name)):
        text += f" (`{expression}`)"
    return text


def settings_table(path: str) -> str:
    """The Markdown table of the settings dataclass at ``path``."""
    module_name, _, name = path.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module_name), name)
        doc_cls = planner_tree.lookup(path)
    except (ImportError, AttributeError, KeyError) as error:
        raise PluginError(f"settings-table: no class {path} ({error})") from None
    if not dataclasses.is_dataclass(cls):
        raise PluginError(f"settings-table: {path} is not a dataclass")
    documented = {}
    for section in doc_cls.docstring.parsed if doc_cls.docstring else []:
        if section.kind.value == "attributes":
            documented.update({item.name: item.description for item in section.value})
    rows = ["| Setting | Type | Default | Unit | Description |", "|---|---|---|---|---|"]
    for field in dataclasses.fields(cls):
        member = doc_cls.members.get(field.name)
        description = documented.get(field.name) or (member.docstring.value if member is not None and member.docstring
                                                     else "")
        if not description and member is not None:
            description = planner_tree.markdown(_comments(Path(member.filepath), member.lineno), doc_cls)
        unit, description = split_unit(_one_line(description))
        annotation = str(member.annotation) if member is not None and member.annotation is not None else ""
        expression = str(member.value) if member is not None and member.value is not None else None
        rows.append(f"| `{field.name}` | `{_one_line(annotation)}` | {_default(field, expression)} | {unit} | "
                    f"{_cell(description) or '(undocumented)'} |")
    text = [s.value for s in (doc_cls.docstring.parsed if doc_cls.docstring else []) if s.kind.value == "text"]
    summary = _one_line(text[0]) if text else ""
    head = f"[`{name}`][{path}]" + (f": {summary.split('. ')[0].rstrip('.')}." if summary else "")
    return f'{head}\n\n<div class="settings-table" markdown>\n\n' + "\n".join(rows) + "\n\n</div>\n"


def on_page_markdown(markdown: str, **kwargs) -> str:
    return planner_tree.replace_markers(markdown, MARKER, settings_table)
