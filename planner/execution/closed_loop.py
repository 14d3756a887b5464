"""Closed-loop execution in MuJoCo: watch the objects, repair the prediction or replan when they drift.

The paper ran its plans open-loop and hoped for feedback (Sec. VI). :func:`execute_closed_loop`
follows a plan in MuJoCo (:class:`~.mujoco.Simulation`, the same model, servos and perturbation
draws as open-loop execution) and, every ``period`` seconds of plan time, compares the objects'
observed poses with the plan's prediction for that moment. When an object has drifted by more
than ``threshold`` (m) or ``heading_threshold`` (rad):

At the end of the plan (its last state), a goal object outside the goal region is a drift too, and so
is, at any look, an object whose centre of mass has come nearer the table's edge than plans may
bring it (``physics.edge_margin``; corrections from there plan with the margin the object leaves, and
it is a drift again only :data:`EDGE_CREEP` nearer still). Corrections take objects that MuJoCo left
resting inside each other as touching (``physics.resting_overlaps``).

1. **repair**: the rest of the plan's actions are re-propagated in the planner's own physics from
   the observed state (the arm at its reference configuration, which the stiff servos hold to
   about 1e-3 rad, the objects where MuJoCo has them). If they still bring the goal object into the
   planning goal, the arm goes on with the same motion and the new prediction becomes the one
   watched;
2. **replan**: otherwise a new plan is made from the observed state (:data:`planner.DEFAULT_PLANNER`
   unless told otherwise, an iteration budget so that it is reproducible, and a time cap), and the arm
   follows it from there. A replan that finds nothing is tried again from the same state with a new
   seed (a restart: an RRT's time to a solution varies widely from seed to seed), while the bounds
   allow; past them it ends the trial as a failure, with its reason.

The observed state starts a repair or replan with the arm at its reference; when that overlaps an
object (MuJoCo's arm is held off where the plan's would pass through), MuJoCo's own arm configuration,
moved onto the push plane, is tried instead.

3. **retreat**: an object that tilts past ``tilt_threshold`` (MuJoCo shows it every 50 ms; the planar
   model cannot: a tall object pushed high starts to tip over), or an observed state neither
   configuration can start from, makes the arm stop where it is (:data:`RETREAT_PAUSE`), back off along the
   motion it came by, :data:`RETREAT_SLOWDOWN` times slower (to the latest earlier configuration clear
   of the observed objects, then one period further), and hold there one period, so that a tilted
   object stands again. From there a new plan is made, as above (no repair: the same motion would
   tilt the object again). With ``tipping`` (the default) repairs and replans refuse pushes that
   would tip an object over (:attr:`~planner.physics.PhysicsSettings.tipping`), so the push that
   tilted it is not tried again; with ``tilt_safety`` above 1 they also learn from the tilt: the object
   seen tilting tips more easily than the model says, and replans push it only at ``1 / tilt_safety``
   of its tipping condition (a replan that finds nothing so is tried again without that lesson).

A state that cannot be started from and allows no retreat (none left, or none clear) is skipped
(looked at again one period later; after ``MAX_SKIPS`` in a row the trial goes on open-loop). An
object that falls off the table, or topples over (tilted past ``TOPPLED``), ends the trial as a
failure. While it plans, the simulation waits (the arm holds still): the planning time is reported,
not simulated; ``cancel`` stops a replan. Bounds: ``max_replans`` and
``max_retreats`` per trial and ``planning_budget`` seconds of repairs and replans in all; past
either, the trial goes on open-loop with what it has. A cylinder's heading is not watched (it does
not change what the cylinder occupies). Units: metres, radians, seconds.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from typing import Callable

import numpy as np

from ..collision import ContactKind, ViolationKind
from ..errors import InvalidStateError, RearrangementError
from ..physics import Engine, PhysicsSettings, TippingModel
from ..planning.problem import PlanningProblem, SampleValidity, is_safety_factor
from ..planning.propagation import Action
from ..planning.registry import DEFAULT_PLANNER, planner_info
from ..planning.replay import rollout
from ..planning.types import Cancel, PlanResult, PlanState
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
    sampled_paths,
)

__all__ = ["ClosedLoopSettings", "Correction", "execute_closed_loop", "remaining_actions", "MAX_SKIPS"]


class Correction(StrEnum):
    """What a closed-loop trial did at a look that found drift (an event's ``kind``)."""

    REPAIR = "repair"
    """the remaining actions, re-propagated from the observed state, still reach the goal: go on"""
    REPLAN = "replan"
    """a new plan from the observed state, followed from there"""
    RETREAT = "retreat"
    """an object tilts, or the observed state cannot be started from: the arm backs off along its motion, then the
    trial replans from where it backed to"""
    SKIPPED = "skipped"
    """no correction can start from the observed state: looked at again one period later"""
    LIMIT = "limit"
    """a bound is reached: open-loop from here"""
    NO_PLAN = "no-plan"
    """a replan found nothing within its budget: the trial replans again from the same state with a new seed
    (while ``max_replans`` and ``planning_budget`` allow; the simulation waits meanwhile)"""
    FAILED = "failed"
    """the trial ends as a failure (a replan found nothing, an object fell off the table)"""

MAX_SKIPS = 8
"""Observed states in a row that no correction can start from, before the trial goes on open-loop."""

FALLEN = 0.05
"""m below the table top: an object's origin this low has fallen off the table."""

TOPPLED = 1.0
"""rad: an object tilted this far lies on its side (or upside down): the trial ends, as for a fall."""


@dataclass(frozen=True)
class ClosedLoopSettings:
    """When and how a closed-loop execution corrects itself (see the module docstring)."""

    threshold: float = 0.02
    """m: an object this far from its predicted position triggers a correction."""
    heading_threshold: float = 0.2
    """rad: an object turned this far from its predicted heading triggers one too."""
    period: float = 0.25
    """s of plan time between two looks at the objects."""
    max_replans: int = 10
    """new plans per trial at most (10 reached the goal more often than 5: README, "Closed-loop execution")."""
    planning_budget: float = 240.0
    """s (wall clock) of repairs and replans per trial in all."""
    replan_budget: float = 60.0
    """s: the time cap of one replan."""
    replan_iterations: int = 8000
    """the iteration budget of one replan (the same seed gives the same replan on any machine)."""
    algorithm: str = DEFAULT_PLANNER
    """the planner that replans."""
    correction_engine: Engine = Engine.COMPILED
    """the physics engine of repairs and replans. ``compiled``: the compiled engine, with the numerics new plans have
    (``PhysicsSettings``' defaults of ``pseudoinverse``, ``patch_ends`` and ``corner_snap``) and the plan's
    physical settings otherwise; a plan whose model the engine cannot run (another collision backend or contact
    normals) keeps its own physics. ``reference``: the plan's physics as recorded (a plan made before the
    compiled engine: the reference engine)."""
    replan_sampling: SampleValidity | None = None
    """what a replan's random states must satisfy (``PlannerSettings.sample_validity``); None: the replanner's
    default."""
    tilt_threshold: float = 0.05
    """rad: an object tilted this far from upright (MuJoCo shows it; the planar model cannot) is a drift."""
    max_retreats: int = 10
    """retreats per trial at most."""
    tipping: bool = True
    """repairs and replans refuse pushes that would tip an object over (``physics.tipping``)."""
    tipping_safety: float = 1.0
    """with ``tipping``: repairs and replans refuse a push already at ``1 / tipping_safety`` of the tipping
    condition (``physics.tipping_safety``: a perturbed world's friction, and a push's start)."""
    tipping_model: TippingModel = TippingModel.LINKS
    """with ``tipping``: what repairs' and replans' tipping check judges (``physics.tipping_model``). ``links``
    reached the goal in more closed-loop trials than ``support`` (object pushes judged, the pivot on the support
    on the table), whose stricter refusals left seven-object replans without a plan in budget (README,
    closed-loop execution)."""
    tilt_safety: float = 1.0
    """with ``tipping``: once an object has tilted, replans push it only at ``1 / tilt_safety`` of its tipping
    condition (``physics.tipping_safety_of``; MuJoCo has shown it tips more easily than the model says). A replan
    that finds nothing so is tried again without (the object may have to be pushed). 1: no such lesson."""

    def check(self) -> None:
        """Raise a one-line :class:`RearrangementError` for a threshold or bound that is not positive."""
        for name in ("threshold", "heading_threshold", "period", "planning_budget", "replan_budget", "tilt_threshold"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a positive number, got {value!r}")
        if self.tilt_threshold >= TOPPLED:
            raise RearrangementError(f"--tilt-threshold: needs a number below {TOPPLED:g} rad (an object tilted that far "
                                     f"has toppled over), got {self.tilt_threshold!r}")
        for name in ("max_replans", "replan_iterations", "max_retreats"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a whole number >= 1, got {value!r}")
        for name in ("tipping_safety", "tilt_safety"):
            value = getattr(self, name)
            if not is_safety_factor(value):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs a number >= 1 (1: the tipping condition "
                                         f"itself), got {value!r}")
        planner_info(self.algorithm)  # an unknown planner: one line
        for name, choices, value in (("correction_engine", Engine, self.correction_engine),
                                     ("replan_sampling", SampleValidity, self.replan_sampling)):
            if value is not None and value not in set(choices):
                raise RearrangementError(f"--{name.replace('_', '-')}: needs one of {', '.join(choices)}, "
                                         f"got {value!r}")

    def to_dict(self) -> dict[str, object]:
        """Every setting by name, as plain values (enumerations are strings): what a run's report records."""
        return asdict(self)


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


def _drift(observed: np.ndarray, predicted: np.ndarray, round_objects: np.ndarray) -> tuple[float, float, int]:
    """The largest position error (m), the largest heading error (rad; cylinders' headings not counted: ``round_objects``
    (M,) bool), and the object with the largest position error."""
    d = np.hypot(*(observed[:, :2] - predicted[:, :2]).T)
    h = np.array([0.0 if r else abs(wrap_angle(a - b)) for a, b, r in zip(observed[:, 2], predicted[:, 2], round_objects)])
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
                        progress: Callable[[float], None] | None = None, cancel: Cancel | None = None) -> TrialResult:
    """Execute ``plan`` in MuJoCo with feedback (module docstring); return the verdict, corrections and errors.

    ``perturbation``, ``seed`` and ``trial`` draw exactly what :func:`~.mujoco.execute_plan` draws for
    the same arguments, so a closed-loop trial and an open-loop one meet the same world. ``problem``:
    the plan's own planning problem (its settings), built if absent. ``progress(fraction)`` about
    every 50 ms of simulated time (the fraction of the reference followed so far). ``cancel`` (anything with
    ``is_set()``) stops a replan within one extension (the trial then ends: "replan N found no plan
    (cancelled ...)"); between replans the caller's ``progress`` is where to stop.
    """
    check_executable(plan)
    loop.check()
    scene = plan.scene
    info = planner_info(plan.algorithm)
    if problem is None:
        problem = PlanningProblem.for_plan(plan, scene)
    # Repairs and replans: the plan's physics (the replanner's defaults for a plan without settings), with the
    # tipping check when asked for, and objects that MuJoCo left resting inside each other by a fraction of a
    # millimetre taken as touching (``resting_overlaps``: else every action from such a state jams).
    checker = problem
    replan_settings = planner_info(loop.algorithm).default_settings()
    if loop.replan_sampling is not None:
        replan_settings = replace(replan_settings, sample_validity=SampleValidity(loop.replan_sampling))
    physics = _correction_physics(plan.settings.physics if plan.settings is not None else replan_settings.physics, loop)
    replan_settings = replace(replan_settings, physics=physics)
    if plan.settings is not None and physics != plan.settings.physics:
        checker = PlanningProblem.for_algorithm(scene, plan.algorithm, replace(plan.settings, physics=physics))
    dt = problem.propagator.dt
    draw = draw_perturbation(perturbation, len(scene.objects), seed, trial)
    sim = Simulation(scene, problem.robot, draw, settings, np.asarray(plan.states[0].q, dtype=float))
    ref = _Reference(plan, 0.0, settings.slowdown)
    executed: list[tuple[float, PlanResult]] = [(0.0, plan)]
    stride = max(1, int(round(loop.period / dt)))  # plan states between two looks
    look = stride
    events: list[dict] = []
    repairs = replans = retreats = skips = 0
    spent = 0.0
    planned_margin = checker.world.settings.edge_margin   # the table-edge margin the plan followed was made with
    failure = ""
    correcting = True   # False once a bound is reached: open-loop from then on
    backing: tuple[PlanResult, int] | None = None   # during a retreat: the plan and the state it backs to
    can_repair = info.replays
    round_objects = np.array([o.shape == "cylinder" for o in scene.objects])   # their heading does not matter
    tracking: list[float] = []
    tilted_objects: dict[str, float] = {}   # objects seen tilting -> the safety factor replans push them with
    trajectory = [sim.sample(settings.slowdown)]
    every = max(1, int(round(0.05 / settings.timestep)))
    while sim.t < ref.end + settings.settle - 1e-12:
        local = sim.t - ref.base
        q_ref, qd_ref = _reference(ref.T, ref.Q, local, settings.velocity_blend)
        tracking.append(sim.step(q_ref, qd_ref))
        tilted = False
        if sim.steps % every == 0:
            trajectory.append(sim.sample(settings.slowdown))
            if progress is not None:
                progress(min(1.0, sim.t / max(ref.end + settings.settle, 1e-9)))
            most = float(sim.tilts().max())   # watched while backing off too: a box may topple all the same
            tilted = correcting and ((backing is None and most > loop.tilt_threshold) or most > TOPPLED)
        last = len(ref.T) - 1
        if tilted:   # look now, at the state just passed
            j = min(last, max(0, int(np.searchsorted(ref.T, local, side="right")) - 1))
        else:
            if not correcting or look >= len(ref.T) or local < ref.T[look] - 1e-9:
                continue
            j = look
            look = last if j < last < j + stride else j + stride   # the reference's last state is always looked at
        observed = sim.poses()
        retreated = backing is not None and j == last   # a retreat is done: correct from where it backed to
        drift, turn, worst = _drift(observed, np.asarray(ref.plan.states[j].poses, dtype=float), round_objects)
        margin = _edge_margin_for(checker, observed)
        relaxed = margin < checker.world.settings.edge_margin   # an object is nearer the table's edge than plans may go
        nearer = margin < planned_margin - EDGE_CREEP    # ... and nearer than the plan followed was made for
        if not (tilted or retreated):
            short = j == last and not _in_goal(scene, observed)     # the plan is done, the goal object is not there
            if drift <= loop.threshold and turn <= loop.heading_threshold and not short and not nearer:
                continue
        tilts = sim.tilts()
        if tilted:
            worst = int(np.argmax(tilts))
        event = {"t": sim.t, "drift": drift, "turn": turn, "tilt": float(tilts.max()), "object": scene.objects[worst].name}
        fallen = np.nonzero(sim.heights() < scene.table.height - FALLEN)[0]
        if len(fallen):
            failure = f"object {scene.objects[int(fallen[0])].name!r} fell off the table"
            events.append({**event, "kind": Correction.FAILED, "detail": failure})
            break
        toppled = np.nonzero(tilts > TOPPLED)[0]
        if len(toppled):   # on its side or upside down: no planar pose to correct from
            k = int(toppled[0])
            failure = f"object {scene.objects[k].name!r} toppled over (tilted by {tilts[k]:.2f} rad)"
            events.append({**event, "kind": Correction.FAILED, "detail": failure})
            break
        started = time.perf_counter()
        if retreated:
            source, index = backing   # type: ignore[misc]
            backing = None
        else:
            source, index = ref.plan, j
        source_q = np.asarray(source.states[index].q, dtype=float)
        q = None if tilted else _start_configuration(checker, source_q, sim.q(), observed, margin)
        if q is None:
            back = None
            if retreats < loop.max_retreats and not retreated:
                back = _retreat_index(checker, ref.Q, j, observed, stride)
            if back is not None:
                spent += time.perf_counter() - started
                retreats += 1
                if tilted and loop.tipping and loop.tilt_safety > 1.0:
                    tilted_objects[scene.objects[worst].name] = loop.tilt_safety
                why = (f"{scene.objects[worst].name!r} tilts by {tilts.max():.2f} rad" if tilted else
                       "the observed state cannot be started from: " + _first_violation(checker, source_q, observed))
                retreat = _retreat_plan(ref.plan, j, back, observed, dt, hold=stride, start=q_ref)
                events.append({**event, "kind": Correction.RETREAT,
                               "detail": f"{why}: back {(j - back) * dt:.2f} s along the motion, then correct"})
                backing = (ref.plan, back)
                ref = _Reference(retreat, sim.t, settings.slowdown)
                executed.append((sim.t, retreat))
                look = len(retreat.states) - 1
                continue
            if tilted:   # no retreat left: watch as before
                spent += time.perf_counter() - started
                continue
            spent += time.perf_counter() - started
            skips += 1
            events.append({**event, "kind": Correction.SKIPPED, "detail": "the observed state cannot be started from: "
                           + _first_violation(checker, source_q, observed)})
            if retreated:   # backed off in vain: go on with the plan it backed along, from where it stopped
                ref = _Reference(_from_state(source, index), sim.t, settings.slowdown)
                look = stride
            if skips >= MAX_SKIPS:
                events.append({**event, "kind": Correction.LIMIT, "detail": f"{MAX_SKIPS} observed states in a row could not be "
                                                                  "started from: open-loop from here"})
                correcting = False
            continue
        skips = 0
        repaired = None
        # No repair after a retreat (the same motion would tilt the object again) or near the table's edge.
        if can_repair and not retreated and not relaxed and np.array_equal(q, source_q):
            rest = remaining_actions(source, index, dt)
            start = PlanState(0.0, q, checker.to_search(observed), ())
            states, spans, reached = rollout(checker, start, rest)
            if reached:
                repaired = replace(source, states=[replace(s, poses=checker.to_scene(s.poses)) for s in states],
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
            if retreated:   # the arm is backed off: carry on with the plan it backed along, from where it stopped
                ref = _Reference(_from_state(source, index), sim.t, settings.slowdown)
            continue
        observed_scene = replace(scene.with_object_poses(observed), robot=replace(scene.robot, start=tuple(map(float, q))))
        settings_now = replan_settings if not relaxed else replace(
            replan_settings, physics=replace(replan_settings.physics, edge_margin=margin))
        unplannable = ""
        while True:   # a replan that finds nothing is tried again, from the same state with a new seed, within the bounds
            budget = max(1e-3, min(loop.replan_budget, loop.planning_budget - spent))
            replan_seed = None if seed is None else int(np.random.SeedSequence([seed, trial, replans]).generate_state(1)[0])
            cautious = tuple(sorted(tilted_objects.items()))
            settings_try = settings_now if not cautious else replace(
                settings_now, physics=replace(settings_now.physics, tipping_safety_of=cautious))
            try:
                result = _replan(observed_scene, loop, settings_try, budget, replan_seed, cancel)
            except InvalidStateError as exc:
                unplannable = str(exc).rsplit(": ", 1)[-1]
                break
            spent += time.perf_counter() - started
            started = time.perf_counter()
            replans += 1
            if result.success:
                break
            failure = f"replan {replans} found no plan ({result.why()}, {result.plan_time:.1f} s)"
            if (cancel is not None and cancel.is_set()) or replans >= loop.max_replans or spent >= loop.planning_budget:
                break
            again = ": again with a new seed"
            if cautious:   # pushing the objects seen tilting only far from their tipping condition finds nothing
                again += f" and {', '.join(repr(n) for n, _ in cautious)} pushed as the tipping condition allows"
                tilted_objects.clear()
            events.append({**event, "kind": Correction.NO_PLAN, "detail": failure + again})
            failure = ""
        if unplannable:
            spent += time.perf_counter() - started
            events.append({**event, "kind": Correction.SKIPPED, "detail": f"the observed state cannot be planned from: "
                                                                f"{unplannable}"})
            skips += 1
            if skips >= MAX_SKIPS:
                correcting = False
            continue
        if not result.success:
            events.append({**event, "kind": Correction.FAILED, "detail": failure})
            break
        events.append({**event, "kind": Correction.REPLAN, "detail": f"a new plan of {len(result.states)} steps in "
                                                          f"{result.plan_time:.1f} s"})
        ref = _Reference(result, sim.t, settings.slowdown)
        executed.append((sim.t, result))
        planned_margin = margin if relaxed else checker.world.settings.edge_margin
        look = stride
    final = sim.poses()
    success, distance, errors = judge(scene, final, np.asarray(ref.plan.states[-1].poses, dtype=float))
    if failure:
        success = False
    track = np.asarray(tracking) if tracking else np.zeros(1)
    return TrialResult(success=success, goal_distance=distance, object_errors=errors,
                       max_tracking_error=float(track.max()), median_tracking_error=float(np.median(track)),
                       perturbation=draw.to_dict(), final_poses=final,
                       paths=sampled_paths(trajectory), closed_loop=True,
                       repairs=repairs, replans=replans, planning_time=spent, events=events, failure=failure,
                       executed=executed, retreats=retreats, trajectory=trajectory)


def _correction_physics(physics: PhysicsSettings, loop: ClosedLoopSettings) -> PhysicsSettings:
    """The physics repairs and replans use: ``physics`` on ``loop.correction_engine`` (see there), with resting overlaps
    taken as touching and, with ``loop.tipping``, the tipping check with ``loop.tipping_safety`` and
    ``loop.tipping_model``."""
    from ..engine import supports

    if loop.correction_engine == Engine.COMPILED and physics.engine != Engine.COMPILED:
        new = PhysicsSettings()
        compiled = replace(physics, engine=Engine.COMPILED, pseudoinverse=new.pseudoinverse,
                           patch_ends=new.patch_ends, corner_snap=new.corner_snap)
        if not supports(compiled):
            physics = compiled
    if loop.tipping:
        physics = replace(physics, tipping=True, tipping_safety=loop.tipping_safety, tipping_model=loop.tipping_model)
    return replace(physics, resting_overlaps=True)


def _first_violation(problem: PlanningProblem, q: np.ndarray, observed: np.ndarray) -> str:
    """What makes the observed state invalid with the arm at ``q`` (one phrase)."""
    found = problem.world.violations(q, problem.to_search(observed))
    return found[0].describe(problem.world.settings.penetration_tolerance) if found else "no correction can start there"


_ARM_KINDS = frozenset({ContactKind.LINK_OBJECT, ContactKind.LINK_TABLE, ContactKind.LINK_OBSTACLE, ContactKind.LINK_LINK,
                        ViolationKind.JOINT_LIMIT})
"""Violations that involve the arm (the others are the objects' own: overlaps, the table's edge)."""


def _retreat_index(problem: PlanningProblem, Q: np.ndarray, j: int, observed: np.ndarray, extra: int) -> int | None:
    """The state of the reference to back off to from state ``j``: the latest earlier configuration in which the arm is
    clear of the observed objects (whatever the objects' own state), then ``extra`` states further back (clearance
    for a tilted object to settle); None at none."""
    poses = problem.to_search(observed)
    for i in range(j - 1, -1, -1):
        if not any(v.kind in _ARM_KINDS for v in problem.world.violations(Q[i], poses)):
            return max(0, i - extra)
    return None


def _edge_margin_for(problem: PlanningProblem, observed: np.ndarray) -> float:
    """The edge margin a correction may start from (m): the problem's, or less when an observed object's centre of
    mass is already nearer the table's edge (1 mm inside where it is; 0 at the edge or beyond)."""
    margin = problem.world.settings.edge_margin
    nearest = problem.world.edge_clearance(problem.to_search(observed))
    return margin if nearest >= margin else max(0.0, nearest - 0.001)


def _from_state(plan: PlanResult, index: int) -> PlanResult:
    """The plan's states from ``index`` on, timed from 0 (a reference to follow; its actions are not kept)."""
    t0 = plan.states[index].t
    return replace(plan, states=[replace(s, t=s.t - t0) for s in plan.states[index:]], actions=[], tree=None)


EDGE_CREEP = 0.005
"""m: an object already nearer the table's edge than plans may go is a drift again only when it comes this much
nearer than the plan being followed was made for (else every look replanned around a bottle at rest there)."""

RETREAT_PAUSE = 2
"""Plan states the arm holds still before it backs off: the servos stop the push before they reverse it (an
instant reversal jerked the forearm into the tipping can it was meant to leave, 0.05 to 0.23 rad in 50 ms)."""
RETREAT_SLOWDOWN = 2
"""A retreat runs this many times slower than the motion it backs along."""


def _retreat_plan(plan: PlanResult, j: int, back: int, observed: np.ndarray, dt: float, hold: int,
                  start: np.ndarray | None = None) -> PlanResult:
    """The arm's motion from ``start`` (n,), its reference when the retreat is decided (default: the plan's
    state ``j``), through state ``j`` back along the plan to state ``back``: held still :data:`RETREAT_PAUSE`
    steps, then :data:`RETREAT_SLOWDOWN` times slower than it came, then held still ``hold`` steps; the
    objects predicted where they were observed (M, 3), nothing pushed on purpose. A tilt is seen between
    the plan's states, where the arm is up to a step past state ``j``: starting there, not at ``j``, keeps
    the stiff servos from snapping the arm back by that much at once (seen: a box kicked into a 6 rad/s
    spin, toppled)."""
    poses = [tuple(map(float, p)) for p in observed]
    path = [np.asarray(plan.states[k].q, dtype=float) for k in range(j, back - 1, -1)]
    if start is not None and not np.allclose(start, path[0], rtol=0.0, atol=1e-12):
        path.insert(0, np.asarray(start, dtype=float))
    slow = [path[0]] * RETREAT_PAUSE
    for a, b in zip(path, path[1:]):
        slow += [a + (b - a) * (i / RETREAT_SLOWDOWN) for i in range(RETREAT_SLOWDOWN)]
    qs = slow + [path[-1]] * (hold + 1)
    states = [PlanState(k * dt, q, poses, ()) for k, q in enumerate(qs)]
    return replace(plan, states=states, actions=[], tree=None)


def _in_goal(scene, poses: np.ndarray) -> bool:
    """Whether the goal object is inside the goal region (its full radius) at ``poses`` (M, 3)."""
    goal = scene.goal
    p = poses[scene.object_index(goal.object), :2]
    return bool(math.hypot(p[0] - goal.position[0], p[1] - goal.position[1]) <= goal.radius)


def _start_configuration(problem: PlanningProblem, reference: np.ndarray, measured: np.ndarray,
                         observed: np.ndarray, edge_margin: float | None = None) -> np.ndarray | None:
    """The arm configuration a correction starts from: the reference if the observed state is valid with it,
    else MuJoCo's measured one moved onto the push plane (hand where it is), if valid; None if neither is.
    ``edge_margin``: the table-edge margin to judge the objects by (default: the problem's)."""
    world, poses = problem.world, problem.to_search(observed)
    if world.is_valid(reference, poses, edge_margin=edge_margin):
        return reference
    prop = problem.propagator
    q, ok = prop.project(np.asarray(measured, dtype=float), prop.hand_pose(measured).translation[:2], iterations=20)
    if ok and world.is_valid(q, poses, edge_margin=edge_margin):
        return q
    return None


def _replan(scene, loop: ClosedLoopSettings, settings, budget: float, seed: int | None,
            cancel: Cancel | None = None) -> PlanResult:
    """A new plan from the observed state (the planning problem is built, and its start checked, here)."""
    from ..planning.run import plan

    return plan(scene, loop.algorithm, time_budget=budget, max_iterations=loop.replan_iterations, seed=seed,
                settings=settings, cancel=cancel)
