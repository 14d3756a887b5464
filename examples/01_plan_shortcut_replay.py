"""Plan a rearrangement, shortcut it and replay it through the physics, from Python.

Shows:

* loading a shipped scene and planning with the paper's planner (``pc_rrt``), with a progress
  report printed about twice a second;
* the plan's typed statistics, shortcutting it (the paper's Sec. IV) and saving it as a plan file;
* replaying the saved plan's actions through the physics and comparing with its stored states
  (the physics is deterministic: they agree to the last bit).

Run it: ``python examples/01_plan_shortcut_replay.py [--scene scenes/low_clutter.yaml] [--budget 60]``
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import planner


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", type=Path, default=planner.scenes_dir() / "low_clutter.yaml")
    parser.add_argument("--budget", type=float, default=60.0, help="planning time budget in seconds")
    parser.add_argument("--shortcut-budget", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    scene = planner.load_scene(args.scene)
    print(f"planning {scene.name} with {planner.planner_info('pc_rrt').label} for up to {args.budget:g} s")
    result = planner.plan(scene, "pc_rrt", time_budget=args.budget, seed=args.seed, progress=print)
    s = result.stats
    print(f"{'solved' if result.success else 'not solved: ' + result.why()} after {result.plan_time:.1f} s; "
          f"{s.iterations} iterations, {s.tree_size} nodes, {s.physics_steps} physics steps")
    if not result.success:
        return

    short = planner.shortcut(scene, result, time_budget=args.shortcut_budget, seed=args.seed, progress=print)
    before = short.stats.shortcut
    print(f"shortcut: manipulator path {before.path_length_joint_before:.2f} -> {short.stats.path_length_joint:.2f} rad "
          f"({before.accepted} of {before.attempts} shortcuts kept)")

    with tempfile.TemporaryDirectory() as folder:
        path = planner.save_plan(short, Path(folder) / "plan.json")
        loaded = planner.load_plan(path)
        states = planner.replay(loaded.scene, loaded)
        worst = max(float(np.abs(a.poses - b.poses).max()) for a, b in zip(states, loaded.states))
        print(f"replayed {len(states)} states from {path.name}: largest object difference {worst:.1e} m")


if __name__ == "__main__":
    main()
