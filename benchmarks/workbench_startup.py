"""Workbench start-up and the first plan (issue #29): how soon it is ready to plan warm, and how soon a plan reports.

Targets: the workbench ready to plan with the compiled engine loaded and a raced plan's search workers
started within 5 s of its start; the first progress line within 1 s of pressing **Plan**; the plan's
budget spent on the search alone.

Each repeat starts a fresh interpreter (no module, process or kernel left from another run) that
serves the workbench in-process on a free port (``workbench.app.serve``) and connects one client
speaking viser's protocol (``tests/viser_protocol.py``), as a browser tab does. It measures, from
the launch of that interpreter (``time.monotonic``, one clock for every process of the machine):

* **served**: ``serve`` returned (the page answers);
* **warm**: the job process started ahead says it is ready: planner imported, the compiled engine
  loaded, the search workers of a raced plan started (:meth:`workbench.app.Workbench.wait_warm`);
* **first progress**: from the client's click on **Plan** until the first progress line reaches the
  client ("elapsed … · iterations …");
* the plan's own **plan time** against the wall-clock from the click to its final status.

``--right-away`` presses **Plan** as soon as the page is served, without waiting for the warm-up:
the first progress then waits for it, but the plan's budget does not (its plan time is the budget,
not the budget plus the warm-up).

``--replans N [--gap S]`` then presses **Plan** N more times (seeds 1..N), each S seconds after the
last one ended, and reports those re-plans' first progress (target: as soon as the first plan's; the
job process and its search workers serve every plan).

Usage: ``.venv/bin/python benchmarks/workbench_startup.py [--repeats 3] [--scene scenes/seven_objects.yaml]
[--algorithm Push-RRT] [--budget 60] [--right-away] [--replans 8 --gap 0.5]``
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))


def _replans(app, client, count: int, gap: float) -> list[float]:
    """Press Plan ``count`` more times, ``gap`` s after each plan ended; the seconds from each click to its first
    progress line."""
    firsts = []
    for seed in range(1, count + 1):
        time.sleep(gap)
        old = app.state.job
        client.set_value("Seed", seed)
        client.wait_for(lambda: app.plan_tab.seed.value == seed, 30, "the seed set")
        pressed = time.monotonic()
        client.click("Plan")
        client.wait_for(lambda: app.state.job is not old and app.plan_tab.progress.content.startswith("elapsed"),
                        300, "a re-plan's first progress line")
        firsts.append(time.monotonic() - pressed)
        app.state.job.wait(600)
    return firsts


def once(t0: float, scene: Path, algorithm: str, budget: float, right_away: bool, replans: int = 0,
         gap: float = 0.5) -> dict:
    """One fresh workbench, one plan; seconds since ``t0`` (the interpreter's launch, ``time.monotonic``)."""
    import shutil
    import tempfile

    from viser_protocol import ViserClient

    from workbench.app import free_port, serve

    tmp = Path(tempfile.mkdtemp(prefix="wb-startup-"))   # the plans folder: nothing is written to the scenes'
    app = serve(scene, port=free_port(), scenes=scene.parent, plans=tmp / "plans", block=False)
    out: dict = {"served": time.monotonic() - t0}
    try:
        if not right_away:
            if not app.wait_warm(300):
                raise RuntimeError("the job process did not warm up within 300 s")
            out["warm"] = time.monotonic() - t0
            out["warm_in_child"] = app.jobs.ready.warm_seconds
        with ViserClient(app.server.get_port(), connect_timeout=60) as client:
            status = client.markdown_uuid(lambda s: s == "Ready.")
            client.set_value("Algorithm", algorithm)
            client.set_value("Time budget (s)", budget)
            client.wait_for(lambda: app.plan_tab.budget.value == budget, 30, "the budget set")
            pressed = time.monotonic()
            client.click("Plan")
            client.wait_for(lambda: any(str(e["props"].get("_markdown", "")).startswith("elapsed")
                                        for e in list(client.gui.values())), 300, "the first progress line")
            out["first_progress"] = time.monotonic() - pressed
            text = client.wait_for(lambda: ("Solved" in client.markdown(status) or "Not solved" in client.markdown(status))
                                   and client.markdown(status), budget + 120, "the final status")
            out["wall"] = time.monotonic() - pressed
            out["status"] = re.sub(r"\*\*", "", text)
            seconds = re.search(r"(?:in|after) ([0-9.]+) s", text)
            out["plan_time"] = float(seconds.group(1)) if seconds else None
            if replans:
                app.state.job.wait(600)
                firsts = _replans(app, client, replans, gap)
                out["replan_first_progress"] = statistics.median(firsts)
                out["replan_worst"] = max(firsts)
    finally:
        app.close()
        app.server.stop()
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--scene", type=Path, default=ROOT / "scenes" / "seven_objects.yaml")
    parser.add_argument("--algorithm", default="Push-RRT", help="the label in the Algorithm list")
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--right-away", action="store_true", help="press Plan as soon as served, before the warm-up")
    parser.add_argument("--replans", type=int, default=0, help="then plan N more times (seeds 1..N)")
    parser.add_argument("--gap", type=float, default=0.5, help="seconds between a plan's end and the next Plan")
    parser.add_argument("--once", type=float, default=None, help=argparse.SUPPRESS)  # the launch time, in a repeat
    args = parser.parse_args()
    if args.once is not None:
        print(json.dumps(once(args.once, args.scene.resolve(), args.algorithm, args.budget, args.right_away,
                              args.replans, args.gap)), flush=True)
        return

    from _machine import describe

    runs = []
    for i in range(args.repeats):
        launched = time.monotonic()
        command = [sys.executable, __file__, "--once", repr(launched), "--scene", str(args.scene), "--algorithm",
                   args.algorithm, "--budget", str(args.budget), "--replans", str(args.replans), "--gap", str(args.gap)]
        command += ["--right-away"] if args.right_away else []
        done = subprocess.run(command, check=False, capture_output=True, text=True, cwd=ROOT,
                              timeout=(args.budget + 60) * (1 + args.replans) + 600)
        lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
        if done.returncode != 0 or not lines:
            raise SystemExit(f"repeat {i + 1} failed:\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}")
        run = json.loads(lines[-1])
        runs.append(run)
        print(f"repeat {i + 1}: " + ", ".join(f"{k} {v:.2f} s" if isinstance(v, float) else f"{k}: {v}"
                                              for k, v in run.items()), flush=True)
    print(f"\n{describe()}")
    print(f"{args.scene.name}, {args.algorithm}, budget {args.budget:g} s, {args.repeats} fresh workbenches"
          f"{', Plan pressed as soon as served' if args.right_away else ''}:")
    for key, what in (("served", "start -> served"), ("warm", "start -> ready to plan, warm"),
                      ("first_progress", "Plan -> first progress line"), ("plan_time", "plan time (the status)"),
                      ("wall", "Plan -> final status"),
                      ("replan_first_progress", f"re-plan -> first progress (median of {args.replans}, {args.gap:g} s after)"),
                      ("replan_worst", "re-plan -> first progress, worst")):
        values = [r[key] for r in runs if r.get(key) is not None]
        if values:
            print(f"  {what:32s} median {statistics.median(values):6.2f} s   (min {min(values):.2f}, max {max(values):.2f})")


if __name__ == "__main__":
    main()
