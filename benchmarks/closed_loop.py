"""Closed against open loop in MuJoCo, the robustness estimate against MuJoCo, and choosing among candidates (issue #14).

Three measurements on issue #12's MuJoCo table (``results/execution/plans/``: PC-RRT plans of the
four shipped scenes and six of ``results/scenes35``), all under ``friction=0.2,mass=0.2,pose=0.005``:

* **pairs**: each plan executed ``--trials`` times open-loop and closed-loop (default settings of
  ``planner.ClosedLoopSettings``) on the *same* perturbation draws (the plan's seed, trial i: the
  draws of the table itself), so the two are compared trial by trial;
* **robust**: each plan's robustness estimate (``--samples`` replays in the planner's physics, draw i
  for replay i), set against its open-loop MuJoCo success over the trials (Spearman's rho over plans);
* **cand**: for the four shipped scenes and seeds ``0..--cases-1``: four push_rrt candidates (seeds
  10 s + 0..3, 30 s each), the first solved against the most robust (successive rejects, ``--choose``
  replays per candidate on average, on draws of seed ``case``), each executed open-loop ``--trials`` times
  under the same draws of another seed (``1000 + case``: not the worlds it was chosen on).

``--kinds pair`` runs the pairs only (the robustness estimate and the candidates do not depend on the
closed loop's settings). Every finished job is appended to ``--out`` (resumable); the summary is printed and written beside it
as Markdown. Usage::

    .venv/bin/python benchmarks/closed_loop.py [--trials 10] [--samples 20] [--cases 2] [--workers 2]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe, plan_stem  # noqa: E402

from planner.execution import STANDARD_PERTURBATION, Failure  # noqa: E402
from planner.execution.robustness import perturbation_text  # noqa: E402

PERTURB = perturbation_text(STANDARD_PERTURBATION)
MISS_LABELS = {Failure.FELL_OFF: "an object fell", Failure.TOPPLED: "an object toppled",
               Failure.NO_PLAN: "a replan found nothing"}
"""How the summary names a closed-loop trial's early failure (``failure`` in a row: a :class:`Failure` value)."""
SHIPPED = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]


def _plan_meta(path: Path) -> tuple[str, int]:
    name, _, seed = plan_stem(path).rpartition("_seed")
    return name, int(seed)


def _changed(cls, changes: str, option: str):
    """``cls()`` with ``field=value,...`` (numbers, true/false) applied; a bad field stops the run."""
    import json
    from dataclasses import fields, replace

    value, known = cls(), {f.name for f in fields(cls)}
    for item in filter(None, (x.strip() for x in changes.split(","))):
        key, _, text = item.partition("=")
        if key not in known:
            raise SystemExit(f"error: {option}: unknown field {key!r} ({', '.join(sorted(known))})")
        value = replace(value, **{key: json.loads(text)})
    return value


def loop_settings(changes: str):
    """``planner.ClosedLoopSettings`` with ``field=value,...`` (numbers, true/false) applied."""
    from planner.execution import ClosedLoopSettings

    loop = _changed(ClosedLoopSettings, changes, "--loop")
    loop.check()
    return loop


def execution_settings(changes: str):
    """``planner.ExecutionSettings`` with ``field=value,...`` applied: the servos of *both* modes of a pair."""
    from planner.execution import ExecutionSettings

    return _changed(ExecutionSettings, changes, "--exec")


def pair_job(plan_file: str, trial: int, changes: str = "", exec_changes: str = "") -> dict:
    import planner
    from planner.execution import execute_closed_loop
    from planner.execution import execute_plan, parse_perturbation

    plan = planner.load_plan(plan_file)
    name, seed = _plan_meta(Path(plan_file))
    p = parse_perturbation(PERTURB)
    servos = execution_settings(exec_changes)
    opened = execute_plan(plan, perturbation=p, seed=seed, trial=trial, settings=servos)
    started = time.perf_counter()
    closed = execute_closed_loop(plan, perturbation=p, seed=seed, trial=trial, loop=loop_settings(changes),
                                 settings=servos)
    c = closed.corrections
    return {"kind": "pair", "scene": name, "seed": seed, "trial": trial, "open": opened.success,
            "open_miss_cm": round(100 * opened.goal_distance, 2), "closed": closed.success,
            "closed_miss_cm": round(100 * closed.goal_distance, 2), "repairs": c.repairs, "replans": c.replans,
            "retreats": c.retreats, "planning_time": c.planning_time,
            "failure": None if closed.failure is None else closed.failure.value, "failure_detail": closed.failure_detail,
            "events": [e.kind.value for e in c.events], "closed_wall": time.perf_counter() - started}


def robust_job(plan_file: str, samples: int) -> dict:
    import planner
    from planner.execution import parse_perturbation
    from planner.execution.robustness import estimate_robustness

    plan = planner.load_plan(plan_file)
    name, seed = _plan_meta(Path(plan_file))
    r = estimate_robustness(plan, samples, perturbation=parse_perturbation(PERTURB), seed=seed)
    return {"kind": "robust", "scene": name, "seed": seed, "samples": r.samples, "successes": r.successes,
            "estimate": r.estimate}


def candidates_job(scene_name: str, case: int, trials: int, choose: int) -> dict:
    import planner
    from planner.execution import execute_plan, parse_perturbation
    from planner.execution.robustness import choose_robust_plan

    scene = planner.load_scene(ROOT / "scenes" / f"{scene_name}.yaml")
    p = parse_perturbation(PERTURB)
    plans = [planner.plan(scene, "push_rrt", time_budget=30, seed=10 * case + c, workers=1) for c in range(4)]
    solved = [x for x in plans if x.success]
    row = {"kind": "cand", "scene": scene_name, "case": case, "solved": len(solved), "trials": trials}
    if not solved:
        return row
    first = solved[0]
    chosen = choose_robust_plan(plans, choose, perturbation=p, seed=case)

    def successes(plan) -> int:  # other worlds than the ones the choice was made on
        return sum(execute_plan(plan, perturbation=p, seed=1000 + case, trial=i).success for i in range(trials))

    row.update(first_seed=first.seed, chosen_seed=chosen.seed, first=successes(first),
               estimates=chosen.stats.planner.get("candidate_estimates"))
    row["chosen"] = row["first"] if chosen.seed == first.seed else successes(chosen)
    return row


def summary(rows: list[dict]) -> list[str]:
    from scipy.stats import spearmanr

    out = []
    pairs = [r for r in rows if r["kind"] == "pair"]
    if pairs:
        out += ["| scene | plans | trials | open-loop | closed-loop | repairs | replans | retreats | median planning s per trial |",
                "|---|---|---|---|---|---|---|---|---|"]
        scenes = list(dict.fromkeys(r["scene"] for r in pairs))
        for name in scenes + ["**all**"]:
            sel = [r for r in pairs if r["scene"] == name or name == "**all**"]
            plans = len({(r["scene"], r["seed"]) for r in sel})
            out.append(f"| {name} | {plans} | {len(sel)} | {sum(r['open'] for r in sel)}/{len(sel)} | "
                       f"{sum(r['closed'] for r in sel)}/{len(sel)} | {sum(r['repairs'] for r in sel)} | "
                       f"{sum(r['replans'] for r in sel)} | {sum(r.get('retreats', 0) for r in sel)} | "
                       f"{statistics.median(r['planning_time'] for r in sel):.1f} |")
        both = sum(r["open"] and r["closed"] for r in pairs)
        only_closed = sum(r["closed"] and not r["open"] for r in pairs)
        only_open = sum(r["open"] and not r["closed"] for r in pairs)
        reasons = [r["failure_detail"] for r in pairs if r.get("failure_detail")]
        out += ["", f"trial by trial: both {both}, closed only {only_closed}, open only {only_open}, neither "
                    f"{len(pairs) - both - only_closed - only_open}; closed-loop trials that gave up: {len(reasons)}"
                    + (f" (e.g. {reasons[0]})" if reasons else "")]
        misses: dict[str, int] = {}
        for r in pairs:
            if not r["closed"]:
                why = MISS_LABELS.get(r["failure"]) or ("a bound, then open-loop" if r["events"] and r["events"][-1] == "limit"
                                                        else "missed at the end")
                misses[why] = misses.get(why, 0) + 1
        out += ["", "closed-loop misses: " + (", ".join(f"{k} {v}" for k, v in sorted(misses.items(), key=lambda kv: -kv[1]))
                                               or "none")]
    robust = {(r["scene"], r["seed"]): r["estimate"] for r in rows if r["kind"] == "robust"}
    if robust and pairs:
        xs, ys = [], []
        for key, est in robust.items():
            sel = [r for r in pairs if (r["scene"], r["seed"]) == key]
            if sel:
                xs.append(est)
                ys.append(sum(r["open"] for r in sel) / len(sel))
        if len(xs) >= 3:
            rho, p = spearmanr(xs, ys)
            out += ["", f"robustness estimate against MuJoCo open-loop success, over {len(xs)} plans: Spearman rho = "
                        f"{rho:.2f} (p = {p:.3g})"]
    cands = [r for r in rows if r["kind"] == "cand" and "first" in r]
    if cands:
        t = sum(r["trials"] for r in cands)
        out += ["", f"most robust of 4 candidates against the first solution, {len(cands)} cases, open-loop: "
                    f"{sum(r['chosen'] for r in cands)}/{t} against {sum(r['first'] for r in cands)}/{t} "
                    f"(the chosen one was not the first in {sum(r['chosen_seed'] != r['first_seed'] for r in cands)} cases)"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--cases", type=int, default=2, help="seeds per shipped scene for the candidates (0: none)")
    parser.add_argument("--choose", type=int, default=10, help="replays per candidate when choosing")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--plans", type=Path, default=ROOT / "results" / "execution" / "plans")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "execution" / "closed_loop.jsonl")
    parser.add_argument("--kinds", default="pair,robust,cand", help="which measurements (default all three)")
    parser.add_argument("--loop", default="", help="closed-loop settings changed, field=value,... (e.g. replan_iterations=8000)")
    parser.add_argument("--exec", default="", help="execution settings of both modes changed, field=value,... "
                        "(e.g. velocity_blend=0.1)")
    args = parser.parse_args()
    kinds = set(args.kinds.split(","))
    loop_settings(args.loop)   # refuse a bad --loop or --exec before any job
    execution_settings(args.exec)
    rows = [json.loads(x) for x in args.out.read_text().splitlines() if x.strip()] if args.out.exists() else []
    done = {json.dumps([r["kind"], r.get("scene"), r.get("seed", r.get("case")), r.get("trial")]) for r in rows}
    jobs = []
    plan_files = sorted([*args.plans.glob("*.json"), *args.plans.glob("*.json.gz")])
    for f in plan_files:
        name, seed = _plan_meta(f)
        if "robust" in kinds and json.dumps(["robust", name, seed, None]) not in done:
            jobs.append((robust_job, (str(f), args.samples)))
        for trial in range(args.trials):
            if "pair" in kinds and json.dumps(["pair", name, seed, trial]) not in done:
                jobs.append((pair_job, (str(f), trial, args.loop, args.exec)))
    for case in range(args.cases if "cand" in kinds else 0):
        for name in SHIPPED:
            if json.dumps(["cand", name, case, None]) not in done:
                jobs.append((candidates_job, (name, case, args.trials, args.choose)))
    print(f"machine: {describe()}; {len(plan_files)} plans, {len(jobs)} jobs to do, {len(rows)} in {args.out}", flush=True)
    from planner import exit_with_parent

    started = time.perf_counter()
    with ProcessPoolExecutor(args.workers, initializer=exit_with_parent, initargs=(0.2, os.getpid())) as pool, \
            args.out.open("a") as fh:
        futures = [pool.submit(fn, *a) for fn, a in jobs]
        for k, fut in enumerate(as_completed(futures), 1):
            row = fut.result()
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            rows.append(row)
            print(f"[{k}/{len(jobs)} {time.perf_counter() - started:6.0f} s] {row['kind']} {row['scene']} "
                  f"{row.get('seed', row.get('case'))} {row.get('trial', '')}", flush=True)
    lines = summary(rows)
    print("\n".join(lines))
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
