"""The experiments (issue #6): random scene sets, the DARRT baseline, the benchmark runner
(local processes and a Dask cluster, resuming, refusing mixed settings) and the report."""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

import planner
from planner import CollisionWorld, RearrangementError, load_scene, scene_to_dict
from planner.experiments.bench import load_trials, run_bench
from planner import ContactKind, PlanningProblem
from planner.experiments.generator import GOAL, MAX_OBJECTS, generate_scenes, parse_range, write_scenes

from conftest import ROOT

DATA = Path(__file__).parent / "data"

try:
    import ompl  # noqa: F401

    import planner.planning.peers.ompl_rrt  # noqa: F401
    PLANNERS = ["pc_rrt", "static_rrt", "darrt", "ompl_rrt"]
except ImportError:  # the optional peer is not installed: the other planners are still exercised
    PLANNERS = ["pc_rrt", "static_rrt", "darrt"]


# ---------------------------------------------------------------------- scene sets
def test_generated_scenes_are_valid_and_like_the_papers() -> None:
    scenes = generate_scenes(14, (1, 7), seed=3)
    assert [len(s.objects) for s in scenes] == [1, 2, 3, 4, 5, 6, 7] * 2
    for s in scenes:
        world = CollisionWorld(s)
        assert world.is_valid(s.robot.start, s.start_poses()), s.name
        assert s.goal == GOAL and s.objects[0].name == "target"
        assert math.dist(s.objects[0].pose[:2], GOAL.position) > GOAL.radius
        assert s.robot.start == scenes[0].robot.start
        assert planner.scene_from_dict(scene_to_dict(s)) == s           # passes the scene rules
    assert len({s.objects[0].pose for s in scenes}) == len(scenes)       # the target's start is random


def test_the_same_seed_gives_the_same_scenes() -> None:
    a, b, c = generate_scenes(5, (2, 4), seed=7), generate_scenes(5, (2, 4), seed=7), generate_scenes(5, (2, 4), seed=8)
    assert a == b and a != c


def test_writing_a_scene_set_never_overwrites(tmp_path: Path) -> None:
    scenes = generate_scenes(3, (1, 3), seed=0)
    paths = write_scenes(scenes, tmp_path / "set")
    assert [load_scene(p) == s for p, s in zip(paths, scenes)] == [True] * 3
    before = {p.name: p.read_bytes() for p in paths}
    with pytest.raises(RearrangementError, match="overwrite"):
        write_scenes(scenes, tmp_path / "set")
    assert {p.name: p.read_bytes() for p in paths} == before


def test_twenty_objects_fit_on_the_table() -> None:
    (scene,) = generate_scenes(1, (MAX_OBJECTS, MAX_OBJECTS), seed=1)
    assert len(scene.objects) == MAX_OBJECTS == 20
    world = CollisionWorld(scene)
    assert world.is_valid(scene.robot.start, scene.start_poses())
    assert not world.contacts(scene.robot.start, scene.start_poses(), margin=0.0)
    assert len({o.name for o in scene.objects}) == MAX_OBJECTS
    assert planner.scene_from_dict(scene_to_dict(scene)) == scene


@pytest.mark.parametrize("text", ["0-3", "3-1", "x", "1-99", "21", ""])
def test_bad_object_ranges_are_refused(text: str) -> None:
    with pytest.raises(RearrangementError, match="--objects"):
        parse_range(text)


# ---------------------------------------------------------------------- DARRT
def test_darrt_solves_a_one_push_scene_with_valid_rigid_pushes() -> None:
    scene = load_scene(DATA / "first_push.yaml")
    result = planner.plan(scene, "darrt", time_budget=60, seed=0)
    assert result.success and result.algorithm == "darrt"
    states = result.states
    assert PlanningProblem(scene).reached(states[-1].q, states[-1].poses)
    world = CollisionWorld(scene)
    robot = world.robot
    pushes = 0
    for prev, s in zip(states[:-1], states[1:]):
        bad = [v for v in world.violations(s.q, s.poses)
               if not (v.kind == ContactKind.LINK_OBJECT and s.contacts and v.b == s.contacts[0][1])]
        assert not bad, bad[0].describe()
        moved = np.flatnonzero(np.abs(s.poses - prev.poses).max(axis=1) > 1e-12)
        if not s.contacts:
            assert moved.size == 0, "an object moved during a transit"
            continue
        pushes += 1
        (link, obj), = s.contacts
        i = scene.object_index(obj)
        assert set(moved) <= {i}, "only the caged object moves in a push"
        # Caged: the hand keeps its distance to the object's centre along the whole push.
        d_prev = np.linalg.norm(robot.frame_pose(link, prev.q)[:2, 3] - prev.poses[i, :2])
        d_now = np.linalg.norm(robot.frame_pose(link, s.q)[:2, 3] - s.poses[i, :2])
        if prev.contacts:
            assert d_now == pytest.approx(d_prev, abs=2e-4)
    assert pushes > 0


def test_darrt_refuses_an_invalid_start() -> None:
    scene = load_scene(DATA / "first_push.yaml")
    bad = scene.with_object_poses(np.array([scene.objects[1].pose, scene.objects[1].pose]))
    with pytest.raises(planner.InvalidStateError):
        planner.plan(bad, "darrt", time_budget=5, seed=0)


# ---------------------------------------------------------------------- the benchmark runner
@pytest.fixture(scope="module")
def small_set(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three easy scenes: the one-push scene and two with the target a little elsewhere."""
    folder = tmp_path_factory.mktemp("scenes")
    data = yaml.safe_load((DATA / "first_push.yaml").read_text())
    for k, (dx, dy) in enumerate([(0.0, 0.0), (0.0, -0.03), (-0.03, 0.0)]):
        d = copy.deepcopy(data)
        d["name"] = f"easy{k}"
        d["objects"][0]["pose"] = [d["objects"][0]["pose"][0] + dx, d["objects"][0]["pose"][1] + dy, 0.0]
        (folder / f"easy{k}.yaml").write_text(yaml.safe_dump(d, sort_keys=False))
    return folder


REQUIRED = {"trial", "scene", "objects", "algorithm", "run", "seed", "budget", "success", "reason", "plan_time",
            "iterations", "tree_size", "propagations", "path_length_joint", "path_length_hand", "object_displacement",
            "short_path_length_joint", "short_path_length_hand", "short_object_displacement", "machine"}


@pytest.fixture(scope="module")
def local_results(small_set: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("results") / "local"
    run_bench(small_set, PLANNERS, 2, 5.0, out, shortcut_budget=1.0, workers=2, progress=False)
    return out


def test_a_local_run_records_every_trial_with_paired_seeds(local_results: Path) -> None:
    records, bad = load_trials(local_results)
    assert bad == 0 and len(records) == 3 * 2 * len(PLANNERS)
    assert {r["algorithm"] for r in records} == set(PLANNERS)
    for r in records:
        assert REQUIRED <= set(r), REQUIRED - set(r)
    seeds = {}
    for r in records:
        seeds.setdefault((r["scene"], r["run"]), set()).add(r["seed"])
    assert all(len(s) == 1 for s in seeds.values()), "planners must share the seed of a (scene, run)"
    assert len({next(iter(s)) for s in seeds.values()}) == len(seeds)
    solved_pc = [r for r in records if r["algorithm"] == "pc_rrt" and r["success"]]
    assert solved_pc, "PC-RRT solves these easy scenes within 5 s"
    assert all(r["short_path_length_joint"] is not None and r["short_path_length_joint"] <= r["path_length_joint"] + 1e-9
               for r in solved_pc)
    config = json.loads((local_results / "config.json").read_text())
    assert config["budget"] == 5.0 and config["runs"] == 2 and len(config["scenes"]) == 3


def test_a_run_resumes_where_it_stopped_and_loses_nothing(local_results: Path, small_set: Path, tmp_path: Path) -> None:
    out = tmp_path / "resumed"
    shutil.copytree(local_results, out)
    lines = (out / "trials.jsonl").read_text().splitlines()
    kept = lines[:-3]
    (out / "trials.jsonl").write_text("\n".join(kept) + "\n" + lines[-3][: len(lines[-3]) // 2])  # torn last write
    again = run_bench(small_set, PLANNERS, 2, 5.0, out, shortcut_budget=1.0, workers=2, progress=False)
    assert sorted(r["trial"] for r in again) == sorted(json.loads(x)["trial"] for x in lines[-3:])
    records, bad = load_trials(out)
    assert bad == 1 and len(records) == len(lines)                       # the torn line is skipped, nothing mixed
    assert [json.loads(x) for x in kept] == records[: len(kept)]          # what was there is untouched
    assert run_bench(small_set, PLANNERS, 2, 5.0, out, shortcut_budget=1.0, workers=2, progress=False) == []


def test_results_of_other_settings_are_never_mixed(local_results: Path, small_set: Path) -> None:
    before = {p.name: p.read_bytes() for p in local_results.iterdir()}
    for kwargs, flag in [({"budget": 6.0}, "--budget"), ({"shortcut_budget": 2.0}, "--shortcut"), ({"seed": 1}, "--seed")]:
        args = {"budget": 5.0, "shortcut_budget": 1.0, "seed": 0, **kwargs}
        with pytest.raises(RearrangementError, match=flag):
            run_bench(small_set, PLANNERS, 2, args["budget"], local_results, shortcut_budget=args["shortcut_budget"],
                      seed=args["seed"], progress=False)
    assert {p.name: p.read_bytes() for p in local_results.iterdir()} == before


def test_bad_benchmark_input_is_refused_before_anything_is_written(small_set: Path, tmp_path: Path) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(RearrangementError, match="no scene files"):
        run_bench(empty, ["pc_rrt"], 1, 5.0, tmp_path / "a", progress=False)
    with pytest.raises(RearrangementError, match="unknown planner 'rrt_star'"):
        run_bench(small_set, ["pc_rrt", "rrt_star"], 1, 5.0, tmp_path / "b", progress=False)
    with pytest.raises(RearrangementError, match="cannot reach a Dask scheduler"):
        run_bench(small_set, ["pc_rrt"], 1, 5.0, tmp_path / "c", executor="dask", scheduler="tcp://127.0.0.1:1",
                  progress=False)
    assert not any((tmp_path / x).exists() for x in "abc")


def test_a_variant_runs_its_planner_with_its_changes_and_keeps_its_definition(small_set: Path, tmp_path: Path) -> None:
    from planner.experiments.bench import parse_variant

    out = tmp_path / "ablation"
    one = parse_variant("pc_k1=pc_rrt:k=1")
    records = run_bench(small_set, ["pc_rrt"], 1, 3.0, out, shortcut_budget=0.0, workers=2, progress=False,
                        variants=[one])
    by = {(r["algorithm"], r["scene"]): r for r in records}
    assert {a for a, _ in by} == {"pc_rrt", "pc_k1"} and len(records) == 6
    for (alg, _), r in by.items():
        # k controls per extension: three propagations per iteration for the paper's planner, one for the variant
        per_iteration = r["propagations"] / max(1, r["iterations"])
        assert (per_iteration > 2.5) if alg == "pc_rrt" else (per_iteration < 1.5), (alg, r)
        assert ("changes" in r) == (alg == "pc_k1")
    config = json.loads((out / "config.json").read_text())
    assert config["variants"] == {"pc_k1": {"planner": "pc_rrt", "changes": "k=1"}}
    assert config["algorithms"] == ["pc_rrt", "pc_k1"]
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(RearrangementError, match="variant 'pc_k1' as pc_rrt:k=1, not pc_rrt:k=2"):
        run_bench(small_set, [], 1, 3.0, out, shortcut_budget=0.0, progress=False,
                  variants=[parse_variant("pc_k1=pc_rrt:k=2")])
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


@pytest.mark.parametrize("text, message", [
    ("no_pushes", "needs NAME=PLANNER:field=value"),
    ("pc_rrt=push_rrt:k=1", "registered planner's name"),
    ("x=rrt_star:k=1", "unknown planner 'rrt_star'"),
    ("x=push_rrt:pushes=0", "--variant x: pushes: unknown setting"),
    ("x=push_rrt:object_pushes=-0.5", "--variant x: object_pushes: needs a probability in \\[0, 1\\], got -0.5"),
    ("x=push_rrt:arm_sampling=sideways", "arm_sampling: needs one of joint_space, push_plane, got 'sideways'"),
])
def test_a_bad_variant_is_refused_in_one_line(text: str, message: str) -> None:
    from planner.experiments.bench import parse_variant

    with pytest.raises(RearrangementError, match=message):
        parse_variant(text)


def test_the_same_trials_run_on_a_dask_cluster(small_set: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as cluster:
        out = tmp_path / "dask"
        records = run_bench(small_set, PLANNERS, 2, 5.0, out, shortcut_budget=1.0, executor="dask",
                            scheduler=cluster.scheduler_address, progress=False)
    local = {t.trial for t in planner.experiments.bench.plan_trials(small_set, PLANNERS, 2, 5.0, 1.0)[1]}
    assert {r["trial"] for r in records} == local
    assert load_trials(out)[0] == records
    assert any(r["success"] for r in records if r["algorithm"] == "pc_rrt")


def test_the_report_is_written_from_benchmark_results(local_results: Path, tmp_path: Path) -> None:
    report = pytest.importorskip("planner.experiments.report")
    pytest.importorskip("matplotlib")
    summary = report.make_report(local_results, tmp_path / "report")
    text = Path(summary).read_text()
    for alg in PLANNERS:
        assert alg in text
    assert list((tmp_path / "report").glob("*.png"))


# ---------------------------------------------------------------------- stopping a run
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="walks /proc for the process tree")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL], ids=["SIGTERM", "SIGINT", "SIGKILL"])
def test_a_stopped_bench_leaves_no_process_behind_and_keeps_what_finished(small_set: Path, tmp_path: Path, sig) -> None:
    from conftest import rearrange_command
    from process_tree import alive, cmdline, descendants, wait

    hard = tmp_path / "hard"  # scenes that take the whole budget: the trials are running when the signal comes
    hard.mkdir()
    for name in ("seven_objects", "high_clutter"):
        planner.save_scene(load_scene(planner.scenes_dir() / f"{name}.yaml"), hard / f"{name}.yaml")
    out = tmp_path / "out"
    proc = subprocess.Popen(rearrange_command() + ["bench", "--scenes", str(hard), "--algorithms", "pc_rrt", "--runs", "2",
                                                   "--budget", "600", "--shortcut", "0", "--workers", "2", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tree: dict[int, int] = {}

    def two_workers() -> list[int] | None:
        workers = [p for p in descendants(proc.pid) if "spawn_main" in cmdline(p)]
        return workers if len(workers) >= 2 else None

    try:
        workers = wait(two_workers, 120, "two workers")
        tree = descendants(proc.pid)
        assert set(workers) <= set(tree)
        ignored = next((line for line in Path(f"/proc/{proc.pid}/status").read_text().splitlines()
                        if line.startswith("SigIgn")), "")
        proc.send_signal(sig)
        try:
            code = proc.wait(60)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"the bench did not stop within 60 s of {sig.name} ({ignored}; "
                                 f"pytest's own SIGINT handler: {signal.getsignal(signal.SIGINT)})") from None
        assert code == (-signal.SIGKILL if sig == signal.SIGKILL else 130)
        for pid, start in tree.items():
            wait(lambda: not alive(pid, start), 60, f"process {pid} ({cmdline(pid)[:80]}) to end")
        assert json.loads((out / "config.json").read_text())["budget"] == 600.0  # the folder is intact
        assert load_trials(out) == ([], 0)                                      # no trial finished, none torn
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid, start in tree.items():
            if alive(pid, start):
                os.kill(pid, signal.SIGKILL)


def test_bench_for_a_robot_generates_the_papers_scene_set_and_runs_it(run_cli, tmp_path):
    out = tmp_path / "bench"
    result = run_cli("bench", "--robot", "wam7", "--algorithms", "push_rrt", "--runs", "1", "--budget", "2",
                     "--shortcut", "0", "--workers", "2", "--out", out)
    assert result.returncode == 0, result.stderr
    made = sorted((out / "scenes").glob("*.yaml"))
    shipped = sorted((ROOT / "results" / "scenes35").glob("*.yaml"))
    assert [p.name for p in made] == [p.name for p in shipped]          # the WAM's set is results/scenes35
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(made, shipped))
    assert len((out / "trials.jsonl").read_text().splitlines()) == 35
    again = run_cli("bench", "--robot", "wam7", "--algorithms", "push_rrt", "--runs", "1", "--budget", "2",
                    "--shortcut", "0", "--workers", "2", "--out", out)
    assert again.returncode == 0 and "wrote the 35 scenes" not in again.stdout   # resumed: nothing left to run


def test_bench_takes_scenes_or_a_robot_not_both(run_cli, tmp_path):
    result = run_cli("bench", "--robot", "wam7", "--scenes", tmp_path, "--out", tmp_path / "b")
    assert result.returncode == 2 and "not allowed with argument" in result.stderr
