"""Forward re-propagation of a plan's actions: what the shortcutter and replay both do (Sec. IV, Fig. 3).

The physics is deterministic, so a plan made by this package replays to its stored states to
the last bit; re-propagating the actions after a shortcut shows where the objects go now.
"""

from __future__ import annotations

from dataclasses import replace

from .problem import PlanningProblem
from .propagation import Action, PropagationEnd
from .types import PlanAction, PlanResult, PlanState

__all__ = ["rollout", "replay_plan"]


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


def replay_plan(problem: PlanningProblem, plan: PlanResult) -> list[PlanState]:
    """Forward-propagate the plan's actions from its first state; return the states reached (in the scene).

    ``problem`` is the one the plan was made in (for its algorithm); a plan without states (an
    unsolved search) replays to none.
    """
    if not plan.states:
        return []
    first = plan.states[0]
    start = replace(first, poses=problem.to_search(first.poses))
    states, _, _ = rollout(problem, start, [span.action for span in plan.actions], stop_at_goal=False)
    return [replace(s, poses=problem.to_scene(s.poses)) for s in states]
