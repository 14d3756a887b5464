"""The Python API: plan, shortcut, replay, and plan files.

>>> import planner
>>> scene = planner.load_scene("scenes/high_clutter.yaml")                       # doctest: +SKIP
>>> result = planner.plan(scene, algorithm="pc_rrt", time_budget=60, seed=0)      # doctest: +SKIP
>>> result.success, result.plan_time, len(result.states)                          # doctest: +SKIP
>>> short = planner.shortcut(scene, result, time_budget=15, seed=0)               # doctest: +SKIP
>>> planner.save_plan(short, "plan.json")                                         # doctest: +SKIP
>>> states = planner.replay(scene, planner.load_plan("plan.json"))                # doctest: +SKIP
"""

from __future__ import annotations

from dataclasses import replace as _replace
from typing import Callable

from .planning import darrt as _darrt  # noqa: F401  (registers darrt)
from .planning import rrt as _rrt  # noqa: F401  (registers pc_rrt and static_rrt)
from .errors import RearrangementError
from .planning.peers import ompl_rrt as _ompl_rrt  # noqa: F401  (registers ompl_rrt; imports ompl only when it runs)
from .planning.plan_file import load_plan, save_plan
from .registry import planner_info, planner_runner
from .planning.rrt import Cancel, PlannerSettings, PlanResult, PlanState
from .scene import Scene
from .planning.shortcut import replay_plan, shortcut_plan

__all__ = ["plan", "check_start", "shortcut", "replay", "save_plan", "load_plan"]

def plan(scene: Scene, algorithm: str = "pc_rrt", *, time_budget: float = 60.0, max_iterations: int | None = None,
         seed: int | None = 0, settings: PlannerSettings | None = None, progress: Callable[[dict], None] | None = None,
         cancel: Cancel | None = None) -> PlanResult:
    """Plan a rearrangement with one of the registered planners (:func:`planner.planners`).

    ``progress`` is called about twice a second with ``elapsed``, ``iterations``, ``tree_size``,
    ``propagations_per_second`` and ``best_goal_distance``, and the tree nodes added since the
    last report: ``new_q`` (N, nq) and ``new_goal_xy`` (N, 2) world positions of the goal object
    (None for a robot goal); ``cancel`` (anything with
    ``is_set()``, e.g. a ``threading.Event``) stops the search within one extension.
    """
    info = planner_info(algorithm)
    if not info.available():
        raise RearrangementError(info.missing())
    return planner_runner(algorithm)(scene, time_budget=time_budget, max_iterations=max_iterations, seed=seed,
                                     settings=settings or PlannerSettings(), progress=progress, cancel=cancel)


def check_start(scene: Scene, settings: PlannerSettings | None = None) -> None:
    """Run every check :func:`plan` runs on the start before it searches; raise the first failure.

    The start state must be in the free state space, the hand on the push plane with its paddle
    upright, and the goal region within the arm's reach on the push plane.

    Raises:
        InvalidStateError: one line naming the scene file, the field and what is wrong.
    """
    from .planning.rrt import check_problem, make_propagator

    propagator, search_scene, _, _ = make_propagator(scene, "pc_rrt", settings or PlannerSettings())
    check_problem(search_scene, propagator.model.world, propagator)


def shortcut(scene: Scene, plan_result: PlanResult, *, time_budget: float = 15.0, max_attempts: int | None = None,
             seed: int | None = 0,
             settings: PlannerSettings | None = None, progress: Callable[[dict], None] | None = None,
             cancel: Cancel | None = None) -> PlanResult:
    """Shortcut a successful plan (Sec. IV) for ``time_budget`` seconds; return the new plan."""
    return shortcut_plan(_replace(plan_result, scene=scene), time_budget=time_budget, max_attempts=max_attempts, seed=seed,
                         settings=settings or PlannerSettings(), progress=progress, cancel=cancel)


def replay(scene: Scene, plan_result: PlanResult, settings: PlannerSettings | None = None) -> list[PlanState]:
    """Forward-propagate a plan's actions from its start; return the states (one per physics step)."""
    return replay_plan(_replace(plan_result, scene=scene), settings or PlannerSettings())
