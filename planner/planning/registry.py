"""The planner registry: every planner this package can run, listed once.

Each planner registers a :class:`PlannerInfo` (its name, a label for people, whether its plans
replay through the physics and can be shortcut, which scene it searches, and which optional
extra it needs) with the function that runs it, a :data:`PlannerFn`:
``run(problem, search) -> PlanResult``. :func:`planner.plan`, the command line's
``--algorithm`` choices, ``rearrange bench``, the report and the workbench's list all read
:func:`planners`. Adding a planner is one module and one :func:`register` call:

.. code-block:: python

    def straight_line(problem: PlanningProblem, search: Search) -> PlanResult:
        ...
        return search.finish(reason=StopReason.SOLVED, states=states, actions=actions)

    register(PlannerInfo("straight_line", "Straight line", "pushes the goal object straight"), straight_line)

>>> [p.name for p in planners()]                                      # doctest: +SKIP
['pc_rrt', 'static_rrt', 'push_rrt', 'darrt', 'ompl_rrt']
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass

from typing import TYPE_CHECKING

from ..errors import RearrangementError

if TYPE_CHECKING:
    from .problem import PlanningProblem
    from .settings import PlannerSettings
    from .search import Search
    from .types import PlanResult

__all__ = ["PlannerInfo", "PlannerFn", "register", "unregister", "planners", "planner_info", "planner_names",
           "planner_runner"]

PlannerFn = Callable[["PlanningProblem", "Search"], "PlanResult"]
"""A planner: grows its search in the problem, within the search's budget, and returns ``search.finish(...)``."""


@dataclass(frozen=True)
class PlannerInfo:
    """What the rest of the package needs to know about one planner.

    Attributes:
        name: the name users pass (``--algorithm NAME``); lower case, no spaces.
        label: the name shown to people (figures, the workbench).
        description: one line: what it is.
        replays: its plans hold actions that re-propagate through the physics to the same states.
        shortcuts: its plans can be shortcut (Sec. IV); implies ``replays``.
        static_objects: it searches the scene with every object but the goal object made a
            static obstacle (Static RRT); its plans replay and shortcut in that scene too.
        object_goals_only: it plans for goals that place an object, not for arm goals.
        in_paper: one of the paper's planners (Sec. V): what ``rearrange bench`` runs by default.
        extra: the optional extra it needs (``pip install 'whole-arm-rearrangement[EXTRA]'``), or None.
        module: the module that extra provides, imported to tell whether the planner is available.
        color: its colour in figures (``"#rrggbb"``).
        settings: the planner settings it runs with when the caller gives none (None: the
            defaults of :class:`~.settings.PlannerSettings`, the paper's).
    """

    name: str
    label: str
    description: str
    replays: bool = True
    shortcuts: bool = True
    static_objects: bool = False
    object_goals_only: bool = False
    in_paper: bool = False
    extra: str | None = None
    module: str | None = None
    color: str = "#7f7f7f"
    settings: PlannerSettings | None = None

    def default_settings(self) -> PlannerSettings:
        """The settings it runs with when none are given."""
        from .settings import PlannerSettings

        return self.settings if self.settings is not None else PlannerSettings()

    def available(self) -> bool:
        """Whether the optional package it needs (if any) is installed."""
        return self.module is None or importlib.util.find_spec(self.module) is not None

    def missing(self) -> str:
        """The one-line install hint when it is not available (empty when it is)."""
        if self.available():
            return ""
        return f"{self.name} needs the optional {self.module} package: pip install 'whole-arm-rearrangement[{self.extra}]'"


DEFAULT_PLANNER = "push_rrt"
"""The planner of ``rearrange plan``, :func:`planner.plan` and the workbench when none is named
(``pc_rrt`` is the paper's, for reproduction)."""

_REGISTRY: dict[str, tuple[PlannerInfo, PlannerFn]] = {}


def register(info: PlannerInfo, run: PlannerFn) -> PlannerInfo:
    """Add a planner; ``run`` is called by :func:`planner.plan`. A name may be registered once."""
    if not info.name or not info.name.replace("_", "").isalnum() or info.name != info.name.lower():
        raise ValueError(f"a planner's name needs lower-case letters, digits and '_', got {info.name!r}")
    if info.name in _REGISTRY:
        raise ValueError(f"a planner called {info.name!r} is already registered")
    if info.shortcuts and not info.replays:
        raise ValueError(f"{info.name}: a planner whose plans do not replay cannot shortcut them")
    _REGISTRY[info.name] = (info, run)
    return info


def unregister(name: str) -> None:
    """Remove a registered planner (for tests and plug-ins that were registered for a while)."""
    _REGISTRY.pop(name, None)


def planners() -> tuple[PlannerInfo, ...]:
    """Every registered planner, in registration order (the paper's first)."""
    return tuple(info for info, _ in _REGISTRY.values())


def planner_names() -> tuple[str, ...]:
    """The names of every registered planner."""
    return tuple(p.name for p in planners())


def planner_info(name: str) -> PlannerInfo:
    """The registered planner called ``name``; :class:`RearrangementError` naming the known ones otherwise."""
    if name not in _REGISTRY:
        raise RearrangementError(f"unknown algorithm {name!r} (known: {', '.join(_REGISTRY)})")
    return _REGISTRY[name][0]


def planner_runner(name: str) -> PlannerFn:
    """The function that runs the planner called ``name``."""
    planner_info(name)
    return _REGISTRY[name][1]


def require_replays(algorithm: str) -> None:
    """Raise unless the planner's plans replay through the physics (DARRT's rigid pushes do not).

    Raises:
        RearrangementError: one line saying so.
    """
    if not planner_info(algorithm).replays:
        raise RearrangementError(f"a {algorithm} plan holds no actions to re-propagate: it cannot be replayed or "
                                 "shortcut through the physics")
