"""The behaviour contract: digests of what every planner computes, committed and checked by the suite.

Every registered planner plans every shipped scene on a fixed seed and an *iteration* budget (a
time budget is not reproducible), in one search, and one solved plan is shortcut with a fixed number
of attempts. Each case is kept as digests: the plan (its states, actions and outcome) and the search
tree (its nodes and parents), with the statistics that are counts or lengths (not times) in the clear.
``tests/data/behaviour_contract.json`` holds them; ``tests/test_behaviour_contract.py`` computes them
again and compares. A change of behaviour is then a deliberate re-baselining::

    python tools/behaviour_contract.py baseline      # rewrites tests/data/behaviour_contract.json
    git commit -m "Behaviour contract re-baselined: <why the plans changed>" tests/data/behaviour_contract.json

``check`` compares without writing and lists the cases that differ (exit 1 if any).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import planner

ROOT = Path(__file__).resolve().parent.parent
CONTRACT = ROOT / "tests" / "data" / "behaviour_contract.json"
SEED = 7
ITERATIONS = {"push_rrt": 400, "robust_push_rrt": 400, "pc_rrt": 400, "static_rrt": 800, "darrt": 80, "ompl_rrt": 1500}
"""Iterations per planner: at most a few seconds a case on the compiled engine."""
SHORTCUT = ("low_clutter", "push_rrt", 1, 300, 40)
"""(scene, planner, seed, iterations, attempts) of the shortcut case: a plan solved within its budget."""
ROUND_OFF = {"darrt": "its pushes' inverse kinematics runs on Pinocchio (libm's sin and cos) and LAPACK (OpenBLAS "
                      "picks its kernels by CPU): the arm's path differs by round-off from one CPU to another"}
"""Planners whose arm path is compared to :data:`ARM_TOLERANCE` rather than to the bit, and why; their tree, their
counts and their objects' path are still compared to the bit."""
ARM_TOLERANCE = 1e-12
"""rad, and relative for path lengths: measured differences were up to 6.4e-15 rad (a generic OpenBLAS kernel) and
1.3e-15 rad (glibc's non-FMA libm)."""


def _floats(h: Any, values: Any) -> None:
    h.update(np.ascontiguousarray(values, dtype=np.float64).tobytes())


def plan_digest(result: planner.PlanResult) -> str:
    """sha256 of a plan's outcome, states (time, q, poses, contacts) and actions, to the bit."""
    h = hashlib.sha256()
    h.update(f"{result.success}|{result.reason.value}|{result.detail}|{len(result.states)}|{len(result.actions)}".encode())
    for s in result.states:
        _floats(h, [s.t])
        _floats(h, s.q)
        _floats(h, s.poses)
        h.update(repr(s.contacts).encode())
    for a in result.actions:
        _floats(h, [*a.action.velocity, a.action.yaw_rate, a.action.duration, *a.action.nullspace])
        h.update(f"{a.start}|{a.end}".encode())
    return h.hexdigest()


def objects_digest(result: planner.PlanResult) -> str:
    """sha256 of a plan's outcome and its objects' path (poses and contacts), to the bit."""
    h = hashlib.sha256()
    h.update(f"{result.success}|{result.reason.value}|{len(result.states)}".encode())
    for s in result.states:
        _floats(h, s.poses)
        h.update(repr(s.contacts).encode())
    return h.hexdigest()


def tree_digest(result: planner.PlanResult) -> dict | None:
    """The search tree (which a plan file does not hold): its size and sha256 of its nodes and parents."""
    tree = result.tree
    if tree is None:
        return None
    h = hashlib.sha256()
    for key in ("q", "poses", "parent"):
        h.update(key.encode())
        h.update(np.ascontiguousarray(getattr(tree, key)).tobytes())
    return {"nodes": len(tree), "sha256": h.hexdigest()}


def _stats(result: planner.PlanResult) -> dict:
    stats = result.stats.to_dict()
    stats.pop("shortcut", None)
    return {k: v for k, v in stats.items() if "time" not in k}


def case_digest(result: planner.PlanResult) -> dict:
    """What the contract keeps of one case."""
    out = {"success": bool(result.success), "states": len(result.states), "plan": plan_digest(result),
           "objects": objects_digest(result), "tree": tree_digest(result), "stats": _stats(result)}
    if result.states:
        picks = np.linspace(0, len(result.states) - 1, 8).astype(int)
        out["arm_samples"] = [np.asarray(result.states[i].q, dtype=float).tolist() for i in picks]
    if result.states:
        out["final_poses_um"] = np.round(result.states[-1].poses * 1e6).astype(int).tolist()   # readable, to 1 um
    return out


def cases() -> list[tuple[str, str, int, int]]:
    """(scene, planner, seed, iterations) for every registered planner and shipped scene."""
    return [(path.stem, algorithm, SEED, ITERATIONS.get(algorithm, 150))
            for path in planner.shipped_scenes() for algorithm in planner.planner_names()]


def run_case(scene: str, algorithm: str, seed: int, iterations: int) -> dict:
    result = planner.plan(planner.load_scene(planner.scenes_dir() / f"{scene}.yaml"), algorithm, seed=seed,
                          time_budget=3600.0, max_iterations=iterations, workers=1)
    return case_digest(result)


def run_shortcut() -> dict:
    scene_name, algorithm, seed, iterations, attempts = SHORTCUT
    scene = planner.load_scene(planner.scenes_dir() / f"{scene_name}.yaml")
    solved = planner.plan(scene, algorithm, seed=seed, time_budget=3600.0, max_iterations=iterations, workers=1)
    if not solved.success:
        raise RuntimeError(f"the shortcut case, {scene_name} {algorithm} seed {seed}, is not solved in {iterations} "
                           "iterations: pick another in tools/behaviour_contract.py")
    short = planner.shortcut(scene, solved, time_budget=3600.0, max_attempts=attempts, seed=SEED)
    return case_digest(short)


def key(case: tuple) -> str:
    return " ".join(map(str, case))


def contract(progress: bool = False) -> dict:
    """Every case's digests, as the committed file holds them."""
    out: dict[str, Any] = {"seed": SEED, "iterations": ITERATIONS, "cases": {}}
    for case in cases():
        started = time.perf_counter()
        out["cases"][key(case)] = run_case(*case)
        if progress:
            print(f"{key(case):34s} {out['cases'][key(case)]['states']:4d} states ({time.perf_counter() - started:.1f} s)",
                  flush=True)
    out["cases"]["shortcut " + key(SHORTCUT)] = run_shortcut()
    return out


def _close(a: Any, b: Any) -> bool:
    """Equal, numbers within :data:`ARM_TOLERANCE` (relative above 1)."""
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) <= ARM_TOLERANCE * max(1.0, abs(a))
    return a == b


def differences(expected: dict, actual: dict) -> list[str]:
    """One line per case whose digests differ (or that one side lacks). A :data:`ROUND_OFF` planner's arm path
    (``plan``, ``arm_samples``, ``stats``' lengths) is compared to :data:`ARM_TOLERANCE`, the rest to the bit."""
    lines = []
    for name in sorted(set(expected["cases"]) | set(actual["cases"])):
        a, b = expected["cases"].get(name), actual["cases"].get(name)
        if a == b:
            continue
        if a is None or b is None:
            lines.append(f"{name}: {'new' if a is None else 'gone'}")
            continue
        loose = name.split()[1] in ROUND_OFF if not name.startswith("shortcut") else False
        parts = [k for k in sorted(set(a) | set(b))
                 if not (loose and k == "plan") and not (_close(a.get(k), b.get(k)) if loose else a.get(k) == b.get(k))]
        if not parts:
            continue
        lines.append(f"{name}: {', '.join(parts)} differ (states {a.get('states')} -> {b.get('states')})")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    sub.add_parser("baseline", help=f"compute the contract and write it to {CONTRACT.relative_to(ROOT)}")
    sub.add_parser("check", help="compute the contract and compare it with the committed one")
    args = parser.parse_args()
    actual = contract(progress=True)
    if args.cmd == "baseline":
        CONTRACT.write_text(json.dumps(actual, indent=1) + "\n")
        print(f"wrote {CONTRACT}")
        return 0
    lines = differences(json.loads(CONTRACT.read_text()), actual)
    print("\n".join(lines) or f"all {len(actual['cases'])} cases as committed")
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())
