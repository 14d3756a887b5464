"""Trials of a plan in MuJoCo: draw a perturbed world, follow the plan open- or closed-loop, judge the end.

:func:`execute_plan` follows a plan open-loop (:mod:`.open_loop`), :func:`execute_closed_loop` with feedback
(:mod:`.closed_loop`); :func:`run_trials` repeats either over perturbation draws. The same ``seed`` and
``trial`` draw the same world for both, and for the robustness estimate (:mod:`.robustness`), so that they
compare trial by trial. Lengths in metres, angles in radians, times in seconds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import RearrangementError
from ..planning.problem import PlanningProblem
from ..planning.types import Cancel, PlanResult, PlanStats, RunRecord, StopReason
from ..scene import Scene
from ..util import wrap_angle
from .closed_loop import ClosedLoop, Corrections
from .open_loop import follow_open_loop
from .settings import ClosedLoopSettings, ExecutionSettings, Perturbation, Simulator
from .simulation import Failure, PerturbationDraw, Run, Simulation, check_executable, sampled_paths

__all__ = [
    "TrialResult",
    "divergence",
    "draw_perturbation",
    "execute_closed_loop",
    "execute_plan",
    "executed_plan",
    "judge",
    "run_trials",
]


def draw_perturbation(perturbation: Perturbation, objects: int, seed: int | None, trial: int = 0) -> PerturbationDraw:
    """Trial ``trial``'s draw from ``seed``: the same numbers for open-loop, closed-loop and robustness runs,
    so that they can be compared trial by trial (``numpy.random.default_rng([seed, trial])``)."""
    rng = np.random.default_rng(None if seed is None else [seed, trial])
    m, p = objects, perturbation
    friction = 1 + rng.uniform(-p.friction, p.friction, m) if p.friction else np.ones(m)
    mass = 1 + rng.uniform(-p.mass, p.mass, m) if p.mass else np.ones(m)
    offset = np.zeros((m, 3))
    if p.pose:
        offset[:, :2] = rng.uniform(-p.pose, p.pose, (m, 2))
    return PerturbationDraw(friction, mass, offset)


def judge(plan_scene: Scene, final: np.ndarray, planned: np.ndarray) -> tuple[bool, float, dict[str, tuple[float, float]]]:
    """Whether the goal object ended in the goal region (its full radius), how far outside it (m; 0 inside),
    and each object's (position m, heading rad) error against ``planned`` (M, 3)."""
    scene = plan_scene
    errors = {o.name: (float(np.linalg.norm(final[i, :2] - planned[i, :2])), abs(wrap_angle(final[i, 2] - planned[i, 2])))
              for i, o in enumerate(scene.objects)}
    gi = scene.object_index(scene.goal.object)
    dist = float(np.linalg.norm(final[gi, :2] - np.asarray(scene.goal.position)))
    return dist <= scene.goal.radius, max(0.0, dist - scene.goal.radius), errors


@dataclass
class TrialResult:
    """One execution: the verdict and how far things ended from the plan.

    ``object_errors``: name → (position m, heading rad) from where the plan executed (the one given, not a closed
    loop's corrections of it) has the object at its end;
    ``max_tracking_error``: rad, the largest |q - q_reference| over the run (any joint, any step);
    ``median_tracking_error``: rad, the median over the steps of the largest joint error; ``perturbation``: the
    draw (:meth:`~.simulation.PerturbationDraw.to_dict`); ``final_poses`` (M, 3) and ``paths`` (M, K, 2): the
    objects at the end and along the run (world frame); ``trajectory``: the run every 50 ms of simulated time as
    plan states (``t`` in plan time); ``failure``: why it failed (None when it succeeded), ``failure_detail`` in
    words; ``corrections``: what the closed loop did (None for an open-loop run).
    """

    success: bool
    goal_distance: float
    """m from the goal region's edge (0 inside)."""
    object_errors: dict[str, tuple[float, float]] = field(default_factory=dict)
    max_tracking_error: float = 0.0
    median_tracking_error: float = 0.0
    perturbation: dict = field(default_factory=dict)
    final_poses: np.ndarray | None = None
    paths: np.ndarray | None = None
    trajectory: list | None = None
    failure: Failure | None = None
    failure_detail: str = ""
    corrections: Corrections | None = None

    @property
    def closed_loop(self) -> bool:
        """Whether the run was watched and corrected."""
        return self.corrections is not None

    def to_dict(self) -> dict:
        """As a run's report records it: plain values, the failure as its string."""
        out = {"success": self.success, "goal_distance": self.goal_distance,
               "object_errors": {k: {"position": p, "heading": h} for k, (p, h) in self.object_errors.items()},
               "max_tracking_error": self.max_tracking_error, "median_tracking_error": self.median_tracking_error,
               "perturbation": self.perturbation,
               "final_poses": None if self.final_poses is None else self.final_poses.tolist(),
               "failure": None if self.failure is None else self.failure.value, "failure_detail": self.failure_detail}
        c = self.corrections
        if c is not None:
            out.update(closed_loop=True, repairs=c.repairs, replans=c.replans, retreats=c.retreats,
                       planning_time=c.planning_time, events=[e.to_dict() for e in c.events])
        return out


def trial_result(scene: Scene, run: Run, draw: PerturbationDraw, corrections: Corrections | None = None) -> TrialResult:
    """Judge ``run`` of a plan of ``scene`` (drawn as ``draw``): :class:`TrialResult`."""
    success, distance, errors = judge(scene, run.final_poses, run.planned_final)
    failure = run.failure
    if failure is not None:
        success = False
    elif not success:
        failure = Failure.MISSED
    return TrialResult(success=success, goal_distance=distance, object_errors=errors,
                       max_tracking_error=float(run.tracking.max()), median_tracking_error=float(np.median(run.tracking)),
                       perturbation=draw.to_dict(), final_poses=run.final_poses, paths=sampled_paths(run.trajectory),
                       trajectory=run.trajectory, failure=failure,
                       failure_detail=run.detail, corrections=corrections)


def _simulation(plan: PlanResult, problem: PlanningProblem, perturbation: Perturbation, seed: int | None, trial: int,
                settings: ExecutionSettings) -> tuple[Simulation, PerturbationDraw]:
    draw = draw_perturbation(perturbation, len(plan.scene.objects), seed, trial)
    q0 = np.asarray(plan.states[0].q, dtype=float)
    if settings.simulator is Simulator.MUJOCO:
        return Simulation(plan.scene, problem.robot, draw, settings, q0), draw
    from .drake_sim import DrakeContact, DrakeSimulation

    contact = DrakeContact.POINT if settings.simulator is Simulator.DRAKE_POINT else DrakeContact.HYDROELASTIC
    return DrakeSimulation(plan.scene, problem.robot, draw, settings, q0, contact), draw


def execute_plan(plan: PlanResult, *, perturbation: Perturbation = Perturbation(), seed: int | None = 0,
                 settings: ExecutionSettings = ExecutionSettings(), trial: int = 0,
                 progress: Callable[[float], None] | None = None, problem: PlanningProblem | None = None) -> TrialResult:
    """Follow ``plan``'s joint trajectory open-loop in MuJoCo once, in trial ``trial``'s draw of ``perturbation`` from
    ``seed``; return the verdict and errors.

    ``problem``: the plan's scene, already built (its robot gives the MuJoCo arm); built here if absent.
    ``progress(fraction)`` is called about every 50 ms of simulated time.
    """
    check_executable(plan)
    sim, draw = _simulation(plan, problem or PlanningProblem(plan.scene), perturbation, seed, trial, settings)
    return trial_result(plan.scene, follow_open_loop(plan, sim, settings, progress), draw)


def execute_closed_loop(plan: PlanResult, *, perturbation: Perturbation = Perturbation(), seed: int | None = 0,
                        trial: int = 0, settings: ExecutionSettings = ExecutionSettings(),
                        loop: ClosedLoopSettings = ClosedLoopSettings(), problem: PlanningProblem | None = None,
                        progress: Callable[[float], None] | None = None, cancel: Cancel | None = None) -> TrialResult:
    """Execute ``plan`` in MuJoCo with feedback (:class:`~.closed_loop.ClosedLoop`); return the verdict, corrections
    and errors.

    ``perturbation``, ``seed`` and ``trial`` draw exactly what :func:`execute_plan` draws for the same arguments, so a
    closed-loop trial and an open-loop one meet the same world. ``problem``: the plan's own planning problem (its
    settings), built if absent. ``progress(fraction)`` about every 50 ms of simulated time; ``cancel`` (anything with
    ``is_set()``) stops a replan within one extension; between replans the caller's ``progress`` is where to stop.
    """
    check_executable(plan)
    loop.check()
    if problem is None:
        problem = PlanningProblem.for_plan(plan, plan.scene)
    sim, draw = _simulation(plan, problem, perturbation, seed, trial, settings)
    run, corrections = ClosedLoop(plan, sim, problem, loop, settings, seed=seed, trial=trial, progress=progress,
                                  cancel=cancel).run()
    return trial_result(plan.scene, run, draw, corrections)


def run_trials(plan: PlanResult, trials: int, *, perturbation: Perturbation = Perturbation(), seed: int | None = 0,
               settings: ExecutionSettings = ExecutionSettings(), loop: ClosedLoopSettings | None = None,
               progress: Callable[[int, TrialResult], None] | None = None) -> list[TrialResult]:
    """``trials`` executions (each its own draw of the perturbation from ``seed``), open-loop, or closed-loop
    with ``loop`` given: the same draws either way. ``progress(i, result)`` after each trial."""
    if trials < 1:
        raise RearrangementError(f"--trials: needs at least 1, got {trials}")
    check_executable(plan)
    problem = PlanningProblem.for_plan(plan)
    out = []
    for i in range(trials):
        if loop is None:
            result = execute_plan(plan, perturbation=perturbation, seed=seed, settings=settings, trial=i, problem=problem)
        else:
            result = execute_closed_loop(plan, perturbation=perturbation, seed=seed, trial=i, settings=settings,
                                         loop=loop, problem=problem)
        out.append(result)
        if progress is not None:
            progress(i, result)
    return out


def executed_plan(plan: PlanResult, run: TrialResult) -> PlanResult:
    """A MuJoCo run of ``plan`` as a plan of its own, to scrub like one: its recorded states (every 50 ms of
    simulated time, timed in plan time), no actions, ``success`` the run's verdict; ``algorithm`` is the plan's.

    Its ``stats.run`` (:class:`~planner.planning.types.RunRecord`) marks it as a run, in memory and in its plan file:
    :func:`planner.check_replay`, :func:`planner.replay` and :func:`planner.shortcut` refuse it."""
    if not run.trajectory:
        raise RearrangementError("this run recorded no trajectory")
    reason = StopReason.SOLVED if run.success else StopReason.NO_SOLUTION
    detail = "" if run.success else f"the goal object ended {100 * run.goal_distance:.1f} cm outside the goal region"
    c = run.corrections
    planning = c.planning_time if c is not None else 0.0
    record = RunRecord(c is not None, float(run.goal_distance), "" if run.failure is None else str(run.failure.value),
                       *((c.repairs, c.replans, c.retreats) if c is not None else (0, 0, 0)),
                       len(plan.states), len(plan.actions))
    return PlanResult(run.success, reason, planning, plan.algorithm, plan.seed, plan.scene, list(run.trajectory),
                      [], PlanStats(run=record), None, detail, plan.settings)


def divergence(plan: PlanResult, run: TrialResult, threshold: float = 0.02) -> tuple[float, str, float] | None:
    """When (plan time, s) the run first has an object ``threshold`` m or more from where the plan has it at the same
    time (the plan's last state after it ends), which object, and by how much (m); None if it never does."""
    if not run.trajectory:
        return None
    T = np.array([s.t for s in plan.states], dtype=float)
    P = np.array([s.poses for s in plan.states], dtype=float)
    names = plan.scene.object_names
    for s in run.trajectory:
        i = min(len(T) - 1, int(np.searchsorted(T, s.t + 1e-9)))
        d = np.hypot(*(np.asarray(s.poses, dtype=float)[:, :2] - P[i][:, :2]).T)
        worst = int(np.argmax(d))
        if d[worst] >= threshold:
            return float(s.t), names[worst], float(d[worst])
    return None
