"""MkDocs hook: ``<!-- api-exports: planner -->`` on a line of its own in a page becomes the table of every name the package exports
(its ``__all__``), each linked to where it is defined and documented, with its kind and its docstring's first
sentence. Generated from the code at build time; a name whose definition is not documented fails the build
(``--strict``: an unresolved cross-reference)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from mkdocs.exceptions import PluginError

sys.path.insert(0, str(Path(__file__).parent))
import planner_tree

MARKER = re.compile(r"<!--\s*api-exports:\s*([\w.]+)\s*-->")


SENTENCE_END = re.compile(r"(?<!\bSec)(?<!\bAlg)(?<!\bFig)(?<!\bEq)(?<!\be\.g)(?<!\bi\.e)(?<!\bcf)\.\s+(?=[A-Z(`])")


def _first_sentence(obj) -> str:
    if obj.docstring is None:
        return ""
    text = " ".join(obj.docstring.value.split("\n\n")[0].split())
    return (SENTENCE_END.split(text)[0].rstrip(".") + ".").replace("|", "\\|") if text else ""


def exports_table(path: str) -> str:
    try:
        package = planner_tree.lookup(path)
    except KeyError:
        raise PluginError(f"api-exports: no package {path}") from None
    if not package.exports:
        raise PluginError(f"api-exports: {path} has no __all__")
    rows = ["| Name | Kind | Defined in | What it is |", "|---|---|---|---|"]
    for name in package.exports:
        member = package.members[name]
        target = member.final_target if member.is_alias else member
        rows.append(f"| [`{name}`][{target.path}] | {target.kind.value} | `{target.parent.path}` | "
                    f"{_first_sentence(target)} |")
    return '<div class="api-exports" markdown>\n\n' + "\n".join(rows) + "\n\n</div>\n"


def on_page_markdown(markdown: str, **kwargs) -> str:
    return planner_tree.replace_markers(markdown, MARKER, exports_table)
