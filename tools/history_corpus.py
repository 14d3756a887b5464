"""Write the plan files of one release of the physics, for ``tests/data/plans_history/``.

Run with an earlier commit's ``planner`` first on the path (a ``git archive`` of it, with its
``scenes/`` and ``static/``), from that folder, so that the plan files are what that release wrote::

    git archive 22d88e1 planner static scenes tests/data | tar -x -C /tmp/r
    cd /tmp/r && PYTHONPATH=/tmp/r python /work/main/tools/history_corpus.py write OUT --release 22d88e1

``write`` plans three shipped scenes with every planner the release has, on one fixed seed and an
*iteration* budget (a time budget is not reproducible), with one search (no race), and
shortcuts the first solved ``pc_rrt`` plan with a fixed number of attempts. Each file is then
replayed in a fresh process of the same release (``python -m planner.cli replay``); the manifest
``OUT/manifest.json`` records each file's answer there, so that a file its own release could not
replay is known as such. Only the API every release since 22d88e1 has is used:
``load_scene``, ``plan``, ``shortcut``, ``save_plan``.
"""

from __future__ import annotations

import argparse
import gzip
import hashlib
import inspect
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import planner

SCENES = ("low_clutter", "table_edge", "high_clutter")
ITERATIONS = {"pc_rrt": 400, "push_rrt": 400, "static_rrt": 400, "darrt": 150, "ompl_rrt": 1500}
SEEDS = (0, 1, 2)


def _algorithms() -> list[str]:
    if hasattr(planner, "planner_names"):
        return list(planner.planner_names())
    if hasattr(planner, "planners"):
        return [p if isinstance(p, str) else p.name for p in planner.planners()]
    return list(planner.ALGORITHMS)


def _plan(scene, algorithm: str, seed: int):
    kwargs = {"time_budget": 3600.0, "max_iterations": ITERATIONS.get(algorithm, 400), "seed": seed}
    if "workers" in inspect.signature(planner.plan).parameters:
        kwargs["workers"] = 1
    return planner.plan(scene, algorithm, **kwargs)


def _replay_fresh(path: Path) -> dict:
    """The release's own answer for the file, from a process that has done nothing else."""
    run = subprocess.run([sys.executable, "-m", "planner.cli", "replay", str(path)], capture_output=True, text=True,
                         timeout=1800)
    return {"exit": run.returncode, "output": " / ".join(line for line in run.stdout.splitlines() if line)}


def _together(result) -> int:
    return sum(int(np.count_nonzero(np.any(a.poses != b.poses, axis=1)) >= 2) for a, b in zip(result.states, result.states[1:]))


def write_multi(out: Path, release: str) -> None:
    """Plans in which several objects move at once, added to OUT: pc_rrt's (and push_rrt's where the release has it)
    in ``tests/data/two_in_a_row.yaml``, where the target pushes a box on its way to the goal."""
    path = out / "manifest.json"
    manifest = json.loads(path.read_text())["files"] if path.exists() else {}
    algorithms = _algorithms()
    for name in ("two_in_a_row",):
        scene = planner.load_scene(Path(__file__).resolve().parent.parent / "tests" / "data" / f"{name}.yaml")
        for algorithm in [a for a in ("pc_rrt", "push_rrt") if a in algorithms]:
            for seed in range(6):
                result = _plan(scene, algorithm, seed)
                if result.success and _together(result) > 0:
                    file = out / f"{name}.{algorithm}.multi.json"
                    planner.save_plan(result, file)
                    manifest[file.name] = {"scene": name, "algorithm": algorithm, "seed": seed, "success": True,
                                           "states": len(result.states), "own_replay": _replay_fresh(file)}
                    print(release, file.name, manifest[file.name], flush=True)
                    break
    path.write_text(json.dumps({"release": release, "files": manifest}, indent=1) + "\n")


def write(out: Path, release: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    manifest: dict[str, dict] = {}
    algorithms = _algorithms()
    first_solved = None
    for name in SCENES:
        scene = planner.load_scene(Path("scenes") / f"{name}.yaml")
        for algorithm in algorithms:
            for seed in SEEDS:
                started = time.perf_counter()
                result = _plan(scene, algorithm, seed)
                if result.success:
                    break
            file = out / f"{name}.{algorithm}.json"
            planner.save_plan(result, file)
            manifest[file.name] = {"scene": name, "algorithm": algorithm, "seed": seed, "success": bool(result.success),
                                   "states": len(result.states), "time": round(time.perf_counter() - started, 1)}
            print(release, file.name, manifest[file.name], flush=True)
            if first_solved is None and algorithm == "pc_rrt" and result.success:
                first_solved = (scene, result, name)
    if first_solved is not None:
        scene, solved, name = first_solved
        short = planner.shortcut(scene, solved, time_budget=3600.0, max_attempts=30, seed=0)
        file = out / f"{name}.pc_rrt.shortcut.json"
        planner.save_plan(short, file)
        manifest[file.name] = {"scene": name, "algorithm": "pc_rrt", "shortcut_of": f"{name}.pc_rrt.json",
                               "success": bool(short.success), "states": len(short.states)}
    for file_name, entry in manifest.items():
        entry["own_replay"] = _replay_fresh(out / file_name)
        print(release, file_name, entry["own_replay"], flush=True)
    (out / "manifest.json").write_text(json.dumps({"release": release, "files": manifest}, indent=1) + "\n")


def _moving_together(states: list[dict]) -> int:
    """Steps in which two or more objects move."""
    count = 0
    for before, after in zip(states, states[1:]):
        moved = sum(1 for a, b in zip(before["objects"], after["objects"]) if a != b)
        count += moved >= 2
    return count


def collect(folders: list[Path], into: Path) -> None:
    """Folders in the order their releases were made: a file the same as an earlier release's (states, actions and
    recorded settings alike) is left out, and its manifest entry names the one it is the same as."""
    root = Path(__file__).resolve().parent.parent
    seen: dict[str, str] = {}
    for folder in folders:
        manifest = json.loads((folder / "manifest.json").read_text())
        release = manifest["release"]
        date = subprocess.run(["git", "-C", str(root), "log", "-1", "--format=%ad", "--date=format-local:%Y-%m-%dT%H%M", release],
                              capture_output=True, text=True, check=True).stdout.strip()
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short=7", release],
                                capture_output=True, text=True, check=True).stdout.strip()
        out = into / f"{date}_{commit}"
        out.mkdir(parents=True, exist_ok=True)
        kept = {}
        for name, entry in manifest["files"].items():
            if not entry["success"]:
                continue
            text = (folder / name).read_text()
            data = json.loads(text)
            key = hashlib.sha256(json.dumps([data["states"], data["actions"], data.get("settings")]).encode()).hexdigest()
            if key in seen:
                kept[f"{name}.gz"] = dict(entry, moving_together=_moving_together(data["states"]), same_as=seen[key])
                continue
            seen[key] = f"{out.name}/{name}.gz"
            mesh = os.path.relpath(root / "static" / "meshes", out)
            text = re.sub(r'"mesh": "[^"]*?/static/meshes/', f'"mesh": "{mesh}/', text)
            (out / f"{name}.gz").write_bytes(gzip.compress(text.encode(), compresslevel=9, mtime=0))
            kept[f"{name}.gz"] = dict(entry, moving_together=_moving_together(data["states"]))
        (out / "manifest.json").write_text(json.dumps({"release": commit, "date": date, "files": kept}, indent=1) + "\n")
        print(out, len(kept), "files")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    w = sub.add_parser("write", help="write one release's plan files and their manifest")
    w.add_argument("out", type=Path)
    w.add_argument("--release", required=True, help="the commit the files are written with")
    w.add_argument("--multi", action="store_true", help="only add plans in which several objects move at once")
    c = sub.add_parser("collect", help="copy releases' solved plan files into the test corpus")
    c.add_argument("folders", type=Path, nargs="+")
    c.add_argument("--into", type=Path, required=True)
    args = parser.parse_args()
    if args.command == "write":
        (write_multi if args.multi else write)(args.out.resolve(), args.release)
    else:
        collect([f.resolve() for f in args.folders], args.into.resolve())


if __name__ == "__main__":
    main()
