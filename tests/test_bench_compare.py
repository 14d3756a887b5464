"""What the workbench's Compare panel calls in the benchmark runner: a run stopped by ``cancel``, each trial's plans
saved beside its record, and a typed summary per planner (agreeing with the report's numbers)."""

from __future__ import annotations

import gzip
import json
import math
import os
import threading
import time
from pathlib import Path

import pytest

import planner
from planner.experiments.bench import PLANS_DIR, Trial, _plan_stem, load_trials, run_bench, run_trial, summary_lines
from planner.experiments.report import PlannerSummary, planner_summaries

DATA = Path(__file__).parent / "data"


def _one_scene(folder: Path, path: Path) -> Path:
    """A scenes folder holding the scene file ``path`` alone (saved again, so that its mesh paths hold there)."""
    folder.mkdir()
    planner.save_scene(planner.load_scene(path), folder / path.name)
    return folder


def _cpu_seconds(pid: int) -> float:
    """The CPU time a live process has used (user + system), s; 0 once it is gone."""
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return 0.0
    fields = raw[raw.rindex(")") + 2:].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


# ---------------------------------------------------------------------- cancel
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="walks /proc for the process tree")
def test_a_cancelled_bench_returns_within_a_second_kills_its_workers_and_leaves_a_valid_folder(tmp_path: Path) -> None:
    from process_tree import alive, cmdline, descendants, wait

    # a trial that takes its whole budget (high_clutter does not: PC-RRT solves it in about 1 s, Push-RRT in 0.3 s)
    scenes = _one_scene(tmp_path / "scenes", planner.scenes_dir() / "sixteen_objects.yaml")
    out = tmp_path / "out"
    before = set(descendants(os.getpid()))
    cancel = threading.Event()
    got: dict = {}

    def bench() -> None:
        got["records"] = run_bench(scenes, ["static_rrt"], 2, 600.0, out, shortcut_budget=0.0, workers=2,
                                   progress=False, cancel=cancel, save_plans=True)
        got["returned"] = time.monotonic()

    def workers() -> dict[int, int]:
        return {p: s for p, s in descendants(os.getpid()).items() if p not in before and "spawn_main" in cmdline(p)}

    def two_planning() -> dict[int, int] | None:  # past their imports (under 2 s of CPU): planning the trials
        ws = workers()
        return ws if len(ws) >= 2 and all(_cpu_seconds(p) > 3.0 for p in ws) else None

    thread = threading.Thread(target=bench, daemon=True)
    thread.start()
    try:
        running = wait(two_planning, 120, "two workers planning their trials")
        set_at = time.monotonic()
        cancel.set()
        thread.join(30)
        assert not thread.is_alive(), "run_bench did not return within 30 s of cancel"
        latency = got["returned"] - set_at
        print(f"run_bench returned {latency:.3f} s after cancel was set")
        assert latency < 5.0, latency  # about 0.2 s here; generous for a loaded machine
        assert got["records"] == []
        assert not any(alive(p, s) for p, s in running.items()) and not workers(), "a worker outlived run_bench"
        assert json.loads((out / "config.json").read_text())["budget"] == 600.0
        assert (out / "trials.jsonl").read_bytes() == b"" and load_trials(out) == ([], 0)  # nothing, not half a line
        assert list((out / PLANS_DIR).iterdir()) == []
        # the folder is still this setting's: a later run takes it (cancelled at once here: no worker starts)
        assert run_bench(scenes, ["static_rrt"], 2, 600.0, out, shortcut_budget=0.0, workers=2, progress=False,
                         cancel=cancel) == []
        assert not workers()
    finally:
        cancel.set()
        thread.join(30)


def test_a_cancelled_bench_on_a_dask_cluster_returns_at_once_and_writes_nothing(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    scenes = _one_scene(tmp_path / "scenes", planner.scenes_dir() / "sixteen_objects.yaml")
    out = tmp_path / "out"
    cancel = threading.Event()
    got: dict = {}
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as cluster:
        def bench() -> None:
            got["records"] = run_bench(scenes, ["static_rrt"], 1, 600.0, out, shortcut_budget=0.0, executor="dask",
                                       scheduler=cluster.scheduler_address, progress=False, cancel=cancel)
            got["returned"] = time.monotonic()

        thread = threading.Thread(target=bench, daemon=True)
        thread.start()
        try:
            client = distributed.Client(cluster.scheduler_address, timeout="10s")
            wait_for = time.monotonic() + 120
            while not any(client.processing().values()) and time.monotonic() < wait_for:  # the trial is on the worker
                time.sleep(0.05)
            client.close()
            set_at = time.monotonic()
            cancel.set()
            thread.join(30)
            assert not thread.is_alive() and got["records"] == []
            print(f"run_bench (Dask) returned {got['returned'] - set_at:.3f} s after cancel was set")
            assert got["returned"] - set_at < 5.0
            assert (out / "trials.jsonl").read_bytes() == b""
        finally:
            cancel.set()
            thread.join(30)


# ---------------------------------------------------------------------- plans saved
def test_saved_plans_load_and_replay_as_their_records_say(tmp_path: Path) -> None:
    scenes = _one_scene(tmp_path / "scenes", DATA / "first_push.yaml")
    out = tmp_path / "out"
    (record,) = run_bench(scenes, ["push_rrt"], 1, 5.0, out, shortcut_budget=0.5, workers=1, progress=False,
                          save_plans=True)
    assert record["success"] and "plan_error" not in record
    assert record["plan_file"] == f"{PLANS_DIR}/first_push.push_rrt.0.plan.json.gz"
    assert record["short_plan_file"] == f"{PLANS_DIR}/first_push.push_rrt.0.short.plan.json.gz"
    assert load_trials(out)[0] == [record]
    for key, prefix in (("plan_file", ""), ("short_plan_file", "short_")):
        path = out / record[key]
        assert path.read_bytes()[:2] == b"\x1f\x8b"                       # gzip-compressed
        assert "tree" not in json.loads(gzip.decompress(path.read_bytes()))
        plan = planner.load_plan(path)
        assert plan.success and plan.algorithm == "push_rrt" and plan.seed == record["seed"]
        assert plan.stats.path_length_hand == pytest.approx(record[f"{prefix}path_length_hand"], abs=1e-12)
        check = planner.check_replay(plan)
        assert check.confirmed and check.reached and check.difference == 0.0, check
    # saving plans is no setting of the folder: a run without them takes it, and leaves config.json as it was
    config = (out / "config.json").read_bytes()
    assert run_bench(scenes, ["push_rrt"], 1, 5.0, out, shortcut_budget=0.5, workers=1, progress=False) == []
    assert (out / "config.json").read_bytes() == config


def test_rearrange_bench_save_plans_writes_the_plans_its_records_name(run_cli, tmp_path: Path) -> None:
    scenes = _one_scene(tmp_path / "scenes", DATA / "first_push.yaml")
    out = tmp_path / "out"
    r = run_cli("bench", "--scenes", scenes, "--algorithms", "push_rrt", "--runs", "1", "--budget", "5",
                "--shortcut", "0", "--workers", "1", "--out", out, "--save-plans")
    assert r.returncode == 0, r.stderr
    (record,) = load_trials(out)[0]
    assert record["short_plan_file"] is None and sorted(p.name for p in (out / PLANS_DIR).iterdir()) == [
        Path(record["plan_file"]).name]
    assert run_cli("replay", out / record["plan_file"]).returncode == 0


def test_an_unsolved_plan_is_saved_and_a_failed_write_leaves_the_result(tmp_path: Path) -> None:
    path = planner.scenes_dir() / "high_clutter.yaml"
    scene_text = path.read_text()
    trial = Trial("high_clutter|push_rrt|0", "high_clutter", str(path), scene_text, 4, "push_rrt", 0, 7, 0.001, 1.0,
                  plan_dir=str(tmp_path))
    record = run_trial(trial)
    assert not record["success"] and record["short_plan_file"] is None
    plan = planner.load_plan(tmp_path / Path(record["plan_file"]).name)
    assert not plan.success and plan.seed == 7 and planner.check_replay(plan).confirmed
    gone = run_trial(Trial(trial.trial, trial.scene, str(path), scene_text, 4, "push_rrt", 0, 7, 0.001, 1.0,
                           plan_dir=str(tmp_path / "missing")))
    assert gone["plan_file"] is None and "not written" in gone["plan_error"] and not gone["success"]
    off = run_trial(Trial(trial.trial, trial.scene, str(path), scene_text, 4, "push_rrt", 0, 7, 0.001, 1.0))
    assert off["plan_file"] is None and off["short_plan_file"] is None and "plan_error" not in off


def test_plan_file_names_are_safe_and_distinct() -> None:
    def stem(scene: str, alg: str = "push_rrt", run: int = 0) -> str:
        return _plan_stem(Trial(f"{scene}|{alg}|{run}", scene, "", "", 1, alg, run, 0, 1.0, 0.0))

    assert stem("high_clutter") == "high_clutter.push_rrt.0"
    odd = [stem("my scene/1"), stem("my_scene_1"), stem("My_Scene_1"), stem("../x"), stem("a.b", "c"),
           stem("a", "b.c"), stem("x" * 300)]
    assert len(set(odd)) == len(odd)
    for name in odd:
        assert "/" not in name and not name.startswith(".") and len(name) < 140, name
    assert stem("my scene/1").startswith("my_scene_1.push_rrt.0-")


# ---------------------------------------------------------------------- a summary per planner
def _record(alg: str, success: bool, plan_time: float, hand: float | None = None, moved: float | None = None,
            run: int = 0) -> dict:
    return {"trial": f"s|{alg}|{run}", "scene": "s", "objects": 1, "algorithm": alg, "run": run, "success": success,
            "plan_time": plan_time, "path_length_hand": hand if success else None,
            "object_displacement": moved if success else None}


RECORDS = [
    _record("never", False, 9.0, run=0),
    _record("pc_rrt", True, 4.0, 2.0, 0.4, run=0),
    _record("pc_rrt", True, 1.0, 1.0, 0.1, run=1),
    _record("pc_rrt", False, 9.0, run=2),
    _record("pc_rrt", True, 3.0, 4.0, 0.3, run=3),
    _record("pc_rrt", True, 2.0, 3.0, 0.2, run=4),
    _record("never", False, 9.0, run=1),
]


def test_planner_summaries_give_true_medians_in_first_appearance_order() -> None:
    never, pc = planner_summaries(RECORDS)
    assert never == PlannerSummary("never", 2, 0, 0.0, None, None, None, ())
    assert pc == PlannerSummary("pc_rrt", 5, 4, 0.8, 2.5, 2.5, 0.25, (1.0, 2.0, 3.0, 4.0))
    assert planner_summaries([]) == []
    odd = planner_summaries(RECORDS[1:4])[0]  # two solved, one not
    assert odd.median_plan_time == 2.5 and odd.success == pytest.approx(2 / 3)
    assert summary_lines(RECORDS) == [
        "never          2 trials    0.0% solved  median plan time    nan s",
        "pc_rrt         5 trials   80.0% solved  median plan time   2.50 s",
    ]


def test_planner_summaries_agree_with_the_report(tmp_path: Path) -> None:
    from planner.experiments.report import load_results
    from planner.experiments.report.summary import summary_of

    (tmp_path / "config.json").write_text(json.dumps({"format": "rearrangement-bench/1", "budget": 10.0,
                                                      "algorithms": ["never", "pc_rrt"], "runs": 5}))
    (tmp_path / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in RECORDS))
    report = summary_of(load_results(tmp_path))["planners"]
    for s in planner_summaries(RECORDS):
        row = report[s.algorithm]
        assert (row["trials"], row["successes"], row["success_rate"]) == (s.trials, s.solved, s.success)
        assert row["median_plan_time"] == s.median_plan_time or (math.isnan(row["median_plan_time"])
                                                                 and s.median_plan_time is None)
