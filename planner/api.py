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

from .plan_file import load_plan, save_plan
from .rrt import Cancel, PlannerSettings, PlanResult, PlanState, plan_rrt
from .scene import Scene
from .shortcut import replay_plan, shortcut_plan

__all__ = ["plan", "shortcut", "replay", "save_plan", "load_plan", "ALGORITHMS"]

ALGORITHMS = ("pc_rrt", "static_rrt", "darrt", "ompl_rrt")
"""``pc_rrt``: the paper's planner; ``static_rrt`` and ``darrt``: its baselines (Sec. V-A1);
``ompl_rrt``: OMPL's control-based RRT on our physics (optional extra ``peers``)."""


def plan(scene: Scene, algorithm: str = "pc_rrt", *, time_budget: float = 60.0, max_iterations: int | None = None,
         seed: int | None = 0, settings: PlannerSettings | None = None, progress: Callable[[dict], None] | None = None,
         cancel: Cancel | None = None) -> PlanResult:
    """Plan a rearrangement with one of :data:`ALGORITHMS`.

    ``progress`` is called about twice a second with ``elapsed``, ``iterations``, ``tree_size``,
    ``propagations_per_second`` and ``best_goal_distance``, and the tree nodes added since the
    last report: ``new_q`` (N, nq) and ``new_goal_xy`` (N, 2) world positions of the goal object
    (None for a robot goal); ``cancel`` (anything with
    ``is_set()``, e.g. a ``threading.Event``) stops the search within one extension.
    """
    settings = settings or PlannerSettings()
    if algorithm == "darrt":
        from .darrt import plan_darrt

        return plan_darrt(scene, time_budget=time_budget, max_iterations=max_iterations, seed=seed, settings=settings,
                          progress=progress, cancel=cancel)
    if algorithm == "ompl_rrt":
        from .peers.ompl_rrt import plan_ompl_rrt

        return plan_ompl_rrt(scene, time_budget=time_budget, max_iterations=max_iterations, seed=seed, settings=settings,
                             progress=progress, cancel=cancel)
    if algorithm not in ALGORITHMS:
        from .errors import RearrangementError

        raise RearrangementError(f"unknown algorithm {algorithm!r} ({', '.join(ALGORITHMS)})")
    return plan_rrt(scene, algorithm=algorithm, time_budget=time_budget, max_iterations=max_iterations, seed=seed,
                    settings=settings, progress=progress, cancel=cancel)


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
