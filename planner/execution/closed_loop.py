"""Closed-loop execution in MuJoCo: watch the objects, repair the prediction or replan when they drift.

The paper ran its plans open-loop and hoped for feedback (Sec. VI). :func:`execute_closed_loop`
follows a plan in MuJoCo (:class:`~.mujoco.Simulation`, the same model, servos and perturbation
draws as open-loop execution) and, every ``period`` seconds of plan time, compares the objects'
observed poses with the plan's prediction for that moment. When an object has drifted by more
than ``threshold`` (m) or ``heading_threshold`` (rad):

At the end of the plan (its last state), a goal object outside the goal region is a drift too.

1. **repair**: the rest of the plan's actions are re-propagated in the planner's own physics from
   the observed state (the arm at its reference configuration, which the stiff servos hold to
   about 1e-3 rad, the objects where MuJoCo has them). If they still bring the goal object into the
   planning goal, the arm goes on with the same motion and the new prediction becomes the one
   watched;
2. **replan**: otherwise a new plan is made from the observed state (:data:`planner.DEFAULT_PLANNER`
   unless told otherwise, an iteration budget so that it is reproducible, and a time cap), and the arm
   follows it from there. A replan that finds nothing ends the trial as a failure, with its reason.

The observed state starts a repair or replan with the arm at its reference; when that overlaps an
object (MuJoCo's arm is held off where the plan's would pass through), MuJoCo's own arm configuration,
moved onto the push plane, is tried instead. A state neither can start from is skipped (looked at
again one period later; after ``MAX_SKIPS`` in a row the trial goes on open-loop). An object that
falls off the table ends the trial as a failure. While it plans, the simulation waits (the arm
holds still): the planning time is reported, not simulated. Bounds: ``max_replans`` per trial and ``planning_budget`` seconds of repairs and replans
in all; past either, the trial goes on open-loop with what it has. Units: metres, radians, seconds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ..errors import InvalidStateError, RearrangementError
from ..planning.problem import PlanningProblem
from ..planning.propagation import Action
from ..planning.registry import DEFAULT_PLANNER, planner_info
from ..planning.replay import rollout
from ..planning.types import PlanResult, PlanState
from ..util import StrEnum, wrap_angle
from .mujoco import (
    ExecutionSettings,
    Perturbation,
    Simulation,
    TrialResult,
    _reference,
    check_executable,
    draw_perturbation,
    judge,
)

__all__ = ["ClosedLoopSettings", "Correction", "execute_closed_loop", "remaining_actions", "MAX_SKIPS"]


class Correction(StrEnum):
    """What a closed-loop trial did at a look that found drift (an event's ``kind``)."""

    REPAIR = "repair"
    """the remaining actions, re-propagated from the observed state, still reach the goal: go on"""
    REPLAN = "replan"
    """a new plan from the observed state, followed from there"""
    SKIPPED = "skipped"
    """no correction can start from the observed state: looked at again one period later"""
    LIMIT = "limit"
    """a bound is reached: open-loop from here"""
    FAILED = "failed"
    """the trial ends as a failure (a replan found nothing, an object fell off the table)"""

MAX_SKIPS = 8
"""Observed states in a row that no correction can start from, before the trial goes on open-loop."""

FALLEN = 0.05
"""m below the table top: an object's origin this low has fallen off the table."""


@dataclass(frozen=True)
class ClosedLoopSettings:
    """When and how a closed-loop execution corrects itself (see the module docstring)."""

    threshold: float = 0.02
    """m: an object this far from its predicted position triggers a correction."""
    heading_threshold: float = 0.2
    """rad: an object turned this far from its predicted heading triggers one too."""
    period: float = 0.25
    """s of plan time between two looks at the objects."""
    max_replans: int = 5
    """new plans per trial at most."""
    planning_budget: float = 120.0
    """s (wall clock) of repairs and replans per trial in all."""
    replan_budget: float = 30.0
    """s: the time cap of one replan."""
    replan_iterations: int = 3000
    """the iteration budget of one replan (the same seed gives the same replan on any machine)."""
    algorithm: str = DEFAULT_PLANNER
    """the planner that replans."""

    def check(self) -> None:
        """Raise a one-line :class:`RearrangementError` for a threshold or bound that is not positive."""
        for name in ("threshold", "heading_threshold", "period", "planning_budget", "replan_budget"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a positive number, got {value!r}")
        for name in ("max_replans", "replan_iterations"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a whole number >= 1, got {value!r}")
        planner_info(self.algorithm)  # an unknown planner: one line


def remaining_actions(plan: PlanResult, index: int, dt: float) -> list[Action]:
    """The plan's actions from its state ``index`` on: the rest of the action under way, then the later ones."""
    out: list[Action] = []
    for span in plan.actions:
        if span.end <= index:
            continue
        if span.start < index:
            out.append(replace(span.action, duration=(span.end - index) * dt))
        else:
            out.append(span.action)
    return out


def _drift(observed: np.ndarray, predicted: np.ndarray) -> tuple[float, float, int]:
    """The largest position error (m), the largest heading error (rad), and the object with the larger share."""
    d = np.hypot(*(observed[:, :2] - predicted[:, :2]).T)
    h = np.array([abs(wrap_angle(a - b)) for a, b in zip(observed[:, 2], predicted[:, 2])])
    return float(d.max()), float(h.max()), int(np.argmax(d))


class _Reference:
    """The trajectory being followed: a plan, from ``base`` s of simulated time, at the execution's slowdown."""

    def __init__(self, plan: PlanResult, base: float, slowdown: float) -> None:
        self.plan, self.base = plan, base
        self.T = np.array([s.t for s in plan.states], dtype=float) * slowdown
        self.Q = np.array([s.q for s in plan.states], dtype=float)

    @property
    def end(self) -> float:
        return self.base + float(self.T[-1])


def execute_closed_loop(plan: PlanResult, *, perturbation: Perturbation = Perturbation(), seed: int | None = 0,
                        trial: int = 0, settings: ExecutionSettings = ExecutionSettings(),
                        loop: ClosedLoopSettings = ClosedLoopSettings(), problem: PlanningProblem | None = None,
                        progress: Callable[[float], None] | None = None) -> TrialResult:
    """Execute ``plan`` in MuJoCo with feedback (module docstring); return the verdict, corrections and errors.

    ``perturbation``, ``seed`` and ``trial`` draw exactly what :func:`~.mujoco.execute_plan` draws for
    the same arguments, so a closed-loop trial and an open-loop one meet the same world. ``problem``:
    the plan's own planning problem (its settings), built if absent. ``progress(fraction)`` about
    every 50 ms of simulated time (the fraction of the reference followed so far).
    """
    check_executable(plan)
    loop.check()
    scene = plan.scene
    info = planner_info(plan.algorithm)
    if problem is None:
        problem = PlanningProblem.for_algorithm(scene, plan.algorithm, plan.settings)
    dt = problem.propagator.dt
    draw = draw_perturbation(perturbation, len(scene.objects), seed, trial)
    sim = Simulation(scene, problem.robot, draw, settings, np.asarray(plan.states[0].q, dtype=float))
    ref = _Reference(plan, 0.0, settings.slowdown)
    executed: list[tuple[float, PlanResult]] = [(0.0, plan)]
    stride = max(1, int(round(loop.period / dt)))  # plan states between two looks
    look = stride
    events: list[dict] = []
    repairs = replans = skips = 0
    spent = 0.0
    failure = ""
    correcting = True   # False once a bound is reached: open-loop from then on
    can_repair = info.replays
    replanner = planner_info(loop.algorithm)
    replan_settings = replanner.default_settings()
    if plan.settings is not None:
        replan_settings = replace(replan_settings, physics=plan.settings.physics)
    tracking: list[float] = []
    paths: list[np.ndarray] = []
    every = max(1, int(round(0.05 / settings.timestep)))
    while sim.t < ref.end + settings.settle - 1e-12:
        local = sim.t - ref.base
        q_ref, qd_ref = _reference(ref.T, ref.Q, local)
        tracking.append(sim.step(q_ref, qd_ref))
        if sim.steps % every == 0:
            paths.append(sim.positions())
            if progress is not None:
                progress(min(1.0, sim.t / max(ref.end + settings.settle, 1e-9)))
        if not correcting or look >= len(ref.T) or sim.t - ref.base < ref.T[look] - 1e-9:
            continue
        j = look
        last = len(ref.T) - 1
        look = last if j < last < j + stride else j + stride   # the reference's last state is always looked at
        observed = sim.poses()
        drift, turn, worst = _drift(observed, np.asarray(ref.plan.states[j].poses, dtype=float))
        short = j == last and not _in_goal(scene, observed)     # the plan is done, the goal object is not there
        if drift <= loop.threshold and turn <= loop.heading_threshold and not short:
            continue
        event = {"t": sim.t, "drift": drift, "turn": turn, "tilt": float(sim.tilts().max()), "object": scene.objects[worst].name}
        fallen = np.nonzero(sim.heights() < scene.table.height - FALLEN)[0]
        if len(fallen):
            failure = f"object {scene.objects[int(fallen[0])].name!r} fell off the table"
            events.append({**event, "kind": Correction.FAILED, "detail": failure})
            break
        started = time.perf_counter()
        q = _start_configuration(problem, ref.Q[j], sim.q(), observed)
        if q is None:
            spent += time.perf_counter() - started
            skips += 1
            events.append({**event, "kind": Correction.SKIPPED, "detail": "the observed state cannot be started from: "
                           + problem.world.violations(ref.Q[j], problem.to_search(observed))[0].describe(
                               problem.world.settings.penetration_tolerance)})
            if skips >= MAX_SKIPS:
                events.append({**event, "kind": Correction.LIMIT, "detail": f"{MAX_SKIPS} observed states in a row could not be "
                                                                  "started from: open-loop from here"})
                correcting = False
            continue
        skips = 0
        repaired = None
        if can_repair and np.array_equal(q, ref.Q[j]):
            rest = remaining_actions(ref.plan, j, dt)
            start = PlanState(0.0, q, problem.to_search(observed), ())
            states, spans, reached = rollout(problem, start, rest)
            if reached:
                repaired = replace(ref.plan, states=[replace(s, poses=problem.to_scene(s.poses)) for s in states],
                                   actions=spans, tree=None)
        if repaired is not None:
            spent += time.perf_counter() - started
            repairs += 1
            events.append({**event, "kind": Correction.REPAIR, "detail": f"the remaining {len(spans)} actions still reach the goal"})
            ref = _Reference(repaired, sim.t, settings.slowdown)
            executed.append((sim.t, repaired))
            look = stride
            continue
        if replans >= loop.max_replans or spent >= loop.planning_budget:
            spent += time.perf_counter() - started
            why = (f"the replan limit ({loop.max_replans})" if replans >= loop.max_replans
                   else f"the planning budget ({loop.planning_budget:g} s)")
            events.append({**event, "kind": Correction.LIMIT, "detail": f"{why} is reached: open-loop from here"})
            correcting = False
            continue
        observed_scene = replace(scene.with_object_poses(observed), robot=replace(scene.robot, start=tuple(map(float, q))))
        budget = max(1e-3, min(loop.replan_budget, loop.planning_budget - spent))
        replan_seed = None if seed is None else int(np.random.SeedSequence([seed, trial, replans]).generate_state(1)[0])
        try:
            result = _replan(observed_scene, loop, replan_settings, budget, replan_seed)
        except InvalidStateError as exc:
            spent += time.perf_counter() - started
            events.append({**event, "kind": Correction.SKIPPED, "detail": f"the observed state cannot be planned from: "
                                                                f"{str(exc).rsplit(': ', 1)[-1]}"})
            skips += 1
            if skips >= MAX_SKIPS:
                correcting = False
            continue
        spent += time.perf_counter() - started
        replans += 1
        if not result.success:
            failure = f"replan {replans} found no plan ({result.why()}, {result.plan_time:.1f} s)"
            events.append({**event, "kind": Correction.FAILED, "detail": failure})
            break
        events.append({**event, "kind": Correction.REPLAN, "detail": f"a new plan of {len(result.states)} steps in "
                                                          f"{result.plan_time:.1f} s"})
        ref = _Reference(result, sim.t, settings.slowdown)
        executed.append((sim.t, result))
        look = stride
    final = sim.poses()
    success, distance, errors = judge(scene, final, np.asarray(ref.plan.states[-1].poses, dtype=float))
    if failure:
        success = False
    track = np.asarray(tracking) if tracking else np.zeros(1)
    return TrialResult(success=success, goal_distance=distance, object_errors=errors,
                       max_tracking_error=float(track.max()), median_tracking_error=float(np.median(track)),
                       perturbation=draw.to_dict(), final_poses=final,
                       paths=np.transpose(np.array(paths), (1, 0, 2)) if paths else None, closed_loop=True,
                       repairs=repairs, replans=replans, planning_time=spent, events=events, failure=failure,
                       executed=executed)


def _in_goal(scene, poses: np.ndarray) -> bool:
    """Whether the goal object is inside the goal region (its full radius) at ``poses`` (M, 3)."""
    goal = scene.goal
    p = poses[scene.object_index(goal.object), :2]
    return bool(math.hypot(p[0] - goal.position[0], p[1] - goal.position[1]) <= goal.radius)


def _start_configuration(problem: PlanningProblem, reference: np.ndarray, measured: np.ndarray,
                         observed: np.ndarray) -> np.ndarray | None:
    """The arm configuration a correction starts from: the reference if the observed state is valid with it,
    else MuJoCo's measured one moved onto the push plane (hand where it is), if valid; None if neither is."""
    world, poses = problem.world, problem.to_search(observed)
    if world.is_valid(reference, poses):
        return reference
    prop = problem.propagator
    q, ok = prop.project(np.asarray(measured, dtype=float), prop.hand_pose(measured).translation[:2], iterations=20)
    if ok and world.is_valid(q, poses):
        return q
    return None


def _replan(scene, loop: ClosedLoopSettings, settings, budget: float, seed: int | None) -> PlanResult:
    """A new plan from the observed state (the planning problem is built, and its start checked, here)."""
    from ..api import plan

    return plan(scene, loop.algorithm, time_budget=budget, max_iterations=loop.replan_iterations, seed=seed,
                settings=settings)
