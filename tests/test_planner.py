"""PC-RRT and Static RRT: planning, determinism, replay, shortcutting, plan files, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import yaml
import pytest

import planner
from planner import (InvalidStateError, Metric, PlanFileError, Progress, Propagator, RearrangementError, StopReason,
                     scene_from_dict, static_scene)

from conftest import SCENES, CountingCancel, assert_actions_tile_states, base_scene_dict, easy_scene


@pytest.fixture(scope="module")
def solved():
    scene = easy_scene()
    # Seed 1: solved in 158 iterations under both collision back ends. (Seed 0 took 1,776 iterations
    # with python-fcl and none within 4,000 with coal: the two trees part at propagation 153, where
    # the contact points on the can differ by millimetres, and chance does the rest.)
    result = planner.plan(scene, "pc_rrt", seed=1, time_budget=300, max_iterations=4000)
    assert result.success, result.why()
    return scene, result


def test_pc_rrt_solves_and_its_states_follow_the_physics(solved):
    scene, result = solved
    target = scene.object_index("target")
    final = result.states[-1]
    assert np.hypot(*(final.poses[target, :2] - np.array(scene.goal.position))) <= scene.goal.radius
    assert result.states[0].q.tolist() == list(scene.robot.start)
    assert_actions_tile_states(result)   # consecutive, each with its duration in physics steps
    # every state is on the push plane, valid, and the hand moved no faster than the bound
    prop = Propagator(scene)
    world = prop.model.world
    for s in result.states[::10]:
        assert prop.plane_error(s.q) < 1e-3
        assert world.is_valid(s.q, s.poses)
    assert any(s.contacts for s in result.states)  # it pushed something
    assert result.stats.iterations > 0 and result.stats.tree_size == len(result.tree.q)
    assert result.stats.object_displacement > 0.05


def test_replay_reproduces_the_stored_states_exactly(solved, tmp_path):
    scene, result = solved
    path = planner.save_plan(result, tmp_path / "p.json")
    loaded = planner.load_plan(path)
    assert loaded.scene == scene and len(loaded.states) == len(result.states)
    states = planner.replay(loaded.scene, loaded)
    assert len(states) == len(result.states)
    worst = max(max(np.abs(a.q - b.q).max(), np.abs(a.poses - b.poses).max()) for a, b in zip(states, loaded.states))
    assert worst <= 1e-9


def test_the_same_seed_gives_the_same_plan():
    scene = easy_scene()
    a = planner.plan(scene, "pc_rrt", seed=3, time_budget=300, max_iterations=60)
    b = planner.plan(scene, "pc_rrt", seed=3, time_budget=300, max_iterations=60)
    c = planner.plan(scene, "pc_rrt", seed=4, time_budget=300, max_iterations=60)
    assert np.array_equal(a.tree.q, b.tree.q) and np.array_equal(a.tree.poses, b.tree.poses)
    assert not np.array_equal(a.tree.q[: len(c.tree.q)], c.tree.q[: len(a.tree.q)])


def test_shortcutting_shortens_and_the_result_replays(solved):
    scene, result = solved
    short = planner.shortcut(scene, result, time_budget=120, max_attempts=40, seed=0)
    s = short.stats
    assert s.path_length_joint <= s.shortcut.path_length_joint_before
    assert s.shortcut.attempts == 40
    target = scene.object_index("target")
    assert np.hypot(*(short.states[-1].poses[target, :2] - np.array(scene.goal.position))) <= scene.goal.radius
    states = planner.replay(scene, short)
    worst = max(max(np.abs(a.q - b.q).max(), np.abs(a.poses - b.poses).max()) for a, b in zip(states, short.states))
    assert len(states) == len(short.states) and worst <= 1e-9
    assert result.stats.shortcut is None  # the input plan is left as it was


def test_static_rrt_moves_only_the_goal_object():
    scene = easy_scene()
    fixed = static_scene(scene)
    assert fixed.object_names == ("target",) and [o.name for o in fixed.obstacles] == ["can"]
    assert fixed.obstacles[0].pose[2] == pytest.approx(0.74 + 0.06)
    result = planner.plan(scene, "static_rrt", seed=1, time_budget=300, max_iterations=4000)
    assert result.success
    can = scene.object_index("can")
    assert all(s.poses[can].tobytes() == result.states[0].poses[can].tobytes() for s in result.states)
    assert result.algorithm == "static_rrt"


def test_a_goal_already_reached_is_a_zero_length_success():
    scene = easy_scene(position=[0.42, -0.1])
    result = planner.plan(scene, seed=0, time_budget=5)
    assert result.success and len(result.states) == 1 and result.actions == []


def test_an_invalid_start_names_the_pair():
    d = base_scene_dict()
    d["objects"][1]["pose"] = [0.63, 0.12, 0.0]
    scene = scene_from_dict(d, source="bad_start.yaml")
    with pytest.raises(InvalidStateError, match=r"bad_start.yaml: robot.start: the start state is invalid: object 'target' penetrates object 'can'"):
        planner.plan(scene, time_budget=5)


def test_a_goal_out_of_reach_is_a_clear_error():
    d = base_scene_dict()
    d["table"] = {"position": [1.3, 0.0], "size": [0.8, 0.8], "height": 0.74}
    d["objects"] = [{"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [1.2, 0.0, 0.0]}]
    d["goal"] = {"object": "target", "position": [1.6, 0.2], "radius": 0.1}
    scene = scene_from_dict(d, source="far.yaml")
    with pytest.raises(InvalidStateError, match=r"goal.position: the goal region at \[1.6, 0.2\] is out of the arm's reach"):
        planner.plan(scene, time_budget=5)


def test_a_goal_whose_far_edge_is_out_of_reach_is_a_clear_error():
    d = base_scene_dict()
    d["table"] = {"position": [0.8, 0.0], "size": [1.2, 0.8], "height": 0.74}
    d["goal"] = {"object": "target", "position": [0.9, 0.0], "radius": 0.1}   # its centre is reached, 1.0 m is not
    scene = scene_from_dict(d, source="edge.yaml")
    with pytest.raises(InvalidStateError, match=r"goal.position: the goal region's far edge at \[1, 0\] is out of the "
                                                r"arm's reach on the push plane"):
        planner.check_start(scene)


def test_a_start_off_the_push_plane_is_a_clear_error():
    d = base_scene_dict()
    d["robot"]["start"] = [0.0, 0.3, 0.0, 1.0, 0.0, 0.5, 0.0]
    scene = scene_from_dict(d, source="tilted.yaml")
    with pytest.raises(InvalidStateError, match="not on the push plane"):
        planner.plan(scene, time_budget=5)


@pytest.mark.parametrize("budget", [0, -1.0])
def test_budgets_must_be_positive(budget):
    with pytest.raises(RearrangementError, match="must be positive"):
        planner.plan(easy_scene(), time_budget=budget)
    with pytest.raises(RearrangementError, match="must be positive"):
        planner.plan(easy_scene(), max_iterations=0)


def test_unknown_algorithm():
    with pytest.raises(RearrangementError, match="unknown algorithm 'darrt2'"):
        planner.plan(easy_scene(), "darrt2")


UNREACHABLE_SOON = planner.PlannerSettings(goal_margin=0.0999)
"""Settings under which no search ends by itself in a test's time: the goal object's centre must come
within 0.1 mm of the goal's centre. For the tests of cancelling and progress."""


def test_progress_is_reported_and_cancel_stops_at_the_next_extension():
    scene = scene_from_dict(base_scene_dict(), source="two_objects.yaml")
    reports: list[Progress] = []
    cancel = CountingCancel()

    def progress(report: Progress) -> None:
        reports.append(report)
        if len(reports) == 3:  # cancel after the third report, from inside the search
            cancel.set()

    result = planner.plan(scene, seed=0, time_budget=600, progress=progress, cancel=cancel, settings=UNREACHABLE_SOON)
    assert result.reason == StopReason.CANCELLED and not result.success
    assert cancel.seen_set == 1  # it stopped the first time it looked: within one extension
    # Three reports on the clock, then the search's last one (at its end: the nodes grown since the third).
    assert len(reports) == 4 and all(isinstance(r, Progress) for r in reports)
    last = reports[-1]
    assert last.iterations == result.stats.iterations and last.tree_size == result.stats.tree_size
    assert sum(len(r.new_q) for r in reports) == last.tree_size  # every node (the root too) streamed once
    gaps = np.diff([r.elapsed for r in reports[:3]])
    assert gaps.min() >= planner.PlannerSettings().progress_interval  # never more often than the interval
    assert "\n" not in str(last) and len(repr(last)) < 300  # printable: no arrays dumped


def test_the_metric_wraps_angles_and_weights_objects():
    Q = np.zeros((2, 7))
    P = np.array([[[0.0, 0.0, np.pi - 0.01]], [[0.1, 0.0, 0.0]]])
    metric = Metric(1.0, np.array([10.0]), 0.05)
    d = metric.distances(Q, P, np.zeros(7), np.array([[0.0, 0.0, -np.pi + 0.01]]))
    assert d[0] == pytest.approx(10 * 0.05 * 0.02, rel=1e-6)  # 0.02 rad the short way round
    assert d[1] == pytest.approx(10 * np.hypot(0.1, 0.05 * (np.pi - 0.01)), rel=1e-6)
    scratch = (np.empty((5, 7)), np.empty((5, 1, 3)))
    assert metric.distances(Q, P, np.zeros(7), np.array([[0.0, 0.0, -np.pi + 0.01]]), scratch).tobytes() == d.tobytes()


# ------------------------------------------------------------------ plan files
@pytest.mark.parametrize("mutate,words", [
    (lambda d: d.update(format="rearrangement-plan/0"), "format: needs 'rearrangement-plan/1'"),
    (lambda d: d.pop("states"), "states: missing"),
    (lambda d: d["states"][1].update(q=[0.0, 1.0]), "states[1].q: needs 7 numbers"),
    (lambda d: d["states"][0].update(objects=[[0, 0, 0]]), "states[0].objects: needs 2 poses"),
    (lambda d: d["actions"][0].update(end=10 ** 6), "actions[0].start: needs state indices"),
    (lambda d: d["scene"]["objects"][0].update(size=[0.1, -0.1, 0.1]), "scene: objects[0].size"),
])
def test_a_malformed_plan_file_gives_one_line(solved, tmp_path, mutate, words):
    _, result = solved
    path = planner.save_plan(result, tmp_path / "p.json")
    data = json.loads(path.read_text())
    mutate(data)
    path.write_text(json.dumps(data))
    with pytest.raises((PlanFileError, planner.SceneError)) as info:
        planner.load_plan(path)
    message = str(info.value).replace(f"{path}: ", "", 1)
    assert "\n" not in str(info.value)
    assert words.replace("scene: ", "") in message


def test_an_action_of_negative_duration_is_bad_input_not_an_unconfirmed_plan(run_cli, solved, tmp_path):
    _, result = solved
    path = planner.save_plan(result, tmp_path / "p.json")
    data = json.loads(path.read_text())
    data["actions"][1]["duration"] = -0.5
    path.write_text(json.dumps(data))
    with pytest.raises(PlanFileError, match=r"p.json: actions\[1\].duration: needs a positive duration \(s\), got -0.5$"):
        planner.load_plan(path)
    r = run_cli("replay", path)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip().splitlines() == [f"error: {path}: actions[1].duration: needs a positive duration (s), got -0.5"]


def test_every_plan_statistic_survives_a_plan_file():
    # Each scalar field by its own name: a field added to PlanStats and not to its file keys fails here.
    from dataclasses import fields

    from planner.planning.types import PlanStats, RunRecord

    nested = {"planner", "shortcut", "robustness", "run"}
    values = {f.name: (k + 1 if f.type == "int" else k + 0.25) for k, f in enumerate(fields(PlanStats))
              if f.name not in nested}
    stats = PlanStats(**values, planner={"workers": 2}, run=RunRecord(True, 0.5, "missed", 1, 2, 3, 40, 5))
    again = PlanStats.from_dict(json.loads(json.dumps(stats.to_dict())))
    assert again == stats
    assert PlanStats.from_dict(PlanStats().to_dict()) == PlanStats()


def test_a_plan_file_moved_to_a_folder_of_another_depth_loads_and_replays(run_cli, tmp_path):
    # Shipped meshes are named by resource name, a user's own by absolute path: both survive a move.
    import shutil

    scene = planner.load_scene(SCENES / "seven_objects.yaml")
    result = planner.plan(scene, "push_rrt", seed=3, time_budget=300, max_iterations=800, workers=1)
    assert result.success, result.why()
    deep = tmp_path / "a" / "b" / "c"
    deep.mkdir(parents=True)
    path = planner.save_plan(result, deep / "p.json")
    meshes = [o["mesh"] for o in json.loads(path.read_text())["scene"]["objects"] if o["shape"] == "mesh"]
    assert meshes == ["static:meshes/bowl.stl"]
    moved = tmp_path / "shared.json"
    shutil.copy(path, moved)
    plan = planner.load_plan(moved)
    states = planner.replay(plan.scene, plan)
    assert all(np.array_equal(a.poses, b.poses) and np.array_equal(a.q, b.q) for a, b in zip(states, plan.states))
    r = run_cli("replay", moved)
    assert r.returncode == 0 and "plan confirmed" in r.stdout, r.stdout + r.stderr
    # a user's own mesh, beside the scene: named by its absolute path, it loads from any folder
    own = tmp_path / "meshes" / "my_bowl.stl"
    own.parent.mkdir()
    shutil.copy(planner.resources.static_dir() / "meshes" / "bowl.stl", own)
    data = planner.scene_to_dict(scene, tmp_path)
    data["objects"] = [dict(o, mesh="meshes/my_bowl.stl") if o["shape"] == "mesh" else o for o in data["objects"]]
    mine = planner.scene_from_dict(data, base_dir=tmp_path)
    portable = planner.scene_to_dict(mine, portable=True)
    assert [o["mesh"] for o in portable["objects"] if o["shape"] == "mesh"] == [str(own.resolve())]
    assert planner.scene_from_dict(portable, base_dir=deep).objects == mine.objects


def test_a_truncated_plan_file(solved, tmp_path):
    _, result = solved
    path = planner.save_plan(result, tmp_path / "p.json")
    path.write_text(path.read_text()[:200])
    with pytest.raises(PlanFileError, match=r"p.json: line \d+, column \d+: not valid JSON"):
        planner.load_plan(path)
    with pytest.raises(PlanFileError, match="no such file"):
        planner.load_plan(tmp_path / "absent.json")


# ------------------------------------------------------------------ the command line
def test_cli_plan_replay_and_shortcut(run_cli, tmp_path, solved):
    import yaml

    scene, _ = solved
    scene_path = tmp_path / "easy.yaml"
    planner.save_scene(scene, scene_path)
    out = tmp_path / "p.json"
    # The default race of searches: with a time budget the winner depends on the clock, and whichever
    # wins, its plan replays to the bit in the fresh process of `rearrange replay`.
    r = run_cli("plan", scene_path, "--seed", "0", "--budget", "120", "--out", out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "solved in" in r.stdout and out.exists()
    r = run_cli("replay", out)
    assert r.returncode == 0 and "plan confirmed" in r.stdout
    # A fixed number of attempts, not a time budget: the same shortcut on every run and machine.
    r = run_cli("shortcut", out, "--budget", "120", "--max-attempts", "40", "--out", tmp_path / "s.json")
    assert r.returncode == 0 and "manipulator path" in r.stdout
    assert run_cli("replay", tmp_path / "s.json").returncode == 0
    # a tampered plan is not confirmed
    data = json.loads(out.read_text())
    data["states"][-1]["objects"][0][0] += 0.01
    out.write_text(json.dumps(data))
    r = run_cli("replay", out)
    assert r.returncode == 1 and "NOT confirmed" in r.stdout
    del yaml


def test_cli_plan_not_solved_and_bad_input(run_cli, tmp_path):
    r = run_cli("plan", "scenes/seven_objects.yaml", "--budget", "0.5", "--out", tmp_path / "x.json")
    assert r.returncode == 1 and "not solved (budget spent)" in r.stdout
    r = run_cli("plan", "scenes/seven_objects.yaml", "--budget", "-3")
    assert r.returncode == 2 and "positive" in r.stderr
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    r = run_cli("replay", bad)
    assert r.returncode == 2 and r.stderr.startswith("error: ") and "Traceback" not in r.stderr


# ------------------------------------------------------------------ plan files written before the typed statistics
V1 = Path(__file__).resolve().parent / "data" / "plans_v1"


@pytest.mark.parametrize("name", ["first_push.shortcut.json", "first_push.ompl_rrt.json"])
def test_plan_files_written_before_still_load_replay_and_keep_their_content(name, tmp_path):
    # Written by the code of 22d88e1 (before PlanStats, StopReason, SearchTree and recorded settings), plan_time 0.
    old = V1 / name
    plan = planner.load_plan(old)
    assert plan.success and plan.reason == StopReason.SOLVED and plan.stats.iterations > 0
    if "shortcut" in name:
        assert plan.stats.shortcut is not None and plan.stats.shortcut.attempts == 40
    else:
        assert plan.stats.planner["ompl_status"] == "Exact solution" and plan.stats.shortcut is None
    # No settings recorded: the physics of then (the collision library's normals, numpy's quasistatic solve). The
    # files are 6.1e-15 and 1.1e-16 from what 22d88e1 itself replays in a fresh process (they were written by a
    # process with another history), and today's replay is that one to the bit (measured by digest at 22d88e1).
    assert plan.settings == planner.LEGACY_SETTINGS
    states = planner.replay(plan.scene, plan)
    assert len(states) == len(plan.states)
    assert all(np.allclose(a.q, b.q, rtol=0, atol=1e-12) and np.allclose(a.poses, b.poses, rtol=0, atol=1e-12)
               for a, b in zip(states, plan.states))
    # Saved again, everything it held is byte for byte the same, and the settings are now recorded.
    again = json.loads(planner.save_plan(plan, tmp_path / name).read_text())
    recorded = again.pop("settings")
    assert json.dumps(again, indent=1) == old.read_text()
    assert recorded["physics"]["contact_normals"] == "collision"
    assert planner.load_plan(tmp_path / name).settings == plan.settings


def test_a_plan_file_without_the_pseudoinverse_setting_replays_with_the_svd_it_was_made_with(solved, tmp_path):
    from dataclasses import replace as with_

    from planner.planning.replay import replay_plan

    # A plan made with the SVD pseudoinverse: a solved plan's actions propagated under it (planning one anew on the
    # reference engine took minutes).
    svd = planner.PlannerSettings(physics=planner.PhysicsSettings(pseudoinverse=planner.Pseudoinverse.SVD,
                                                                  engine=planner.Engine.REFERENCE))
    scene, stored = solved
    states = replay_plan(planner.PlanningProblem(scene, svd), stored)
    assert len(states) > 50
    result = with_(stored, settings=svd, states=states)
    data = json.loads(planner.save_plan(result, tmp_path / "p.json").read_text())
    assert data["settings"]["physics"]["pseudoinverse"] == "svd"
    del data["settings"]["physics"]["pseudoinverse"]  # as files written before the setting existed
    (tmp_path / "old.json").write_text(json.dumps(data))
    loaded = planner.load_plan(tmp_path / "old.json")
    assert loaded.settings.physics.pseudoinverse == planner.Pseudoinverse.SVD
    replayed = planner.replay(scene, loaded)
    assert len(replayed) == len(states)
    assert all(np.array_equal(a.q, b.q) and np.array_equal(a.poses, b.poses) for a, b in zip(replayed, states))
    eigh_states = replay_plan(planner.PlanningProblem(scene, with_(svd, physics=with_(
        svd.physics, pseudoinverse=planner.Pseudoinverse.EIGH))), stored)
    assert not all(np.array_equal(a.q, b.q) for a, b in zip(eigh_states, states))  # the check can tell them apart
    # The default (eigen-decomposition) applies the same pseudoinverse: the same joint velocities to round-off.
    assert planner.PlannerSettings().physics.pseudoinverse == planner.Pseudoinverse.EIGH
    eigh, old = planner.Propagator(scene), planner.Propagator(scene, settings=svd.physics)
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = eigh.robot.random_configuration(rng)
        action = eigh.sample_action(rng, planner.ActionBounds())
        J, z = eigh._jacobian(q), np.asarray(action.nullspace)
        xdot = np.array([*action.velocity, 0.0, 0.0, 0.0, action.yaw_rate])
        pinv = np.linalg.pinv(J, rcond=1e-4)
        expected = pinv @ xdot + (np.eye(7) - pinv @ J) @ z  # Alg. 2, line 5, as written
        assert np.array_equal(old.joint_velocity(q, action), expected)
        assert np.allclose(eigh.joint_velocity(q, action), expected, rtol=0, atol=1e-8 * max(1.0, np.abs(expected).max()))


def test_free_text_reasons_of_old_files_are_kept_as_detail(tmp_path):
    data = json.loads((V1 / "first_push.ompl_rrt.json").read_text())
    data.update(success=False, reason="OMPL: Approximate solution", states=data["states"][:1], actions=[])
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data, indent=1))
    plan = planner.load_plan(path)
    assert plan.reason == StopReason.NO_SOLUTION and plan.detail == "OMPL: Approximate solution"
    assert json.loads(planner.save_plan(plan, tmp_path / "new.json").read_text())["reason"] == "OMPL: Approximate solution"


def test_a_crowded_table_makes_the_sampler_say_so():
    # Seven objects on a 40 x 30 cm table: almost every uniform sample overlaps something.
    d = base_scene_dict()
    d["table"] = {"position": [0.5, 0.0], "size": [0.4, 0.3], "height": 0.74}
    d["objects"] = [{"name": f"box{i}", "shape": "box", "size": [0.09, 0.09, 0.1],
                     "pose": [0.35 + 0.1 * (i % 4), -0.08 + 0.15 * (i // 4), 0.0]} for i in range(7)]
    d["goal"] = {"object": "box0", "position": [0.4, -0.05], "radius": 0.05}
    scene = scene_from_dict(d, source="crowded.yaml")
    settings = planner.PlannerSettings(max_sample_attempts=2)
    result = planner.plan(scene, seed=0, time_budget=300, max_iterations=30, settings=settings)
    assert 0 < result.stats.sample_failures <= result.stats.iterations
    assert planner.plan_to_dict(result)["stats"]["sample_failures"] == result.stats.sample_failures


def test_an_unsolved_plan_file_loads_and_replays_to_nothing(tmp_path, run_cli):
    scene = easy_scene()
    result = planner.plan(scene, seed=0, time_budget=300, max_iterations=1)
    assert not result.success and result.states == []
    loaded = planner.load_plan(planner.save_plan(result, tmp_path / "unsolved.json"))
    assert not loaded.success and loaded.reason == StopReason.ITERATION_BUDGET and planner.replay(scene, loaded) == []
    r = run_cli("replay", tmp_path / "unsolved.json")
    assert r.returncode == 0 and "replayed 0 of 0 states" in r.stdout and "Traceback" not in r.stderr


def test_a_goal_margin_makes_the_plan_end_inside_the_shrunk_region_and_is_recorded(tmp_path, run_cli):
    scene = easy_scene()
    settings = planner.PlannerSettings(goal_margin=0.04)
    result = planner.plan(scene, seed=0, time_budget=300, max_iterations=4000, settings=settings)
    assert result.success, result.why()
    target = scene.object_index("target")
    end = np.hypot(*(result.states[-1].poses[target, :2] - np.array(scene.goal.position)))
    assert end <= scene.goal.radius - 0.04
    loaded = planner.load_plan(planner.save_plan(result, tmp_path / "m.json"))
    assert loaded.settings.goal_margin == 0.04
    states = planner.replay(scene, loaded)  # under its own settings: it reaches the shrunk region again
    assert np.array_equal(states[-1].poses, result.states[-1].poses)
    # A margin must leave some goal region: refused with one line, exit 2 at the command line.
    with pytest.raises(RearrangementError, match=r"goal_margin: needs a number >= 0 and below the goal's radius \(0.1\), got 0.1"):
        planner.plan(scene, settings=planner.PlannerSettings(goal_margin=0.1))
    path = tmp_path / "easy.yaml"
    planner.save_scene(scene, path)
    r = run_cli("plan", path, "--goal-margin", "-0.01", "--out", tmp_path / "x.json")
    assert r.returncode == 2 and r.stderr.startswith("error: goal_margin") and not (tmp_path / "x.json").exists()


def test_the_edge_margin_is_a_setting_the_command_line_can_change(tmp_path, run_cli):
    # A 2 cm die with its centre 1.5 cm inside the table's edge (its footprint on the table, as scene files
    # require): invalid at the default margin (2.5 cm), fine at 0 (the paper's).
    d = base_scene_dict()
    d["objects"].append({"name": "die", "shape": "box", "size": [0.02, 0.02, 0.02],
                         "pose": [0.5, d["table"]["position"][1] + d["table"]["size"][1] / 2 - 0.015, 0.0]})
    path = tmp_path / "edge.yaml"
    path.write_text(yaml.safe_dump(d))
    r = run_cli("plan", path, "--budget", "0.5", "--out", tmp_path / "a.json")
    assert r.returncode == 2 and "within 2.5 cm of its edge" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("plan", path, "--budget", "0.5", "--edge-margin", "0", "--out", tmp_path / "b.json")
    assert r.returncode in (0, 1), r.stderr
    assert planner.load_plan(tmp_path / "b.json").settings.physics.edge_margin == 0.0
    r = run_cli("plan", path, "--edge-margin", "-0.01", "--out", tmp_path / "c.json")
    assert r.returncode == 2 and r.stderr.startswith("error: edge_margin") and not (tmp_path / "c.json").exists()


def test_plan_set_changes_any_setting_and_the_plan_file_records_it(tmp_path, run_cli):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(base_scene_dict()))
    r = run_cli("plan", path, "--budget", "0.5", "--workers", "1", "--set", "physics.tipping=true,goal_bias=0.3",
                "--out", tmp_path / "a.json")
    assert r.returncode in (0, 1), r.stderr
    loaded = planner.load_plan(tmp_path / "a.json")
    assert loaded.settings.physics.tipping is True and loaded.settings.goal_bias == 0.3
    r = run_cli("plan", path, "--set", "physics.tiping=true", "--out", tmp_path / "b.json")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "tiping" in r.stderr
    assert not (tmp_path / "b.json").exists()
    r = run_cli("plan", path, "--set", "physics.tipping=true,physics.tipping_safety=0.5", "--out", tmp_path / "c.json")
    assert r.returncode == 2 and r.stderr.strip() == ("error: physics.tipping_safety: needs a number >= 1 (1: the tipping "
                                                      "condition itself), got 0.5")
    assert not (tmp_path / "c.json").exists()
    own = planner.PlannerSettings(physics=planner.PhysicsSettings(tipping=True, tipping_safety_of=(("box", 1.3),)))
    with pytest.raises(planner.RearrangementError, match=r"^physics.tipping_safety_of: needs \(object name, factor >= 1\) "
                                                         r"pairs naming objects of the scene \(.*\), got \('box', 1.3\)$"):
        planner.PlanningProblem(planner.load_scene(path), own)
    from dataclasses import replace

    from planner.planning.settings import settings_from_dict, settings_to_dict

    own = replace(own, physics=replace(own.physics, tipping_safety_of=(("can", 1.3),)))
    planner.PlanningProblem(planner.load_scene(path), own)
    assert settings_from_dict(json.loads(json.dumps(settings_to_dict(own)))) == own     # as plan files record it
    with pytest.raises(ValueError, match=r"^settings.physics.tipping_safety_of: needs a list of \[object name, factor\] pairs"):
        settings_from_dict({"physics": {"tipping_safety_of": [["can"]]}})
