"""A Griffe extension: the reStructuredText in ``planner``'s docstrings as the Markdown mkdocstrings renders.

The docstrings are Google-style (``Attributes:``, ``Raises:``) with Sphinx's inline markup, which Markdown
would show as written (``:class:`Scene```, ``.. math::``, ``>>>`` as nested quotes). Each docstring is
rewritten once the package is loaded:

* ``:class:`~.types.Pressure``` and the other Python roles become cross-references (``[`Pressure`][path]``),
  resolved the way Sphinx resolves them: a name relative to the object's class, module or a package above
  it, else absolute; a leading ``.`` also finds a unique object whose path ends so. ``~`` shows the last name
  only, functions and methods get ``()``. A name outside ``planner`` (``dataclasses.replace``) stays code.
  The link goes to the object, or where it is not rendered (private, undocumented, or documented in its
  class's ``Attributes:`` table), to the nearest enclosing object that is.
* ``.. math:: ...`` becomes a ``$$`` block (``pymdownx.arithmatex``);
* a paragraph ending in ``::`` and its indented literal block become a fenced code block;
* ``>>>`` examples become a ``pycon`` block, without their ``# doctest:`` directives.

Registered in ``mkdocs.yml`` under the mkdocstrings handler's ``extensions``.
"""

from __future__ import annotations

import re
import textwrap
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(class|mod|func|meth|attr|data|exc|obj|const):`([^`]+)`")
EXPLICIT = re.compile(r"^(.*?)\s*<([^<>]+)>$")
DOCTEST_DIRECTIVE = re.compile(r"\s*#\s*doctest:.*$")


def _lookup(root: griffe.Module, path: str) -> griffe.Object | None:
    """The object at ``path`` in ``root``'s tree (aliases followed), or None."""
    parts = path.split(".")
    if parts[0] != root.name:
        return None
    obj: Any = root
    for name in parts[1:]:
        try:
            obj = obj.members[name]
            if obj.is_alias:
                obj = obj.final_target
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
    return obj


def _rendered(obj: griffe.Object) -> bool:
    """Whether the API pages render ``obj`` (as mkdocs.yml's options say: ``filters: ["!^_"]``, no undocumented
    objects; every module is on a page, which tests/test_docs_site.py checks)."""
    if obj.name.startswith("_") and obj.parent is not None:
        return False
    if obj.kind is not griffe.Kind.MODULE and not obj.has_docstrings:
        return False
    return obj.parent is None or _rendered(obj.parent)


def _scopes(obj: griffe.Object) -> list[str]:
    """The paths a name in ``obj``'s docstring is looked up in, innermost first."""
    node = obj if obj.kind in (griffe.Kind.MODULE, griffe.Kind.CLASS) else obj.parent
    scopes = []
    while node is not None:
        scopes.append(node.path)
        node = node.parent
    return scopes


class RstDocstrings(griffe.Extension):
    def __init__(self) -> None:
        self._suffixes: dict[str, list[str]] = {}

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        objects = list(_walk(pkg))
        for obj in objects:
            path = obj.path
            for i in range(1, path.count(".") + 1):
                self._suffixes.setdefault(path.split(".", i)[-1], []).append(path)
        for obj in objects:
            if obj.docstring is not None:
                obj.docstring.value = self.markdown(obj.docstring.value, obj, pkg)

    def resolve(self, target: str, obj: griffe.Object, root: griffe.Module) -> str | None:
        relative = target.startswith(".")
        name = target.lstrip(".")
        found = None
        for path in [f"{scope}.{name}" for scope in _scopes(obj)] + [name]:
            if (found := _lookup(root, path)) is not None:
                break
        if found is None and relative and len(matches := set(self._suffixes.get(name, ()))) == 1:
            found = _lookup(root, matches.pop())
        while found is not None and not _rendered(found):
            found = found.parent
        return None if found is None else found.path

    def markdown(self, text: str, obj: griffe.Object, root: griffe.Module) -> str:
        def role(match: re.Match) -> str:
            kind, content = match.groups()
            explicit = EXPLICIT.match(content)
            if explicit:
                title, target = explicit.groups()
            else:
                target = content
                title = content.lstrip("~").lstrip(".")
                if content.startswith("~"):
                    title = title.rsplit(".", 1)[-1]
                if kind in ("func", "meth"):
                    title += "()"
            path = self.resolve(target.lstrip("~"), obj, root)
            return f"[`{title}`][{path}]" if path else f"`{title}`"

        return ROLE.sub(role, _blocks(text))


def _walk(obj: griffe.Object):
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _walk(member)


def _blocks(text: str) -> str:
    """``.. math::``, ``::`` literal blocks and ``>>>`` examples as fenced Markdown blocks."""
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        indent = len(line) - len(line.lstrip())
        stripped = line.strip()
        if stripped.startswith(".. math::"):
            body = [stripped[len(".. math::"):].strip()]
            i += 1
            while i < len(lines) and (not lines[i].strip() or len(lines[i]) - len(lines[i].lstrip()) > indent):
                body.append(lines[i].strip())
                i += 1
            out += ["", " " * indent + "$$", *(" " * indent + b for b in body if b), " " * indent + "$$", ""]
            continue
        if stripped.endswith("::") and not stripped.startswith(".."):
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            if j < len(lines) and len(lines[j]) - len(lines[j].lstrip()) > indent:
                block = []
                while j < len(lines) and (not lines[j].strip() or len(lines[j]) - len(lines[j].lstrip()) > indent):
                    block.append(lines[j])
                    j += 1
                while block and not block[-1].strip():
                    block.pop()
                head = line.rstrip()[:-2].rstrip()
                if head.strip():
                    out.append(head + ":")
                code = textwrap.dedent("\n".join(block)).splitlines()
                out += ["", " " * indent + "```", *(" " * indent + c for c in code), " " * indent + "```", ""]
                i = j
                continue
        if stripped.startswith(">>>"):
            block = []
            while i < len(lines) and lines[i].strip():
                block.append(DOCTEST_DIRECTIVE.sub("", lines[i][indent:]))
                i += 1
            out += ["", " " * indent + "```pycon", *(" " * indent + b for b in block), " " * indent + "```", ""]
            continue
        out.append(line)
        i += 1
    return "\n".join(out)
