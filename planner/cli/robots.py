"""``rearrange robot check``: an arm's start, reach and compiled kinematics, before planning with it."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..resources import shipped_robot_names
from .common import EXIT_NO, EXIT_OK

__all__ = ["add_commands"]


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Add this module's subcommands to the ``rearrange`` parser's ``sub``."""
    r = sub.add_parser("robot", help="robot files: rearrange robot check ...")
    rsub = r.add_subparsers(dest="robot_command", metavar="ACTION", required=True)
    check = rsub.add_parser("check", help="check an arm: its start, its reach on the push plane, the engine's kinematics",
                            description="Load a shipped robot (by name) or a robot file (a robot.yaml), and check that "
                                        "its ready configuration is a valid start, that the hand reaches its "
                                        "workspace's table on the push plane, and that the compiled engine computes "
                                        "its kinematics as Pinocchio does. Exit 0 when all hold, 1 when one does not, "
                                        "2 on bad input.")
    check.add_argument("robot", metavar="NAME|FILE", help=f"a shipped robot ({', '.join(shipped_robot_names())}) or "
                                                           "the path of a robot.yaml")
    check.add_argument("--samples", type=int, default=200, help="random configurations for the engine check")
    check.set_defaults(run=_cmd_check)


def _cmd_check(args: argparse.Namespace) -> int:
    from ..planning.robot_check import check_robot
    from ..scene.description import load_robot_description, load_robot_file

    if args.robot in shipped_robot_names():
        description = load_robot_description(args.robot)
    else:
        description = load_robot_file(Path(args.robot))
    report = check_robot(description, samples=args.samples)
    print("\n".join(report.lines()))
    return EXIT_OK if report.ok else EXIT_NO
