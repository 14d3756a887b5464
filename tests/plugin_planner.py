"""greedy_push: the plug-in planner of tests/test_plugins.py, which copies this file into a package of its own.

Each round it tries eight straight pushes from where the last one ended and keeps the one that
brings the goal object nearest its goal (the one towards the goal when none moves it). Its plans
hold their actions, so they replay and shortcut.
"""

from __future__ import annotations

import math

import numpy as np

import planner
from planner import PlanAction, PlannerInfo, PlanningProblem, PlanResult, PlanState, Search, StopReason

SPEED, DURATION, ROUNDS = 0.05, 0.5, 30


def greedy_push(problem: PlanningProblem, search: Search) -> PlanResult:
    """Push greedily towards the goal, one of eight directions a round."""
    start = problem.start
    states, actions = [PlanState(0.0, start.q, start.poses)], []
    nullspace = (0.0,) * len(start.q)
    reason = None
    for _ in range(ROUNDS):
        last = states[-1]
        if problem.reached(last.q, last.poses):
            reason = StopReason.SOLVED
            break
        if (reason := search.interrupted() or search.exhausted()) is not None:
            break
        search.iterations += 1
        best = _best_push(problem, search, last, nullspace)
        if best is None:
            break
        action, prop = best
        first = len(states) - 1
        for s in prop.steps:
            states.append(PlanState(states[-1].t + problem.propagator.dt, s.q, s.poses, s.contacts))
        actions.append(PlanAction(action, first, len(states) - 1))
    if reason is None:
        last = states[-1]
        reason = StopReason.SOLVED if problem.reached(last.q, last.poses) else StopReason.NO_SOLUTION
    return search.finish(reason=reason, states=states, actions=actions)


def _best_push(problem: PlanningProblem, search: Search, last: PlanState, nullspace: tuple[float, ...]):
    """The (action, propagation) of this round's best push from ``last``, or None when none completes."""
    from planner.planning.propagation import PropagationEnd

    goal = np.asarray(problem.search_scene.goal.position, dtype=float)
    toward = goal - np.asarray(last.poses)[problem.goal_index, :2]
    heading = math.atan2(toward[1], toward[0])
    best, best_key = None, None
    for k in range(8):
        angle = heading + k * math.pi / 4
        action = planner.Action((SPEED * math.cos(angle), SPEED * math.sin(angle)), 0.0, DURATION, nullspace)
        prop = problem.propagator.propagate(last.q, last.poses, action)
        search.propagations += 1
        search.physics_steps += len(prop.steps)
        if prop.end != PropagationEnd.COMPLETED or not prop.steps:
            continue
        key = (round(problem.goal_distance(prop.final.q, prop.final.poses), 4), k)   # ties: nearest the heading
        if best_key is None or key < best_key:
            best, best_key = (action, prop), key
    return best


planner.register(PlannerInfo("greedy_push", "Greedy push", "eight straight pushes a round, the best kept",
                             color="#17becf"), greedy_push)
