"""Workbench scrub frames with a 20,000-node search tree drawn and a browser connected (issue #29).

Target: a scrub frame still under 30 ms (median and p90) with a 20,000-node search tree drawn.

One workbench serves ``scenes/high_clutter.yaml`` in-process on a free port (``workbench.app.serve``,
``block=False``), its job process warmed up first so it does not compete. A solved plan, made in
this process by ``planner.plan`` with a fixed seed and iteration budget (the same plan every run), is
put in the player (``Workbench.show_plans``). A search tree of ``--tree-nodes`` is drawn through the
view method the Plan tab uses (``SceneView.add_tree_points``), in batches of ``--chunk`` with their edges
made as the plan job makes them (``workbench.worker``), then dimmed as a solved plan's tree is: the
plan's own tree first (its hands by forward kinematics, its goal-object positions, its parents), then
grown to the node count from random earlier parents by steps the size of the real tree's edges,
inside the real tree's hand box, the goal object moving on the share of edges that moved it there.

A real headless Chromium (``/usr/bin/chromium``, driven by Playwright as ``tests/chromium.py`` does;
``--client protocol``: a websocket client speaking viser's protocol, ``tests/viser_protocol.py``;
``none``: nobody) is connected, so every frame's messages are sent to a browser that draws them.

* **server**: ``Workbench.render_time(t)`` over ``--frames`` times spread evenly over the plan, swept
  forward at ``--rate`` frames per second (30, the player's rate; 0: back to back), without and with
  the tree, ``--repeats`` times (the tree cleared and drawn again each time); median, p90, max.
* **browser** (Chromium only), during the same sweeps: the page's ``requestAnimationFrame`` intervals
  (does the page keep up?), the WebGL renders (``scene.onBefore/AfterRender``: how many, main-thread
  ms each), how many of the arm poses the server sent were drawn, and from the server's frame to the
  end of the first render that drew it and to the start of the page's next frame (which comes once
  that render is presented); the two clocks compared once per sweep. Then the page is asked for a
  render every frame with nothing changing: its drawing throughput, renders per second.
* **slider** (Chromium only): the *Time* box beside the Player's slider set in the page (as typing a
  time does), to the first render that draws the new arm pose and to the next frame after it:
  ``--slider-samples`` times, without and with the tree.

``--profile`` prints cProfile's top functions over the with-tree frames of one more sweep; ``--breakdown``
(Chromium) the page's renders per second with the tree's edges, its points, or all of it hidden in the page.

Usage: ``.venv/bin/python benchmarks/workbench_scrub.py [--frames 200] [--repeats 3] [--tree-nodes 20000]
[--client chromium|protocol|none] [--rate 30] [--slider-samples 30] [--profile] [--breakdown]``
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import io
import os
import pstats
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import commit, describe

# In the page: rAF timestamps, WebGL renders (start, main-thread ms) and, per render that drew a new arm pose, [the
# render's end, the pose, the start of the next frame after it]: the page gets its next frame once the one drawn is
# presented (with software GL, its rasterizing lags the main thread's calls). Times are the page's epoch milliseconds
# (performance.timeOrigin + performance.now()).
RECORDER = """(name) => {
    const m = window.__viserMutable, scene = m.scene;
    const rec = {frames: [], renders: [], seen: [], last: null, pending: null, on: true};
    window.__bench = rec;
    const now = () => performance.timeOrigin + performance.now();
    let started = 0;
    scene.onBeforeRender = () => { started = now(); };
    scene.onAfterRender = () => {
        const end = now();
        rec.renders.push([started, end - started]);
        const pose = m.nodePoseData[name];
        const p = pose === undefined ? null : pose.position;
        if (p && p !== rec.last) { rec.last = p; rec.seen.push([end, Array.from(p), null]); rec.pending = rec.seen.at(-1); }
    };
    const tick = (t) => {
        if (!rec.on) return;
        const at = performance.timeOrigin + t;
        rec.frames.push(at);
        if (rec.pending !== null && at > rec.pending[0]) { rec.pending[2] = at; rec.pending = null; }
        requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
}"""
RESET = "() => { const r = window.__bench; r.frames = []; r.renders = []; r.seen = []; r.pending = null; }"
TAKE = "() => { const r = window.__bench; return {frames: r.frames, renders: r.renders, seen: r.seen}; }"
NOW = "() => performance.timeOrigin + performance.now()"
# Ask for a render every frame for ``ms`` and at least 5 frames (nothing else changing): the page's drawing
# throughput, as rAF timestamps (ms).
FORCED = """(ms) => new Promise(done => {
    const m = window.__viserMutable, ts = [], end = performance.now() + ms;
    const f = (t) => { ts.push(t); m.requestRender(); if (t < end || ts.length < 5) requestAnimationFrame(f); else done(ts); };
    requestAnimationFrame(f);
})"""
# Hide the drawn tree's nodes of the given kinds (hand, goal, hand_edges, goal_edges) in the page's three.js scene
# only (the server's scene is untouched); show the others. Returns how many tree nodes it set.
HIDE = """(kinds) => {
    let n = 0;
    for (const [name, obj] of Object.entries(window.__viserMutable.nodeRefFromName)) {
        if (obj === undefined || !name.startsWith('/tree/') || name.split('/').length !== 4) continue;
        // the node's own flag is set again from the scene tree every frame: its children's are not
        for (const child of obj.children) child.visible = !kinds.includes(name.split('/')[2]);
        n += 1;
    }
    window.__viserMutable.requestRender();
    return n;
}"""
INFO = "() => { const r = window.__viserTestpoints.rendererInfo.render; return [r.calls, r.triangles, r.points]; }"
# Type a value into an input as a user does (React's onChange hears the input event); the page's time of it.
TYPE = """([el, text]) => {
    Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set.call(el, text);
    const t = performance.timeOrigin + performance.now();
    el.dispatchEvent(new Event('input', {bubbles: true}));
    return t;
}"""


# ---------------------------------------------------------------------- the plan and the tree
def solved_plan(scene_path: Path, seed: int, iterations: int):
    import planner

    scene = planner.load_scene(scene_path)
    result = planner.plan(scene, seed=seed, max_iterations=iterations, time_budget=600.0, workers=1)
    if not result.success or result.tree is None:
        raise SystemExit(f"{scene_path.name}: seed {seed} did not solve within {iterations} iterations; "
                         "try another --seed or more --iterations")
    return result


def tree_batches(plan, robot, nodes: int, chunk: int, seed: int):
    """``nodes`` tree nodes as the plan job streams them: (hand (N, 3), goal_xy (N, 2), hand edges, goal edges) per
    batch of ``chunk`` (the module docstring says how they are placed)."""
    from workbench.worker import _TreeSoFar

    scene, tree = plan.scene, plan.tree
    real_hand = np.array([robot.frame_pose(robot.end_effector, q)[:3, 3] for q in tree.q], np.float32)
    real_goal = np.asarray(tree.poses, np.float32)[:, scene.object_index(scene.goal.object), :2]
    real_parent = np.asarray(tree.parent, np.int64)
    has = real_parent >= 0
    kids, dads = np.flatnonzero(has), real_parent[has]
    step = float(np.median(np.linalg.norm(real_hand[kids] - real_hand[dads], axis=1)))
    goal_steps = np.linalg.norm(real_goal[kids] - real_goal[dads], axis=1)
    moved = goal_steps > 1e-5
    push_share, goal_step = float(moved.mean()), float(np.median(goal_steps[moved])) if moved.any() else 0.01
    lo, hi = real_hand.min(axis=0), real_hand.max(axis=0)

    n0 = min(nodes, len(tree))
    hand = np.zeros((nodes, 3), np.float32)
    goal = np.zeros((nodes, 2), np.float32)
    parent = np.full(nodes, -1, np.int64)
    hand[:n0], goal[:n0], parent[:n0] = real_hand[:n0], real_goal[:n0], real_parent[:n0]
    rng = np.random.default_rng(seed)
    for i in range(n0, nodes):
        p = int(rng.integers(0, i))
        parent[i] = p
        hand[i, :2] = np.clip(hand[p, :2] + rng.normal(0.0, step / np.sqrt(2), 2), lo[:2], hi[:2])
        hand[i, 2] = hand[p, 2]
        goal[i] = goal[p] + (rng.normal(0.0, goal_step / np.sqrt(2), 2) if rng.uniform() < push_share else 0.0)
    drawn = _TreeSoFar()
    z = np.float32(scene.table.height + 0.004)
    for a in range(0, nodes, chunk):
        b = min(nodes, a + chunk)
        hand_edges, goal_edges = drawn.add(hand[a:b], goal[a:b], parent[a:b], z)
        yield hand[a:b], goal[a:b], hand_edges, goal_edges


def draw_tree(app, batches, page) -> int:
    """Draw the batches and dim the tree as a solved plan's is; wait until the page holds every batch."""
    chunks = 0
    for batch in batches:
        with app.lock:
            app.view.add_tree_points(*batch)
        chunks += 1
    with app.lock:
        app.view.dim_tree()
    if page is not None:
        page.wait_for_function("(n) => Object.keys(window.__viserSceneTree.getState())"
                               ".filter(k => k.startsWith('/tree/hand/')).length === n", arg=chunks, timeout=120_000)
        page.wait_for_timeout(2000)   # the buffers uploaded and drawn, the page idle again
    return app.view.tree_size()


def clear_tree(app, page) -> None:
    with app.lock:
        app.view.clear_tree()
    if page is not None:
        page.wait_for_function("() => !Object.keys(window.__viserSceneTree.getState()).some(k => k.startsWith('/tree/'))",
                               timeout=60_000)
        page.wait_for_timeout(1000)


# ---------------------------------------------------------------------- measuring
def clock_offset(page, tries: int = 7) -> float:
    """The page's epoch clock minus this process's (s), from the quickest of ``tries`` evaluate round trips."""
    best = (float("inf"), 0.0)
    for _ in range(tries):
        before = time.time()
        page_now = page.evaluate(NOW) / 1000.0
        after = time.time()
        best = min(best, (after - before, page_now - (before + after) / 2))
    return best[1]


def pct(values, q: float) -> float:
    return float(np.percentile(values, q)) if len(values) else float("nan")


def ms(values) -> str:
    values = [1000.0 * v for v in values]
    if not values:
        return "n/a"
    return f"median {statistics.median(values):6.2f} ms, p90 {pct(values, 90):6.2f} ms, max {max(values):6.2f} ms"


def sweep(app, times: np.ndarray, rate: float, page=None) -> dict:
    """``render_time`` at each of ``times`` (paced at ``rate``/s); with a page, what it drew meanwhile."""
    hand = list(app.view.links.values())[-1][0][0]   # the arm's last link: the hand
    offset = clock_offset(page) if page is not None else 0.0
    if page is not None:
        page.evaluate(RESET)
    frames, starts, poses = [], [], []
    start = due = time.perf_counter()
    for t in times:
        if rate > 0:
            time.sleep(max(0.0, due - time.perf_counter()))
            due += 1.0 / rate
        starts.append(time.time())
        frames.append(app.render_time(float(t)))
        poses.append(np.round(np.asarray(hand.position, float), 5))
    out = {"frames": frames, "seconds": time.perf_counter() - start}
    if page is None:
        return out
    page.wait_for_timeout(1000)   # the last frames drawn
    got = page.evaluate(TAKE)
    first, last = starts[0] + offset, starts[-1] + offset    # the sweep on the page's clock (s)
    raf = np.array(got["frames"]) / 1000.0
    raf = raf[(raf >= first) & (raf <= last + 0.1)]
    renders = [(s / 1000.0, d / 1000.0) for s, d in got["renders"] if first <= s / 1000.0 <= last + 0.1]
    # each pose the page drew, matched in order to the first server frame that sent it
    changed = [i for i in range(len(poses)) if i == 0 or not np.array_equal(poses[i], poses[i - 1])]
    latency, presented, j = [], [], 0
    for drawn_at, position, next_frame in got["seen"]:
        position = np.round(np.asarray(position, float), 5)
        k = next((k for k in range(j, len(changed)) if np.array_equal(poses[changed[k]], position)), None)
        if k is None:
            continue
        latency.append(drawn_at / 1000.0 - offset - starts[changed[k]])
        if next_frame is not None:
            presented.append(next_frame / 1000.0 - offset - starts[changed[k]])
        j = k + 1
    out.update(raf=list(np.diff(raf)), renders=[d for _, d in renders], sent=len(changed), latency=latency,
               presented=presented)
    return out


def throughput(page, seconds: float = 4.0) -> dict:
    """Renders per second when the page is asked for one every frame and nothing changes; what one render draws."""
    page.wait_for_timeout(500)
    stamps = page.evaluate(FORCED, 1000.0 * seconds)
    calls, triangles, points = page.evaluate(INFO)
    return {"fps": (len(stamps) - 1) / ((stamps[-1] - stamps[0]) / 1000.0) if len(stamps) > 1 else 0.0,
            "calls": calls, "triangles": triangles, "points": points}


def breakdown(page, rounds: int = 3) -> list[tuple[str, list[float], tuple[int, int, int]]]:
    """Renders per second with parts of the drawn tree hidden in the page (the cases interleaved, ``rounds`` times, the
    machine's load moving meanwhile): what of the tree costs the page; with one render's draw calls, triangles, points."""
    cases = (("tree as drawn", []), ("edges hidden", ["hand_edges", "goal_edges"]), ("points hidden", ["hand", "goal"]),
             ("whole tree hidden", ["hand", "goal", "hand_edges", "goal_edges"]))
    fps: dict[str, list[float]] = {label: [] for label, _ in cases}
    drawn: dict[str, tuple[int, int, int]] = {}
    for _ in range(rounds):
        for label, kinds in cases:
            if page.evaluate(HIDE, kinds) == 0:
                raise RuntimeError("the page holds no tree nodes to hide")
            rate = throughput(page, 3.0)
            fps[label].append(rate["fps"])
            drawn[label] = (rate["calls"], rate["triangles"], rate["points"])
    page.evaluate(HIDE, [])
    return [(label, fps[label], drawn[label]) for label, _ in cases]


def slider(app, page, samples: int, seed: int) -> tuple[list[float], list[float]]:
    """Seconds from typing a time into the Player's *Time* box to the end of the first render that draws the new arm
    pose, and to the start of the page's next frame after it."""
    from chromium import labelled

    page.get_by_role("tab", name="Player", exact=True).click()
    box = labelled(page, "Time")
    box.wait_for(state="visible")
    element = box.element_handle()
    pb, digits = app.playback, int(app.player.time_slider.precision)
    rng = np.random.default_rng(seed)
    drawn, presented = [], []
    for _ in range(samples):
        now = pb.index_at(float(app.player.time_slider.value))
        for _ in range(100):   # a time whose arm pose differs from the one shown
            t = round(float(pb.times[int(rng.integers(0, len(pb)))]), digits)
            if np.abs(pb.frame(pb.index_at(t)).q - pb.frame(now).q).max() > 1e-3:
                break
        n = page.evaluate("() => window.__bench.seen.length")
        typed = page.evaluate(TYPE, [element, f"{t:.{digits}f}"])
        page.wait_for_function("(n) => window.__bench.seen.length > n && window.__bench.seen.at(-1)[2] !== null",
                               arg=n, timeout=60_000)
        end, next_frame = page.evaluate("() => [window.__bench.seen.at(-1)[0], window.__bench.seen.at(-1)[2]]")
        drawn.append((end - typed) / 1000.0)
        presented.append((next_frame - typed) / 1000.0)
        deadline = time.monotonic() + 10
        while abs(float(app.player.time_slider.value) - t) > 1e-6 and time.monotonic() < deadline:
            time.sleep(0.01)
        page.wait_for_timeout(300)
    return drawn, presented


def profile(app, times: np.ndarray, top: int = 25) -> str:
    prof = cProfile.Profile()
    for t in times:
        prof.enable()
        app.render_time(float(t))
        prof.disable()
    text = io.StringIO()
    pstats.Stats(prof, stream=text).sort_stats("cumulative").print_stats(top)
    return text.getvalue()


# ---------------------------------------------------------------------- the run
@contextlib.contextmanager
def connected(app, kind: str, tmp: Path):
    """The page (Chromium), or None for a protocol client or nobody, connected to ``app`` for the body."""
    if kind == "chromium":
        from chromium import workbench_page

        with workbench_page(app, tmp) as page:
            hand = list(app.view.links.values())[-1][0][0].name
            page.wait_for_function(f"() => window.__viserMutable.nodePoseData[{hand!r}] !== undefined", timeout=60_000)
            page.evaluate(RECORDER, hand)
            yield page
    elif kind == "protocol":
        from viser_protocol import ViserClient

        with ViserClient(app.server.get_port(), connect_timeout=60):
            yield None
    else:
        yield None


def report(label: str, runs: list[dict], browser: bool, rates: list[dict]) -> None:
    frames = [f for r in runs for f in r["frames"]]
    print(f"  {label:11s} server render_time      {ms(frames)}   (per repeat medians "
          + ", ".join(f"{1000 * statistics.median(r['frames']):.2f}" for r in runs) + " ms)")
    if not browser:
        return
    raf = [x for r in runs for x in r["raf"]]
    renders = [x for r in runs for x in r["renders"]]
    latency = [x for r in runs for x in r["latency"]]
    presented = [x for r in runs for x in r["presented"]]
    seconds = sum(r["seconds"] for r in runs)
    sent, drawn = sum(r["sent"] for r in runs), sum(len(r["latency"]) for r in runs)
    print(f"  {'':11s} page rAF interval       {ms(raf)}   ({sum(x > 0.05 for x in raf)} of {len(raf)} over 50 ms)")
    print(f"  {'':11s} page render, main thread {ms(renders)}   ({len(renders) / seconds:.1f} renders/s while scrubbing)")
    print(f"  {'':11s} server frame -> drawn   {ms(latency)}   ({drawn} of {sent} arm poses sent were drawn)")
    print(f"  {'':11s} ... -> next page frame  {ms(presented)}")
    if rates:
        fps = [r["fps"] for r in rates]
        print(f"  {'':11s} page asked to render every frame, scene still: {statistics.median(fps):.1f} renders/s "
              f"(per repeat {', '.join(f'{x:.1f}' for x in fps)}); one render: {rates[-1]['calls']} draw calls, "
              f"{rates[-1]['triangles']:,} triangles, {rates[-1]['points']:,} points")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", type=Path, default=ROOT / "scenes" / "high_clutter.yaml")
    parser.add_argument("--seed", type=int, default=0, help="the plan's seed")
    parser.add_argument("--iterations", type=int, default=5000, help="the plan's iteration budget (reproducible)")
    parser.add_argument("--frames", type=int, default=200, help="render_time calls per sweep")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rate", type=float, default=30.0, help="frames per second of a sweep (0: back to back)")
    parser.add_argument("--tree-nodes", type=int, default=20000)
    parser.add_argument("--chunk", type=int, default=500, help="tree nodes per batch, as a plan streams them")
    parser.add_argument("--client", choices=("chromium", "protocol", "none"), default="chromium")
    parser.add_argument("--slider-samples", type=int, default=30, help="typed times per case (Chromium; 0: none)")
    parser.add_argument("--profile", action="store_true", help="cProfile over one more sweep with the tree")
    parser.add_argument("--breakdown", action="store_true",
                        help="Chromium: renders per second with the tree's edges, points, or all of it hidden in the page")
    args = parser.parse_args()

    import planner
    from workbench.app import free_port, serve

    scene_path = args.scene.resolve()
    made = time.perf_counter()
    plan = solved_plan(scene_path, args.seed, args.iterations)
    made = time.perf_counter() - made
    tmp = Path(tempfile.mkdtemp(prefix="wb-scrub-"))
    app = serve(scene_path, port=free_port(), scenes=scene_path.parent, plans=tmp / "plans", block=False)
    cases = ("no tree", "tree")
    results: dict[str, list[dict]] = {c: [] for c in cases}
    rates: dict[str, list[dict]] = {c: [] for c in cases}
    sliders: dict[str, tuple[list[float], list[float]]] = {c: ([], []) for c in cases}
    nodes, loads = 0, [os.getloadavg()[0]]
    try:
        if not app.wait_warm(300):
            raise SystemExit("the job process did not warm up within 300 s")
        robot = planner.build_robot(plan.scene)
        times = np.linspace(0.0, plan.states[-1].t, args.frames)
        with connected(app, args.client, tmp) as page:
            with app.lock:
                app.show_plans([plan])
            if page is not None:
                page.wait_for_timeout(2000)
            for r in range(args.repeats):
                for case in cases:
                    if case == "tree":
                        batches = tree_batches(plan, robot, args.tree_nodes, args.chunk, args.seed + r)
                        nodes = draw_tree(app, batches, page)
                    else:
                        clear_tree(app, page)
                    results[case].append(sweep(app, times, args.rate, page))
                    if page is not None:
                        rates[case].append(throughput(page))
                        if r == 0 and args.slider_samples:
                            sliders[case] = slider(app, page, args.slider_samples, args.seed)
                    print(f"repeat {r + 1}, {case}: median {1000 * statistics.median(results[case][-1]['frames']):.2f} ms",
                          file=sys.stderr, flush=True)
                assert app.view.tree_size() == nodes, "the tree was removed while scrubbing"
                loads.append(os.getloadavg()[0])
            parts = breakdown(page) if args.breakdown and page is not None else []
            profiled = profile(app, times) if args.profile else ""
    finally:
        app.close()
        app.server.stop()
        shutil.rmtree(tmp, ignore_errors=True)

    print(describe())
    print(f"commit {commit()}; load average (1 min) {min(loads):.1f}-{max(loads):.1f} while measuring; client: {args.client}")
    print(f"{scene_path.name}: {plan.algorithm} plan, seed {args.seed}, {len(plan.states)} states, "
          f"{plan.states[-1].t:.1f} s long, {plan.stats.iterations} iterations ({made:.1f} s to plan)")
    print(f"{args.repeats} repeats x {args.frames} frames swept over the plan at "
          f"{f'{args.rate:g} frames/s' if args.rate > 0 else 'full speed'}; tree: {nodes:,} nodes "
          f"(the plan's own {len(plan.tree):,}, grown; batches of {args.chunk}, edges, dimmed); target < 30 ms")
    browser = args.client == "chromium"
    for case in cases:
        report(case if case == "no tree" else f"{nodes:,} nodes", results[case], browser, rates[case])
    for case, (drawn, presented) in sliders.items():
        if drawn:
            print(f"  Time typed in the page, {case:7s} -> new arm pose drawn {ms(drawn)}; -> next page frame "
                  f"{ms(presented)} ({len(drawn)} times)")
    if parts:
        print("  the page asked to render every frame with the tree drawn, parts of it hidden in the page only "
              "(median of interleaved rounds):")
        for label, fps, (calls, triangles, points) in parts:
            print(f"    {label:18s} {statistics.median(fps):5.1f} renders/s  ({', '.join(f'{x:.1f}' for x in fps)}; "
                  f"{calls} draw calls, {triangles:,} triangles, {points:,} points)")
    if profiled:
        print("\ncProfile, render_time with the tree drawn (cumulative):\n" + profiled)


if __name__ == "__main__":
    main()
