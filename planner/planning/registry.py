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
['pc_rrt', 'static_rrt', 'push_rrt', 'darrt', 'ompl_rrt', 'robust_push_rrt']

Plug-ins: the first time the planners are listed or looked up, the registry imports, once per process,
each module named by an entry point of the group ``rearrange.planners`` (an installed package's
``[project.entry-points."rearrange.planners"] NAME = "MODULE"``; importing the module registers its
planners) and each module of the environment variable ``REARRANGE_PLUGINS`` (comma-separated;
``rearrange --plugin MODULE`` adds to it, so spawned workers load the same). The built-in planners
come first; a plug-in that fails to import is told in one line on stderr and left out.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import RearrangementError

if TYPE_CHECKING:
    from .problem import PlanningProblem
    from .search import Search
    from .settings import PlannerSettings
    from .types import PlanResult

__all__ = [
    "ENTRY_POINT_GROUP",
    "PLUGINS_ENV",
    "PlannerFn",
    "PlannerInfo",
    "load_plugins",
    "planner_info",
    "planner_names",
    "planner_runner",
    "planners",
    "plugin_errors",
    "register",
    "unregister",
]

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

ENTRY_POINT_GROUP = "rearrange.planners"
"""The entry-point group of plug-in planners: each entry point's value names a module to import."""
PLUGINS_ENV = "REARRANGE_PLUGINS"
"""The environment variable naming plug-in modules that are not installed (comma-separated)."""

_PLUGINS_LOCK = threading.RLock()   # the workbench lists planners from several threads
_PLUGINS: dict[str, bool] = {"loaded": False, "loading": False}
_ERRORS: list[str] = []
_TRIED: set[str] = set()   # the plug-in modules imported, or tried, in this process


def plugin_errors() -> tuple[str, ...]:
    """The one-line reports of the plug-ins that failed to load in this process (also printed on stderr)."""
    return tuple(_ERRORS)


def _failed(what: str, exc: BaseException) -> None:
    import multiprocessing

    message = f"rearrange: plug-in {what} failed to load and is left out: {type(exc).__name__}: {exc}"
    _ERRORS.append(message)
    if multiprocessing.parent_process() is None:   # told once, by the process the user started, not by its workers
        print(message, file=sys.stderr)


def _import_plugin(module: str, what: str) -> None:
    """Import ``module``, once: a second attempt (the same module from an entry point and by name) does nothing."""
    if module in _TRIED:
        return
    _TRIED.add(module)
    for attempt in (1, 2):
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if attempt == 1 and exc.name == module.partition(".")[0] and os.getcwd() not in sys.path:
                sys.path.append(os.getcwd())   # a module in the current directory (spawned workers inherit sys.path)
                continue
            _failed(what, exc)
        except Exception as exc:  # noqa: BLE001 - a broken plug-in must not break the rest
            _failed(what, exc)
        return


def load_plugins(modules: Iterable[str] = ()) -> None:
    """Load the plug-ins once: every entry point of :data:`ENTRY_POINT_GROUP`, then every module of
    :data:`PLUGINS_ENV`; then import each of ``modules`` (one imported already: nothing happens). Called by
    every function here that lists or looks up planners; a plug-in may call them while it is imported."""
    if not _PLUGINS["loaded"]:
        with _PLUGINS_LOCK:
            if not (_PLUGINS["loaded"] or _PLUGINS["loading"]):
                _PLUGINS["loading"] = True
                try:
                    _load_installed()
                finally:
                    _PLUGINS.update(loaded=True, loading=False)
    named = [m.strip() for m in modules if m.strip()]
    if named:
        with _PLUGINS_LOCK:
            for module in named:
                _import_plugin(module, repr(module))


def _load_installed() -> None:
    from importlib.metadata import entry_points

    try:
        found = sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda ep: (ep.name, ep.value))
    except Exception as exc:  # noqa: BLE001 - broken package metadata
        found = []
        _failed(f"entry points of {ENTRY_POINT_GROUP}", exc)
    for ep in found:
        what = f"{ep.name!r} (entry point {ep.name} = {ep.value} of {ENTRY_POINT_GROUP})"
        if ep.attr:   # "module:callable": the callable registers
            try:
                ep.load()()
            except Exception as exc:  # noqa: BLE001 - a broken plug-in must not break the rest
                _failed(what, exc)
        else:
            _import_plugin(ep.module, what)
    for module in os.environ.get(PLUGINS_ENV, "").split(","):
        if module.strip():
            _import_plugin(module.strip(), f"{module.strip()!r} (of {PLUGINS_ENV})")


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
    """Every registered planner, in registration order (the paper's first, then the plug-ins')."""
    load_plugins()
    return tuple(info for info, _ in _REGISTRY.values())


def planner_names() -> tuple[str, ...]:
    """The names of every registered planner."""
    return tuple(p.name for p in planners())


def planner_info(name: str) -> PlannerInfo:
    """The registered planner called ``name``; :class:`RearrangementError` naming the known ones otherwise."""
    load_plugins()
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
