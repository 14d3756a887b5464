"""``rearrange scenes generate``, ``bench`` and ``report``: the experiment."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..experiments.generator import MAX_OBJECTS
from ..planning.registry import planner_names, planners
from .common import EXIT_OK, positive_seconds

__all__ = ["add_commands"]


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Add this module's subcommands to the ``rearrange`` parser's ``sub``."""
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
    gen.add_argument("--robot", default="wam7", metavar="NAME",
                     help="a shipped robot whose robot.yaml gives a workspace: the table and goal it reaches "
                          "(default wam7, the paper's; panda needs the extra 'arms')")
    gen.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder for the scene files (created)")
    gen.set_defaults(run=_cmd_scenes_generate)



    b = sub.add_parser("bench", help="run the experiment: every scene x planner x run, resumable",
                       description="Run every (scene, planner, run) trial; each finished trial is appended to "
                                   "OUT/trials.jsonl at once, so an interrupted run resumes where it stopped.")
    where = b.add_mutually_exclusive_group(required=True)
    where.add_argument("--scenes", type=Path, metavar="DIR", help="folder of scene files")
    where.add_argument("--robot", metavar="NAME",
                       help="instead of --scenes: the paper's 35-scene set generated for a shipped robot (1-7 "
                            "objects, seed 2015) into OUT/scenes, then run (e.g. panda, with the extra 'arms')")
    paper = ",".join(p.name for p in planners() if p.in_paper)
    b.add_argument("--algorithms", default=None, metavar="A,B,...",
                   help=f"planners, comma-separated (of {', '.join(planner_names())}; default the paper's: {paper}, "
                        "or none when --variant is given)")
    b.add_argument("--variant", action="append", default=[], metavar="NAME=PLANNER:FIELD=VALUE,...",
                   help="also run a registered planner with some of its settings changed, reported as NAME "
                        "(an ablation; repeatable), e.g. no_pushes=push_rrt:object_pushes=0")
    b.add_argument("--runs", type=int, default=20, help="runs per scene and planner (default 20)")
    b.add_argument("--time-budget", "--budget", dest="budget", type=positive_seconds, default=300.0, metavar="SECONDS",
                   help="time budget per trial (default 300)")
    b.add_argument("--shortcut", type=float, default=5.0, metavar="SECONDS",
                   help="shortcut each solution for this long (default 5; 0: no shortcutting)")
    b.add_argument("--seed", type=int, default=0, help="base seed; trial seeds derive from it (default 0)")
    b.add_argument("--out", type=Path, required=True, metavar="DIR", help="results folder")
    b.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local: processes on this machine's cores (default); dask: an existing Dask cluster")
    b.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="the Dask scheduler (with --executor dask)")
    b.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    b.add_argument("--save-plans", action="store_true",
                   help="also write each trial's plan (solved or not) and its shortcut plan to OUT/plans/ as "
                        "gzip-compressed plan files (SCENE.PLANNER.RUN.plan.json.gz, .short.plan.json.gz), named "
                        "in each record's plan_file and short_plan_file (rearrange replay and planner.load_plan read them)")
    b.set_defaults(run=_cmd_bench, default_algorithms=paper)



    rep = sub.add_parser("report", help="figures and a Markdown summary from benchmark results")
    rep.add_argument("results", type=Path, metavar="RESULTS", help="a results folder written by rearrange bench")
    rep.add_argument("--out", type=Path, required=True, metavar="DIR")
    rep.set_defaults(run=_cmd_report)


def _cmd_scenes_generate(args: argparse.Namespace) -> int:
    from ..experiments.generator import generate_scenes, parse_range, write_scenes

    objects = parse_range(args.objects)
    scenes = generate_scenes(args.count, objects, args.seed, robot=args.robot)
    paths = write_scenes(scenes, args.out)
    print(f"wrote {len(paths)} scenes for {args.robot} ({objects[0]}-{objects[1]} objects, seed {args.seed}) "
          f"to {args.out}")
    return EXIT_OK


def _cmd_bench(args: argparse.Namespace) -> int:
    from ..experiments.bench import load_trials, parse_variant, run_bench, summary_lines

    variants = [parse_variant(v) for v in args.variant]
    if args.robot is not None:
        args.scenes = _robot_scene_set(args.robot, args.out / "scenes")
    # with variants only, --algorithms left at its default runs none of the paper's planners
    algorithms = [] if variants and args.algorithms is None else (args.algorithms or args.default_algorithms).split(",")
    records = run_bench(args.scenes, algorithms, args.runs, args.budget, args.out, shortcut_budget=args.shortcut,
                        seed=args.seed, executor=args.executor, scheduler=args.scheduler, workers=args.workers,
                        variants=variants, save_plans=args.save_plans)
    everything, bad = load_trials(args.out)
    print(f"{len(records)} trials run now; {len(everything)} in {args.out / 'trials.jsonl'}"
          + (f" ({bad} unreadable lines skipped)" if bad else ""))
    for line in summary_lines(everything):
        print(line)
    return EXIT_OK


def _robot_scene_set(robot: str, folder: Path) -> Path:
    """The paper's 35-scene set generated for ``robot`` in ``folder``: written once, reused when the run resumes."""
    from ..experiments.generator import generate_scenes, write_scenes

    if not folder.is_dir() or not any(folder.glob("*.yaml")):
        write_scenes(generate_scenes(35, (1, 7), seed=2015, robot=robot), folder)
        print(f"wrote the 35 scenes for {robot} (1-7 objects, seed 2015) to {folder}")
    return folder


def _cmd_report(args: argparse.Namespace) -> int:
    from ..experiments.report import make_report

    path = make_report(args.results, args.out)
    print(f"wrote {path}")
    return EXIT_OK
