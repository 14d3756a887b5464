"""push_rrt: PC-RRT with joint-space arm samples, goal and target bias, and object-centric pushes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import planner
from planner import ArmSampling, PlannerSettings, SampleValidity, RearrangementError, load_scene, scene_from_dict
from planner.planning.problem import PlanningProblem
from planner.planning.pushes import ObjectPushes
from planner.experiments.generator import generate_scenes
from planner.planning.sampling import StateSampler, route_objects

from conftest import SCENES, assert_actions_tile_states, base_scene_dict, easy_scene


def generated_scene(objects: int):
    (scene,) = generate_scenes(1, (objects, objects), seed=0)
    return scene


@pytest.fixture(scope="module")
def solved():
    scene = easy_scene()
    result = planner.plan(scene, "push_rrt", seed=0, time_budget=300, max_iterations=3000)
    assert result.success, result.why()
    return scene, result


def test_the_paper_s_planner_keeps_the_paper_s_settings():
    paper = planner.planner_info("pc_rrt").default_settings()
    assert paper == PlannerSettings()
    assert (paper.k, paper.goal_bias, paper.target_bias, paper.object_pushes) == (3, 0.0, 0.0, 0.0)
    assert paper.arm_sampling == ArmSampling.JOINT_SPACE
    ours = planner.planner_info("push_rrt").default_settings()
    assert ours.k == 1 and ours.goal_bias > 0 and ours.target_bias > 0 and ours.object_pushes > 0
    assert paper.sample_validity == SampleValidity.STATE and ours.sample_validity == SampleValidity.ARM


def test_push_plane_samples_are_on_the_manifold_and_valid():
    problem = PlanningProblem(load_scene(SCENES / "high_clutter.yaml"), PlannerSettings(arm_sampling=ArmSampling.PUSH_PLANE))
    sampler = StateSampler(problem, np.random.default_rng(0))
    qs = [sampler.sample() for _ in range(30)]
    assert sampler.failures == 0
    for s in qs:
        assert problem.propagator.plane_error(s.q) < 1e-3
        assert problem.world.is_valid(s.q, s.poses, edge_margin=0.0)
    # random redundancy: the elbow (joint 3) differs between samples
    assert np.std([s.q[2] for s in qs]) > 0.1


def test_arm_validity_samples_keep_the_arm_valid_and_the_objects_as_drawn():
    scene = generated_scene(12)
    settings = PlannerSettings(sample_validity=SampleValidity.ARM)
    problem = PlanningProblem(scene, settings)
    sampler = StateSampler(problem, np.random.default_rng(0))
    samples = [sampler.sample() for _ in range(40)]
    assert sampler.failures == 0
    assert all(problem.world.arm_is_valid(s.q) for s in samples)
    # twelve objects dropped at random on the table overlap in most draws: the whole state is seldom valid
    assert sum(problem.world.is_valid(s.q, s.poses, edge_margin=0.0) for s in samples) < len(samples) / 2
    paper = StateSampler(PlanningProblem(scene), np.random.default_rng(0))
    assert all(paper.problem.world.is_valid(s.q, s.poses, edge_margin=0.0) for s in (paper.sample() for _ in range(5)))


def test_joint_space_samples_are_the_paper_s_draws():
    problem = PlanningProblem(easy_scene())
    rng_a, rng_b = np.random.default_rng(5), np.random.default_rng(5)
    s = StateSampler(problem, rng_a).sample()
    robot = problem.robot
    q = rng_b.uniform(robot.lower, robot.upper)  # Alg. 1's uniform draw, first
    assert np.array_equal(s.q, q)


def test_an_object_centric_push_moves_the_goal_object_towards_the_goal():
    scene = load_scene(SCENES / "low_clutter.yaml")
    problem = PlanningProblem(scene, planner.planner_info("push_rrt").default_settings())
    pushes = ObjectPushes(problem)
    rng = np.random.default_rng(0)
    start = problem.start
    gi = problem.goal_index
    goal = np.asarray(scene.goal.position)
    gains = []
    for _ in range(12):
        actions = pushes.actions(rng, start.q, start.poses, problem.settings.actions)
        assert len(actions) >= 2  # an approach (one or two legs) and the push
        q, poses = start.q, start.poses
        for a in actions:
            prop = problem.propagator.propagate(q, poses, a)
            if not prop.steps:
                break
            q, poses = prop.steps[-1].q, prop.steps[-1].poses
        if np.any(poses[gi] != start.poses[gi]):
            gains.append(np.linalg.norm(start.poses[gi, :2] - goal) - np.linalg.norm(poses[gi, :2] - goal))
    assert gains and np.median(gains) > 0.01  # pushes of the goal object bring it nearer the goal


def test_route_objects_are_those_beside_the_goal_object_s_way():
    d = base_scene_dict()
    d["objects"] = [{"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.42, -0.2, 0.0]},
                    {"name": "in_the_way", "shape": "cylinder", "size": [0.033, 0.12], "pose": [0.5, 0.0, 0.0]},
                    {"name": "far", "shape": "cylinder", "size": [0.033, 0.12], "pose": [0.75, -0.3, 0.0]}]
    d["goal"] = {"object": "target", "position": [0.55, 0.2], "radius": 0.1}
    problem = PlanningProblem(scene_from_dict(d, source="route.yaml"))
    assert [problem.search_scene.object_names[i] for i in route_objects(problem)] == ["in_the_way"]


def test_push_rrt_solves_replays_bit_for_bit_and_shortcuts(solved, tmp_path):
    scene, result = solved
    assert result.algorithm == "push_rrt"
    assert_actions_tile_states(result)
    assert result.stats.planner["object_pushes"] > 0
    loaded = planner.load_plan(planner.save_plan(result, tmp_path / "p.json"))
    assert loaded.settings == planner.planner_info("push_rrt").default_settings()
    states = planner.replay(scene, loaded)
    assert len(states) == len(result.states)
    assert all(np.array_equal(a.q, b.q) and np.array_equal(a.poses, b.poses) for a, b in zip(states, result.states))
    short = planner.shortcut(scene, loaded, time_budget=120, max_attempts=20, seed=0)
    assert short.success and short.stats.path_length_joint <= short.stats.shortcut.path_length_joint_before


def test_a_start_with_no_object_push_possible_still_plans_with_random_actions():
    """Every extension asks for a push (object_pushes = 1), but the goal object is beyond one approach from
    the hand (60 cm): those extensions fall back to random actions, which grow the tree towards it."""
    d = base_scene_dict()
    d["objects"] = [{"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.72, -0.3, 0.0]}]
    d["goal"] = {"object": "target", "position": [0.58, -0.3], "radius": 0.1}
    scene = planner.scene_from_dict(d, source="far.yaml")
    settings = replace(planner.planner_info("push_rrt").default_settings(), object_pushes=1.0)
    problem = PlanningProblem(scene, settings)
    rng = np.random.default_rng(0)
    start = problem.start
    assert not any(ObjectPushes(problem).actions(rng, start.q, start.poses, settings.actions) for _ in range(100))
    result = planner.plan(scene, "push_rrt", settings=settings, seed=0, max_iterations=60, time_budget=300)
    assert result.stats.tree_size > 20
    assert 0 <= result.stats.planner["object_pushes"] < result.stats.iterations


def test_the_same_seed_gives_the_same_push_rrt_tree():
    scene = easy_scene()
    a = planner.plan(scene, "push_rrt", seed=3, time_budget=300, max_iterations=40)
    b = planner.plan(scene, "push_rrt", seed=3, time_budget=300, max_iterations=40)
    assert np.array_equal(a.tree.q, b.tree.q) and np.array_equal(a.tree.poses, b.tree.poses)


@pytest.mark.parametrize("field", ["goal_bias", "target_bias", "object_pushes"])
def test_a_bias_outside_zero_to_one_is_refused_in_one_line(field, run_cli, tmp_path):
    with pytest.raises(RearrangementError, match=rf"^{field}: needs a probability in \[0, 1\], got -0.1$"):
        planner.plan(easy_scene(), "push_rrt", settings=PlannerSettings(**{field: -0.1}))
    path = tmp_path / "easy.yaml"
    planner.save_scene(easy_scene(), path)
    r = run_cli("plan", path, "--algorithm", "push_rrt", "--set", f"{field}=-0.1", "--out", tmp_path / "x.json")
    assert r.returncode == 2 and r.stderr.strip() == f"error: --set {field}: needs a probability in [0, 1], got -0.1"
    assert not (tmp_path / "x.json").exists()


def test_two_workers_race_two_searches_and_pick_the_same_winner_every_time():
    scene = easy_scene()
    runs = [planner.plan(scene, "push_rrt", seed=0, time_budget=300, max_iterations=400, workers=2) for _ in range(2)]
    one = planner.plan(scene, "push_rrt", seed=0, time_budget=300, max_iterations=400)
    for r in runs:
        assert r.success and r.stats.planner["workers"] == 2 and r.stats.planner["winner"] in (0, 1)
    a, b = runs
    assert a.stats.planner["winner"] == b.stats.planner["winner"] and len(a.states) == len(b.states)
    assert all(np.array_equal(x.q, y.q) and np.array_equal(x.poses, y.poses) for x, y in zip(a.states, b.states))
    # the winner solved in no more iterations than worker 0, which is the one-worker search
    assert a.stats.iterations <= one.stats.iterations
    if a.stats.planner["winner"] == 0:
        assert all(np.array_equal(x.q, y.q) for x, y in zip(a.states, one.states))
    states = planner.replay(scene, a)  # a raced plan replays like any other
    assert all(np.array_equal(x.q, y.q) and np.array_equal(x.poses, y.poses) for x, y in zip(states, a.states))


def test_a_script_that_plans_on_two_workers_without_a_main_guard_is_told_what_to_do(tmp_path):
    # Spawned workers import the caller's script; unguarded, its top level plans again in each of
    # them. The plan must end with one line saying what to do, not a traceback per worker.
    import subprocess
    import sys

    from planner.planning.parallel import UNGUARDED

    script = tmp_path / "unguarded.py"
    script.write_text("import planner\n"
                      f"scene = planner.load_scene({str(SCENES.parent / 'tests' / 'data' / 'first_push.yaml')!r})\n"
                      "try:\n"
                      "    planner.plan(scene, 'push_rrt', time_budget=60, max_iterations=5, seed=0, workers=2)\n"
                      "except planner.RearrangementError as exc:\n"
                      "    print(exc)\n")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == UNGUARDED and r.stderr.strip() == "", (r.stdout, r.stderr)
    assert 'if __name__ == "__main__":' in UNGUARDED


def test_a_worker_count_below_one_is_refused_in_one_line(run_cli, tmp_path):
    with pytest.raises(RearrangementError, match=r"^workers: needs a whole number >= 1, got 0$"):
        planner.plan(easy_scene(), workers=0)
    path = tmp_path / "easy.yaml"
    planner.save_scene(easy_scene(), path)
    r = run_cli("plan", path, "--workers", "0", "--out", tmp_path / "x.json")
    assert r.returncode == 2 and r.stderr.strip() == "error: workers: needs a whole number >= 1, got 0"
    assert not (tmp_path / "x.json").exists()


def test_the_experiment_runs_each_planner_with_its_own_search_under_the_paper_s_conditions():
    from planner.planning.settings import PAPER_SETTINGS, experiment_settings

    assert experiment_settings(planner.planner_info("pc_rrt").default_settings()) == PAPER_SETTINGS
    ours = experiment_settings(planner.planner_info("push_rrt").default_settings())
    assert (ours.goal_margin, ours.physics.edge_margin) == (PAPER_SETTINGS.goal_margin, PAPER_SETTINGS.physics.edge_margin)
    assert (ours.k, ours.object_pushes) == (1, planner.planner_info("push_rrt").default_settings().object_pushes)


@pytest.mark.parametrize("changes, message", [
    ("object_pushes=2", r"^--set object_pushes: needs a probability in \[0, 1\], got 2.0$"),
    ("k=0", r"^--set k: needs a whole number >= 1, got 0$"),
    ("reach=1", r"^--set reach: unknown setting \(known: k, "),
    ("physics.gravity_x=1", r"^--set physics.gravity_x: unknown setting"),
    ("actions.duration=[0.25", r"^--set actions.duration: needs a list of 2 numbers, got '\[0.25'$"),
    ("actions.duration=[2,1]", r"^--set actions.duration: needs 0 < min <= max seconds, got \(2.0, 1.0\)$"),
    ("arm_sampling=sideways", r"^--set arm_sampling: needs one of joint_space, push_plane, got 'sideways'$"),
    ("goal_bias", r"^--set: needs field=value, got 'goal_bias'$"),
])
def test_settings_changes_are_read_or_refused_in_one_line(changes, message):
    from planner.planning.settings import settings_with

    base = planner.planner_info("push_rrt").default_settings()
    with pytest.raises(RearrangementError, match=message):
        settings_with(base, changes)
    changed = settings_with(base, "k=2,actions.duration=[0.25,3.0],physics.edge_margin=0,arm_sampling=push_plane")
    assert (changed.k, changed.actions.duration, changed.physics.edge_margin, changed.arm_sampling) == \
        (2, (0.25, 3.0), 0.0, ArmSampling.PUSH_PLANE)
    assert replace(changed, k=base.k, actions=base.actions, physics=base.physics, arm_sampling=base.arm_sampling) == base
