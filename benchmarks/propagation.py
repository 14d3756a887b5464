"""Constrained-propagation throughput, both engines side by side, and nearest-neighbour cost at 100,000 nodes.

    .venv/bin/python benchmarks/propagation.py

* steps per second of :meth:`planner.Propagator.propagate` (Alg. 2: Jacobian pseudoinverse,
  nullspace, projection onto the push plane, pushing physics, validity) on the compiled engine (a
  whole action in one call, the Python ``Propagation`` built around it included) and on the
  reference engine, in free space (random actions from the start of high_clutter.yaml, touching
  nothing) and while pushing (the hand driving straight through the green box of low_clutter.yaml);
* the RRT's nearest-neighbour query (weighted metric over preallocated arrays) at 1,000,
  10,000 and 100,000 nodes of seven_objects.yaml's state (7 joints, 7 objects).

Beside each propagation figure: the same propagations with the python-fcl back end (that of
plans made before issue #12), and issue #12's floor, one ``pin.computeCollisions`` per step
(forward kinematics included) over every pair at the step's contact margin, at the configurations
the propagation passed through.

One core, median of 5 repeats.
"""


from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe, median_seconds  # noqa: E402

from planner import load_scene, scenes_dir  # noqa: E402
import pinocchio as pin  # noqa: E402

from planner import CollisionBackend, PhysicsSettings  # noqa: E402
from planner.physics import Engine, PushingModel  # noqa: E402
from planner.planning.metric import Metric  # noqa: E402
from planner.planning.propagation import Action, Propagator  # noqa: E402
from planner.planning.settings import ActionBounds  # noqa: E402
from planner.planning.rrt import Tree  # noqa: E402


def floor_rate(prop: Propagator, configurations: list[np.ndarray]) -> float:
    """Steps per second of the floor: one pin.computeCollisions over every pair per configuration."""
    world = prop.model.world
    pairs = world._pairs
    gm, gd = pairs.gm, pairs._geometry_data(prop.model.settings.margin)
    model, data = world.robot.model, world.robot.model.createData()
    t = median_seconds(lambda: [pin.computeCollisions(model, data, gm, gd, q, False) for q in configurations], 5)
    return len(configurations) / t


def reference(scene) -> Propagator:
    return Propagator(scene, PushingModel(scene, settings=PhysicsSettings(engine=Engine.REFERENCE)))


def legacy(scene) -> Propagator:
    return Propagator(scene, PushingModel(scene, settings=PhysicsSettings(collision_backend=CollisionBackend.FCL, engine=Engine.REFERENCE)))


def main() -> None:
    print(f"machine: {describe()}")
    scene = load_scene(scenes_dir() / "high_clutter.yaml")
    prop = Propagator(scene)
    q0, p0 = np.asarray(scene.robot.start), scene.start_poses()
    rng = np.random.default_rng(0)
    free = []
    while len(free) < 20:
        a = prop.sample_action(rng, ActionBounds())
        r = prop.propagate(q0, p0, a)
        if len(r.steps) == prop.steps_of(a) and not any(s.contacts for s in r.steps):
            free.append(a)
    n_free = sum(prop.steps_of(a) for a in free)
    t = median_seconds(lambda: [prop.propagate(q0, p0, a) for a in free], 5)
    ref = reference(scene)
    t_ref = median_seconds(lambda: [ref.propagate(q0, p0, a) for a in free], 5)
    old = legacy(scene)
    t_old = median_seconds(lambda: [old.propagate(q0, p0, a) for a in free], 5)
    passed = [s.q for a in free for s in prop.propagate(q0, p0, a).steps]
    f = floor_rate(ref, passed)
    print(f"propagation, free space:   compiled {n_free / t:8.0f} steps/s ({1e6 * t / n_free:.1f} us/step, {n_free} steps); "
          f"reference {n_free / t_ref:.0f}/s ({t_ref / t:.1f}x slower); python-fcl {n_free / t_old:.0f}/s; "
          f"floor {f:.0f}/s ({f * t / n_free:.2f}x the compiled)")
    # Where a free-space step's time goes: the engine's whole-action call, the same joint path given to the engine
    # (its physics and validity only), and the rest (Propagator's Python: one PropagatedStep per step).
    # Timed in turns (a busy machine slows all three alike), median of 15 rounds.
    eng = prop.engine
    paths = [np.vstack([q0] + [s.q for s in prop.propagate(q0, p0, a).steps]) for a in free]
    whole = lambda: [prop.propagate(q0, p0, a) for a in free]  # noqa: E731
    call = lambda: [eng.propagate(prop.plane, q0, p0, a.velocity, a.yaw_rate, a.nullspace,  # noqa: E731
                                  prop.steps_of(a)) for a in free]
    path = lambda: [eng.follow(qs, p0) for qs in paths]  # noqa: E731
    rounds = [[median_seconds(f, 1) for f in (whole, call, path)] for _ in range(15)]
    t, t_raw, t_path = (float(np.median([r[k] for r in rounds])) for k in range(3))
    us = 1e6 / n_free
    print(f"free-space step split:     {us * t:.1f} us = the physics on the joint path {us * t_path:.1f} us + Alg. 2's "
          f"next configuration (Jacobian, eigh, projection, speed check) {us * (t_raw - t_path):.1f} us + Python "
          f"around the call {us * (t - t_raw):.1f} us")

    low = load_scene(scenes_dir() / "low_clutter.yaml")
    lp = Propagator(low)
    target = low.start_poses()[0]
    robot = lp.robot
    start = np.array([target[0] - 0.04 - 0.02 - 0.002, target[1], low.push_plane_z])
    q = None
    for seed in [np.asarray(low.robot.start)] + [robot.random_configuration(np.random.default_rng(i)) for i in range(60)]:
        q, ok = robot.inverse_kinematics("hand", start, seed, axes=[((1, 0, 0), (0, 0, 1)), ((0, 1, 0), (1, 0, 0))],
                                         tolerance=1e-10, max_iterations=400)
        if ok and lp.model.world.is_valid(q, low.start_poses()):
            break
    push = Action((0.08, 0.0), 0.0, 0.5, (0.0,) * 7)
    r = lp.propagate(q, low.start_poses(), push)
    pushing = sum(1 for s in r.steps if s.contacts)
    t = median_seconds(lambda: lp.propagate(q, low.start_poses(), push), 5)
    ref = reference(low)
    r_ref = ref.propagate(q, low.start_poses(), push)
    t_ref = median_seconds(lambda: ref.propagate(q, low.start_poses(), push), 5)
    old = legacy(low)
    t_old = median_seconds(lambda: old.propagate(q, low.start_poses(), push), 5)
    f = floor_rate(ref, [s.q for s in r.steps])
    n, n_ref = len(r.steps), len(r_ref.steps)
    print(f"propagation, pushing:      compiled {n / t:8.0f} steps/s ({1e6 * t / n:.1f} us/step, "
          f"{n} steps, {pushing} in contact; ended: {r.reason or r.end}); reference {n_ref / t_ref:.0f}/s "
          f"({(n / t) / (n_ref / t_ref):.1f}x slower); python-fcl {n_ref / t_old:.0f}/s; floor {f:.0f}/s "
          f"({f * t / n:.2f}x the compiled)")

    seven = load_scene(scenes_dir() / "seven_objects.yaml")
    m = len(seven.objects)
    metric = Metric(1.0, np.ones(m), 0.05)
    qs = [rng.uniform(-2, 2, 7) for _ in range(20)]
    ps = [rng.uniform(-1, 1, (m, 3)) for _ in range(20)]
    for n in (1_000, 20_000, 100_000):
        for share in (1.0, 0.5):
            # A tree whose nodes have their own object arrangement with probability ``share`` (1: every
            # node, the worst case; real trees: 0.28 of pc_rrt's nodes on high_clutter, 0.51 of push_rrt's)
            tree = Tree(7, m, capacity=n)
            tree.add(rng.uniform(-2, 2, 7), rng.uniform(-1, 1, (m, 3)), -1, None)
            parents = rng.integers(0, np.arange(1, n))
            own = rng.uniform(size=n) < share
            for i in range(1, n):
                parent = int(parents[i - 1])
                tree.add(rng.uniform(-2, 2, 7), rng.uniform(-1, 1, (m, 3)) if own[i] else tree.poses[parent], parent, None)
            t_linear = median_seconds(lambda: [int(np.argmin(metric.distances(tree.q[:n], tree.poses[:n], a, b, tree.scratch())))
                                               for a, b in zip(qs, ps)], 5)
            t_tree = median_seconds(lambda: [tree.nearest(metric, a, b) for a, b in zip(qs, ps)], 5)
            print(f"nearest neighbour, {n:>7,d} nodes, {tree.n_layouts / n:4.0%} own arrangements: "
                  f"{1e3 * t_tree / 20:7.2f} ms per query (every node's full metric: {1e3 * t_linear / 20:.2f} ms)")


if __name__ == "__main__":
    main()
