"""robust_push_rrt: push_rrt on the push-moment model whose path must hold across sampled physics models."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import planner
from planner.physics import SupportLoad
from planner.planning.robust import SampledModels
from planner.planning.settings import settings_with

SCENE = planner.scenes_dir() / "low_clutter.yaml"


def test_it_is_registered_with_the_push_moment_model_and_sixteen_models():
    info = planner.planner_info("robust_push_rrt")
    s = info.default_settings()
    push = planner.planner_info("push_rrt").default_settings()
    assert s.physics.support_load is SupportLoad.PUSH_MOMENT and s.robust_models == 16 and s.robust_spread == 0.01
    assert replace(s, physics=push.physics, robust_models=0, robust_spread=0.0) == push   # push_rrt's search otherwise
    assert info.replays


def test_its_plan_reaches_the_goal_in_the_share_of_models_it_reports():
    scene = planner.load_scene(SCENE)
    result = planner.plan(scene, "robust_push_rrt", max_iterations=1500, seed=3, workers=1)
    assert result.success
    stats = result.stats.planner
    assert stats["robust_models"] == 16 and stats["robust_checks"] >= 1
    problem = planner.PlanningProblem(scene, result.settings)
    models = SampledModels(problem, 16, result.settings.robust_friction, result.settings.robust_pose, 3)
    rate = models.success_rate(np.array([s.q for s in result.states]))
    assert rate == stats["robust_rate"]
    # The models are drawn from the seed: another seed draws other worlds.
    other = SampledModels(problem, 16, result.settings.robust_friction, result.settings.robust_pose, 4)
    assert any(not np.array_equal(a, b) for a, b in zip(models.offsets, other.offsets))


def test_the_same_seed_gives_the_same_plan_and_no_models_give_push_rrt_s_search():
    scene = planner.load_scene(SCENE)
    a = planner.plan(scene, "robust_push_rrt", max_iterations=600, seed=5, workers=1)
    b = planner.plan(scene, "robust_push_rrt", max_iterations=600, seed=5, workers=1)
    assert a.success == b.success and len(a.states) == len(b.states)
    assert all(np.array_equal(x.q, y.q) and np.array_equal(x.poses, y.poses) for x, y in zip(a.states, b.states))
    # With no models the robust planner is push_rrt on the same physics: the models take nothing from the search's
    # own random stream.
    s = planner.planner_info("robust_push_rrt").default_settings()
    off = planner.plan(scene, "robust_push_rrt", max_iterations=600, seed=5, workers=1,
                       settings=replace(s, robust_models=0, robust_spread=0.0))
    push = planner.plan(scene, "push_rrt", max_iterations=600, seed=5, workers=1,
                        settings=settings_with(planner.planner_info("push_rrt").default_settings(),
                                               "physics.support_load=push_moment"))
    assert len(off.states) == len(push.states)
    assert all(np.array_equal(x.q, y.q) for x, y in zip(off.states, push.states))


def test_without_patience_the_first_path_to_the_goal_is_the_plan():
    scene = planner.load_scene(SCENE)
    s = replace(planner.planner_info("robust_push_rrt").default_settings(), robust_accept=1.0, robust_patience=0.0)
    result = planner.plan(scene, "robust_push_rrt", max_iterations=1500, seed=3, workers=1, settings=s)
    assert result.success and result.stats.planner["robust_checks"] == 1


def test_the_spread_checked_in_all_the_models_is_the_default_and_in_fewer_checks_less():
    scene = planner.load_scene(SCENE)
    s = planner.planner_info("robust_push_rrt").default_settings()
    runs = {n: planner.plan(scene, "robust_push_rrt", max_iterations=600, seed=5, workers=1,
                            settings=replace(s, robust_spread_models=n)) for n in (0, 16, 1)}
    every, sixteen, one = runs[0], runs[16], runs[1]
    assert every.stats.planner["robust_extension_checks"] > 0
    assert len(every.states) == len(sixteen.states)
    assert all(np.array_equal(x.q, y.q) and np.array_equal(x.poses, y.poses) for x, y in zip(every.states, sixteen.states))
    assert every.stats.planner == sixteen.stats.planner
    # In one model an extension is refused only when that model scatters it: never more often than in all 16.
    share = {n: r.stats.planner["robust_scattered"] / r.stats.planner["robust_extension_checks"] for n, r in runs.items()}
    assert share[1] <= share[0] and one.stats.planner["robust_models"] == 16


@pytest.mark.parametrize("change,field", [("robust_accept=1.5", "robust_accept"), ("robust_models=-1", "robust_models"),
                                          ("robust_patience=-2", "robust_patience"), ("robust_pose=-0.1", "robust_pose"),
                                          ("robust_spread_models=-1", "robust_spread_models")])
def test_bad_robust_settings_are_one_line(change, field):
    with pytest.raises(planner.RearrangementError, match=field) as info:
        settings_with(planner.planner_info("robust_push_rrt").default_settings(), change)
    assert "\n" not in str(info.value)


def _pushes(problem, result):
    """Each action of ``result`` propagated again from its start state: (q, poses, propagation)."""
    out = []
    for action in result.actions:
        state = result.states[action.start]
        out.append((state.q, state.poses, problem.propagator.propagate(state.q, state.poses, action.action)))
    return out


def test_the_spread_of_every_object_is_checked_only_when_asked():
    from types import SimpleNamespace

    from planner.planning.robust import RobustGoal
    from planner.planning.rrt import Tree

    scene = planner.load_scene(planner.scenes_dir() / "seven_objects.yaml")
    plan = planner.plan(scene, "push_rrt", max_iterations=3000, seed=1, workers=1)
    s = planner.planner_info("robust_push_rrt").default_settings()
    problem = planner.PlanningProblem(scene, s)
    gi = problem.goal_index
    others = [(q, p, prop) for q, p, prop in _pushes(problem, plan) if prop.steps
              and np.array_equal(prop.steps[-1].poses[gi], p[gi]) and not np.array_equal(prop.steps[-1].poses, p)]
    assert others, "the plan pushes some object other than the goal object on its own"
    q, poses, prop = others[0]
    for spread_all, checks in ((False, 0), (True, 1)):
        settings = replace(s, robust_spread_all=spread_all)
        tree = Tree(len(q), len(poses))
        tree.add(q, poses, -1, None)
        goal = RobustGoal(planner.PlanningProblem(scene, settings), SimpleNamespace(seed=0), tree)
        goal.consistent(0, prop)
        assert goal.extension_checks == checks
