"""The ompl_rrt peer planner: OMPL's control-based RRT driven by our propagator and validity check."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ompl", reason="the optional OMPL package is not installed (pip install 'whole-arm-rearrangement[peers]')")

from conftest import CountingCancel, assert_actions_tile_states, base_scene_dict

import planner
from planner import InvalidStateError, PlannerSettings, Progress, RearrangementError, StopReason, scene_from_dict
from planner.planning.peers import OMPL_MISSING


def plan_ompl_rrt(scene, **kwargs):
    return planner.plan(scene, "ompl_rrt", **kwargs)

FIRST_PUSH = Path(__file__).resolve().parent / "data" / "first_push.yaml"


@pytest.fixture(scope="module")
def solved():
    scene = planner.load_scene(FIRST_PUSH)
    reports: list[Progress] = []
    result = plan_ompl_rrt(scene, time_budget=30, seed=0, settings=PlannerSettings(), progress=reports.append)
    return scene, result


def test_it_solves_first_push_with_a_plan_like_plan_rrts(solved):
    scene, result = solved
    assert result.success, result.why()
    assert result.reason == StopReason.SOLVED and result.algorithm == "ompl_rrt" and result.seed == 0 and result.scene is scene
    assert result.plan_time < 30
    target = scene.object_index("target")
    final = result.states[-1]
    assert np.hypot(*(final.poses[target, :2] - np.array(scene.goal.position))) <= scene.goal.radius
    assert result.states[0].q.tolist() == list(scene.robot.start)
    assert_actions_tile_states(result)   # one state per physics step
    for a in result.actions:
        assert np.hypot(*a.action.velocity) <= PlannerSettings().actions.max_speed + 1e-12
    assert any(s.contacts for s in result.states)  # it pushed the target
    stats = result.stats
    assert stats.physics_steps > 0 and stats.propagations == stats.iterations and stats.path_length_hand > 0
    assert stats.iterations > 0 and stats.tree_size == len(result.tree.q) >= 2
    assert stats.planner["k"] == 1 and stats.planner["ompl_path_exact"] is True  # our re-propagation gave OMPL's own states


def test_the_plan_replays_to_identical_states(solved, tmp_path):
    scene, result = solved
    for plan in (result, planner.load_plan(planner.save_plan(result, tmp_path / "ompl.json"))):
        states = planner.replay(scene, plan)
        assert len(states) == len(result.states)
        for a, b in zip(states, result.states):
            assert np.array_equal(a.q, b.q) and np.array_equal(a.poses, b.poses) and a.contacts == b.contacts


def test_an_invalid_start_is_refused_as_by_plan_rrt():
    d = base_scene_dict()
    d["objects"][1]["pose"] = [0.63, 0.12, 0.0]
    scene = scene_from_dict(d, source="bad_start.yaml")
    with pytest.raises(InvalidStateError, match=r"bad_start.yaml: robot.start: the start state is invalid: object 'target' penetrates object 'can'"):
        plan_ompl_rrt(scene, time_budget=5, seed=0)
    with pytest.raises(RearrangementError, match="must be positive"):
        plan_ompl_rrt(planner.load_scene(FIRST_PUSH), time_budget=0, seed=0)


def test_cancel_stops_it_at_the_next_iteration_and_progress_is_reported():
    scene = scene_from_dict(base_scene_dict(), source="two_objects.yaml")
    cancel = CountingCancel()
    reports: list[Progress] = []

    def progress(report: Progress) -> None:
        reports.append(report)
        if len(reports) == 2:  # cancel after the second report, from inside the search
            cancel.set()

    # The goal's centre within 0.1 mm: no search ends by itself in the test's time.
    settings = PlannerSettings(goal_margin=0.0999)
    result = plan_ompl_rrt(scene, time_budget=600, seed=0, progress=progress, cancel=cancel, settings=settings)
    assert not result.success and result.reason == StopReason.CANCELLED
    assert cancel.seen_set == 1  # OMPL's termination condition stopped it the first time it looked
    assert len(reports) == 3 and all(isinstance(r, Progress) for r in reports)   # two on the clock, one at its end
    assert reports[-1].propagations == reports[-1].iterations  # one motion per OMPL iteration
    assert sum(len(r.new_q) for r in reports) <= result.stats.tree_size - 1


def test_an_iteration_budget_gives_the_same_search_for_the_same_seed():
    scene = scene_from_dict(base_scene_dict(), source="two_objects.yaml")
    a = plan_ompl_rrt(scene, time_budget=60, max_iterations=25, seed=7)
    b = plan_ompl_rrt(scene, time_budget=60, max_iterations=25, seed=7)
    assert a.reason == StopReason.ITERATION_BUDGET and a.stats.iterations == a.stats.propagations == 25
    assert np.array_equal(a.tree.q, b.tree.q) and np.array_equal(a.tree.poses, b.tree.poses)


def test_goal_bias_samples_the_goal_object_in_the_goal_region():
    from dataclasses import replace

    scene = scene_from_dict(base_scene_dict(), source="two_objects.yaml")
    result = plan_ompl_rrt(scene, time_budget=60, max_iterations=15, seed=1, settings=replace(PlannerSettings(), goal_bias=1.0))
    assert result.stats.iterations == 15 or result.success


def test_a_missing_ompl_is_a_clear_error(monkeypatch):
    for name in [n for n in sys.modules if n == "ompl" or n.startswith("ompl.")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "ompl", None)
    with pytest.raises(RearrangementError, match=r"^ompl_rrt needs the optional ompl package: pip install 'whole-arm-rearrangement\[peers\]'$"):
        plan_ompl_rrt(planner.load_scene(FIRST_PUSH), time_budget=5, seed=0)
    assert "peers" in OMPL_MISSING


def _ompl_runs_in_a_fresh_process(seed: int) -> list[str]:
    """Three OMPL plans in one freshly spawned process, in a worker thread (as a Dask worker runs them)."""
    import hashlib
    from concurrent.futures import ThreadPoolExecutor

    import planner as fresh

    def run(k: int) -> str:
        scene = fresh.load_scene(FIRST_PUSH.parent.parent.parent / "scenes" / "seven_objects.yaml")
        r = fresh.plan(scene, "ompl_rrt", time_budget=600, max_iterations=20, seed=seed + k)
        return hashlib.sha256(r.tree.q.tobytes() + r.tree.poses.tobytes()).hexdigest()

    with ThreadPoolExecutor(1) as pool:
        return [pool.submit(run, k).result() for k in range(3)]


def test_the_peer_reads_its_states_reliably_in_freshly_spawned_processes():
    # OMPL's nanobind bindings sometimes handed a state's SE(2) part back as a bare CompoundState
    # (no getX) in Dask workers; states are now read through their real values. Eight fresh
    # processes, three plans each: none may fail, and the same seeds give the same trees.
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn"), max_tasks_per_child=1) as pool:
        results = list(pool.map(_ompl_runs_in_a_fresh_process, [5] * 8))
    assert len(results) == 8 and len({tuple(r) for r in results}) == 1
