"""Workbench responsiveness (issue #5): start-up, GUI round trip while a plan runs, scrub frames.

Targets: ready for a browser within 3 s of start; a GUI round trip (button click to callback)
under 100 ms while a plan runs; one scrub frame (arm and 7 objects, highlights) applied in
under 30 ms.

* **start-up**: ``rearrange workbench`` as a subprocess, from launch until it has printed its
  address and answers HTTP (median of ``--repeats``).
* **round trip**: a websocket client speaking viser's protocol toggles the "Show tree" checkbox
  while a PC-RRT plan runs in the background process; time from the client's send to the
  server callback (same process clock).
* **cancel**: from pressing Cancel to the planner process's final answer reaching the app.
* **scrub**: ``Workbench.render_time`` over every state of a 7-object plan made by random
  pushes in ``scenes/seven_objects.yaml`` (FK of the visual model, 13 link meshes, 7 objects,
  contact colours), median and 95th percentile; again with a search tree of ``--tree-nodes``
  (20,000) drawn, points and edges in batches of 500 as a plan streams them, then dimmed (issue #15).

Usage: ``.venv/bin/python benchmarks/gui_responsiveness.py [--repeats 3] [--clicks 40]``
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe


def startup(repeats: int) -> list[float]:
    from workbench.app import free_port

    times = []
    for _ in range(repeats):
        port = free_port()
        started = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "planner.cli", "workbench", "--port", str(port)],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT)
        try:
            assert proc.stdout is not None
            for line in proc.stdout:
                if "workbench ready" in line:
                    break
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10).read()
            times.append(time.perf_counter() - started)
        finally:
            proc.terminate()
            proc.wait(10)
    return times


def random_push_plan(scene, steps: int = 400, seed: int = 0):
    """A plan-shaped sequence of states from random actions (pushing whatever they meet)."""
    from planner import ActionBounds, PlanResult, PlanState, Propagator, StopReason

    propagator = Propagator(scene)
    rng = np.random.default_rng(seed)
    q, poses = np.asarray(scene.robot.start, float), scene.start_poses()
    states = [PlanState(0.0, q, poses, ())]
    while len(states) < steps:
        prop = propagator.propagate(q, poses, propagator.sample_action(rng, ActionBounds()))
        for s in prop.steps:
            states.append(PlanState(states[-1].t + propagator.dt, s.q, s.poses, s.contacts))
        if prop.steps:
            q, poses = prop.steps[-1].q, prop.steps[-1].poses
    return PlanResult(True, StopReason.SOLVED, 0.0, "pc_rrt", seed, scene, states)


def synthetic_tree(scene, nodes: int, chunk: int, seed: int = 0):
    """``nodes`` tree nodes in batches of ``chunk`` as a plan streams them: hand points on the push plane, goal-object
    points on the table, each node's edge to a random earlier node (its hand, and its goal object where it moved)."""
    rng = np.random.default_rng(seed)
    t = scene.table
    lo = np.array([t.position[0] - t.size[0] / 2, t.position[1] - t.size[1] / 2])
    hand = np.column_stack([lo + rng.uniform(0, 1, (nodes, 2)) * t.size, np.full(nodes, scene.push_plane_z)]).astype(np.float32)
    goal = (lo + rng.uniform(0, 1, (nodes, 2)) * t.size).astype(np.float32)
    parent = np.array([-1] + [int(rng.integers(0, i)) for i in range(1, nodes)])
    z = np.float32(t.height + 0.004)
    for a in range(0, nodes, chunk):
        idx = np.arange(a, min(nodes, a + chunk))
        ok = idx[parent[idx] >= 0]
        edges = np.stack([hand[parent[ok]], hand[ok]], axis=1)
        pushed = ok[rng.uniform(0, 1, len(ok)) < 0.3]
        flat = np.full((len(pushed), 1), z, np.float32)
        gedges = np.stack([np.hstack([goal[parent[pushed]], flat]), np.hstack([goal[pushed], flat])], axis=1)
        yield hand[idx], goal[idx], edges, gedges


def scrub(tmp: Path, tree_nodes: int = 0) -> tuple[list[float], int, int, list[float]]:
    import planner
    from workbench.app import free_port, serve

    scene = planner.load_scene(ROOT / "scenes" / "seven_objects.yaml")
    plan = random_push_plan(scene)
    app = serve(ROOT / "scenes" / "seven_objects.yaml", port=free_port(), plans=tmp / "plans", block=False)
    try:
        app.open_plan(plan)
        chunks: list[float] = []
        if tree_nodes:
            for batch in synthetic_tree(scene, tree_nodes, 500):
                started = time.perf_counter()
                with app.lock:
                    app.view.add_tree_points(*batch)
                chunks.append(time.perf_counter() - started)
            started = time.perf_counter()
            with app.lock:
                app.view.dim_tree()
            chunks.append(time.perf_counter() - started)   # the last entry: dimming the whole tree once
        times = [app.render_time(float(t)) for t in plan_times(plan)]
        with_contact = sum(bool(s.contacts) for s in plan.states)
        return times, len(plan.states), with_contact, chunks
    finally:
        app.close()
        app.server.stop()


def plan_times(plan) -> list[float]:
    return [s.t for s in plan.states]


def round_trip(tmp: Path, clicks: int) -> tuple[list[float], bool, float]:
    from viser_protocol import ViserClient

    from workbench.app import free_port, serve

    port = free_port()
    app = serve(ROOT / "scenes" / "high_clutter.yaml", port=port, plans=tmp / "plans", block=False)
    fired: list[float] = []
    app.plan_tab.show_tree.on_update(lambda _: fired.append(time.perf_counter()))
    try:
        app.plan_tab.budget.value = 120.0
        app.plan()
        client = ViserClient(port)
        try:
            time.sleep(1.5)  # the planner process is up and searching
            running = app.job is not None and app.job.running
            out = []
            for i in range(clicks):
                n = len(fired)
                sent = time.perf_counter()
                client.set_value("Show tree", bool(i % 2 == 1))  # starts checked: first click unchecks
                deadline = sent + 5.0
                while len(fired) == n and time.perf_counter() < deadline:
                    time.sleep(0.0005)
                if len(fired) > n:
                    out.append(fired[-1] - sent)
                time.sleep(0.05)
            running = running and app.job is not None and app.job.running
        finally:
            client.close()
        cancelled = time.perf_counter()
        app.cancel()
        app.wait_idle(30)
        return out, running, time.perf_counter() - cancelled
    finally:
        app.close()
        app.server.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--clicks", type=int, default=40)
    parser.add_argument("--tree-nodes", type=int, default=20000, help="the drawn tree for the second scrub (issue #15)")
    args = parser.parse_args()
    print(describe())
    tmp = Path(tempfile.mkdtemp(prefix="wb-bench-"))

    ready = startup(args.repeats)
    print(f"start-up to ready (HTTP answers): median {statistics.median(ready):.2f} s over {len(ready)} "
          f"[{', '.join(f'{t:.2f}' for t in ready)}] (target <= 3 s)")

    rt, running, cancel = round_trip(tmp, args.clicks)
    print(f"GUI round trip while planning ({'plan running throughout' if running else 'PLAN NOT RUNNING'}): "
          f"median {1000 * statistics.median(rt):.1f} ms, p95 {1000 * float(np.percentile(rt, 95)):.1f} ms, "
          f"max {1000 * max(rt):.1f} ms over {len(rt)} of {args.clicks} clicks (target < 100 ms)")

    print(f"Cancel to the planner's final answer in the app: {cancel:.2f} s (target < 1 s)")

    frames, n, with_contact, _ = scrub(tmp)
    print(f"scrub frame, 7 objects, {n} states ({with_contact} with contact): median {1000 * statistics.median(frames):.2f} ms, "
          f"p95 {1000 * float(np.percentile(frames, 95)):.2f} ms, max {1000 * max(frames):.2f} ms (target < 30 ms)")
    frames, n, _, chunks = scrub(tmp, tree_nodes=args.tree_nodes)
    print(f"scrub frame with the search tree drawn ({args.tree_nodes} nodes, edges, dimmed): median "
          f"{1000 * statistics.median(frames):.2f} ms, p95 {1000 * float(np.percentile(frames, 95)):.2f} ms "
          f"(target < 30 ms); adding a batch of 500 nodes: median {1000 * statistics.median(chunks[:-1]):.2f} ms; "
          f"dimming the tree: {1000 * chunks[-1]:.1f} ms")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
