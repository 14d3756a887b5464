"""``rearrange check``, ``plan``, ``robustness``, ``shortcut`` and ``replay``: one scene or plan at a time."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import RearrangementError
from ..execution import STANDARD_PERTURBATION
from ..execution.robustness import perturbation_text
from ..planning.registry import DEFAULT_PLANNER, planner_info, planner_names
from ..planning.settings import DEFAULT_SHORTCUT_BUDGET, DEFAULT_TIME_BUDGET, WORKERS_VARIABLE
from ..scene import load_scene
from ..util import code_version
from .common import (
    EXIT_BAD_INPUT,
    EXIT_NO,
    EXIT_OK,
    OWN_PRESSURE,
    ProgressLine,
    count,
    default_out,
    describe_scene,
    positive_seconds,
    pressures_of,
)

__all__ = ["add_commands"]


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Add this module's subcommands to the ``rearrange`` parser's ``sub``."""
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
    p.add_argument("--time-budget", "--budget", dest="budget", type=positive_seconds, default=DEFAULT_TIME_BUDGET,
                   metavar="SECONDS", help="time budget, planner.plan's time_budget (default %(default)g)")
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
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="independent searches raced on N cores, the first to solve wins (default: "
                        f"planner.plan's, one per core, or ${WORKERS_VARIABLE}; 1: the plain search)")
    p.add_argument("--robustness", type=int, default=0, metavar="N",
                   help="estimate the plan's chance of success under --perturb from N replays in the planner's "
                        "physics (in its statistics; default 0: none)")
    p.add_argument("--candidates", type=int, default=1, metavar="C",
                   help="plan C times (seeds SEED..SEED+C-1) and keep the most robust solution, choosing with "
                        "about N replays per candidate (needs --robustness N; default 1)")
    p.add_argument("--perturb", default=perturbation_text(STANDARD_PERTURBATION), metavar="friction=F,mass=M,pose=P",
                   help="the perturbation the robustness is estimated under (default %(default)s)")
    p.add_argument("--own-pressure", action="store_true", help=OWN_PRESSURE)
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
    rb.add_argument("--own-pressure", action="store_true", help=OWN_PRESSURE)
    rb.set_defaults(run=_cmd_robustness)



    s = sub.add_parser("shortcut", help="shortcut a plan (the paper's Sec. IV)")
    s.add_argument("plan", type=Path, metavar="PLAN")
    s.add_argument("--time-budget", "--budget", dest="budget", type=positive_seconds, default=DEFAULT_SHORTCUT_BUDGET,
                   metavar="SECONDS", help="time budget, planner.shortcut's time_budget (default %(default)g)")
    s.add_argument("--max-attempts", type=count, default=None, metavar="N",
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


def _cmd_check(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene)
    lines, problem = describe_scene(scene)
    print("\n".join(lines))
    if problem is not None:
        print(f"error: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


def _cmd_plan(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from ..api import plan, save_plan

    scene = load_scene(args.scene)
    settings = planner_info(args.algorithm).default_settings()  # the planner's own, then the flags'
    if args.goal_margin is not None:
        settings = replace(settings, goal_margin=args.goal_margin)
    if args.edge_margin is not None:
        settings = replace(settings, physics=replace(settings.physics, edge_margin=args.edge_margin))
    if args.set:
        from ..planning.settings import settings_with

        settings = settings_with(settings, args.set)
    from ..execution import parse_perturbation

    perturbation = parse_perturbation(args.perturb)
    if args.robustness < 0:
        raise RearrangementError(f"--robustness: needs a whole number >= 0, got {args.robustness}")
    if args.candidates < 1:
        raise RearrangementError(f"--candidates: needs a whole number >= 1, got {args.candidates}")
    if args.candidates > 1 and args.robustness < 1:
        raise RearrangementError("--candidates: choosing the most robust plan needs --robustness N (replays per candidate)")
    results = []
    for c in range(args.candidates):
        line = ProgressLine(sys.stderr.isatty())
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
        from ..execution.robustness import choose_robust_plan

        result = choose_robust_plan(results, args.robustness, perturbation=perturbation, seed=args.seed,
                                    pressures=pressures_of(args))
    out = args.out or default_out(args.scene, ".plan.json")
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


def _cmd_robustness(args: argparse.Namespace) -> int:
    from ..api import load_plan
    from ..execution import parse_perturbation
    from ..execution.robustness import estimate_robustness

    perturbation = parse_perturbation(args.perturb)
    stored = load_plan(args.plan)
    rb = estimate_robustness(stored, args.samples, perturbation=perturbation, seed=args.seed,
                             pressures=pressures_of(args))
    print(f"{rb.successes} of {rb.samples} perturbed replays reached the goal: estimated success {rb.estimate:.0%} "
          f"[95% {rb.low:.0%}, {rb.high:.0%}] under {rb.perturbation}, seed {args.seed}")
    return EXIT_OK


def _cmd_shortcut(args: argparse.Namespace) -> int:
    from ..api import load_plan, save_plan, shortcut
    from ..planning.replay import require_plan

    original = load_plan(args.plan)
    require_plan(original)  # a recorded MuJoCo run: one line, whether or not it reached the goal
    if not original.success:
        print(f"error: {args.plan}: success: the plan does not reach its goal; there is nothing to shortcut", file=sys.stderr)
        return EXIT_BAD_INPUT
    line = ProgressLine(sys.stderr.isatty())
    try:
        result = shortcut(original.scene, original, time_budget=args.budget, max_attempts=args.max_attempts,
                          seed=args.seed, progress=line)
    finally:
        line.done()
    out = args.out or default_out(args.plan, ".short.json")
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
    from ..api import check_replay, load_plan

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
