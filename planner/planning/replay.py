"""Forward re-propagation of a plan's actions: what the shortcutter and replay both do (Sec. IV, Fig. 3).

The physics is deterministic, so a plan made by this package replays to its stored states to
the last bit; re-propagating the actions after a shortcut shows where the objects go now.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import RearrangementError
from .problem import PlanningProblem
from .settings import PlannerSettings
from .propagation import Action, PropagationEnd
from .registry import require_replays
from .types import PlanAction, PlanResult, PlanState

__all__ = ["rollout", "replay_plan", "ReplayCheck", "check_replay", "require_plan", "require_actions", "REPLAY_TOLERANCE"]

REPLAY_TOLERANCE = 1e-9
"""The largest difference (m, rad) between a replayed and a recorded state that still confirms a plan."""


def rollout(problem: PlanningProblem, start: PlanState, actions: list[Action], *, stop_at_goal: bool = True
            ) -> tuple[list[PlanState], list[PlanAction], bool]:
    """Apply ``actions`` in turn from ``start`` (a state of the search scene).

    Returns the states (``start`` first, then one per physics step), the actions as applied
    with the state indices they span (an action cut short keeps the steps it ran), and whether
    the last state is in the goal region. It stops at the first action that ends early, and with
    ``stop_at_goal`` as soon as the goal is reached.
    """
    propagator = problem.propagator
    states = [start]
    spans: list[PlanAction] = []
    dt = propagator.dt

    for action in actions:
        prop = propagator.propagate(states[-1].q, states[-1].poses, action,
                                    stop=problem.goal_test if stop_at_goal else None)
        if not prop.steps:
            return states, spans, False
        begin = len(states) - 1
        for s in prop.steps:
            states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
        spans.append(PlanAction(replace(action, duration=len(prop.steps) * dt), begin, len(states) - 1))
        if prop.end == PropagationEnd.GOAL:
            return states, spans, True
        if len(prop.steps) < propagator.steps_of(action):
            return states, spans, False
    return states, spans, problem.reached(states[-1].q, states[-1].poses)


def require_plan(plan: PlanResult) -> None:
    """Raise unless ``plan`` is a plan: a recorded MuJoCo run (its ``stats.run`` set) has no actions to re-propagate.

    Raises:
        RearrangementError: one line saying what it is.
    """
    run = plan.stats.run
    if run is not None:
        raise RearrangementError(f"this is {run.describe()} of a {plan.algorithm} plan ({len(plan.states)} recorded "
                                 "states), not a plan: it has no actions to replay or shortcut (replay the plan it executed)")


def require_actions(plan: PlanResult) -> None:
    """Raise unless ``plan``'s states come with the actions that reach them: a plan of several states and no
    actions (a planner registered as replaying that returned none) would replay to its first state alone.

    Raises:
        RearrangementError: one line saying so.
    """
    if len(plan.states) > 1 and not plan.actions:
        raise RearrangementError(f"this {plan.algorithm} plan has {len(plan.states)} states but no actions, so it cannot be "
                                 "replayed or shortcut (a planner registered with replays=True returns its actions: "
                                 "search.finish(actions=...))")


def replay_plan(problem: PlanningProblem, plan: PlanResult) -> list[PlanState]:
    """Forward-propagate the plan's actions from its first state; return the states reached (in the scene).

    ``problem`` is the one the plan was made in (for its algorithm); a plan without states (an
    unsolved search) replays to none. A recorded MuJoCo run is refused (:func:`require_plan`), and so is a plan
    whose states have no actions (:func:`require_actions`).
    """
    require_plan(plan)
    require_actions(plan)
    if not plan.states:
        return []
    first = plan.states[0]
    start = replace(first, poses=problem.to_search(first.poses))
    states, _, _ = rollout(problem, start, [span.action for span in plan.actions], stop_at_goal=False)
    return [replace(s, poses=problem.to_scene(s.poses)) for s in states]


@dataclass(frozen=True)
class ReplayCheck:
    """Whether the physics confirms a plan: its actions re-propagated from its start, against its states.

    Attributes:
        replayed: states the replay reached (the start included).
        recorded: states the plan holds.
        difference: the largest difference in any joint (rad) or object coordinate (m, rad) over the states both have.
        reached: whether the replay's last state is in the goal region.
        confirmed: the replay has every state, within the tolerance, and reaches the goal if the plan did.
        settings: the settings it was replayed under (the plan's, or a reading of an ambiguous file's).
    """

    replayed: int
    recorded: int
    difference: float
    reached: bool
    confirmed: bool
    settings: PlannerSettings


def check_replay(plan: PlanResult, tolerance: float = REPLAY_TOLERANCE) -> ReplayCheck:
    """Replay ``plan`` under the settings it was made with and compare (``rearrange replay``).

    A plan file whose recorded settings two releases wrote alike (:attr:`PlanResult.alternatives`) is
    replayed under each reading in turn, until one confirms it.

    Raises:
        PhysicsUnavailable: the plan was made with physics this release does not have.
        RearrangementError: a recorded MuJoCo run (:func:`require_plan`), or a plan whose planner's plans do not
            replay through the physics.
    """
    require_plan(plan)
    require_replays(plan.algorithm)
    check = None
    for settings in (plan.settings, *plan.alternatives):
        problem = PlanningProblem.for_plan(replace(plan, settings=settings))
        states = replay_plan(problem, plan)
        n = min(len(states), len(plan.states))
        worst = max((max(float(np.abs(a.q - b.q).max()), float(np.abs(a.poses - b.poses).max(initial=0.0)))
                     for a, b in zip(states[:n], plan.states[:n])), default=0.0)
        reached = bool(states) and problem.reached(states[-1].q, problem.to_search(states[-1].poses))
        ok = len(states) == len(plan.states) and worst <= tolerance and (reached or not plan.success)
        check = ReplayCheck(len(states), len(plan.states), worst, reached, ok, problem.settings)
        if ok:
            break
    assert check is not None
    return check
