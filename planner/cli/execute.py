"""``rearrange execute``: a plan in MuJoCo, open- or closed-loop."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import RearrangementError
from ..execution import ClosedLoopSettings, ExecutionSettings, Simulator
from ..physics import Engine, TippingCheck, TippingModel
from ..planning.settings import SampleValidity
from ..util import atomic_write_text
from .common import EXIT_NO, EXIT_OK

__all__ = ["add_commands"]


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Add this module's subcommands to the ``rearrange`` parser's ``sub``."""
    x = sub.add_parser("execute", help="execute a plan open-loop in MuJoCo and say whether it still works",
                       description="Follow the plan's joint trajectory open-loop in MuJoCo (full dynamics), slowly, "
                                   "N times with optional perturbations. Exit 0 when every trial reached the goal, "
                                   "1 otherwise, 2 on bad input.")
    x.add_argument("plan", type=Path, metavar="PLAN")
    x.add_argument("--engine", choices=[e.value for e in Simulator], default=Simulator.MUJOCO.value,
                   help="the simulator: MuJoCo, or Drake's point or hydroelastic contact (open-loop; the extra 'drake')")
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
    x.add_argument("--tipping-safety", type=float, default=TippingCheck().safety, metavar="F",
                   help=f"closed loop: repairs and replans refuse a push already at 1/F of the tipping condition "
                        f"(default {TippingCheck().safety:g}; 1: the condition itself)")
    x.add_argument("--tipping-model", choices=[m.value for m in TippingModel], default=TippingCheck().model.value,
                   help=f"closed loop: what the tipping check of repairs and replans judges (default "
                        f"{TippingCheck().model.value}; links: pushes by links, pivoting on the whole projection; support: "
                        "pushes by links and objects, pivoting on the support on the table)")
    x.add_argument("--tilt-safety", type=float, default=loop.tilt_safety, metavar="F",
                   help=f"closed loop: once an object has tilted, replans push it only at 1/F of its tipping condition "
                        f"(default {loop.tilt_safety:g}; 1: no such lesson)")
    x.set_defaults(run=_cmd_execute)


def _cmd_execute(args: argparse.Namespace) -> int:
    import json

    from ..execution import parse_perturbation, require_mujoco, run_trials
    from ..planning.plan_file import load_plan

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
                                  tipping=None if args.no_tipping else TippingCheck(args.tipping_safety,
                                                                                    TippingModel(args.tipping_model)),
                                  tilt_safety=args.tilt_safety,
                                  correction_engine=Engine(args.correction_engine),
                                  replan_sampling=None if args.replan_sampling is None
                                  else SampleValidity(args.replan_sampling))
        loop.check()
        if args.engine != Simulator.MUJOCO:
            raise RearrangementError(f"--engine {args.engine}: the closed loop runs in MuJoCo only (--engine mujoco)")
    if args.out is not None and not args.out.resolve().parent.is_dir():
        raise RearrangementError(f"--out {args.out}: folder does not exist")
    if args.engine == Simulator.MUJOCO:
        require_mujoco()
    else:
        from ..execution.drake_sim import require_drake

        require_drake()
    plan = load_plan(args.plan)
    if not plan.success:
        raise RearrangementError(f"{args.plan}: the plan does not reach its goal (success: false); nothing to execute")

    def show(i: int, t) -> None:
        worst = max(t.object_errors.items(), key=lambda kv: kv[1][0])
        line = (f"trial {i + 1}: {'reached the goal' if t.success else 'MISSED the goal'}"
                f"{'' if t.success else f' by {t.goal_distance * 100:.1f} cm'}; largest object error {worst[1][0] * 100:.1f} cm "
                f"({worst[0]}, from where the plan put it); arm tracking error median {t.median_tracking_error:.4f} rad, "
                f"max {t.max_tracking_error:.4f} rad")
        c = t.corrections
        if c is not None:
            line += (f"; {c.repairs} repairs, {c.replans} replans, {c.retreats} retreats, {c.planning_time:.1f} s planning"
                     + (f"; gave up: {t.failure_detail}" if t.failure_detail else ""))
        print(line, flush=True)

    trials = run_trials(plan, args.trials, perturbation=perturbation, seed=args.seed,
                        settings=ExecutionSettings(slowdown=args.slowdown, velocity_blend=args.velocity_blend,
                                                   simulator=Simulator(args.engine)), loop=loop, progress=show)
    ok = sum(t.success for t in trials)
    where = "MuJoCo" if args.engine == Simulator.MUJOCO else f"Drake ({args.engine.split('_')[1]} contact)"
    print(f"{ok} of {len(trials)} trials reached the goal {'closed' if loop else 'open'}-loop in {where}")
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
