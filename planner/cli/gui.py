"""``rearrange workbench``: the browser workbench (the package :mod:`workbench`, imported only here)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import RearrangementError
from ..scene import load_scene
from .common import EXIT_OK

__all__ = ["add_commands"]


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Add this module's subcommands to the ``rearrange`` parser's ``sub``."""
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
    def ready(app, url: str) -> None:
        print(f"workbench ready at {url}  (scene: {app.editor.name}; Ctrl-C to stop)", flush=True)
        if args.open:
            import webbrowser

            webbrowser.open(url)

    try:
        serve(args.scene, host=args.host, port=args.port, scenes=args.scenes, plans=args.plans, ready=ready)
    except RearrangementError:   # a missing file is an OSError too (FileNotFoundError): it says so itself
        raise
    except OSError as exc:
        raise RearrangementError(f"--port {args.port}: cannot listen on {args.host}:{args.port} ({exc.strerror or exc})") from None
    return EXIT_OK
