"""Path shortcutting with forward re-propagation: the paper's Sec. IV and Fig. 3.

Repeatedly pick two states on the path, connect their hands with a new action (a straight
line on the push plane), propagate it with the physics, then re-propagate every later action
from where the shortcut ended: the objects may now be elsewhere (Fig. 3c, d). The new path is
accepted when it still reaches the goal and the manipulator's path is shorter.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from .problem import PlanningProblem
from .propagation import Action
from .replay import rollout
from .search import Budget, Run
from .types import Cancel, PlanAction, PlanResult, PlanState, ShortcutProgress, ShortcutStats

__all__ = ["shortcut_plan"]


def _joint_length(states: list[PlanState]) -> float:
    if len(states) < 2:
        return 0.0
    Q = np.array([s.q for s in states])
    return float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum())


def _actions_after(plan_actions: list[PlanAction], j: int, dt: float) -> list[Action]:
    """The actions that follow state ``j``: the one containing it cut at ``j``, then the rest."""
    out = []
    for span in plan_actions:
        if span.end <= j:
            continue
        out.append(replace(span.action, duration=(span.end - j) * dt) if span.start < j else span.action)
    return out


def _spans_before(plan_actions: list[PlanAction], i: int, dt: float) -> list[PlanAction]:
    """The action spans up to state ``i``: the one containing it cut at ``i``."""
    out = []
    for span in plan_actions:
        if span.end <= i:
            out.append(span)
        elif span.start < i:
            out.append(PlanAction(replace(span.action, duration=(i - span.start) * dt), span.start, i))
    return out


def shortcut_plan(problem: PlanningProblem, plan: PlanResult, budget: Budget, *, seed: int | None = 0,
                  progress: Callable[[ShortcutProgress], None] | None = None, cancel: Cancel | None = None) -> PlanResult:
    """Return a shortcut copy of a successful plan; the input is not changed.

    ``problem`` is the one the plan was made in (for its algorithm);
    ``budget.iterations`` bounds the number of shortcuts tried: with it (and a time budget that
    does not run out first) the result depends on the seed alone. The result's
    ``stats.shortcut`` holds the path before and the tries; its path measures are the new path's.
    """
    if not plan.success or len(plan.states) < 3:
        return plan
    started = time.perf_counter()
    run = Run(budget, progress=progress, cancel=cancel, interval=problem.settings.progress_interval, started=started)
    propagator = problem.propagator
    rng = np.random.default_rng(seed)
    states = [replace(s, poses=problem.to_search(s.poses)) for s in plan.states]
    actions = list(plan.actions)
    length = _joint_length(states)
    accepted = 0
    speed = problem.settings.actions.max_speed
    dt = propagator.dt

    def report(elapsed: float) -> ShortcutProgress:
        return ShortcutProgress(elapsed, run.iterations, accepted, length)

    while run.interrupted(report) is None and run.exhausted() is None:
        n = len(states)
        if n < 3:
            break
        i, j = sorted(rng.choice(n, size=2, replace=False).tolist())
        if j - i < 2:
            continue
        run.iterations += 1
        hand_i = propagator.hand_xy(states[i].q)
        hand_j = propagator.hand_xy(states[j].q)
        delta = hand_j - hand_i
        distance = float(np.linalg.norm(delta))
        steps = max(1, math.ceil(distance / (speed * dt)))
        # Drift the redundancy towards the arm configuration at j, so later actions start where they did.
        drift = (states[j].q - states[i].q) / (steps * dt)
        line = Action(tuple((delta / (steps * dt)).tolist()), 0.0, steps * dt, tuple(drift.tolist()))
        new_states, new_spans, ok = rollout(problem, states[i], [line] + _actions_after(actions, j, dt))
        if not ok:
            continue
        candidate = states[: i + 1] + new_states[1:]
        new_length = _joint_length(candidate)
        if new_length >= length - 1e-9:
            continue
        spans = _spans_before(actions, i, dt) + [PlanAction(s.action, s.start + i, s.end + i) for s in new_spans]
        # Times follow the new sequence of physics steps.
        states = [replace(s, t=k * dt) for k, s in enumerate(candidate)]
        actions, length = spans, new_length
        accepted += 1
    out_states = [replace(s, poses=problem.to_scene(s.poses)) for s in states]
    before, after = problem.path_metrics(plan.states), problem.path_metrics(out_states)
    shortcut = ShortcutStats(before.path_length_joint, before.path_length_hand, before.object_displacement,
                             run.iterations, accepted, time.perf_counter() - started)
    stats = replace(plan.stats, path_length_joint=after.path_length_joint, path_length_hand=after.path_length_hand,
                    object_displacement=after.object_displacement, shortcut=shortcut)
    return replace(plan, states=out_states, actions=actions, stats=stats)
