"""The Python entry points' argument checks: a wrong type is a :class:`TypeError` naming the parameter and the
type it needs, before anything deeper fails on it (``AttributeError: 'dict' object has no attribute 'table'``).

One helper per kind of argument: a scene (a :class:`~planner.scene.Scene`, a
:class:`~.problem.PlanningProblem`, or a scene file's path, loaded), a plan, a number of seconds, a whole
number.
A value of the right type that is out of range is still the function's own :class:`~planner.RearrangementError`.
"""

from __future__ import annotations

import numbers
import os
from typing import Any

from ..scene import Scene
from ..scene.format import scene_argument as scene_from_argument
from .problem import PlanningProblem
from .types import PlanResult

__all__ = ["plan_argument", "scene_argument", "seconds_argument", "whole_number_argument"]


def scene_argument(scene: Any, function: str) -> Scene | PlanningProblem:
    """``scene`` as ``function`` works on it: a PlanningProblem as it is, else as
    :func:`planner.scene.format.scene_argument` takes it (a Scene as it is, a path loaded with
    :func:`~planner.load_scene`, whose errors are the file's own).

    Raises:
        TypeError: anything else, naming ``function``'s parameter and the type it got.
    """
    if isinstance(scene, PlanningProblem):
        return scene
    return scene_from_argument(scene, function)


def plan_argument(plan: Any, function: str) -> PlanResult:
    """``plan``, a :class:`~.types.PlanResult` (a plan file's path is named as such: load it first).

    Raises:
        TypeError: anything else, naming ``function``'s parameter and the type it got.
    """
    if isinstance(plan, PlanResult):
        return plan
    hint = " (a plan file: load it with planner.load_plan)" if isinstance(plan, (str, os.PathLike)) else ""
    raise TypeError(f"{function}(plan_result=...): needs a planner.PlanResult{hint}, got {type(plan).__name__}")


def seconds_argument(value: Any, name: str) -> float:
    """``value``, a number of seconds (int or float; not a bool, not a string). Its range is the caller's to check.

    Raises:
        TypeError: ``NAME: needs a number of seconds, got TYPE VALUE``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: needs a number of seconds, got {type(value).__name__} {value!r}")
    return value


def whole_number_argument(value: Any, name: str, *, optional: bool = False) -> int | None:
    """``value``, a whole number (an int or NumPy integer; not a bool), or None if ``optional``.

    Raises:
        TypeError: ``NAME: needs a whole number[ or None], got TYPE VALUE``.
    """
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        wanted = "a whole number or None" if optional else "a whole number"
        raise TypeError(f"{name}: needs {wanted}, got {type(value).__name__} {value!r}")
    return value
