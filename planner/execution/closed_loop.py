"""Closed-loop execution in MuJoCo: watch the objects, repair the prediction or replan when they drift.

The paper ran its plans open-loop and hoped for feedback (Sec. VI). :class:`ClosedLoop` follows a plan in
MuJoCo (:class:`~.simulation.Simulation`: the same model, servos and perturbation draws as open-loop
execution) and, every ``period`` s of plan time, compares the objects' observed poses with the plan's
prediction. A drift is an object more than ``threshold`` (m) or ``heading_threshold`` (rad) off; at the
reference's last state, a goal object outside the goal region; at any look, an object nearer the table's
edge than plans may bring it (``physics.edge_margin``; corrections then plan with the margin it leaves, and
it is a drift again only :data:`~.settings.EDGE_CREEP` nearer still). Corrections take objects that MuJoCo
left resting inside each other as touching (``physics.resting_overlaps``). A drift is corrected by:

1. **repair** (:meth:`ClosedLoop.repair`): the rest of the plan's actions re-propagated in the planner's
   physics from the observed state (the arm at its reference, which the stiff servos hold to about 1e-3 rad).
   If they still bring the goal object into the goal, the arm goes on and the new prediction is watched;
2. **replan** (:meth:`ClosedLoop.replan`): otherwise a new plan from the observed state (``algorithm``, an
   iteration budget so that it is reproducible, and a time cap), followed from there. One that finds nothing
   is tried again with a new seed while the bounds allow; past them the trial ends as a failure. When the
   arm's reference overlaps an object, MuJoCo's own arm configuration, moved onto the push plane, is tried;
3. **retreat** (:meth:`ClosedLoop.retreat`): an object tilted past ``tilt_threshold`` (MuJoCo shows it; the
   planar model cannot), or a state neither configuration can start from, makes the arm pause
   (:data:`~.settings.RETREAT_PAUSE`), back off along its motion :data:`~.settings.RETREAT_SLOWDOWN` times
   slower to the latest configuration clear of the objects and one period further, and hold one period, so
   that a tilted object stands again; then it replans (no repair: the same motion would tilt it again). With
   ``tipping`` corrections refuse pushes that would tip an object over; with ``tilt_safety`` above 1 replans
   push an object seen tilting only at ``1 / tilt_safety`` of its tipping condition (retried without).

A state that allows none of these is skipped (looked at again one period later; after
:data:`~.settings.MAX_SKIPS` in a row the trial goes on open-loop). An object that falls off the table, or
topples (tilted past :data:`~.settings.TOPPLED`), ends the trial as a failure. While it plans, the simulation
waits: the planning time is reported, not simulated. Past ``max_replans``, ``max_retreats`` or
``planning_budget`` the trial goes on open-loop. A cylinder's heading is not watched. Units: metres,
radians, seconds.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..collision import ContactKind, ViolationKind
from ..errors import InvalidStateError
from ..physics import Engine, PhysicsSettings
from ..planning import run as planning
from ..planning.problem import PlanningProblem
from ..planning.propagation import Action
from ..planning.registry import planner_info
from ..planning.replay import rollout
from ..planning.settings import SampleValidity
from ..planning.types import Cancel, PlanResult, PlanState
from ..scene import ShapeKind
from ..util import StrEnum, wrap_angle
from .settings import (
    EDGE_CREEP,
    FALLEN,
    MAX_SKIPS,
    RETREAT_PAUSE,
    RETREAT_SLOWDOWN,
    SAMPLE_PERIOD,
    TOPPLED,
    ClosedLoopSettings,
    ExecutionSettings,
)
from .simulation import Failure, Reference, Run, Simulation

__all__ = ["ClosedLoop", "Correction", "CorrectionKind", "Corrections", "correction_physics", "remaining_actions"]


class CorrectionKind(StrEnum):
    """What a closed-loop trial did at a look that found drift (:attr:`Correction.kind`)."""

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
    """the trial ends as a failure (a replan found nothing, an object fell off the table or toppled over)"""


@dataclass(frozen=True)
class Correction:
    """One look that found drift, and what the trial did: at ``t`` s of simulated time, the largest position drift
    (m) and heading drift (rad) from the prediction, the largest tilt (rad), the object concerned, and why."""

    t: float
    kind: CorrectionKind
    drift: float
    turn: float
    tilt: float
    object: str
    detail: str = ""

    def to_dict(self) -> dict[str, object]:
        """As a run's report records it (the kind as its string)."""
        return {"t": self.t, "drift": self.drift, "turn": self.turn, "tilt": self.tilt, "object": self.object,
                "kind": self.kind.value, "detail": self.detail}


@dataclass
class Corrections:
    """What the closed loop did in one trial: its corrections in order, their counts, the wall-clock seconds spent
    re-propagating and replanning, and the references followed, ``[(t_start s of simulated time, plan)]``."""

    events: list[Correction]
    repairs: int
    replans: int
    retreats: int
    planning_time: float
    executed: list[tuple[float, PlanResult]]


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


class ClosedLoop:
    """One closed-loop trial of ``plan`` in ``sim`` (module docstring): :meth:`run` steps it to the end.

    ``problem``: the plan's own planning problem. ``seed`` and ``trial`` seed the replans
    (``SeedSequence([seed, trial, replan])``). ``progress(fraction)`` about every 50 ms of simulated time (the
    fraction of the reference followed so far); ``cancel`` (anything with ``is_set()``) stops a replan within one
    extension (the trial then ends: "replan N found no plan (cancelled ...)").
    """

    def __init__(self, plan: PlanResult, sim: Simulation, problem: PlanningProblem, loop: ClosedLoopSettings,
                 settings: ExecutionSettings, *, seed: int | None, trial: int,
                 progress: Callable[[float], None] | None = None, cancel: Cancel | None = None) -> None:
        self.plan, self.sim, self.loop, self.settings = plan, sim, loop, settings
        self.seed, self.trial, self.progress, self.cancel = seed, trial, progress, cancel
        self.scene = scene = plan.scene
        # Repairs and replans: the plan's physics (the replanner's defaults for a plan without settings), with the
        # tipping check when asked for, and objects that MuJoCo left resting inside each other by a fraction of a
        # millimetre taken as touching (``resting_overlaps``: else every action from such a state jams).
        self.checker = problem
        replan_settings = planner_info(loop.algorithm).default_settings()
        if loop.replan_sampling is not None:
            replan_settings = replace(replan_settings, sample_validity=SampleValidity(loop.replan_sampling))
        physics = correction_physics(plan.settings.physics if plan.settings is not None else replan_settings.physics, loop)
        self.replan_settings = replace(replan_settings, physics=physics)
        if plan.settings is not None and physics != plan.settings.physics:
            self.checker = PlanningProblem.for_algorithm(scene, plan.algorithm, replace(plan.settings, physics=physics))
        self.dt = problem.propagator.dt
        self.ref = Reference(plan, 0.0, settings.slowdown)
        self.executed: list[tuple[float, PlanResult]] = [(0.0, plan)]
        self.stride = max(1, round(loop.period / self.dt))  # plan states between two looks
        self.look = self.stride
        self.events: list[Correction] = []
        self.repairs = self.replans = self.retreats = self.skips = 0
        self.spent = 0.0
        self.planned_margin = self.checker.world.settings.edge_margin   # the edge margin the followed plan was made with
        self.failure: Failure | None = None
        self.detail = ""
        self.correcting = True   # False once a bound is reached: open-loop from then on
        self.backing: tuple[PlanResult, int] | None = None   # during a retreat: the plan and the state it backs to
        self.can_repair = planner_info(plan.algorithm).replays
        self.round_objects = np.array([o.shape is ShapeKind.CYLINDER for o in scene.objects])   # their heading does not matter
        self.tracking: list[float] = []
        self.tilted_objects: dict[str, float] = {}   # objects seen tilting -> the safety factor replans push them with
        self.trajectory = [sim.sample(settings.slowdown)]
        self._seen = (0.0, 0.0, 0.0, 0.0, "")   # the look under way: t, drift, turn, tilt, object

    def run(self) -> tuple[Run, Corrections]:
        """Step the simulation to the end of the reference (and ``settle`` s beyond), correcting at each look."""
        sim, settings, loop = self.sim, self.settings, self.loop
        every = max(1, round(SAMPLE_PERIOD / settings.timestep))
        while sim.t < self.ref.end + settings.settle - 1e-12:
            local = sim.t - self.ref.base
            q_ref, qd_ref = self.ref.at(sim.t, settings.velocity_blend)
            self.tracking.append(sim.step(q_ref, qd_ref))
            tilted = False
            if sim.steps % every == 0:
                self.trajectory.append(sim.sample(settings.slowdown))
                if self.progress is not None:
                    self.progress(min(1.0, sim.t / max(self.ref.end + settings.settle, 1e-9)))
                most = float(sim.tilts().max())   # watched while backing off too: a box may topple all the same
                tilted = self.correcting and ((self.backing is None and most > loop.tilt_threshold) or most > TOPPLED)
            j = self._look_index(local, tilted)
            if j is not None and self._look(j, tilted, q_ref):
                break
        tracking = np.asarray(self.tracking) if self.tracking else np.zeros(1)
        # judged against where the plan given puts the objects, not the last reference followed (a repair's
        # prediction, a replan or a retreat from the observed state): else a missed goal reads as no error at all
        run = Run(self.trajectory, tracking, sim.poses(), np.asarray(self.plan.states[-1].poses, dtype=float),
                  self.failure, self.detail)
        return run, Corrections(self.events, self.repairs, self.replans, self.retreats, self.spent, self.executed)

    def _look_index(self, local: float, tilted: bool) -> int | None:
        """The reference's state to compare the objects with now (``local`` s into it), or None: not a look."""
        ref, last = self.ref, len(self.ref.T) - 1
        if tilted:   # look now, at the state just passed
            return min(last, max(0, int(np.searchsorted(ref.T, local, side="right")) - 1))
        if not self.correcting or self.look >= len(ref.T) or local < ref.T[self.look] - 1e-9:
            return None
        j = self.look
        self.look = last if j < last < j + self.stride else j + self.stride   # the reference's last state is looked at
        return j

    def _note(self, kind: CorrectionKind, detail: str) -> None:
        t, drift, turn, tilt, name = self._seen
        self.events.append(Correction(t, kind, drift, turn, tilt, name, detail))

    def _fail(self, failure: Failure, detail: str) -> bool:
        self.failure, self.detail = failure, detail
        self._note(CorrectionKind.FAILED, detail)
        return True

    def _look(self, j: int, tilted: bool, q_ref: np.ndarray) -> bool:
        """Compare the objects with the reference's state ``j`` and correct a drift; True when the trial ends."""
        sim, scene, loop, checker, ref = self.sim, self.scene, self.loop, self.checker, self.ref
        last = len(ref.T) - 1
        observed = sim.poses()
        retreated = self.backing is not None and j == last   # a retreat is done: correct from where it backed to
        drift, turn, worst = _drift(observed, np.asarray(ref.plan.states[j].poses, dtype=float), self.round_objects)
        margin = _edge_margin_for(checker, observed)
        relaxed = margin < checker.world.settings.edge_margin   # an object is nearer the table's edge than plans may go
        nearer = margin < self.planned_margin - EDGE_CREEP    # ... and nearer than the plan followed was made for
        if not (tilted or retreated):
            short = j == last and not _in_goal(scene, observed)     # the plan is done, the goal object is not there
            if drift <= loop.threshold and turn <= loop.heading_threshold and not short and not nearer:
                return False
        tilts = sim.tilts()
        if tilted:
            worst = int(np.argmax(tilts))
        self._seen = (sim.t, drift, turn, float(tilts.max()), scene.objects[worst].name)
        fallen = np.nonzero(sim.heights() < scene.table.height - FALLEN)[0]
        if len(fallen):
            return self._fail(Failure.FELL_OFF, f"object {scene.objects[int(fallen[0])].name!r} fell off the table")
        toppled = np.nonzero(tilts > TOPPLED)[0]
        if len(toppled):   # on its side or upside down: no planar pose to correct from
            k = int(toppled[0])
            return self._fail(Failure.TOPPLED, f"object {scene.objects[k].name!r} toppled over (tilted by {tilts[k]:.2f} rad)")
        started = time.perf_counter()
        if retreated:
            source, index = self.backing   # type: ignore[misc]
            self.backing = None
        else:
            source, index = ref.plan, j
        source_q = np.asarray(source.states[index].q, dtype=float)
        q = None if tilted else _start_configuration(checker, source_q, sim.q(), observed, margin)
        if q is None:
            self._cannot_start(j, tilted, retreated, source, index, observed, q_ref, tilts, worst, started)
            return False
        self.skips = 0
        # No repair after a retreat (the same motion would tilt the object again) or near the table's edge.
        if (self.can_repair and not retreated and not relaxed and np.array_equal(q, source_q)
                and self.repair(source, index, q, observed, started)):
            return False
        if self.replans >= loop.max_replans or self.spent >= loop.planning_budget:
            self.spent += time.perf_counter() - started
            why = (f"the replan limit ({loop.max_replans})" if self.replans >= loop.max_replans
                   else f"the planning budget ({loop.planning_budget:g} s)")
            self._note(CorrectionKind.LIMIT, f"{why} is reached: open-loop from here")
            self.correcting = False
            if retreated:   # the arm is backed off: carry on with the plan it backed along, from where it stopped
                self.ref = Reference(_from_state(source, index), sim.t, self.settings.slowdown)
            return False
        return self.replan(q, observed, margin, relaxed, started)

    def _cannot_start(self, j: int, tilted: bool, retreated: bool, source: PlanResult, index: int,
                      observed: np.ndarray, q_ref: np.ndarray, tilts: np.ndarray, worst: int, started: float) -> None:
        """No correction can start from the observed state (or an object tilts): retreat if allowed, else skip."""
        checker, sim = self.checker, self.sim
        source_q = np.asarray(source.states[index].q, dtype=float)
        back = None
        if self.retreats < self.loop.max_retreats and not retreated:
            back = _retreat_index(checker, self.ref.Q, j, observed, self.stride)
        if back is not None:
            self.retreat(j, back, observed, q_ref, tilted, tilts, worst, source_q, started)
            return
        self.spent += time.perf_counter() - started
        if tilted:   # no retreat left: watch as before
            return
        self.skips += 1
        self._note(CorrectionKind.SKIPPED, "the observed state cannot be started from: "
                   + _first_violation(checker, source_q, observed))
        if retreated:   # backed off in vain: go on with the plan it backed along, from where it stopped
            self.ref = Reference(_from_state(source, index), sim.t, self.settings.slowdown)
            self.look = self.stride
        if self.skips >= MAX_SKIPS:
            self._note(CorrectionKind.LIMIT, f"{MAX_SKIPS} observed states in a row could not be started from: "
                                             "open-loop from here")
            self.correcting = False

    def repair(self, source: PlanResult, index: int, q: np.ndarray, observed: np.ndarray, started: float) -> bool:
        """Re-propagate ``source``'s actions from its state ``index`` with the arm at ``q`` and the objects where they
        are observed (M, 3); follow them if they still reach the goal (True), else leave it to a replan."""
        checker = self.checker
        start = PlanState(0.0, q, checker.to_search(observed), ())
        states, spans, reached = rollout(checker, start, remaining_actions(source, index, self.dt))
        if not reached:
            return False
        repaired = replace(source, states=[replace(s, poses=checker.to_scene(s.poses)) for s in states],
                           actions=spans, tree=None)
        self.spent += time.perf_counter() - started
        self.repairs += 1
        self._note(CorrectionKind.REPAIR, f"the remaining {len(spans)} actions still reach the goal")
        self._follow(repaired)
        self.look = self.stride
        return True

    def retreat(self, j: int, back: int, observed: np.ndarray, q_ref: np.ndarray, tilted: bool, tilts: np.ndarray,
                worst: int, source_q: np.ndarray, started: float) -> None:
        """Back off from the reference's state ``j`` (the arm at ``q_ref``) along the motion to its state ``back``."""
        loop, name = self.loop, self.scene.objects[worst].name
        self.spent += time.perf_counter() - started
        self.retreats += 1
        if tilted and loop.tipping is not None and loop.tilt_safety > 1.0:
            self.tilted_objects[name] = loop.tilt_safety
        why = (f"{name!r} tilts by {tilts.max():.2f} rad" if tilted else
               "the observed state cannot be started from: " + _first_violation(self.checker, source_q, observed))
        motion = _retreat_plan(self.ref.plan, j, back, observed, self.dt, hold=self.stride, start=q_ref)
        self._note(CorrectionKind.RETREAT, f"{why}: back {(j - back) * self.dt:.2f} s along the motion, then correct")
        self.backing = (self.ref.plan, back)
        self._follow(motion)
        self.look = len(motion.states) - 1

    def replan(self, q: np.ndarray, observed: np.ndarray, margin: float, relaxed: bool, started: float) -> bool:
        """Plan anew from the observed state with the arm at ``q`` (retried with new seeds within the bounds) and follow
        the plan; True when no plan is found and the trial ends."""
        scene, loop = self.scene, self.loop
        observed_scene = replace(scene.with_object_poses(observed), robot=replace(scene.robot, start=tuple(map(float, q))))
        settings_now = self.replan_settings if not relaxed else replace(
            self.replan_settings, physics=replace(self.replan_settings.physics, edge_margin=margin))
        unplannable = detail = ""
        while True:   # a replan that finds nothing is tried again, from the same state with a new seed, within the bounds
            budget = max(1e-3, min(loop.replan_budget, loop.planning_budget - self.spent))
            seed = None if self.seed is None else int(
                np.random.SeedSequence([self.seed, self.trial, self.replans]).generate_state(1)[0])
            cautious = tuple(sorted(self.tilted_objects.items()))
            settings_try = settings_now if not cautious else replace(
                settings_now, physics=replace(settings_now.physics, tipping_safety_of=cautious))
            try:
                result = planning.plan(observed_scene, loop.algorithm, time_budget=budget,
                                       max_iterations=loop.replan_iterations, seed=seed, settings=settings_try,
                                       cancel=self.cancel, workers=1)
            except InvalidStateError as exc:
                unplannable = str(exc).rsplit(": ", 1)[-1]
                break
            self.spent += time.perf_counter() - started
            started = time.perf_counter()
            self.replans += 1
            if result.success:
                break
            detail = f"replan {self.replans} found no plan ({result.why()}, {result.plan_time:.1f} s)"
            if ((self.cancel is not None and self.cancel.is_set()) or self.replans >= loop.max_replans
                    or self.spent >= loop.planning_budget):
                break
            again = ": again with a new seed"
            if cautious:   # pushing the objects seen tilting only far from their tipping condition finds nothing
                again += f" and {', '.join(repr(n) for n, _ in cautious)} pushed as the tipping condition allows"
                self.tilted_objects.clear()
            self._note(CorrectionKind.NO_PLAN, detail + again)
            detail = ""
        if unplannable:
            self.spent += time.perf_counter() - started
            self._note(CorrectionKind.SKIPPED, f"the observed state cannot be planned from: {unplannable}")
            self.skips += 1
            if self.skips >= MAX_SKIPS:
                self.correcting = False
            return False
        if not result.success:
            return self._fail(Failure.NO_PLAN, detail)
        self._note(CorrectionKind.REPLAN, f"a new plan of {len(result.states)} steps in {result.plan_time:.1f} s")
        self._follow(result)
        self.planned_margin = margin if relaxed else self.checker.world.settings.edge_margin
        self.look = self.stride
        return False

    def _follow(self, plan: PlanResult) -> None:
        """Follow ``plan`` from now on."""
        self.ref = Reference(plan, self.sim.t, self.settings.slowdown)
        self.executed.append((self.sim.t, plan))


def correction_physics(physics: PhysicsSettings, loop: ClosedLoopSettings) -> PhysicsSettings:
    """The physics repairs and replans use: ``physics`` on ``loop.correction_engine`` (see there), with resting overlaps
    taken as touching and the tipping check ``loop.tipping`` (if any)."""
    from ..engine import supports

    if loop.correction_engine == Engine.COMPILED and physics.engine != Engine.COMPILED:
        new = PhysicsSettings()
        compiled = replace(physics, engine=Engine.COMPILED, pseudoinverse=new.pseudoinverse,
                           patch_ends=new.patch_ends, corner_snap=new.corner_snap)
        if not supports(compiled):
            physics = compiled
    if loop.tipping is not None:
        physics = physics.with_tipping(loop.tipping)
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


def _retreat_plan(plan: PlanResult, j: int, back: int, observed: np.ndarray, dt: float, hold: int,
                  start: np.ndarray | None = None) -> PlanResult:
    """The arm's motion from ``start`` (n,), its reference when the retreat is decided (default: the plan's
    state ``j``), through state ``j`` back along the plan to state ``back``: held still :data:`RETREAT_PAUSE`
    steps, then :data:`RETREAT_SLOWDOWN` times slower than it came, then held still ``hold`` steps; the
    objects predicted where they were observed (M, 3), nothing pushed on purpose. A tilt is seen between
    the plan's states, where the arm is up to a step past state ``j``: starting there, not at ``j``, keeps
    the stiff servos from snapping the arm back by that much at once (a kick to what the arm touches)."""
    poses = [tuple(map(float, p)) for p in observed]
    path = [np.asarray(plan.states[k].q, dtype=float) for k in range(j, back - 1, -1)]
    if start is not None and not np.allclose(start, path[0], rtol=0.0, atol=1e-12):
        path.insert(0, np.asarray(start, dtype=float))
    slow = [path[0]] * RETREAT_PAUSE
    for a, b in itertools.pairwise(path):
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
