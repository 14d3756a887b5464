"""The workbench's Compare tab: a comparison's wall-clock time against its budgets, and how soon Cancel ends it.

Targets: 3 planners x 5 seeds on ``high_clutter`` finish within the comparison's budgets plus 10%
(:func:`workbench.compare_tab.compare_budget`: the runs' budgets, as many at once as it has cores);
*Cancel comparison* ends a running comparison within 1 s.

It serves the workbench in-process on a free port and drives it with one client speaking viser's
protocol (``tests/viser_protocol.py``), as a browser tab does, waiting first until the job process
started ahead is warm (as a user who opened the page a few seconds before). It measures, with
``time.monotonic``:

* **wall**: from the click on **Compare** until its final status;
* **bound**: the comparison's budgets, and wall / bound;
* **cancel**: a second comparison (planners that cannot solve the scene in the budget: Static RRT) is
  cancelled after ``--cancel-after`` seconds; from the click on **Cancel comparison** until the status
  says *Cancelled* (its bench workers killed, the finished runs kept), and until the job's process has
  ended.

Usage: ``.venv/bin/python benchmarks/workbench_compare.py [--scene scenes/high_clutter.yaml]
[--planners Push-RRT,PC-RRT,Static RRT] [--seeds 5] [--budget 20] [--cancel-repeats 3]``
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))


def _choose(client, app, labels: list[str], seeds: int, budget: float) -> None:
    import planner

    for info in planner.planners():
        if info.available():
            client.set_value(info.label, info.label in labels)
    client.set_value("Seeds per planner", seeds)
    client.set_value("Budget per run (s)", budget)
    client.set_value("Shortcut per run (s)", 0)
    want = [i.name for i in planner.planners() if i.label in labels]
    client.wait_for(lambda: app.compare.algorithms() == want and app.compare.runs.value == seeds
                    and app.compare.budget.value == budget, 30, "the choices")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", type=Path, default=ROOT / "scenes" / "high_clutter.yaml")
    parser.add_argument("--planners", default="Push-RRT,PC-RRT,Static RRT", help="labels, comma-separated")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=float, default=20.0, help="seconds per run")
    parser.add_argument("--cancel-repeats", type=int, default=3)
    parser.add_argument("--cancel-after", type=float, default=6.0, help="seconds into a comparison to cancel it")
    args = parser.parse_args()

    from _machine import commit, describe
    from viser_protocol import ViserClient

    from workbench.app import free_port, serve

    tmp = Path(tempfile.mkdtemp(prefix="wb-compare-"))
    app = serve(args.scene.resolve(), port=free_port(), scenes=args.scene.resolve().parent, plans=tmp / "plans",
                block=False)
    labels = [s.strip() for s in args.planners.split(",") if s.strip()]
    try:
        with ViserClient(app.server.get_port(), connect_timeout=60) as client:
            if not app.wait_warm(300):
                raise SystemExit("the job process did not warm up within 300 s")
            _choose(client, app, labels, args.seeds, args.budget)
            pressed = time.monotonic()
            client.click("Compare")
            client.wait_for(lambda: app.compare.status.content.startswith(("**Compared**", "**Not compared**")),
                            len(labels) * args.seeds * (args.budget + 60), "the comparison's end")
            wall = time.monotonic() - pressed
            bound = app.compare.bound
            print(app.compare.status.content)
            print(app.compare.table.content)

            cancels, ended = [], []
            for _ in range(args.cancel_repeats):
                app.wait_warm(300)
                _choose(client, app, ["Static RRT"], 4, 120.0)
                client.click("Compare")
                client.wait_for(lambda: app.job is not None and app.job.kind.value == "compare" and app.job.running,
                                60, "the comparison running")
                job = app.job
                time.sleep(args.cancel_after)
                clicked = time.monotonic()
                client.click("Cancel comparison")
                client.wait_for(lambda: app.compare.status.content.startswith("**Cancelled**"), 60, "Cancelled")
                cancels.append(time.monotonic() - clicked)
                job.wait(60)
                ended.append(time.monotonic() - clicked)
                client.wait_for(lambda: not app.compare.compare_button.disabled, 60, "Compare enabled again")
    finally:
        app.close()
        app.server.stop()
        shutil.rmtree(tmp, ignore_errors=True)

    print(f"\n{describe()}, commit {commit()}")
    print(f"{args.scene.name}: {', '.join(labels)} x {args.seeds} seeds, {args.budget:g} s per run, "
          f"{app.compare.workers.value:g} cores")
    print(f"  Compare -> final status      {wall:7.1f} s   (budgets {bound:.1f} s; wall / budgets {wall / bound:.2f})")
    if cancels:
        print(f"  Cancel -> 'Cancelled' shown  median {statistics.median(cancels):.2f} s   "
              f"(max {max(cancels):.2f} s, {len(cancels)} cancels, each {args.cancel_after:g} s into a comparison)")
        print(f"  Cancel -> its processes gone median {statistics.median(ended):.2f} s   (max {max(ended):.2f} s)")


if __name__ == "__main__":
    main()
