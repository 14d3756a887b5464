"""The ``rearrange`` command line.

Subcommands:

* ``rearrange check SCENE``: validate a scene file and summarise it (robot, joints, objects,
  goal, and whether the start state is valid and, if not, which pair collides).
* ``rearrange plan SCENE [--algorithm NAME] [--budget S] [--seed N] [--out FILE]``: any registered planner;
  plan; exit 0 when solved, 1 when not solved within the budget.
* ``rearrange shortcut PLAN [--budget S] [--seed N] [--out FILE]``: shortcut a plan (Sec. IV).
* ``rearrange replay PLAN``: forward-propagate a plan's actions and compare with its states;
  exit 0 when they agree, 1 when they do not.
* ``rearrange scenes generate --count 35 --objects 1-7 --seed S --out DIR``: a random scene set.
* ``rearrange bench --scenes DIR --algorithms A,B --runs N --budget S --out DIR [--executor local|dask]
  [--scheduler tcp://HOST:PORT]``: the experiment, resumable; ``rearrange report RESULTS --out DIR``.
* ``rearrange workbench [SCENE] [--host H] [--port P]``: the browser workbench (package
  :mod:`workbench`, imported only by this subcommand: the planner core never imports viser).

Exit codes: 0 success, 1 a negative answer (later subcommands: not solved), 2 bad input.
A user's mistake prints one line, ``error: FILE: FIELD: what is wrong``, and no traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import sys
import threading
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from .collision import ContactKind
from .errors import RearrangementError
from .execution import STANDARD_PERTURBATION, ExecutionSettings
from .execution.robustness import perturbation_text
from .experiments.generator import MAX_OBJECTS
from .util import atomic_write_text, code_version
from .planning.registry import DEFAULT_PLANNER, planner_info, planner_names, planners
from .scene import PRESSURES, ObjectGoal, Scene, load_scene

__all__ = ["main"]

EXIT_OK, EXIT_NO, EXIT_BAD_INPUT = 0, 1, 2


def _fmt(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"


def describe_scene(scene: Scene) -> tuple[list[str], str | None]:
    """Return the summary lines of a scene and, if the planner would refuse its start, the reason.

    The start is judged by the very checks :func:`planner.plan` runs
    (:meth:`~planner.planning.problem.PlanningProblem.check_start`): collisions, the hand on the
    push plane, the goal within reach.
    """
    from .errors import InvalidStateError
    from .planning.problem import PlanningProblem  # imported here: building FCL geometry is the slow part

    problem = PlanningProblem(scene)
    world, robot = problem.world, problem.robot
    q0 = np.asarray(scene.robot.start)
    poses = scene.start_poses()
    name = scene.robot.model or str(scene.robot.urdf)
    joints = ", ".join(robot.joint_names)
    lines = [
        f"scene      {scene.source or scene.name} ({scene.name})",
        f"robot      {name}: {robot.nq} joints ({joints}), end effector {scene.robot.end_effector!r}, "
        f"base {_fmt(scene.robot.base)}",
        f"table      {scene.table.size[0]:g} x {scene.table.size[1]:g} m centred at {_fmt(scene.table.position)}, "
        f"top at z = {scene.table.height:g} m; push plane at z = {scene.push_plane_z:g} m",
    ]
    if scene.objects:
        lines.append(f"objects    {len(scene.objects)}: " + ", ".join(f"{o.name} ({o.shape})" for o in scene.objects))
    else:
        lines.append("objects    none")
    lines.append("obstacles  " + (", ".join(f"{o.name} ({o.shape})" for o in scene.obstacles) or "none"))
    if isinstance(scene.goal, ObjectGoal):
        g = scene.goal
        lines.append(f"goal       {g.object!r} within {g.radius:g} m of {_fmt(g.position)}")
    else:
        lines.append(f"goal       arm within {scene.goal.tolerance:g} of {_fmt(scene.goal.configuration)}")
    ee = robot.frame_pose(robot.end_effector, q0)[:3, 3]
    lines.append(f"hand       {scene.robot.end_effector!r} at {_fmt(ee)}, "
                 f"{(ee[2] - scene.push_plane_z) * 1000:+.1f} mm from the push plane")
    violations = world.violations(q0, poses)
    touching = sorted({(c.a, c.b) for c in world.contacts(q0, poses) if c.kind != ContactKind.LINK_TABLE or c.depth > 0})
    if violations:
        tol = world.settings.penetration_tolerance
        lines.append("start      INVALID: " + "; ".join(v.describe(tol) for v in violations))
    try:
        problem.check_start()
    except InvalidStateError as exc:
        if not violations:
            lines.append(f"start      INVALID: {exc}")
        return lines, str(exc)
    lines.append("start      valid" + (f" (touching: {', '.join(f'{a}-{b}' for a, b in touching)})" if touching else ""))
    return lines, None


def _cmd_check(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene)
    lines, problem = describe_scene(scene)
    print("\n".join(lines))
    if problem is not None:
        print(f"error: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


class _ProgressLine:
    """A live one-line progress report on a terminal (stderr); silent when not a terminal."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.width = 0

    def __call__(self, report: object) -> None:
        if not self.enabled:
            return
        text = str(report)  # Progress and ShortcutProgress say themselves in one short line
        sys.stderr.write("\r" + text.ljust(self.width))
        sys.stderr.flush()
        self.width = len(text)

    def done(self) -> None:
        if self.enabled and self.width:
            sys.stderr.write("\r" + " " * self.width + "\r")
            sys.stderr.flush()


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"needs a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"needs a positive whole number, got {text!r}")
    return value


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"needs a number of seconds, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"needs a positive number of seconds, got {text!r}")
    return value


def _default_out(path: Path, suffix: str) -> Path:
    return path.with_name(path.stem + suffix)


def _cmd_plan(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from .api import plan, save_plan

    scene = load_scene(args.scene)
    settings = planner_info(args.algorithm).default_settings()  # the planner's own, then the flags'
    if args.goal_margin is not None:
        settings = replace(settings, goal_margin=args.goal_margin)
    if args.edge_margin is not None:
        settings = replace(settings, physics=replace(settings.physics, edge_margin=args.edge_margin))
    for name in ("goal_bias", "target_bias", "object_pushes"):
        if getattr(args, name) is not None:
            settings = replace(settings, **{name: getattr(args, name)})
    if args.set:
        from .planning.problem import settings_with

        settings = settings_with(settings, args.set)
    from .execution import parse_perturbation

    perturbation = parse_perturbation(args.perturb)
    if args.robustness < 0:
        raise RearrangementError(f"--robustness: needs a whole number >= 0, got {args.robustness}")
    if args.candidates < 1:
        raise RearrangementError(f"--candidates: needs a whole number >= 1, got {args.candidates}")
    if args.candidates > 1 and args.robustness < 1:
        raise RearrangementError("--candidates: choosing the most robust plan needs --robustness N (replays per candidate)")
    results = []
    for c in range(args.candidates):
        line = _ProgressLine(sys.stderr.isatty())
        try:
            results.append(plan(scene, args.algorithm, time_budget=args.budget, seed=args.seed + c, settings=settings,
                                progress=line, workers=args.workers))
        finally:
            line.done()
        if args.candidates > 1:
            r = results[-1]
            print(f"candidate {c + 1} (seed {args.seed + c}): "
                  + (f"solved in {r.plan_time:.1f} s" if r.success else f"not solved ({r.why()})"), flush=True)
    result = results[0]
    if args.robustness and any(r.success for r in results):
        from .execution.robustness import choose_robust_plan

        result = choose_robust_plan(results, args.robustness, perturbation=perturbation, seed=args.seed,
                                    pressures=_pressures(args))
    out = args.out or _default_out(args.scene, ".plan.json")
    save_plan(result, out)
    stats = result.stats
    if result.success:
        print(f"solved in {result.plan_time:.1f} s: {len(result.states)} states, {len(result.actions)} actions, "
              f"{stats.iterations} iterations, {stats.tree_size} nodes; hand path {stats.path_length_hand:.2f} m, "
              f"objects moved {stats.object_displacement:.2f} m")
    else:
        print(f"not solved ({result.detail or result.reason}) after {result.plan_time:.1f} s: {stats.iterations} iterations, "
              f"{stats.tree_size} nodes")
    if stats.sample_failures:
        print(f"note: {stats.sample_failures} random samples found no valid state in "
              f"{result.scene.name}'s free space (crowded?); the search used them anyway")
    if stats.robustness is not None:
        rb = stats.robustness
        chosen = (f" (candidate with seed {result.seed}, the most robust of {stats.planner.get('candidates_solved')} solved)"
                  if args.candidates > 1 else "")
        print(f"robustness: {rb.successes} of {rb.samples} perturbed replays reached the goal, {rb.estimate:.0%} "
              f"[95% {rb.low:.0%}, {rb.high:.0%}] under {rb.perturbation}{chosen}")
    print(f"plan written to {out}")
    return EXIT_OK if result.success else EXIT_NO


_OWN_PRESSURE = ("robustness replays keep each object's own support pressure (default: each replay draws every "
                 "object's from uniform, rim and corners, the model uncertainty that best predicted MuJoCo)")


def _pressures(args: argparse.Namespace) -> tuple[str, ...]:
    """The support pressure models robustness replays draw from: none (each object's own) with ``--own-pressure``."""
    return () if args.own_pressure else PRESSURES


def _cmd_robustness(args: argparse.Namespace) -> int:
    from .api import load_plan
    from .execution import parse_perturbation
    from .execution.robustness import estimate_robustness

    perturbation = parse_perturbation(args.perturb)
    stored = load_plan(args.plan)
    rb = estimate_robustness(stored, args.samples, perturbation=perturbation, seed=args.seed,
                             pressures=_pressures(args))
    print(f"{rb.successes} of {rb.samples} perturbed replays reached the goal: estimated success {rb.estimate:.0%} "
          f"[95% {rb.low:.0%}, {rb.high:.0%}] under {rb.perturbation}, seed {args.seed}")
    return EXIT_OK


def _cmd_shortcut(args: argparse.Namespace) -> int:
    from .api import load_plan, save_plan, shortcut

    original = load_plan(args.plan)
    if not original.success:
        print(f"error: {args.plan}: success: the plan does not reach its goal; there is nothing to shortcut", file=sys.stderr)
        return EXIT_BAD_INPUT
    line = _ProgressLine(sys.stderr.isatty())
    try:
        result = shortcut(original.scene, original, time_budget=args.budget, max_attempts=args.max_attempts,
                          seed=args.seed, progress=line)
    finally:
        line.done()
    out = args.out or _default_out(args.plan, ".short.json")
    save_plan(result, out)
    s, short = result.stats, result.stats.shortcut
    if short is None:  # a plan too short to shortcut comes back as it was
        print(f"the plan has {len(result.states)} states: nothing to shortcut")
    else:
        before, after = short.path_length_joint_before, s.path_length_joint
        change = (after - before) / before * 100 if before else 0.0
        print(f"manipulator path {before:.2f} -> {after:.2f} rad ({change:+.0f}%), hand {short.path_length_hand_before:.2f} -> "
              f"{s.path_length_hand:.2f} m, objects moved {short.object_displacement_before:.2f} -> "
              f"{s.object_displacement:.2f} m; {short.accepted} of {short.attempts} shortcuts kept")
    print(f"plan written to {out}")
    return EXIT_OK


def _cmd_replay(args: argparse.Namespace) -> int:
    from .api import check_replay, load_plan

    stored = load_plan(args.plan)
    if stored.unavailable:
        print(stored.unavailable)
        return EXIT_NO
    check = check_replay(stored, args.tolerance)   # under the settings it was made with
    print(f"replayed {check.replayed} of {check.recorded} states; largest difference {check.difference:.3g} "
          f"(tolerance {args.tolerance:g}); goal {'reached' if check.reached else 'not reached'}")
    if check.settings != stored.settings and check.confirmed:
        print(f"(its settings fit two releases: confirmed with quasistatic_solve={check.settings.physics.quasistatic_solve})")
    if not check.confirmed and stored.written_by and stored.written_by != code_version():
        print(f"(written by {stored.written_by}; this is {code_version()})")
    print("plan confirmed" if check.confirmed else "plan NOT confirmed by the physics")
    return EXIT_OK if check.confirmed else EXIT_NO


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``rearrange`` command."""
    parser = argparse.ArgumentParser(
        prog="rearrange",
        description="Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    check = sub.add_parser("check", help="validate a scene file and summarise it",
                           description="Validate a scene file and print a short summary. "
                                       "Exit 0 when the scene and its start state are valid, 2 otherwise.")
    check.add_argument("scene", type=Path, metavar="SCENE", help="a scene file (YAML, rearrangement-scene/1)")
    check.set_defaults(run=_cmd_check)

    p = sub.add_parser("plan", help="plan a rearrangement for a scene",
                       description=f"Plan with {DEFAULT_PLANNER} (the default), pc_rrt (the paper's planner) or another "
                                   "registered planner. Exit 0 when solved, "
                                   "1 when not solved within the budget, 2 on bad input.")
    p.add_argument("scene", type=Path, metavar="SCENE")
    p.add_argument("--algorithm", choices=list(planner_names()), default=DEFAULT_PLANNER,
                   help=f"the planner (default {DEFAULT_PLANNER}; pc_rrt: the paper's, as published)")
    p.add_argument("--time-budget", "--budget", dest="budget", type=_positive, default=60.0, metavar="SECONDS",
                   help="time budget, planner.plan's time_budget (default 60)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--goal-margin", type=float, default=None, metavar="METRES",
                   help="plan until the goal object is this far inside the goal region (default: 30%% of its "
                        "radius, 3 cm for the usual 10 cm; 0: the paper's); success is still judged at the full radius")
    p.add_argument("--edge-margin", type=float, default=None, metavar="METRES",
                   help="how far inside the table's edge every object's centre of mass must stay (default 0.025: "
                        "nearer, objects tipped over it in MuJoCo; 0: anywhere over the table, the paper's)")
    p.add_argument("--set", default="", metavar="FIELD=VALUE,...",
                   help="change any planner setting, dotted for nested ones (e.g. physics.tipping=true: refuse "
                        "pushes that would tip an object over, for plans meant for MuJoCo or a robot)")
    p.add_argument("--goal-bias", type=float, default=None, metavar="P",
                   help="share of samples with the goal object in the goal region (default: the planner's)")
    p.add_argument("--target-bias", type=float, default=None, metavar="P",
                   help="share of samples with the hand near the goal object or an object on its route "
                        "(default: the planner's)")
    p.add_argument("--object-pushes", type=float, default=None, metavar="P",
                   help="share of extensions that push an object from behind (default: the planner's)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, metavar="N",
                   help="independent searches raced on N cores, the first to solve wins (default: the number "
                        "of cores; 1: the plain search)")
    p.add_argument("--robustness", type=int, default=0, metavar="N",
                   help="estimate the plan's chance of success under --perturb from N replays in the planner's "
                        "physics (in its statistics; default 0: none)")
    p.add_argument("--candidates", type=int, default=1, metavar="C",
                   help="plan C times (seeds SEED..SEED+C-1) and keep the most robust solution, choosing with "
                        "about N replays per candidate (needs --robustness N; default 1)")
    p.add_argument("--perturb", default=perturbation_text(STANDARD_PERTURBATION), metavar="friction=F,mass=M,pose=P",
                   help="the perturbation the robustness is estimated under (default %(default)s)")
    p.add_argument("--own-pressure", action="store_true", help=_OWN_PRESSURE)
    p.add_argument("--out", type=Path, default=None, metavar="FILE", help="plan file (default: SCENE.plan.json)")
    p.set_defaults(run=_cmd_plan)

    rb = sub.add_parser("robustness", help="estimate a plan's chance of success under perturbation",
                        description="Follow the plan's joint trajectory N times in the planner's own physics, each "
                                    "from a perturbed world (friction and mass scaled, start poses moved: MuJoCo "
                                    "trial i's draw for the same --perturb and --seed; each object's support pressure "
                                    "drawn from uniform, rim and corners), and count how often the goal "
                                    "object ends in the goal region. Exit 0; 2 on bad input.")
    rb.add_argument("plan", type=Path, metavar="PLAN")
    rb.add_argument("--samples", type=int, default=20, help="replays (default 20)")
    rb.add_argument("--perturb", default=perturbation_text(STANDARD_PERTURBATION), metavar="friction=F,mass=M,pose=P",
                    help="per replay: friction and mass scaled by 1 +- U(F), U(M); start positions moved by +- U(P) m "
                         "(default %(default)s)")
    rb.add_argument("--seed", type=int, default=0)
    rb.add_argument("--own-pressure", action="store_true", help=_OWN_PRESSURE)
    rb.set_defaults(run=_cmd_robustness)

    s = sub.add_parser("shortcut", help="shortcut a plan (the paper's Sec. IV)")
    s.add_argument("plan", type=Path, metavar="PLAN")
    s.add_argument("--time-budget", "--budget", dest="budget", type=_positive, default=15.0, metavar="SECONDS",
                   help="time budget, planner.shortcut's time_budget (default 15)")
    s.add_argument("--max-attempts", type=_count, default=None, metavar="N",
                   help="stop after N shortcut attempts (with a seed, the same shortcut on any machine)")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--out", type=Path, default=None, metavar="FILE", help="output plan (default: PLAN.short.json)")
    s.set_defaults(run=_cmd_shortcut)

    r = sub.add_parser("replay", help="check a plan against the physics",
                       description="Forward-propagate a plan's actions and compare with its stored states. "
                                   "Exit 0 when they agree (and a solved plan still reaches its goal), 1 otherwise.")
    r.add_argument("plan", type=Path, metavar="PLAN")
    r.add_argument("--tolerance", type=float, default=1e-9, help="largest allowed difference (default 1e-9)")
    r.set_defaults(run=_cmd_replay)

    g = sub.add_parser("scenes", help="scene sets: rearrange scenes generate ...")
    gsub = g.add_subparsers(dest="scenes_command", metavar="ACTION", required=True)
    gen = gsub.add_parser("generate", help="write a random scene set like the paper's 35 scenes",
                          description="Random scenes: the table, the same goal object at a random start pose, the "
                                      "goal region at the same place (radius 0.1 m), and N movable objects in all "
                                      f"(the goal object included, up to {MAX_OBJECTS}), every scene valid.")
    gen.add_argument("--count", type=int, default=35, help="number of scenes (default 35)")
    gen.add_argument("--objects", default="1-7", metavar="N|LO-HI",
                     help="movable objects per scene, the goal object included; counts cycle through the range "
                          f"(default 1-7: five scenes of each for 35; at most {MAX_OBJECTS})")
    gen.add_argument("--seed", type=int, default=0)
    gen.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder for the scene files (created)")
    gen.set_defaults(run=_cmd_scenes_generate)

    b = sub.add_parser("bench", help="run the experiment: every scene x planner x run, resumable",
                       description="Run every (scene, planner, run) trial; each finished trial is appended to "
                                   "OUT/trials.jsonl at once, so an interrupted run resumes where it stopped.")
    b.add_argument("--scenes", type=Path, required=True, metavar="DIR", help="folder of scene files")
    paper = ",".join(p.name for p in planners() if p.in_paper)
    b.add_argument("--algorithms", default=None, metavar="A,B,...",
                   help=f"planners, comma-separated (of {', '.join(planner_names())}; default the paper's: {paper}, "
                        "or none when --variant is given)")
    b.add_argument("--variant", action="append", default=[], metavar="NAME=PLANNER:FIELD=VALUE,...",
                   help="also run a registered planner with some of its settings changed, reported as NAME "
                        "(an ablation; repeatable), e.g. no_pushes=push_rrt:object_pushes=0")
    b.add_argument("--runs", type=int, default=20, help="runs per scene and planner (default 20)")
    b.add_argument("--time-budget", "--budget", dest="budget", type=_positive, default=300.0, metavar="SECONDS",
                   help="time budget per trial (default 300)")
    b.add_argument("--shortcut", type=float, default=5.0, metavar="SECONDS",
                   help="shortcut each solution for this long (default 5; 0: no shortcutting)")
    b.add_argument("--seed", type=int, default=0, help="base seed; trial seeds derive from it (default 0)")
    b.add_argument("--out", type=Path, required=True, metavar="DIR", help="results folder")
    b.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local: processes on this machine's cores (default); dask: an existing Dask cluster")
    b.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="the Dask scheduler (with --executor dask)")
    b.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    b.set_defaults(run=_cmd_bench, default_algorithms=paper)

    rep = sub.add_parser("report", help="figures and a Markdown summary from benchmark results")
    rep.add_argument("results", type=Path, metavar="RESULTS", help="a results folder written by rearrange bench")
    rep.add_argument("--out", type=Path, required=True, metavar="DIR")
    rep.set_defaults(run=_cmd_report)

    x = sub.add_parser("execute", help="execute a plan open-loop in MuJoCo and say whether it still works",
                       description="Follow the plan's joint trajectory open-loop in MuJoCo (full dynamics), slowly, "
                                   "N times with optional perturbations. Exit 0 when every trial reached the goal, "
                                   "1 otherwise, 2 on bad input.")
    x.add_argument("plan", type=Path, metavar="PLAN")
    x.add_argument("--engine", choices=["mujoco"], default="mujoco")
    x.add_argument("--trials", type=int, default=1)
    x.add_argument("--perturb", default=None, metavar="friction=F,mass=M,pose=P",
                   help="per trial: friction and mass scaled by 1 +- U(F), U(M); start positions moved by +- U(P) m")
    x.add_argument("--seed", type=int, default=0)
    servos = ExecutionSettings()
    x.add_argument("--slowdown", type=float, default=servos.slowdown,
                   help="play the plan this many times slower (default %(default)g)")
    x.add_argument("--velocity-blend", type=float, default=servos.velocity_blend, metavar="SECONDS",
                   help="pass the servos' fed-forward joint velocity from one plan step's to the next over this "
                        "much simulated time instead of jumping at every step (default %(default)g; 0: jump; 0.1 "
                        "is one step at --slowdown 2; a jump kicks objects a link touches)")
    x.add_argument("--out", type=Path, default=None, metavar="FILE", help="a JSON report")
    x.add_argument("--closed-loop", action="store_true",
                   help="watch the objects every --period s of plan time; when one drifts past --threshold, "
                        "re-propagate the remaining actions (repair) or replan from what MuJoCo shows")
    from .execution import ClosedLoopSettings
    from .physics import Engine, TippingModel
    from .planning.problem import SampleValidity

    loop = ClosedLoopSettings()   # the defaults, named once
    x.add_argument("--threshold", type=float, default=loop.threshold, metavar="M",
                   help=f"closed loop: object drift that triggers a correction (default {loop.threshold:g} m)")
    x.add_argument("--period", type=float, default=loop.period, metavar="SECONDS",
                   help=f"closed loop: plan time between two looks (default {loop.period:g} s)")
    x.add_argument("--max-replans", type=int, default=loop.max_replans,
                   help=f"closed loop: new plans per trial at most (default {loop.max_replans})")
    x.add_argument("--planning-budget", type=float, default=loop.planning_budget, metavar="SECONDS",
                   help=f"closed loop: seconds of repairs and replans per trial in all (default {loop.planning_budget:g})")
    x.add_argument("--replan-budget", type=float, default=loop.replan_budget, metavar="SECONDS",
                   help=f"closed loop: time cap of one replan (default {loop.replan_budget:g} s; each also stops at "
                        f"--replan-iterations)")
    x.add_argument("--replan-iterations", type=int, default=loop.replan_iterations, metavar="N",
                   help=f"closed loop: iteration budget of one replan (default {loop.replan_iterations}: the same seed, "
                        "the same replan)")
    x.add_argument("--correction-engine", choices=[e.value for e in Engine], default=loop.correction_engine.value,
                   help=f"closed loop: the physics engine of repairs and replans (default {loop.correction_engine.value}: "
                        "the compiled engine, also for a plan made on the reference; reference: the plan's own physics)")
    x.add_argument("--replan-sampling", choices=[v.value for v in SampleValidity], default=None,
                   help="closed loop: what a replan's random states must satisfy (state: the whole state, the arm and "
                        "the objects; arm: the arm only; default: the replanner's own)")
    x.add_argument("--tilt-threshold", type=float, default=loop.tilt_threshold, metavar="RAD",
                   help=f"closed loop: an object tilted this far makes the arm back off (default {loop.tilt_threshold:g} rad)")
    x.add_argument("--max-retreats", type=int, default=loop.max_retreats,
                   help=f"closed loop: retreats per trial at most (default {loop.max_retreats})")
    x.add_argument("--no-tipping", action="store_true",
                   help="closed loop: repairs and replans ignore tipping (by default they refuse pushes that would tip)")
    x.add_argument("--tipping-safety", type=float, default=loop.tipping_safety, metavar="F",
                   help=f"closed loop: repairs and replans refuse a push already at 1/F of the tipping condition "
                        f"(default {loop.tipping_safety:g}; 1: the condition itself)")
    x.add_argument("--tipping-model", choices=[m.value for m in TippingModel], default=loop.tipping_model.value,
                   help=f"closed loop: what the tipping check of repairs and replans judges (default "
                        f"{loop.tipping_model.value}; links: pushes by links, pivoting on the whole projection; support: "
                        "pushes by links and objects, pivoting on the support on the table)")
    x.add_argument("--tilt-safety", type=float, default=loop.tilt_safety, metavar="F",
                   help=f"closed loop: once an object has tilted, replans push it only at 1/F of its tipping condition "
                        f"(default {loop.tilt_safety:g}; 1: no such lesson)")
    x.set_defaults(run=_cmd_execute)

    w = sub.add_parser("workbench", help="the browser workbench: edit scenes, plan, scrub and shortcut plans",
                       description="Start the workbench (a viser server) and print its address. Open the address "
                                   "in a browser. With no SCENE it opens the shipped high_clutter scene.")
    w.add_argument("scene", type=Path, nargs="?", default=None, metavar="SCENE")
    w.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 exposes it)")
    w.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    w.add_argument("--scenes", type=Path, default=None, metavar="DIR",
                   help="the folder the workbench lists, loads and saves scenes in (default: the shipped scenes/)")
    w.add_argument("--plans", type=Path, default=None, metavar="DIR",
                   help="the folder it saves and opens plans in (default: plans/ beside the scenes folder)")
    w.add_argument("--open", action="store_true", help="also open the address in the default browser")
    w.set_defaults(run=_cmd_workbench)
    return parser


def _cmd_scenes_generate(args: argparse.Namespace) -> int:
    from .experiments.generator import generate_scenes, parse_range, write_scenes

    objects = parse_range(args.objects)
    scenes = generate_scenes(args.count, objects, args.seed)
    paths = write_scenes(scenes, args.out)
    print(f"wrote {len(paths)} scenes ({objects[0]}-{objects[1]} objects, seed {args.seed}) to {args.out}")
    return EXIT_OK


def _cmd_bench(args: argparse.Namespace) -> int:
    from .experiments.bench import load_trials, parse_variant, run_bench, summary_lines

    variants = [parse_variant(v) for v in args.variant]
    # with variants only, --algorithms left at its default runs none of the paper's planners
    algorithms = [] if variants and args.algorithms is None else (args.algorithms or args.default_algorithms).split(",")
    records = run_bench(args.scenes, algorithms, args.runs, args.budget, args.out, shortcut_budget=args.shortcut,
                        seed=args.seed, executor=args.executor, scheduler=args.scheduler, workers=args.workers,
                        variants=variants)
    everything, bad = load_trials(args.out)
    print(f"{len(records)} trials run now; {len(everything)} in {args.out / 'trials.jsonl'}"
          + (f" ({bad} unreadable lines skipped)" if bad else ""))
    for line in summary_lines(everything):
        print(line)
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from .experiments.report import make_report

    path = make_report(args.results, args.out)
    print(f"wrote {path}")
    return EXIT_OK


def _cmd_execute(args: argparse.Namespace) -> int:
    import json

    from .execution import ClosedLoopSettings
    from .physics import Engine, TippingModel
    from .execution import parse_perturbation, require_mujoco, run_trials
    from .planning.plan_file import load_plan
    from .planning.problem import SampleValidity

    perturbation = parse_perturbation(args.perturb)
    if not args.slowdown > 0:
        raise RearrangementError(f"--slowdown: needs a positive number, got {args.slowdown}")
    if not (math.isfinite(args.velocity_blend) and args.velocity_blend >= 0):
        raise RearrangementError(f"--velocity-blend: needs a number >= 0 (seconds), got {args.velocity_blend}")
    loop = None
    if args.closed_loop:
        loop = ClosedLoopSettings(threshold=args.threshold, period=args.period, max_replans=args.max_replans,
                                  planning_budget=args.planning_budget, replan_budget=args.replan_budget,
                                  tilt_threshold=args.tilt_threshold, max_retreats=args.max_retreats,
                                  replan_iterations=args.replan_iterations,
                                  tipping=not args.no_tipping, tipping_safety=args.tipping_safety,
                                  tipping_model=TippingModel(args.tipping_model),
                                  tilt_safety=args.tilt_safety,
                                  correction_engine=Engine(args.correction_engine),
                                  replan_sampling=None if args.replan_sampling is None
                                  else SampleValidity(args.replan_sampling))
        loop.check()
    if args.out is not None and not args.out.resolve().parent.is_dir():
        raise RearrangementError(f"--out {args.out}: folder does not exist")
    require_mujoco()
    plan = load_plan(args.plan)
    if not plan.success:
        raise RearrangementError(f"{args.plan}: the plan does not reach its goal (success: false); nothing to execute")

    def show(i: int, t) -> None:
        worst = max(t.object_errors.items(), key=lambda kv: kv[1][0])
        line = (f"trial {i + 1}: {'reached the goal' if t.success else 'MISSED the goal'}"
                f"{'' if t.success else f' by {t.goal_distance * 100:.1f} cm'}; largest object error {worst[1][0] * 100:.1f} cm "
                f"({worst[0]}); arm tracking error median {t.median_tracking_error:.4f} rad, "
                f"max {t.max_tracking_error:.4f} rad")
        c = t.corrections
        if c is not None:
            line += (f"; {c.repairs} repairs, {c.replans} replans, {c.retreats} retreats, {c.planning_time:.1f} s planning"
                     + (f"; gave up: {t.failure_detail}" if t.failure_detail else ""))
        print(line, flush=True)

    trials = run_trials(plan, args.trials, perturbation=perturbation, seed=args.seed,
                        settings=ExecutionSettings(slowdown=args.slowdown, velocity_blend=args.velocity_blend), loop=loop, progress=show)
    ok = sum(t.success for t in trials)
    print(f"{ok} of {len(trials)} trials reached the goal {'closed' if loop else 'open'}-loop in MuJoCo")
    if args.out is not None:
        report = {"plan": str(args.plan), "engine": args.engine, "perturbation": vars(perturbation), "seed": args.seed,
                  "slowdown": args.slowdown, "velocity_blend": args.velocity_blend, "successes": ok, "trials": [t.to_dict() for t in trials]}
        if loop is not None:
            report["closed_loop"] = loop.to_dict()
        folder = args.out.resolve().parent
        if not folder.is_dir():
            raise RearrangementError(f"--out {args.out}: folder does not exist")
        try:
            atomic_write_text(args.out, json.dumps(report, indent=1))
        except OSError as exc:
            raise RearrangementError(f"--out {args.out}: cannot write the file ({exc.strerror or type(exc).__name__})") from None
    return EXIT_OK if ok == len(trials) else EXIT_NO


def _cmd_workbench(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        raise RearrangementError(f"--port: needs a port number 1-65535, got {args.port}")
    if args.scene is not None:
        load_scene(args.scene)  # a bad scene file: one line, exit 2, before any server starts
    try:
        from workbench.app import serve
    except ImportError as exc:
        raise RearrangementError(f"the workbench needs viser ({exc.name} is missing): "
                                 "pip install 'whole-arm-rearrangement[workbench]'") from None
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"warning: listening on {args.host}: anyone who can reach port {args.port} can edit scenes "
              f"and start plans on this machine", file=sys.stderr)

    def ready(app, url: str) -> None:
        print(f"workbench ready at {url}  (scene: {app.editor.name}; Ctrl-C to stop)", flush=True)
        if args.open:
            import webbrowser

            webbrowser.open(url)

    try:
        serve(args.scene, host=args.host, port=args.port, scenes=args.scenes, plans=args.plans, ready=ready)
    except OSError as exc:
        raise RearrangementError(f"--port {args.port}: cannot listen on {args.host}:{args.port} ({exc.strerror or exc})") from None
    return EXIT_OK


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """Treat SIGTERM (what service managers and containers send) and SIGINT as Ctrl-C while a command runs.

    Every command then ends the processes it started (a benchmark's workers, the workbench's
    planner) through the same ``finally`` blocks as for Ctrl-C, and exits with 130.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    # SIGINT too: a parent that ignores Ctrl-C (SIG_IGN is inherited across exec, and Python then keeps
    # it) would otherwise leave a command that cannot be stopped with it.
    handled = (signal.SIGTERM, signal.SIGINT)
    previous = {sig: signal.signal(sig, interrupt) for sig in handled}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with _sigterm_as_interrupt():
            return int(args.run(args))
    except RearrangementError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
