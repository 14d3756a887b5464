"""Plans replay the same in every process: planned with raced workers, replayed in fresh ones, bit for bit."""

from __future__ import annotations

import hashlib
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.planning.registry import planner_info, planner_names

SCENES = Path(__file__).resolve().parent.parent / "scenes"

# (scene, planner, seed, iteration budget): each solves within its budget with two workers, so the
# plan is the solved search with the fewest iterations, the same on any machine however loaded.
CASES = [
    ("low_clutter", "push_rrt", 3, 100),
    ("low_clutter", "pc_rrt", 3, 400),
    ("low_clutter", "static_rrt", 3, 400),
    ("low_clutter", "ompl_rrt", 3, 1500),
    ("low_clutter", "darrt", 3, 100),
    ("table_edge", "push_rrt", 3, 100),
    ("table_edge", "pc_rrt", 4, 400),
    ("table_edge", "static_rrt", 3, 1500),
    ("table_edge", "ompl_rrt", 3, 1500),
    ("table_edge", "darrt", 1, 150),
    ("low_clutter", "robust_push_rrt", 3, 400),
    ("table_edge", "robust_push_rrt", 3, 200),
]


def _plan(scene: str, algorithm: str, seed: int, iterations: int) -> planner.PlanResult:
    return planner.plan(planner.load_scene(SCENES / f"{scene}.yaml"), algorithm, seed=seed, time_budget=600,
                        max_iterations=iterations, workers=2)


def _digest(states: list) -> str:
    h = hashlib.sha256()
    for s in states:
        h.update(np.ascontiguousarray(s.q, dtype=float).tobytes())
        h.update(np.ascontiguousarray(s.poses, dtype=float).tobytes())
    return h.hexdigest()


def _replay_in_a_fresh_process(paths: list[str]) -> list[tuple[float, str]]:
    """Each plan file replayed: (largest difference from its recorded states, digest of the replayed states)."""
    import planner as fresh

    out = []
    for path in paths:
        plan = fresh.load_plan(path)
        states = fresh.replay(plan.scene, plan)
        assert len(states) == len(plan.states), path
        worst = max(max(float(np.max(np.abs(a.q - b.q))), float(np.max(np.abs(a.poses - b.poses))))
                    for a, b in zip(states, plan.states))
        out.append((worst, _digest(states)))
    return out


def _plan_in_a_fresh_process(case: tuple[str, str, int, int]) -> str:
    return _digest(_plan(*case).states)


@pytest.fixture(scope="module")
def plans(tmp_path_factory) -> dict[tuple[str, str, int, int], tuple[Path, planner.PlanResult]]:
    folder = tmp_path_factory.mktemp("plans")
    out = {}
    for case in CASES:
        result = _plan(*case)
        assert result.success, f"{case}: {result.why()}"
        out[case] = (planner.save_plan(result, folder / f"{case[0]}_{case[1]}.json"), result)
    return out


def test_the_cases_cover_every_registered_planner():
    assert {algorithm for _, algorithm, _, _ in CASES} == set(planner_names())
    assert len({scene for scene, _, _, _ in CASES}) == 2


def test_plans_raced_on_two_workers_replay_bit_for_bit_in_three_fresh_processes(plans):
    replayable = [case for case in CASES if planner_info(case[1]).replays]
    paths = [str(plans[case][0]) for case in replayable]
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn"), max_tasks_per_child=1) as pool:
        runs = list(pool.map(_replay_in_a_fresh_process, [paths] * 3))
    for k, case in enumerate(replayable):
        worst = [run[k][0] for run in runs]
        assert worst == [0.0, 0.0, 0.0], f"{case}: replays part from the plan by {worst}"
        assert runs[0][k][1] == runs[1][k][1] == runs[2][k][1] == _digest(plans[case][1].states), case


def test_a_plan_that_cannot_be_replayed_is_planned_the_same_in_a_fresh_process(plans):
    """DARRT's plans hold no actions to re-propagate: the search itself is repeated in a fresh process."""
    cases = [case for case in CASES if not planner_info(case[1]).replays]
    assert cases
    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"), max_tasks_per_child=1) as pool:
        digests = list(pool.map(_plan_in_a_fresh_process, cases))
    assert digests == [_digest(plans[case][1].states) for case in cases]
