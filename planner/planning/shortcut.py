"""Path shortcutting with forward re-propagation: the paper's Sec. IV and Fig. 3.

Repeatedly pick two states on the path, connect their hands with a new action (a straight
line on the push plane), propagate it with the physics, then re-propagate every later action
from where the shortcut ended: the objects may now be elsewhere (Fig. 3c, d). The new path is
accepted when it still reaches the goal and the manipulator's path is shorter.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Callable

import numpy as np

from ..errors import RearrangementError
from .propagation import Action, Propagator
from .rrt import Cancel, PlanAction, PlannerSettings, PlanResult, PlanState, goal_distance, path_metrics, make_propagator

__all__ = ["shortcut_plan", "replay_plan"]


def _rollout(propagator: Propagator, search_scene, start: PlanState, actions: list[Action]) -> tuple[list[PlanState], list[PlanAction], bool]:
    """Apply actions from ``start``; stop at the goal. Returns states, spans, and whether the goal was reached."""
    states = [start]
    spans: list[PlanAction] = []
    dt = propagator.dt

    def reached(step) -> bool:
        return goal_distance(search_scene, step.q, step.poses) == 0.0

    for action in actions:
        prop = propagator.propagate(states[-1].q, states[-1].poses, action, stop=reached)
        if not prop.steps:
            return states, spans, False
        begin = len(states) - 1
        for s in prop.steps:
            states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
        spans.append(PlanAction(replace(action, duration=len(prop.steps) * dt), begin, len(states) - 1))
        if prop.stopped == "goal":
            return states, spans, True
        if len(prop.steps) < propagator.steps_of(action):
            return states, spans, False
    return states, spans, goal_distance(search_scene, states[-1].q, states[-1].poses) == 0.0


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


def shortcut_plan(plan: PlanResult, *, time_budget: float = 15.0, max_attempts: int | None = None, seed: int | None = 0,
                  settings: PlannerSettings = PlannerSettings(), progress: Callable[[dict], None] | None = None,
                  cancel: Cancel | None = None) -> PlanResult:
    """Return a shortcut copy of a successful plan; the input is not changed.

    ``max_attempts`` bounds the number of tried shortcuts: with it (and a budget that does not
    run out first) the result depends on the seed alone. Stats gain ``*_before`` entries (manipulator path length in joint space and at the hand,
    object displacement) beside the new ones, and ``shortcut_attempts``/``shortcuts_accepted``.
    """
    if not time_budget > 0:
        raise RearrangementError(f"the time budget must be positive, got {time_budget!r}")
    if not plan.success or len(plan.states) < 3:
        return plan
    started = time.perf_counter()
    propagator, search_scene, to_search, from_search = make_propagator(plan.scene, plan.algorithm, settings)
    rng = np.random.default_rng(seed)
    states = [replace(s, poses=to_search(s.poses)) for s in plan.states]
    actions = list(plan.actions)
    length = _joint_length(states)
    attempts = accepted = 0
    last = started
    speed = settings.actions.max_speed
    while time.perf_counter() - started < time_budget:
        if max_attempts is not None and attempts >= max_attempts:
            break
        if cancel is not None and cancel.is_set():
            break
        now = time.perf_counter()
        if progress is not None and now - last >= settings.progress_interval:
            progress({"elapsed": now - started, "attempts": attempts, "accepted": accepted, "path_length_joint": length})
            last = now
        n = len(states)
        if n < 3:
            break
        i, j = sorted(rng.choice(n, size=2, replace=False).tolist())
        if j - i < 2:
            continue
        attempts += 1
        hand_i = propagator.hand_pose(states[i].q).translation[:2].copy()
        hand_j = propagator.hand_pose(states[j].q).translation[:2].copy()
        delta = hand_j - hand_i
        distance = float(np.linalg.norm(delta))
        steps = max(1, math.ceil(distance / (speed * propagator.dt)))
        # Drift the redundancy towards the arm configuration at j, so later actions start where they did.
        drift = (states[j].q - states[i].q) / (steps * propagator.dt)
        line = Action(tuple((delta / (steps * propagator.dt)).tolist()), 0.0, steps * propagator.dt, tuple(drift.tolist()))
        new_states, new_spans, ok = _rollout(propagator, search_scene, states[i], [line] + _actions_after(actions, j, propagator.dt))
        if not ok:
            continue
        candidate = states[: i + 1] + new_states[1:]
        new_length = _joint_length(candidate)
        if new_length >= length - 1e-9:
            continue
        offset = i
        spans = _spans_before(actions, i, propagator.dt) + [PlanAction(s.action, s.start + offset, s.end + offset) for s in new_spans]
        # Times follow the new sequence of physics steps.
        dt = propagator.dt
        states = [replace(s, t=k * dt) for k, s in enumerate(candidate)]
        actions, length = spans, new_length
        accepted += 1
    out = replace(plan, states=[replace(s, poses=from_search(s.poses)) for s in states], actions=actions)
    before = {f"{k}_before": v for k, v in path_metrics(plan.scene, plan.states).items()}
    out.stats = dict(plan.stats)
    out.stats.update(path_metrics(plan.scene, out.states))
    out.stats.update(before)
    out.stats.update(shortcut_attempts=attempts, shortcuts_accepted=accepted, shortcut_time=time.perf_counter() - started)
    return out


def replay_plan(plan: PlanResult, settings: PlannerSettings = PlannerSettings()) -> list[PlanState]:
    """Forward-propagate the plan's actions from its first state; return the states reached.

    A plan made by this package replays to its stored states (to 1e-9 and better: the
    physics is deterministic).
    """
    propagator, search_scene, to_search, from_search = make_propagator(plan.scene, plan.algorithm, settings)
    start = replace(plan.states[0], poses=to_search(plan.states[0].poses))
    states = [start]
    for span in plan.actions:
        prop = propagator.propagate(states[-1].q, states[-1].poses, span.action)
        dt = propagator.dt
        for s in prop.steps:
            states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
        if len(prop.steps) < propagator.steps_of(span.action):
            break
    return [replace(s, poses=from_search(s.poses)) for s in states]
