"""A trivial planner for the registry's tests: module-level, so a spawned process can run it too."""

from __future__ import annotations

import planner
from planner import PlanAction, PlanningProblem, PlanResult, PlanState, Search, StopReason

INFO = planner.PlannerInfo("straight_push", "Straight push", "one push along +x", color="#123456")
MISSED = "one straight push did not reach the goal"


def straight_push(problem: PlanningProblem, search: Search) -> PlanResult:
    """Push straight along +x for one second, then report what happened."""
    start = problem.start
    action = planner.Action((0.05, 0.0), 0.0, 1.0, (0.0,) * len(start.q))
    search.iterations = search.propagations = 1
    prop = problem.propagator.propagate(start.q, start.poses, action)
    search.physics_steps = len(prop.steps)
    states = [PlanState(0.0, start.q, start.poses)]
    for s in prop.steps:
        states.append(PlanState(states[-1].t + problem.propagator.dt, s.q, s.poses, s.contacts))
    reached = problem.reached(states[-1].q, states[-1].poses)
    return search.finish(reason=StopReason.SOLVED if reached else StopReason.NO_SOLUTION, states=states,
                         actions=[PlanAction(action, 0, len(states) - 1)], detail="" if reached else MISSED)
