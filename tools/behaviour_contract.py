"""The behaviour contract of a refactoring: plan files that must stay byte-identical.

``write DIR`` plans every shipped scene (and ``tests/data/first_push.yaml``) with every planner
on a fixed seed and an *iteration* budget (time budgets are not reproducible), shortcuts one
solved plan with a fixed number of attempts, and saves each result as a plan file in DIR. The search
tree (which a plan file does not hold) is written beside each as a digest. The wall-clock fields (``plan_time``, ``stats.shortcut_time``) are set to 0 before saving, since
they differ from run to run; everything else is what the planner computed.

``compare A B`` says whether two such folders hold byte-identical files.

Run it before a change that must not alter behaviour, and again after it, on the same machine::

    python tools/behaviour_contract.py write /tmp/before
    ...change the code...
    python tools/behaviour_contract.py write /tmp/after
    python tools/behaviour_contract.py compare /tmp/before /tmp/after
"""

from __future__ import annotations

import argparse
import dataclasses
import filecmp
import hashlib
import json
import sys
import time
from pathlib import Path

import planner

ROOT = Path(__file__).resolve().parent.parent
ITERATIONS = {"pc_rrt": 250, "static_rrt": 250, "darrt": 120, "ompl_rrt": 600}
SEED = 7


def _scenes() -> list[Path]:
    return list(planner.shipped_scenes()) + [ROOT / "tests" / "data" / "first_push.yaml"]


def _zero_times(result):
    stats = result.stats
    if stats.shortcut is not None:
        stats = dataclasses.replace(stats, shortcut=dataclasses.replace(stats.shortcut, time=0.0))
    return dataclasses.replace(result, plan_time=0.0, stats=stats)


def _tree_digest(result) -> dict:
    """The search tree, which plan files do not hold, as a digest: a failed plan is compared too."""
    tree, stats = result.tree, result.stats.to_dict()
    if tree is None:
        return {"tree": None, "stats": stats}
    h = hashlib.sha256()
    for key in ("q", "poses", "parent"):
        h.update(key.encode())
        h.update(getattr(tree, key).tobytes())
    return {"tree": {"nodes": len(tree), "sha256": h.hexdigest()}, "stats": stats}


def write(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for path in _scenes():
        scene = planner.load_scene(path)
        for algorithm, iterations in ITERATIONS.items():
            started = time.perf_counter()
            result = planner.plan(scene, algorithm, time_budget=3600.0, max_iterations=iterations, seed=SEED)
            planner.save_plan(_zero_times(result), out / f"{scene.name}.{algorithm}.json")
            (out / f"{scene.name}.{algorithm}.tree.json").write_text(json.dumps(_tree_digest(result), indent=1, default=str))
            print(f"{scene.name:14s} {algorithm:10s} success={result.success!s:5s} states={len(result.states):4d} "
                  f"({time.perf_counter() - started:.1f} s)", flush=True)
    first = planner.load_scene(ROOT / "tests" / "data" / "first_push.yaml")
    solved = planner.plan(first, "pc_rrt", time_budget=3600.0, max_iterations=400, seed=0)
    assert solved.success, "first_push.yaml is expected to be solved within 400 iterations"
    short = planner.shortcut(first, solved, time_budget=3600.0, max_attempts=40, seed=SEED)
    planner.save_plan(_zero_times(solved), out / "first_push.solved.json")
    planner.save_plan(_zero_times(short), out / "first_push.shortcut.json")
    print(f"first_push     shortcut   {short.stats.shortcut.path_length_joint_before:.4f} -> "
          f"{short.stats.path_length_joint:.4f} rad")


def compare(a: Path, b: Path) -> int:
    names = sorted({p.name for p in a.glob("*.json")} | {p.name for p in b.glob("*.json")})
    bad = [n for n in names if not ((a / n).is_file() and (b / n).is_file() and filecmp.cmp(a / n, b / n, shallow=False))]
    for n in bad:
        print(f"DIFFERENT: {n}")
    print(f"{len(names) - len(bad)} of {len(names)} plan files byte-identical")
    return 1 if bad or not names else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    w = sub.add_parser("write")
    w.add_argument("out", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = parser.parse_args()
    if args.cmd == "write":
        write(args.out)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
