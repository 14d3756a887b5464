"""Any URDF arm by configuration: package:// meshes, locked joints, SRDF pairs, the push frame and an IK start.

The toy arm below is written into a package folder per test; the Franka Panda of example-robot-data is the
worked example (skipped, with the reason, when the extra ``arms`` is absent).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

import planner
from planner import CollisionWorld, Robot, RobotModelError, SceneError, load_scene, scene_from_dict
from planner.planning.propagation import Propagator
from planner.scene.robot import PushFrame, RobotOptions
from planner.scene.writing import dump_scene

from conftest import ARMS_INSTALLED, ARMS_MISSING, ROOT

PANDA_SCENE = ROOT / "examples" / "data" / "panda_push.yaml"
PANDA_URDF = "package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf"
PANDA_SRDF = "package://example-robot-data/robots/panda_description/srdf/panda.srdf"
needs_arms = pytest.mark.skipif(not ARMS_INSTALLED, reason=ARMS_MISSING)

# A 4-joint arm on a post with a prismatic "finger": shoulder yaw, shoulder pitch, elbow and wrist pitch, finger slide.
# Its last link ("hand") is a box whose local z points along the forearm; a mesh link comes from its package.
TOY_URDF = """<?xml version="1.0"?>
<robot name="toy">
  <link name="base"><collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.05" length="0.4"/></geometry>
    </collision></link>
  <link name="shoulder"><visual><geometry><mesh filename="package://toyarm/meshes/shoulder.stl"/></geometry></visual>
    <collision><geometry><sphere radius="0.06"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.06 0.06"/></geometry></collision>
    </link>
  <link name="fore"><collision><origin xyz="0.18 0 0"/><geometry><box size="0.36 0.05 0.05"/></geometry></collision>
    </link>
  <link name="wrist"/>
  <link name="hand"><collision><geometry><box size="0.02 0.1 0.06"/></geometry></collision></link>
  <link name="finger"><collision><geometry><box size="0.01 0.01 0.03"/></geometry></collision></link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="shoulder"/><origin xyz="0 0 0.45"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="pitch" type="revolute"><parent link="shoulder"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="2"/></joint>
  <joint name="wrist_pitch" type="revolute"><parent link="fore"/><child link="wrist"/><origin xyz="0.38 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="2"/></joint>
  <joint name="wrist_mount" type="fixed"><parent link="wrist"/><child link="hand"/><origin rpy="0 1.5708 0"/></joint>
  <joint name="slide" type="prismatic"><parent link="hand"/><child link="finger"/><origin xyz="0 0.03 0.04"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.1"/></joint>
</robot>
"""
TOY_SRDF = """<?xml version="1.0"?>
<robot name="toy"><disable_collisions link1="base" link2="upper" reason="Never"/>
  <disable_collisions link1="hand" link2="finger" reason="Adjacent"/></robot>
"""


@pytest.fixture
def toy_packages(tmp_path: Path) -> Path:
    """A folder holding the package ``toyarm`` (urdf/toy.urdf, srdf/toy.srdf, meshes/shoulder.stl)."""
    package = tmp_path / "packages" / "toyarm"
    for sub in ("urdf", "srdf", "meshes"):
        (package / sub).mkdir(parents=True)
    (package / "urdf" / "toy.urdf").write_text(TOY_URDF)
    (package / "srdf" / "toy.srdf").write_text(TOY_SRDF)
    trimesh.creation.box((0.1, 0.1, 0.1)).export(package / "meshes" / "shoulder.stl")
    return tmp_path / "packages"


def toy_scene_dict(**robot) -> dict:
    r = {"urdf": "package://toyarm/urdf/toy.urdf", "package_path": ["packages"], "locked_joints": {"slide": 0.0},
         "push_frame": {"parent": "hand", "xyz": [0, 0, 0], "up": "-x", "face": "+y"}, "base": [0, 0, 0.4, 0]}
    r.update(robot)
    return {"format": "rearrangement-scene/1", "name": "toy", "robot": {k: v for k, v in r.items() if v is not None},
            "table": {"position": [0.55, 0.0], "size": [0.4, 0.6], "height": 0.74}, "push_height": 0.08,
            "objects": [{"name": "target", "shape": "box", "size": [0.06, 0.06, 0.12], "pose": [0.6, 0.1, 0.0]}],
            "goal": {"object": "target", "position": [0.6, -0.1], "radius": 0.08}}


# ---------------------------------------------------------------------- package:// resolution
def test_package_meshes_are_found_on_the_package_path_the_scene_gives(toy_packages):
    scene = scene_from_dict(toy_scene_dict(), base_dir=toy_packages.parent)
    robot = planner.build_robot(scene)
    meshes = [g.meshPath for g in robot.visual_model.geometryObjects if g.meshPath]
    assert meshes == [str((toy_packages / "toyarm" / "meshes" / "shoulder.stl").resolve())]


def test_a_package_on_no_search_path_is_one_line_naming_the_setting(toy_packages, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    with pytest.raises(SceneError) as info:
        scene_from_dict(toy_scene_dict(package_path=None), source=toy_packages.parent / "toy.yaml")
    text = str(info.value)
    assert "robot.urdf" in text and "toyarm" in text and "robot.package_path or ROS_PACKAGE_PATH" in text
    assert "\n" not in text and isinstance(info.value, FileNotFoundError)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(toy_packages))     # the environment variable alone finds it
    scene = scene_from_dict(toy_scene_dict(package_path=None), source=toy_packages.parent / "toy.yaml")
    assert scene.robot.urdf == (toy_packages / "toyarm" / "urdf" / "toy.urdf").resolve()


def test_a_mesh_of_a_missing_package_names_the_folders_searched(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(TOY_URDF)   # its mesh names package toyarm, which no folder holds
    with pytest.raises(FileNotFoundError) as info:
        _ = Robot(urdf).visual_model
    assert "shoulder.stl" in str(info.value) and "folders searched" in str(info.value)


# ---------------------------------------------------------------------- locked joints, SRDF, push frame
def test_locked_joints_leave_the_configuration_and_the_links_stay(toy_packages):
    options = RobotOptions(package_path=(toy_packages,), locked_joints=(("slide", 0.03),))
    robot = Robot("package://toyarm/urdf/toy.urdf", options=options)
    assert robot.joint_names == ("yaw", "pitch", "elbow", "wrist_pitch")
    assert "finger" in robot.link_names
    full = Robot("package://toyarm/urdf/toy.urdf", options=RobotOptions(package_path=(toy_packages,)))
    assert full.nq == 5
    q = np.array([0.3, -0.2, 0.5, 0.1])
    np.testing.assert_allclose(robot.frame_pose("finger", q), full.frame_pose("finger", np.r_[q, 0.03]), atol=1e-12)


@pytest.mark.parametrize(("locked", "message"), [({"thumb": 0.0}, "no joint named 'thumb' to lock"),
                                                 ({"slide": 0.5}, "slide = 0.5 is outside its limits")])
def test_a_bad_locked_joint_is_one_line_naming_the_field(toy_packages, locked, message):
    with pytest.raises(SceneError) as info:
        scene_from_dict(toy_scene_dict(locked_joints=locked), base_dir=toy_packages.parent)
    assert info.value.field == "robot.locked_joints" and message in str(info.value)


def test_srdf_pairs_are_never_checked(toy_packages):
    options = RobotOptions(package_path=(toy_packages,), srdf="package://toyarm/srdf/toy.srdf",
                           disable_collisions=(("shoulder", "fore"),))
    robot = Robot("package://toyarm/urdf/toy.urdf", options=options)
    assert set(robot.disable_collisions) == {("shoulder", "fore"), ("base", "upper"), ("hand", "finger")}
    bad = RobotOptions(package_path=(toy_packages,), disable_collisions=(("shoulder", "elbow_link"),))
    with pytest.raises(RobotModelError, match="no link named 'elbow_link'"):
        Robot("package://toyarm/urdf/toy.urdf", options=bad)


def test_the_push_frame_sets_the_frame_and_the_axes_the_propagator_holds(toy_packages):
    scene = scene_from_dict(toy_scene_dict(), base_dir=toy_packages.parent)
    assert scene.robot.end_effector == "push_frame"
    robot = planner.build_robot(scene)
    assert robot.push_up_axis == (-1.0, 0.0, 0.0) and robot.push_face_axis == (0.0, 1.0, 0.0)
    propagator = Propagator(scene)
    np.testing.assert_array_equal(propagator.up_axis, [-1.0, 0.0, 0.0])
    # The offset is in the parent frame: 5 cm along the hand's z is 5 cm along the frame's own z.
    shifted = toy_scene_dict(push_frame={"parent": "hand", "xyz": [0, 0, 0.05], "up": "-x", "face": "+y"},
                             start=[0.1, 0.2, 0.3, 0.4])
    moved = planner.build_robot(scene_from_dict(shifted, base_dir=toy_packages.parent))
    q = np.array([0.1, 0.2, 0.3, 0.4])
    hand = moved.frame_pose("hand", q)
    np.testing.assert_allclose(moved.frame_pose("push_frame", q)[:3, 3], hand[:3, 3] + 0.05 * hand[:3, 2], atol=1e-12)


@pytest.mark.parametrize(("frame", "message"), [({"parent": "palm"}, "no frame named 'palm'"),
                                                ({"parent": "hand", "up": "+q"}, "needs a local axis"),
                                                ({"parent": "hand", "up": "+x", "face": "-x"}, "must be orthogonal")])
def test_a_bad_push_frame_is_one_line_naming_the_field(toy_packages, frame, message):
    with pytest.raises(SceneError) as info:
        scene_from_dict(toy_scene_dict(push_frame=frame), base_dir=toy_packages.parent)
    assert info.value.field.startswith("robot.push_frame") and message in str(info.value)


# ---------------------------------------------------------------------- the start
def test_a_start_is_found_on_the_push_plane_when_none_is_given(toy_packages):
    scene = scene_from_dict(toy_scene_dict(), base_dir=toy_packages.parent)
    robot = planner.build_robot(scene)
    q = np.asarray(scene.robot.start)
    assert Propagator(scene).plane_error(q) < 1e-5
    assert not CollisionWorld(scene, robot).violations(q, scene.start_poses())
    planner.check_start(scene)
    again = scene_from_dict(toy_scene_dict(), base_dir=toy_packages.parent)
    assert again.robot.start == scene.robot.start       # deterministic


def test_no_start_found_is_one_line_asking_for_one(toy_packages):
    d = toy_scene_dict(base=[0, 0, 2.5, 0])    # the plane is out of the arm's reach
    with pytest.raises(SceneError) as info:
        scene_from_dict(d, base_dir=toy_packages.parent)
    assert info.value.field == "robot.start" and "give robot.start" in str(info.value)


def test_the_options_survive_saving_and_loading(toy_packages, tmp_path):
    scene = scene_from_dict(toy_scene_dict(srdf="packages/toyarm/srdf/toy.srdf"), source=tmp_path / "toy.yaml")
    text = dump_scene(scene, tmp_path)
    robot = yaml.safe_load(text)["robot"]
    assert robot["urdf"] == "package://toyarm/urdf/toy.urdf"
    assert robot["locked_joints"] == {"slide": 0.0} and robot["push_frame"]["up"] == "-x"
    again = scene_from_dict(yaml.safe_load(text), source=tmp_path / "toy.yaml")
    assert again == scene


def test_robot_file_takes_the_same_options(toy_packages):
    options = planner.scene.robot.parse_robot_options(
        {"locked_joints": {"slide": 0.01}, "push_frame": {"parent": "hand", "up": "x"}}, None, toy_packages)
    assert options.locked_joints == (("slide", 0.01),)
    assert options.push_frame == PushFrame(parent="hand", up="+x")


# ---------------------------------------------------------------------- the Franka Panda, with no edited files
@needs_arms
def test_the_panda_loads_from_example_robot_data_with_seven_joints_and_its_srdf():
    options = RobotOptions(locked_joints=(("panda_finger_joint1", 0.02), ("panda_finger_joint2", 0.02)),
                           srdf=PANDA_SRDF)
    panda = Robot(PANDA_URDF, options=options, base=(0, 0, 0.74, 0))
    assert panda.nq == 7 and all(n.startswith("panda_joint") for n in panda.joint_names)
    assert len(panda.disable_collisions) >= 30
    # The SRDF's ready pose ("default" group state) is free of self-collision with its pairs, not without them.
    scene = load_scene(PANDA_SCENE)
    ready = np.array([0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398])
    without = Robot(PANDA_URDF, options=RobotOptions(locked_joints=options.locked_joints), base=(0, 0, 0.74, 0))
    assert CollisionWorld(scene, panda).arm_is_valid(ready)
    assert not CollisionWorld(scene, without).arm_is_valid(ready)


@needs_arms
def test_the_panda_scene_plans_and_replays_exactly_from_a_saved_plan(tmp_path):
    scene = load_scene(PANDA_SCENE)
    result = planner.plan(scene, time_budget=60, seed=0, workers=1)
    assert result.success, result.why()
    loaded = planner.load_plan(planner.save_plan(result, tmp_path / "panda.plan.json"))
    states = planner.replay(loaded.scene, loaded)
    assert len(states) == len(loaded.states)
    assert max(float(np.abs(a.poses - b.poses).max()) for a, b in zip(states, loaded.states)) == 0.0


@needs_arms
def test_the_panda_plans_from_the_command_line(run_cli, tmp_path):
    out = tmp_path / "panda.plan.json"
    result = run_cli("plan", PANDA_SCENE, "--budget", "60", "--workers", "1", "--out", out)
    assert result.returncode == 0, result.stderr
    replay = run_cli("replay", out)
    assert replay.returncode == 0 and "plan confirmed" in replay.stdout, replay.stdout + replay.stderr


def test_a_scene_naming_a_missing_package_exits_2_with_one_line(run_cli, tmp_path):
    d = yaml.safe_load(PANDA_SCENE.read_text())
    d["robot"]["urdf"] = "package://no-such-robots/arm/urdf/arm.urdf"
    path = tmp_path / "missing.yaml"
    path.write_text(yaml.safe_dump(d))
    result = run_cli("plan", path, "--budget", "5")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot.urdf" in lines[0] and "no-such-robots" in lines[0], result.stderr


# ---------------------------------------------------------------------- the Panda in the workbench
@needs_arms
def test_the_workbench_draws_plans_and_scrubs_the_panda(tmp_path):
    """Served with the Panda scene: the arm is drawn (its visual meshes, or its collision spheres and cylinders where
    the visual COLLADA files cannot be read), a plan solves and the Player scrubs it."""
    from viser_protocol import ViserClient

    from conftest import WORKBENCH_PLAN_TIMEOUT, WORKBENCH_UI_TIMEOUT, served, workbench_solve

    with served(PANDA_SCENE, tmp_path) as app:
        with ViserClient(app.server.get_port()) as client:
            drawn = app.view.links
            assert {"panda_link1", "panda_hand"} <= set(drawn), sorted(drawn)
            workbench_solve(app, client)
            client.set_value("Time", 0.0)
            client.wait_for(lambda: app.state.time == 0.0, WORKBENCH_UI_TIMEOUT, "the plan's start")
            handles = app.view._geom_handles
            before = {n: np.array(h.position) for n, h in handles.items()}
            half = app.playback.duration / 2
            client.set_value("Time", half)
            client.wait_for(lambda: abs(app.state.time - half) < 0.1, WORKBENCH_UI_TIMEOUT, "the scrubbed time")
            moved = [n for n, h in handles.items() if np.abs(np.array(h.position) - before[n]).max() > 1e-3]
            assert moved, "the drawn arm moves when the plan is scrubbed"
            if importlib.util.find_spec("mujoco") is not None:   # and it runs in MuJoCo with the Panda's servo gains
                client.click("Execute in MuJoCo")
                client.wait_for(lambda: app.state.run is not None and app.wait_idle(0.1), WORKBENCH_PLAN_TIMEOUT,
                                "the MuJoCo run")
                assert len(app.state.run.states) > 10 and app.state.run.scene.robot.model is None   # a package URDF


def test_an_arm_whose_visual_meshes_cannot_be_read_is_drawn_from_its_collision_geometry(toy_packages, caplog):
    from workbench.geometry import VisualPlacements, display_geometry

    (toy_packages / "toyarm" / "meshes" / "shoulder.stl").write_bytes(b"not a mesh at all")
    robot = planner.build_robot(scene_from_dict(toy_scene_dict(), base_dir=toy_packages.parent))
    with caplog.at_level("WARNING", logger="workbench"):
        model, meshes = display_geometry(robot)
    assert model is robot.collision_model and len(meshes) == len(robot.collision_model.geometryObjects)
    assert any("collision geometry" in r.getMessage() for r in caplog.records)
    placed = VisualPlacements(robot, model)(np.zeros(robot.nq))
    assert set(placed) == {g.name for g in model.geometryObjects}


# ---------------------------------------------------------------------- the shipped Panda: a robot file of the extra
def _panda_model_scene() -> dict:
    return {"format": "rearrangement-scene/1", "name": "panda_model", "robot": {"model": "panda"},
            "table": {"position": [0.475, 0.0], "size": [0.45, 0.8], "height": 0.74}, "push_height": 0.12,
            "objects": [{"name": "target", "shape": "box", "size": [0.06, 0.06, 0.15], "pose": [0.6, 0.0, 0.0]}],
            "goal": {"object": "target", "position": [0.35, -0.22], "radius": 0.1}}


@needs_arms
def test_the_shipped_panda_is_a_robot_file_naming_the_package_urdf():
    scene = scene_from_dict(_panda_model_scene(), source="panda_model.yaml")
    robot = planner.build_robot(scene)
    assert scene.robot.model == "panda" and robot.nq == 7 and robot.end_effector_name == "push_frame"
    assert robot.urdf.name == "panda_collision.urdf" and robot.push_up_axis == (0.0, 0.0, -1.0)
    planner.check_start(scene)     # its ready configuration: on the push plane, upright, touching nothing


def test_a_package_the_extra_would_install_names_the_extra():
    from planner.scene.packages import PackageNotFound, resolve_package_uri

    with pytest.raises(PackageNotFound) as info:
        resolve_package_uri(PANDA_URDF, [])
    assert "the extra 'arms'" in str(info.value) and "pip install" in str(info.value)


@pytest.mark.skipif(ARMS_INSTALLED, reason="the extra 'arms' is installed: this checks the line a user without it gets")
def test_without_the_extra_a_panda_scene_is_one_line_and_exit_2(run_cli, tmp_path):
    path = tmp_path / "panda_model.yaml"
    path.write_text(yaml.safe_dump(_panda_model_scene()))
    result = run_cli("check", path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot.model" in lines[0] and "the extra 'arms'" in lines[0], result.stderr


@needs_arms
def test_scenes_generated_for_the_panda_sit_in_its_workspace_and_start_valid(tmp_path):
    from planner.experiments.generator import generate_scenes

    workspace = planner.load_robot_description("panda").workspace
    for scene in generate_scenes(3, (1, 5), seed=3, robot="panda"):
        assert scene.robot.model == "panda" and scene.table.size == workspace.table_size
        assert scene.goal.position == workspace.goal and scene.push_height == workspace.push_height
        planner.check_start(scene)


def test_generating_for_a_robot_without_a_workspace_is_one_line(run_cli, tmp_path):
    result = run_cli("scenes", "generate", "--count", "1", "--robot", "kuka_iiwa", "--out", tmp_path / "s")
    assert result.returncode == 2 and "--robot: no shipped robot called 'kuka_iiwa'" in result.stderr, result.stderr


def test_darrt_places_the_hand_by_its_own_thickness():
    from planner.planning.darrt import hand_half_thickness

    wam = planner.build_robot(ROOT / "scenes" / "high_clutter.yaml")
    assert hand_half_thickness(wam, wam.push_face_axis) == 0.02        # the paddle: 4 cm thick, as the paper's
    if ARMS_INSTALLED:
        panda = planner.build_robot(ROOT / "scenes" / "panda" / "low_clutter.yaml")
        assert 0.03 < hand_half_thickness(panda, panda.push_face_axis) < 0.08
        result = planner.plan(ROOT / "scenes" / "panda" / "low_clutter.yaml", "darrt", time_budget=60, seed=0,
                              workers=1)
        assert result.success, result.why()


# ---------------------------------------------------------------------- a paddle, servo gains, speed limits
def _robot_file(tmp_path: Path, toy_packages: Path, **extra) -> Path:
    raw = {"name": "toy", "urdf": "package://toyarm/urdf/toy.urdf", "package_path": [str(toy_packages)],
           "locked_joints": {"slide": 0.0}, "base": [0, 0, 0.4, 0],
           "push_frame": {"parent": "hand", "xyz": [0, 0, 0.05], "up": "-x", "face": "+y"}}
    raw.update(extra)
    path = tmp_path / "toy_robot" / "robot.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(yaml.safe_dump(raw))
    return path


def test_a_paddle_is_a_box_of_its_parent_link_in_the_collision_and_visual_models(toy_packages, tmp_path):
    from planner.scene.description import load_robot_file

    frame = {"parent": "hand", "xyz": [0, 0, 0.05], "up": "-x", "face": "+y", "paddle": [0.1, 0.01, 0.08]}
    robot = Robot.from_description(load_robot_file(_robot_file(tmp_path, toy_packages, push_frame=frame)))
    for model in (robot.collision_model, robot.visual_model):
        paddle = [g for g in model.geometryObjects if g.name == "paddle"]
        assert len(paddle) == 1 and robot.model.frames[paddle[0].parentFrame].name == "hand"
        assert np.allclose(2 * np.asarray(paddle[0].geometry.halfSide), (0.1, 0.01, 0.08))
    # The box is centred on the push frame, its sides along the frame's axes.
    q = robot.ready
    robot.forward(q)
    import pinocchio as pin
    gd = robot.collision_model.createData()
    pin.updateGeometryPlacements(robot.model, robot.data, robot.collision_model, gd)
    g = robot.collision_model.getGeometryId("paddle")
    frame_pose = robot.data.oMf[robot.end_effector]
    assert np.allclose(gd.oMg[g].translation, frame_pose.translation) and np.allclose(gd.oMg[g].rotation,
                                                                                     frame_pose.rotation)
    assert "paddle" not in [robot.collision_model.geometryObjects[i].name for i, j in robot.self_collision_pairs()
                            if robot.collision_model.geometryObjects[j].name == "hand_0"]


@pytest.mark.parametrize("paddle, message", [([0.1, 0.01], "needs 3 numbers"), ([0.1, 0.0, 0.08], "three sides > 0")])
def test_a_bad_paddle_is_one_line_naming_the_field(toy_packages, tmp_path, paddle, message):
    from planner.scene.description import load_robot_file

    frame = {"parent": "hand", "up": "-x", "face": "+y", "paddle": paddle}
    with pytest.raises(RobotModelError, match=message) as info:
        load_robot_file(_robot_file(tmp_path, toy_packages, push_frame=frame))
    assert "push_frame.paddle" in str(info.value)


def test_the_robot_file_gives_mujoco_its_servo_gains_and_the_planner_its_speed_limits(toy_packages, tmp_path):
    from planner.execution import ExecutionSettings
    from planner.execution.mjcf import build_mjcf
    from planner.scene.description import load_robot_file

    path = _robot_file(tmp_path, toy_packages, servo={"kp": 3000.0, "kv": 250.0}, joint_speed_limits=[1, 1.5, 2, 2.5])
    robot = Robot.from_description(load_robot_file(path))
    assert robot.servo.kp == 3000.0 and robot.servo.kv == 250.0
    assert list(robot.model.velocityLimit) == [1, 1.5, 2, 2.5]
    scene = scene_from_dict(toy_scene_dict(), source=toy_packages.parent / "toy.yaml")
    xml, _ = build_mjcf(scene, robot)
    assert 'kp="3000"' in xml and 'kv="250"' in xml and 'kp="20000"' not in xml
    xml, _ = build_mjcf(scene, robot, settings=ExecutionSettings(kp=500.0, kv=50.0))   # a run's own gains win
    assert 'kp="500"' in xml and 'kv="50"' in xml and 'kp="3000"' not in xml
    default = Robot.from_description(load_robot_file(_robot_file(tmp_path, toy_packages)))
    assert 'kp="20000"' in build_mjcf(scene, default)[0]
    assert list(default.model.velocityLimit) == [2, 2, 2, 2]                           # the URDF's


@pytest.mark.parametrize("extra, field, message", [
    ({"servo": {"kp": 100}}, "servo", "needs kp and kv"),
    ({"servo": {"kp": -1, "kv": 1}}, "servo", "kp > 0"),
    ({"joint_speed_limits": [1, 0, 1, 1]}, "joint_speed_limits", "speeds > 0"),
    ({"joint_speed_limits": [1, 1]}, "joint_speed_limits", "needs 4 speeds"),
])
def test_bad_servo_gains_or_speed_limits_are_one_line_naming_the_field(toy_packages, tmp_path, extra, field, message):
    from planner.scene.description import load_robot_file

    with pytest.raises(RobotModelError, match=message) as info:
        Robot.from_description(load_robot_file(_robot_file(tmp_path, toy_packages, **extra)))
    assert field in str(info.value) and "robot.yaml" in str(info.value)


def test_mujoco_collides_an_arm_s_mesh_link_as_its_convex_hull(toy_packages, tmp_path):
    mujoco = pytest.importorskip("mujoco")
    from planner.execution.mjcf import build_mjcf

    toy = ("""<link name="shoulder"><visual><geometry><mesh filename="package://toyarm/meshes/shoulder.stl"/></geometry>"""
           """</visual>\n    <collision><geometry><sphere radius="0.06"/></geometry></collision></link>""")
    urdf = toy_packages / "toyarm" / "urdf" / "toy.urdf"
    text = urdf.read_text()
    assert toy in text
    urdf.write_text(text.replace(toy, """<link name="shoulder"><collision><geometry>"""
                                      """<mesh filename="package://toyarm/meshes/shoulder.stl"/></geometry></collision></link>"""))
    scene = scene_from_dict(toy_scene_dict(), source=toy_packages.parent / "toy.yaml")
    robot = planner.build_robot(scene)
    xml, _ = build_mjcf(scene, robot)
    model = mujoco.MjModel.from_xml_string(xml)
    geom = model.geom("arm_shoulder_0")
    assert geom.type[0] == mujoco.mjtGeom.mjGEOM_MESH
    vertices = model.mesh_vert[model.mesh_vertadr[geom.dataid[0]]:][:model.mesh_vertnum[geom.dataid[0]]]
    assert len(vertices) == 8 and np.allclose(np.abs(vertices).max(axis=0), 0.05, atol=1e-6)   # the 10 cm cube's hull


# ---------------------------------------------------------------------- the UR5, with a paddle
@needs_arms
def test_the_shipped_ur5_pushes_with_a_paddle_on_its_flange_and_its_scenes_plan():
    for name in ("low_clutter", "high_clutter"):
        scene = load_scene(ROOT / "scenes" / "ur5" / f"{name}.yaml")
        robot = planner.build_robot(scene)
        assert robot.nq == 6 and robot.end_effector_name == "push_frame" and robot.servo.kp == 2000.0
        assert "paddle" in [g.name for g in robot.collision_model.geometryObjects]
        planner.check_start(scene)
        result = planner.plan(scene, time_budget=60, seed=0, workers=1)
        assert result.success, result.why()
        assert any(link == "tool0" for s in result.states for link, _ in s.contacts)   # the paddle pushed


# ---------------------------------------------------------------------- the Arm choice of a random scene
def test_scenes_are_generated_for_the_shipped_arms_that_are_installed():
    from planner.experiments.generator import scene_robots

    assert scene_robots() == (["panda", "ur5", "wam7"] if ARMS_INSTALLED else ["wam7"])


@needs_arms
def test_a_random_scene_for_the_ur5_is_laid_out_planned_executed_and_scrubbed_in_the_workbench(app, client):
    pytest.importorskip("mujoco")
    from conftest import WORKBENCH_PLAN_TIMEOUT, WORKBENCH_UI_TIMEOUT, workbench_solve

    assert client.element(client.uuid("Random: arm"))["props"]["options"] == ["panda", "ur5", "wam7"]
    client.set_value("Random: arm", "ur5")
    client.click("New random scene")
    client.wait_for(lambda: app.editor.robot.nq == 6, WORKBENCH_UI_TIMEOUT, "the UR5's random scene")
    ur5 = planner.load_robot_description("ur5")
    assert app.editor.data["table"]["size"] == list(ur5.workspace.table_size) and app.editor.name.startswith("random_ur5")
    client.wait_for(lambda: [s.label for s in app.scene_tab.joint_sliders] == list(app.editor.robot.joint_names),
                    WORKBENCH_UI_TIMEOUT, "a slider per UR5 joint")
    assert app.editor.robot.joint_names[0] == "shoulder_pan_joint" and {"forearm_link", "tool0"} <= set(app.view.links)
    workbench_solve(app, client)
    handles = app.view._geom_handles
    client.set_value("Time", 0.0)
    client.wait_for(lambda: app.state.time == 0.0, WORKBENCH_UI_TIMEOUT, "the plan's start")
    before = {n: np.array(h.position) for n, h in handles.items()}
    client.set_value("Time", app.playback.duration / 2)
    client.wait_for(lambda: app.state.time > 0, WORKBENCH_UI_TIMEOUT, "the scrubbed time")
    assert [n for n, h in handles.items() if np.abs(np.array(h.position) - before[n]).max() > 1e-3]
    client.click("Execute in MuJoCo")                    # open-loop, the UR5's own servo gains
    client.wait_for(lambda: app.state.run is not None and app.wait_idle(0.1), WORKBENCH_PLAN_TIMEOUT, "the MuJoCo run")
    assert len(app.state.run.states) > 10 and app.state.run.scene.robot.model == "ur5"

    client.set_value("Random: arm", "wam7")              # and back: the WAM's seven joints again
    client.click("New random scene")
    client.wait_for(lambda: app.editor.robot.nq == 7 and app.editor.robot.name == "wam7", WORKBENCH_UI_TIMEOUT,
                    "the WAM's random scene")
    client.wait_for(lambda: [s.label for s in app.scene_tab.joint_sliders] == list(app.editor.robot.joint_names),
                    WORKBENCH_UI_TIMEOUT, "a slider per WAM joint")


@needs_arms
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_visual_links_are_drawn_where_the_collision_links_are(name):
    """The base is folded in once: the UR5's base link, on the root, was drawn 0.74 m above its collision mesh."""
    import pinocchio as pin

    robot = planner.Robot.shipped(name)
    placed: list[dict[str, list[np.ndarray]]] = []
    for model in (robot.collision_model, robot.visual_model):
        data, geometry_data = robot.model.createData(), model.createData()
        pin.forwardKinematics(robot.model, data, robot.ready)
        pin.updateGeometryPlacements(robot.model, data, model, geometry_data)
        by_link: dict[str, list[np.ndarray]] = {}
        for i, g in enumerate(model.geometryObjects):
            by_link.setdefault(robot.model.frames[g.parentFrame].name, []).append(geometry_data.oMg[i].translation.copy())
        placed.append(by_link)
    collision, visual = placed
    for link, points in visual.items():   # each drawn part within 15 cm of a collision part of its link
        nearest = max(min(np.linalg.norm(v - c) for c in collision[link]) for v in points)
        assert nearest < 0.15, (link, nearest)
