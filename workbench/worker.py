"""What runs inside the workbench's background process: planning, shortcutting, MuJoCo execution.

This module is imported by a freshly spawned interpreter, so it imports only :mod:`planner`
(no viser). Each entry point takes plain values, rebuilds the scene and the planner's
Pinocchio/FCL objects in the child, streams progress through ``emit`` and returns the result;
:func:`child_main` sends each as a :class:`JobMessage`. The process is a
:class:`planner.util.ChildProcess` (:mod:`workbench.jobs`): if the workbench dies without
stopping it (SIGKILL, a crash), the child ends too instead of spending its budget for nobody.

The process is started before its job (:func:`job_process_main`): it imports the planner, loads the
compiled engine and starts the search workers a raced plan needs, says :attr:`Report.WARM`, and then
waits for its job, so that a plan's progress starts soon after **Plan** is pressed. It serves many jobs:
after each one's final message the workbench may keep it for the next job (:data:`STANDBY`), and it is warm
again at once (its search workers are back in its pool), so a plan pressed again reports as soon as the first.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

import planner
from planner import PlannerSettings, Progress, RearrangementError, scene_from_dict
from planner.util import ParentLink, StrEnum

from .state import JobKind

__all__ = ["STANDBY", "TASKS", "JobMessage", "Report", "TreeProgress", "child_main", "job_process_main",
           "plan_settings", "run_compare", "run_execute", "run_plan", "run_shortcut"]

STANDBY = "standby"
"""The first item of the message that keeps a job process, after a job, for the next one: ``(STANDBY, workers,
workers_after)``; it answers :attr:`Report.WARM` once it has as many search workers as ``workers`` asks."""


class Report(StrEnum):
    """What a background process sends back: any number of ``PROGRESS``, then one final report."""

    PROGRESS = "progress"
    DONE = "done"
    """The result (a plan that did not solve, or was cancelled, is still ``DONE``)."""
    REFUSED = "refused"
    """A user's mistake (an invalid start): one line."""
    CRASHED = "crashed"
    """Anything else: a traceback, or why the process died."""
    WARM = "warm"
    """The process is ready for its job (planner imported, compiled engine loaded, search workers started), with
    the seconds that took: sent before a job's messages (once at the start, and again when the process is kept
    for another job), and kept by :mod:`workbench.jobs`."""

    @property
    def final(self) -> bool:
        return self not in (Report.PROGRESS, Report.WARM)


@dataclass(frozen=True)
class JobMessage:
    """One message of the background process to the workbench.

    ``value`` by ``report``: for ``PROGRESS`` a :class:`TreeProgress` (plan), a
    :class:`planner.ShortcutProgress` (shortcut) or the fraction done (execution, a float); for
    ``DONE`` the task's result; for ``REFUSED`` and ``CRASHED`` the text to show.
    """

    report: Report
    value: Any


Emit = Callable[[Report, Any], None]


@dataclass(frozen=True)
class TreeProgress:
    """A plan's progress as the workbench shows it: the planner's report and the tree nodes to draw.

    ``new_hand`` (N, 3) are the new nodes' hand positions and ``new_goal_xy`` (N, 2) their goal-object
    positions, in the world (float32; None when there are none). ``hand_edges`` (E, 2, 3) are the
    segments from each new node's parent's hand position to its own, and ``goal_edges`` (F, 2, 3) the
    same for the goal object where an edge moved it (on the table top); None for a planner that does
    not stream its edges. ``progress`` is the planner's :class:`planner.Progress` without its arrays.
    ``restart``: these nodes are a whole tree that replaces the one drawn so far (the winner's, once a
    search other than the first, whose tree was streamed, won a race).
    """

    progress: Progress
    new_hand: np.ndarray | None = None
    new_goal_xy: np.ndarray | None = None
    hand_edges: np.ndarray | None = None
    goal_edges: np.ndarray | None = None
    restart: bool = False


class _TreeSoFar:
    """The streamed tree's hand and goal-object positions so far, to turn new nodes' parents into edges."""

    def __init__(self) -> None:
        self.hand = np.zeros((0, 3), np.float32)
        self.goal = np.zeros((0, 2), np.float32)

    def add(self, hand: np.ndarray, goal_xy: np.ndarray | None, parents: np.ndarray | None,
            z: np.float32) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Append the new nodes; return their hand edges (E, 2, 3) and goal-object edges (F, 2, 3), or None."""
        self.hand = np.concatenate([self.hand, hand])
        if goal_xy is not None:
            self.goal = np.concatenate([self.goal, goal_xy])
        if parents is None:
            return None, None
        first = len(self.hand) - len(hand)
        parents = np.asarray(parents, dtype=np.int64)
        child = np.arange(first, first + len(hand))
        ok = (parents >= 0) & (parents < len(self.hand))
        hand_edges = np.stack([self.hand[parents[ok]], self.hand[child[ok]]], axis=1)
        goal_edges = None
        if goal_xy is not None and len(self.goal) == len(self.hand):
            a, b = self.goal[parents[ok]], self.goal[child[ok]]
            moved = np.hypot(*(a - b).T) > 1e-5
            flat = np.full((int(moved.sum()), 1), z, np.float32)
            goal_edges = np.stack([np.hstack([a[moved], flat]), np.hstack([b[moved], flat])], axis=1)
        return hand_edges.astype(np.float32), goal_edges


def plan_settings(options: dict) -> PlannerSettings:
    """The settings a plan from the Plan tab runs with: the chosen planner's own, with the tab's k and object
    contact, its tipping check (``tipping``) and then its ``changes`` (``field=value,...``, as ``rearrange plan
    --set`` reads them).

    Raises:
        RearrangementError: one line for a change the planner's settings refuse.
    """
    from planner.planning.settings import settings_with

    base = planner.planner_info(options["algorithm"]).default_settings() if options.get("algorithm") in \
        planner.planner_names() else PlannerSettings()
    physics = replace(base.physics, object_contact=bool(options.get("object_contact", base.physics.object_contact)))
    if options.get("tipping"):
        physics = replace(physics, tipping=True)
    settings = replace(base, k=int(options.get("k", base.k)), physics=physics)
    return settings_with(settings, str(options.get("changes") or ""), where="Settings")


def run_plan(payload: dict, emit: Emit, cancel) -> planner.PlanResult:
    """Plan from ``payload`` = {scene, base_dir, algorithm, registration, time_budget, seed, k, workers, object_contact,
    tipping, changes, robustness} (:func:`plan_settings`).

    ``registration`` (optional) is the planner's ``(PlannerInfo, function)``: a planner registered
    in the workbench's process at run time is registered here too (its function travels by
    reference, so it must be a module-level function). Reports :class:`TreeProgress`.
    """
    if payload.get("registration") is not None:
        from planner.planning.parallel import ensure_registered

        ensure_registered(*payload["registration"])
    scene = scene_from_dict(payload["scene"], base_dir=payload["base_dir"])
    robot = planner.build_robot(scene)

    table_z = np.float32(scene.table.height + 0.004)
    drawn = _TreeSoFar()
    last: list[Progress] = []

    def hands(q: np.ndarray) -> np.ndarray:
        return np.array([robot.frame_pose(robot.end_effector, c)[:3, 3] for c in q], dtype=np.float32)

    def progress(report: Progress) -> None:
        hand = goal_xy = hand_edges = goal_edges = None
        if report.new_q is not None and len(report.new_q):
            hand = hands(report.new_q)
            goal_xy = None if report.new_goal_xy is None else np.asarray(report.new_goal_xy, dtype=np.float32)
            hand_edges, goal_edges = drawn.add(hand, goal_xy, report.new_parents, table_z)
        plain = replace(report, new_q=None, new_goal_xy=None, new_parents=None)
        last[:] = [plain]
        emit(Report.PROGRESS, TreeProgress(plain, hand, goal_xy, hand_edges, goal_edges))

    result = planner.plan(scene, payload["algorithm"], time_budget=float(payload["time_budget"]),
                          seed=payload.get("seed"), settings=plan_settings(payload), progress=progress, cancel=cancel,
                          workers=max(1, int(payload.get("workers", 1))))
    samples = int(payload.get("robustness") or 0)
    if samples > 0 and result.success and result.actions and not cancel.is_set():
        # replays in the planner's own physics under the standard perturbation, as rearrange plan --robustness N
        result = planner.choose_robust_plan([result], samples, seed=payload.get("seed") or 0)
    tree = result.tree
    if result.success and result.stats.planner.get("winner", 0) != 0 and tree is not None and len(tree):
        # another search than the first won the race: draw its tree instead of the streamed one
        problem = planner.PlanningProblem(scene, result.settings or plan_settings(payload),
                                          static_objects=planner.planner_info(result.algorithm).static_objects)
        hand = hands(tree.q)
        goal = problem.goal_xy(np.asarray(tree.poses))
        goal_xy = None if goal is None else np.asarray(goal, dtype=np.float32)
        hand_edges, goal_edges = _TreeSoFar().add(hand, goal_xy, tree.parent, table_z)
        shown = last[0] if last else Progress(result.plan_time, result.stats.iterations, len(tree),
                                              result.stats.propagations, 0.0, 0.0)
        emit(Report.PROGRESS, TreeProgress(replace(shown, tree_size=len(tree)), hand, goal_xy, hand_edges, goal_edges,
                                           restart=True))
    return result


def run_shortcut(payload: dict, emit: Emit, cancel) -> planner.PlanResult:
    """Shortcut ``payload['plan']`` (a PlanResult) for ``time_budget`` seconds, under the settings it was made with;
    report :class:`planner.ShortcutProgress`."""
    plan = payload["plan"]
    return planner.shortcut(plan.scene, plan, time_budget=float(payload["time_budget"]), seed=payload.get("seed", 0),
                            progress=lambda info: emit(Report.PROGRESS, info), cancel=cancel)


def run_execute(payload: dict, emit: Emit, cancel) -> Any:
    """Execute ``payload['plan']`` once in MuJoCo, open-loop (:func:`planner.execute_plan`) or with ``closed_loop``
    (:func:`planner.execute_closed_loop`); report the fraction done."""
    reported = [0.0]

    def progress(fraction: float) -> None:
        if fraction - reported[0] >= 0.05:
            reported[0] = fraction
            emit(Report.PROGRESS, float(fraction))
        if cancel.is_set():
            raise RearrangementError("cancelled")

    perturbation = planner.parse_perturbation(payload.get("perturb"))
    if payload.get("closed_loop"):
        loop = replace(planner.ClosedLoopSettings(), **payload.get("loop", {}))
        loop.check()   # a RearrangementError: one line, the execution refused
        result = planner.execute_closed_loop(payload["plan"], perturbation=perturbation, seed=payload.get("seed", 0),
                                             loop=loop, progress=progress, cancel=cancel)
        if cancel.is_set():   # a replan stopped by it ended the trial: not a verdict to show
            raise RearrangementError("cancelled")
        return replace(result, corrections=replace(result.corrections, executed=[]))  # the references followed stay here
    return planner.execute_plan(payload["plan"], perturbation=perturbation, seed=payload.get("seed", 0),
                                progress=progress)


def run_compare(payload: dict, emit: Emit, cancel) -> dict:
    """Benchmark ``payload['scene']`` as ``rearrange bench`` does (:func:`planner.experiments.bench.run_bench`),
    with ``payload`` = {scene, base_dir, algorithms, runs, budget, shortcut_budget, seed, workers, out}: the scene
    file goes to ``out/scenes``, the results (with every run's plan) to ``out/results``. Reports each finished
    run's record; returns ``{"cancelled": bool, "records": n}``."""
    from pathlib import Path

    from planner.experiments.bench import run_bench
    scene = scene_from_dict(payload["scene"], base_dir=payload["base_dir"])
    out = Path(payload["out"])
    (out / "scenes").mkdir(parents=True, exist_ok=True)
    planner.save_scene(scene, out / "scenes" / "scene.yaml")
    records = run_bench(out / "scenes", payload["algorithms"], int(payload["runs"]), float(payload["budget"]),
                        out / "results", shortcut_budget=float(payload["shortcut_budget"]), seed=int(payload["seed"]),
                        workers=int(payload["workers"]), progress=False, save_plans=True, cancel=cancel,
                        on_record=lambda record: emit(Report.PROGRESS, record))
    return {"cancelled": bool(cancel.is_set()), "records": len(records)}


TASKS: dict[JobKind, Callable[[dict, Emit, Any], Any]] = {
    JobKind.PLAN: run_plan, JobKind.SHORTCUT: run_shortcut, JobKind.EXECUTE: run_execute,
    JobKind.COMPARE: run_compare}


def job_process_main(link: ParentLink, workers: int = 0, workers_after: float = 0.0) -> None:
    """A job process started before its job: warm up, say :attr:`Report.WARM`, then run each job it is sent.

    The parent sends ``(kind, payload)`` for a job; after the job's final message, ``(STANDBY, workers,
    workers_after)`` to keep the process for the next job (it warms up again, :func:`_standby`, and says WARM);
    None to end it.
    """
    _standby(link, workers, workers_after)
    while True:
        try:
            task = link.recv()
        except EOFError:
            return
        if task is None:
            return
        if task[0] == STANDBY:
            _standby(link, *task[1:])
        else:
            child_main(link, *task)


def _standby(link: ParentLink, workers: int, workers_after: float) -> None:
    """Get ready for a job and say :attr:`Report.WARM`: load the compiled engine and, for a plan raced on ``workers``
    > 1 searches, have that many search workers in the pool (:func:`planner.planning.parallel.prepare_workers`
    starts those missing: none after a raced plan, whose workers are back in the pool) unless the job arrives within
    ``workers_after`` seconds (another kind of job, perhaps: then a race starts its own)."""
    from planner.planning.parallel import pooled_workers, prepare_workers, warm_up, workers_warm

    started = time.perf_counter()
    warm_up()
    missing = workers - pooled_workers() if workers > 1 else 0
    if missing > 0 and not (workers_after > 0 and link.connection.poll(workers_after)):
        prepare_workers(missing)
        workers_warm(timeout=300.0)
    link.send(JobMessage(Report.WARM, time.perf_counter() - started))


def child_main(link: ParentLink, kind: JobKind, payload: dict) -> None:
    """The background process's entry point: run ``kind``'s task, sending :class:`JobMessage` s, a final one last."""

    def emit(report: Report, value: Any) -> None:
        link.send(JobMessage(report, value))

    try:
        result = TASKS[kind](payload, emit, link.cancel)
    except RearrangementError as exc:
        emit(Report.REFUSED, str(exc))
    except BaseException:  # reported to the app, which stays up: anything at all may go wrong in a child
        emit(Report.CRASHED, traceback.format_exc(limit=8))
    else:
        if getattr(result, "tree", None) is not None:  # drawn from the progress reports already; it is large
            result = replace(result, tree=None)
        emit(Report.DONE, result)
