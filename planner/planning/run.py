"""The planning layer's entry points: plan, shortcut, replay and check a start (:mod:`planner.api` names them,
with an example).

Each function takes a :class:`~planner.scene.Scene`, a scene file's path (loaded with
:func:`~planner.scene.load_scene`), or a :class:`~planner.planning.problem.PlanningProblem` already
built from one (the benchmark plans and shortcuts in one problem, built once); an argument of the
wrong type is a :class:`TypeError` naming it (:mod:`.arguments`). The layers above (execution, experiments, the API) call
down to these; nothing here imports them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from os import PathLike

from ..errors import PhysicsUnavailable, RearrangementError
from .arguments import plan_argument, scene_argument, seconds_argument, whole_number_argument
from .problem import PlanningProblem
from .settings import DEFAULT_SHORTCUT_BUDGET, DEFAULT_TIME_BUDGET, PlannerSettings, default_workers
from .registry import DEFAULT_PLANNER, planner_info, planner_runner, require_replays
from .replay import replay_plan, require_actions, require_plan
from .search import Budget, Search
from .shortcut import shortcut_plan
from .types import Cancel, PlanResult, PlanState, Progress, ShortcutProgress
from ..scene import ObjectGoal, Scene
from ..util import code_version

__all__ = ["plan", "check_start", "shortcut", "replay"]


def _problem(scene: Scene | PlanningProblem, algorithm: str, settings: PlannerSettings | None, *,
             replaying: bool = False) -> PlanningProblem:
    """The problem to work in: the one given (it must suit the algorithm), or one built from the scene."""
    info = planner_info(algorithm)
    if replaying:
        require_replays(algorithm)
    if not isinstance(scene, PlanningProblem):
        return PlanningProblem(scene, settings or info.default_settings(), static_objects=info.static_objects)
    if settings is not None and settings != scene.settings:
        raise RearrangementError("settings: they differ from the PlanningProblem's (a plan replays under the settings "
                                 "it was made with): build the problem with them")
    if scene.static_objects != info.static_objects:
        raise RearrangementError(f"this PlanningProblem was built for another search than {algorithm}'s "
                                 f"(static_objects={scene.static_objects})")
    return scene


def plan(scene: Scene | PlanningProblem | str | PathLike, algorithm: str = DEFAULT_PLANNER, *, time_budget: float = DEFAULT_TIME_BUDGET,
         max_iterations: int | None = None, seed: int | None = 0, settings: PlannerSettings | None = None,
         progress: Callable[[Progress], None] | None = None, cancel: Cancel | None = None,
         workers: int | None = None) -> PlanResult:
    """Plan a rearrangement with one of the registered planners (:func:`planner.planners`).

    ``progress`` is called about twice a second with a :class:`~planner.Progress` (elapsed time,
    iterations, tree size, propagations per second, the goal object's best distance, and the tree
    nodes added since the last report); ``cancel`` (anything with ``is_set()``, e.g. a
    ``threading.Event``) stops the search within one extension. ``max_iterations`` makes the
    search reproducible: the same seed gives the same plan.

    The time budget counts the search alone: its clock starts once the problem is built and its start
    checked (with workers, once every worker has built its own), so building problems and starting
    processes spend none of it; the result's ``plan_time`` is the search's time on that clock.

    ``workers`` > 1 races that many independent searches in worker processes and returns the
    winner's plan (:mod:`planner.planning.parallel`): with ``max_iterations``, the same seed and
    worker count still give the same plan; worker 0 is the one-worker search. Left out, it is
    :func:`~planner.planning.settings.default_workers`, as for ``rearrange plan``: one per core
    (``REARRANGE_WORKERS`` if set; 1 in a script without an ``if __name__ == "__main__":`` guard).

    Raises:
        TypeError: an argument of the wrong type (``scene`` neither a Scene, a PlanningProblem nor a path; a
            ``time_budget`` that is not a number; ``max_iterations``, ``seed`` or ``workers`` not whole numbers).
        SceneError: ``scene`` is a path whose file is missing or invalid.
        InvalidStateError: the start state is invalid, the hand is off the push plane, or the goal
            is out of the arm's reach.
        RearrangementError: an unknown or unavailable planner, a budget that is not positive, a
            worker count below 1, or a goal the planner cannot plan for.
    """
    scene = scene_argument(scene, "plan")
    if not seconds_argument(time_budget, "time_budget") > 0:
        raise RearrangementError(f"time_budget: the time budget must be positive, got {time_budget!r}")
    whole_number_argument(max_iterations, "max_iterations", optional=True)
    whole_number_argument(seed, "seed", optional=True)
    if workers is None:
        workers = default_workers()
    if whole_number_argument(workers, "workers") < 1:
        raise RearrangementError(f"workers: needs a whole number >= 1, got {workers!r}")
    info = planner_info(algorithm)
    if not info.available():
        raise RearrangementError(info.missing())
    budget = Budget(time_budget, max_iterations)
    target = scene.scene if isinstance(scene, PlanningProblem) else scene
    if info.object_goals_only and not isinstance(target.goal, ObjectGoal):
        raise RearrangementError(f"{algorithm} plans for object goals only (the goal names an object and a region)")
    problem = _problem(scene, algorithm, settings)
    problem.check_start()
    if workers > 1 and _travels(algorithm):
        from .parallel import plan_in_parallel

        result = plan_in_parallel(problem.scene, algorithm, workers, time_budget=time_budget,
                                  max_iterations=max_iterations, seed=seed, settings=problem.settings,
                                  progress=progress, cancel=cancel)
    else:
        search = Search(problem, algorithm, seed, budget, progress=progress, cancel=cancel)  # the budget's clock starts
        result = planner_runner(algorithm)(problem, search)
    return replace(result, written_by=code_version())


def _travels(algorithm: str) -> bool:
    """Whether a planner can run in worker processes: its registration pickles (a module-level function)."""
    import pickle

    try:
        pickle.dumps((planner_info(algorithm), planner_runner(algorithm)))
    except (pickle.PicklingError, AttributeError, TypeError):
        return False
    return True


def check_start(scene: Scene | PlanningProblem | str | PathLike, settings: PlannerSettings | None = None) -> None:
    """Run every check :func:`plan` runs on the start before it searches; raise the first failure.

    The start state must be in the free state space, the hand on the push plane with its paddle
    upright, and the goal region within the arm's reach on the push plane.

    Raises:
        TypeError: ``scene`` is neither a Scene, a PlanningProblem nor a scene file's path.
        InvalidStateError: one line naming the scene file, the field and what is wrong.
    """
    scene = scene_argument(scene, "check_start")
    problem = scene if isinstance(scene, PlanningProblem) else PlanningProblem(scene, settings or PlannerSettings())
    problem.check_start()


def shortcut(scene: Scene | PlanningProblem | str | PathLike, plan_result: PlanResult, *, time_budget: float = DEFAULT_SHORTCUT_BUDGET,
             max_attempts: int | None = None, seed: int | None = 0, settings: PlannerSettings | None = None,
             progress: Callable[[ShortcutProgress], None] | None = None, cancel: Cancel | None = None) -> PlanResult:
    """Shortcut a successful plan (Sec. IV) for ``time_budget`` seconds (at most ``max_attempts`` tries); return the new plan.

    A plan that did not succeed, or is too short to shortcut, is returned as it is. It is shortcut
    under the settings it was made with (``plan_result.settings``) unless ``settings`` are given.

    Raises:
        TypeError: an argument of the wrong type (``scene`` as for :func:`plan`, ``plan_result`` not a PlanResult,
            a ``time_budget`` that is not a number, ``max_attempts`` or ``seed`` not whole numbers).
        RearrangementError: a budget that is not positive, a recorded MuJoCo run or a plan without actions, or a
            plan whose planner's plans do not replay through the physics (DARRT's rigid pushes).
    """
    scene = scene_argument(scene, "shortcut")
    plan_argument(plan_result, "shortcut")
    if not seconds_argument(time_budget, "time_budget") > 0:
        raise RearrangementError(f"time_budget: the time budget must be positive, got {time_budget!r}")
    whole_number_argument(max_attempts, "max_attempts", optional=True)
    whole_number_argument(seed, "seed", optional=True)
    require_plan(plan_result)
    budget = Budget(time_budget, max_attempts)
    problem = _problem(scene, plan_result.algorithm, _plan_settings(plan_result, settings), replaying=True)
    require_actions(plan_result)
    result = shortcut_plan(problem, replace(plan_result, scene=problem.scene), budget, seed=seed, progress=progress,
                           cancel=cancel)
    return replace(result, written_by=code_version()) if result is not plan_result else result


def _plan_settings(plan_result: PlanResult, settings: PlannerSettings | None) -> PlannerSettings | None:
    """The settings to work on a plan under: ``settings`` if given, else the plan's own, which must be available."""
    if settings is None and plan_result.unavailable:
        raise PhysicsUnavailable(plan_result.unavailable)
    return settings or plan_result.settings


def replay(scene: Scene | PlanningProblem | str | PathLike, plan_result: PlanResult, settings: PlannerSettings | None = None
           ) -> list[PlanState]:
    """Forward-propagate a plan's actions from its start; return the states (one per physics step).

    Under the settings the plan was made with (``plan_result.settings``) unless ``settings`` are given.

    Raises:
        TypeError: ``scene`` as for :func:`plan`, or ``plan_result`` not a PlanResult.
        RearrangementError: a recorded MuJoCo run or a plan without actions, or a plan whose planner's plans do
            not replay through the physics.
    """
    scene = scene_argument(scene, "replay")
    plan_argument(plan_result, "replay")
    require_plan(plan_result)
    problem = _problem(scene, plan_result.algorithm, _plan_settings(plan_result, settings), replaying=True)
    return replay_plan(problem, replace(plan_result, scene=problem.scene))
