"""Reading scene files' YAML with one-line errors: the text parsed, then each value checked where it is read.

:func:`parse_yaml` turns the text into plain values (safe types only, a key given twice refused with its line);
a :class:`FieldReader` then reads one value at a time out of them, raising :class:`~planner.errors.SceneError`
that names the file, the field path (``objects[2].pose``) and the bad value as the user wrote it
(:func:`show_value`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import yaml

from ..errors import SceneError

__all__ = ["FieldReader", "is_hex_color", "parse_yaml", "show_value"]

S = TypeVar("S", bound=str)
_HEX = re.compile(r"^#[0-9a-fA-F]{6}$")


def is_hex_color(value: Any) -> bool:
    """Whether ``value`` is a colour as scene files write it: ``"#rrggbb"``."""
    return isinstance(value, str) and bool(_HEX.match(value))


class FieldReader:
    """Reads values out of parsed YAML, raising SceneError with the file and field path.

    ``where`` is the field path of the value read (``""`` for the document itself); numbers come back as floats.
    """

    def __init__(self, source: Path | None) -> None:
        self.source = source

    def fail(self, where: str | None, message: str) -> SceneError:
        """The error for the value at ``where``: ``FILE: WHERE: message``."""
        return SceneError(self.source, where, message)

    def mapping(self, value: Any, where: str, allowed: Iterable[str], required: Iterable[str] = ()) -> dict:
        """``value``, a mapping whose keys are all ``allowed`` and include every one ``required``."""
        if not isinstance(value, dict):
            raise self.fail(where, f"needs a mapping, got {show_value(value)}")
        allowed = tuple(allowed)
        for key in value:
            if key not in allowed:
                raise self.fail(_join(where, str(key)), f"unknown key (allowed: {', '.join(allowed)})")
        for key in required:
            if key not in value:
                raise self.fail(_join(where, key), "missing")
        return value

    def number(self, value: Any, where: str, *, positive: bool = False, nonnegative: bool = False) -> float:
        """``value``, a finite number (not a boolean), as a float; ``> 0`` if ``positive``, ``≥ 0`` if ``nonnegative``."""
        if not _is_number(value):
            raise self.fail(where, f"needs a number, got {show_value(value)}")
        v = float(value)
        if positive and v <= 0:
            raise self.fail(where, f"needs a positive number, got {show_value(value)}")
        if nonnegative and v < 0:
            raise self.fail(where, f"needs a number ≥ 0, got {show_value(value)}")
        return v

    def vector(self, value: Any, where: str, n: int | None, what: str, *, positive: bool = False) -> tuple[float, ...]:
        """``value``, a list of ``n`` finite numbers (any number of them if ``n`` is None), as floats; ``what`` says
        what is needed when it is not."""
        ok = isinstance(value, list) and (n is None or len(value) == n) and all(_is_number(v) for v in value)
        if ok and positive:
            ok = all(float(v) > 0 for v in value)
        if not ok:
            raise self.fail(where, f"{what}, got {show_value(value)}")
        return tuple(float(v) for v in value)

    def string(self, value: Any, where: str) -> str:
        """``value``, a string with something besides white space."""
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where, f"needs a non-empty string, got {show_value(value)}")
        return value

    def choice(self, value: Any, where: str, options: Sequence[S]) -> S:
        """The one of ``options`` (members of a string enum, or strings) that ``value`` equals."""
        if value not in options:
            raise self.fail(where, f"needs one of {', '.join(options)}, got {show_value(value)}")
        return options[options.index(value)]

    def color(self, value: Any, where: str) -> str:
        """``value``, a colour ``"#rrggbb"``, in lower case."""
        if not is_hex_color(value):
            raise self.fail(where, f"needs a colour \"#rrggbb\", got {show_value(value)}")
        return value.lower()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def show_value(value: Any) -> str:
    """Show a YAML value the way a user wrote it: lists and numbers plainly, ``nothing`` for an empty value,
    anything else by its ``repr`` cut to 80 characters."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(show_value(v) for v in value) + "]"
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a mapping that holds the same key twice (YAML keeps the last silently).

    The whole document is checked before anything is built, so the first duplicate in the file is the one named.
    """

    def construct_document(self, node: yaml.Node) -> Any:
        duplicates: list[tuple[int, str, int]] = []
        stack = [node]
        while stack:
            n = stack.pop()
            if isinstance(n, yaml.MappingNode):
                seen: dict[str, int] = {}
                for key_node, value_node in n.value:
                    if isinstance(key_node, yaml.ScalarNode):
                        line = key_node.start_mark.line + 1
                        if key_node.value in seen:
                            duplicates.append((line, key_node.value, seen[key_node.value]))
                        else:
                            seen[key_node.value] = line
                    stack.append(value_node)
            elif isinstance(n, yaml.SequenceNode):
                stack.extend(n.value)
        if duplicates:
            line, key, first = min(duplicates)
            raise _DuplicateKey(key, line, first)
        return super().construct_document(node)


class _DuplicateKey(Exception):
    def __init__(self, key: Any, line: int, first: int) -> None:
        super().__init__(key)
        self.key, self.line, self.first = key, line, first


def parse_yaml(text: str, source: str | Path | None = None) -> Any:
    """Parse YAML text as scene files are read: safe types only, duplicate keys refused.

    Raises:
        SceneError: ``FILE: line L, column C: YAML syntax error: ...`` or
            ``FILE: line L: duplicate key 'pose' (first on line K)``.
    """
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # a SafeLoader subclass: safe types only
    except _DuplicateKey as dup:
        raise SceneError(source, f"line {dup.line}", f"duplicate key {show_value(dup.key)} (first on line {dup.first})") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or "invalid YAML"
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else None
        raise SceneError(source, where, f"YAML syntax error: {problem}") from None
