"""The planner registry: one list of planners that plan(), the command line, the benchmark and the report read."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from toy_planner import INFO, straight_push

import planner
from planner import PlannerInfo, PlanningProblem
from planner.cli import build_parser, main
from planner.experiments.bench import check_algorithms
from planner.experiments.report.labels import colors, label

FIRST_PUSH = Path(__file__).resolve().parent / "data" / "first_push.yaml"


@pytest.fixture
def registered():
    info = planner.register(INFO, straight_push)
    try:
        yield info
    finally:
        planner.unregister(info.name)


def test_the_built_in_planners_are_registered_once_with_labels():
    names = [p.name for p in planner.planners()]
    assert names[:5] == ["pc_rrt", "static_rrt", "push_rrt", "darrt", "ompl_rrt"] and len(set(names)) == len(names)
    assert planner.DEFAULT_PLANNER == "push_rrt" and planner.planner_info("pc_rrt").settings is None  # the paper's defaults
    darrt = planner.planner_info("darrt")
    assert not darrt.replays and not darrt.shortcuts and darrt.object_goals_only
    assert planner.planner_info("static_rrt").static_objects and planner.planner_info("ompl_rrt").extra == "peers"


def test_a_registered_planner_plans_and_appears_everywhere(registered, tmp_path):
    scene = planner.load_scene(FIRST_PUSH)
    result = planner.plan(scene, "straight_push", seed=0)
    assert result.algorithm == "straight_push" and len(result.states) > 1
    assert result.stats.physics_steps == len(result.states) - 1 and result.stats.path_length_hand > 0
    # the command line offers it and runs it
    choices = next(a for a in build_parser()._subparsers._group_actions[0].choices["plan"]._actions
                   if a.dest == "algorithm").choices
    assert "straight_push" in choices
    out = tmp_path / "p.json"
    code = main(["plan", str(FIRST_PUSH), "--algorithm", "straight_push", "--out", str(out)])
    assert code in (0, 1) and planner.load_plan(out).algorithm == "straight_push"
    # the benchmark accepts it, the report labels and colours it
    assert check_algorithms(["pc_rrt", "straight_push"]) == ("pc_rrt", "straight_push")
    assert label("straight_push") == "Straight push" and colors(["straight_push"]) == {"straight_push": "#123456"}


def test_unknown_and_clashing_names_are_refused(registered):
    with pytest.raises(planner.RearrangementError, match=r"unknown algorithm 'rrt_star' \(known: pc_rrt, "):
        planner.plan(planner.load_scene(FIRST_PUSH), "rrt_star")
    with pytest.raises(ValueError, match="already registered"):
        planner.register(PlannerInfo("straight_push", "again", "a second one"), straight_push)
    with pytest.raises(ValueError, match="lower-case"):
        planner.register(PlannerInfo("Bad Name", "x", "y"), straight_push)
    assert "straight_push" not in planner.planner_info("pc_rrt").name


def test_plans_that_do_not_replay_are_refused_by_replay_and_shortcut():
    scene = planner.load_scene(FIRST_PUSH)
    result = planner.plan(scene, "darrt", time_budget=60, seed=0)
    for call in (lambda: planner.replay(scene, result), lambda: planner.shortcut(scene, result)):
        with pytest.raises(planner.RearrangementError, match="darrt plan holds no actions to re-propagate"):
            call()


def test_a_problem_built_once_serves_planning_and_shortcutting():
    scene = planner.load_scene(FIRST_PUSH)
    problem = PlanningProblem.for_algorithm(scene, "static_rrt")
    assert problem.static_objects and problem.search_scene.object_names == (scene.goal.object,)
    result = planner.plan(problem, "static_rrt", seed=0, max_iterations=400, time_budget=300)
    assert result.success and result.scene is scene
    short = planner.shortcut(problem, result, max_attempts=5, time_budget=300, seed=0)
    assert short.stats.shortcut is not None and short.stats.shortcut.attempts == 5
    with pytest.raises(planner.RearrangementError, match="built for another search"):
        planner.plan(problem, "pc_rrt", seed=0)
    states = planner.replay(problem, short)
    assert all(np.array_equal(a.poses, b.poses) for a, b in zip(states, short.states))
