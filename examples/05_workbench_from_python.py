"""Start the workbench from Python, press Plan from code, and read the plan it made.

Shows:

* ``workbench.app.serve(scene, block=False)``: the browser workbench (a viser server) started from a
  script or a notebook, returning the ``Workbench``;
* its public actions, the same as the buttons: ``plan()``, ``wait_idle()``, ``shortcut()``,
  ``render_time(t)``; the plan runs in a background process, so the page stays live meanwhile;
* stopping it cleanly (``close()``, then the server's ``stop()``), which ends the planner process.

Needs the ``workbench`` extra (viser). Open the printed address in a browser to watch.

Run it: ``python examples/05_workbench_from_python.py [--scene tests/data/first_push.yaml] [--port 8080] [--keep]``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import planner

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", type=Path, default=ROOT / "tests" / "data" / "first_push.yaml")
    parser.add_argument("--port", type=int, default=0, help="port (default: any free one)")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds to wait for the plan")
    parser.add_argument("--keep", action="store_true", help="keep serving until Ctrl-C after the plan")
    args = parser.parse_args()

    from workbench.app import free_port, serve

    port = args.port or free_port()
    app = serve(args.scene, port=port, block=False,
                ready=lambda app, url: print(f"workbench at {url} with {app.editor.name}", flush=True))
    try:
        app.plan()                          # press Plan: a background process plans, the page stays live
        if not app.wait_idle(args.timeout):
            raise SystemExit(f"no plan within {args.timeout:g} s")
        print(f"the background job said: {app.events[-1]}")  # ("plan:done", True) when it solved
        if app.history:                     # a solved plan is in the player
            plan: planner.PlanResult = app.current_plan()
            print(f"solved in {plan.plan_time:.1f} s: {len(plan.states)} states, {len(plan.actions)} actions")
            spent = app.render_time(plan.states[-1].t)  # scrub to the end, as the Time slider does
            print(f"drew the last frame in {spent * 1000:.1f} ms")
        while args.keep:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.close()
        app.server.stop()


if __name__ == "__main__":
    main()
