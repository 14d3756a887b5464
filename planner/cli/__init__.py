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
* ``rearrange robot check NAME|FILE``: an arm's start, reach and compiled kinematics (:mod:`.robots`);
* ``rearrange workbench [SCENE] [--host H] [--port P]``: the browser workbench (package
  :mod:`workbench`, imported only by this subcommand: the planner core never imports viser).

Plug-in planners: an installed package's entry points of ``rearrange.planners`` load by themselves;
``rearrange --plugin MODULE COMMAND ...`` (repeatable, before or after the command) and ``REARRANGE_PLUGINS=MOD,MOD``
load modules that are not installed (importable from PYTHONPATH or the current directory).

The subcommands live in :mod:`.planning`, :mod:`.experiments`, :mod:`.execute` and :mod:`.gui`; what they
share in :mod:`.common`. Exit codes: 0 success, 1 a negative answer (later subcommands: not solved), 2 bad input.
A user's mistake prints one line, ``error: FILE: FIELD: what is wrong``, and no traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator, Sequence

from ..errors import RearrangementError
from . import execute, experiments, gui, planning, robots
from .common import EXIT_BAD_INPUT

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``rearrange`` command."""
    parser = argparse.ArgumentParser(
        prog="rearrange",
        description="Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).",
        allow_abbrev=False,   # --plugin is read before the parser is built (plugin_modules): no --plug
    )
    parser.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                        help="import MODULE first, for the planners it registers (repeatable; before or after the command; "
                             "added to $REARRANGE_PLUGINS, so worker processes load it too)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for commands in (planning, experiments, execute, robots, gui):
        commands.add_commands(sub)
    for command in _all_subparsers(sub):   # --plugin after the command too: `rearrange plan --plugin M ...`
        command.add_argument("--plugin", action="append", default=[], metavar="MODULE", dest="plugin_after",
                             help="import MODULE first, for the planners it registers (as before the command)")
    return parser


def _all_subparsers(sub: argparse._SubParsersAction) -> list[argparse.ArgumentParser]:
    """Every command's parser, nested ones (``scenes generate``) included, each once."""
    found: list[argparse.ArgumentParser] = []
    for parser in dict.fromkeys(sub.choices.values()):
        found.append(parser)
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                found.extend(_all_subparsers(action))
    return found


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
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


def plugin_modules(argv: Sequence[str]) -> list[str]:
    """The ``--plugin MODULE`` options in ``argv``, before or after the command (read before the parser is built,
    since the parser's ``--algorithm`` choices are the registered planners); none after ``--``."""
    modules, i = [], 0
    while i < len(argv) and argv[i] != "--":
        if argv[i] == "--plugin" and i + 1 < len(argv):
            modules.append(argv[i + 1])
            i += 1
        elif argv[i].startswith("--plugin="):
            modules.append(argv[i].partition("=")[2])
        i += 1
    return modules


def load_plugins(modules: Sequence[str]) -> None:
    """Load the installed plug-ins, those of ``$REARRANGE_PLUGINS`` and ``modules``; add ``modules`` to
    ``$REARRANGE_PLUGINS``, so that the processes this one spawns (raced searches, benchmark and workbench
    workers) load them too."""
    from ..planning.registry import PLUGINS_ENV
    from ..planning.registry import load_plugins as load

    load(modules)
    named = [m for m in os.environ.get(PLUGINS_ENV, "").split(",") if m.strip()]
    added = [m for m in modules if m.strip() and m not in named]
    if added:
        os.environ[PLUGINS_ENV] = ",".join(named + added)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return its exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    load_plugins(plugin_modules(argv))
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with sigterm_as_interrupt():
            return int(args.run(args))
    except RearrangementError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130

