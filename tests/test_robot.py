"""The arm: the shipped WAM in Pinocchio, and any URDF named by a scene."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from planner import CollisionWorld, Robot, RobotModelError, SceneError, load_scene, scene_from_dict
from planner.scene.robot import load_robot_description

from conftest import SCENES, base_scene_dict

# Barrett's published 7-DOF WAM joint limits (radians).
WAM_LIMITS = [(-2.6, 2.6), (-2.0, 2.0), (-2.8, 2.8), (-0.9, 3.1), (-4.76, 1.24), (-1.6, 1.6), (-3.0, 3.0)]


@pytest.fixture(scope="module")
def wam() -> Robot:
    return Robot.shipped("wam7")


def test_wam_has_seven_revolute_joints_with_barretts_limits(wam):
    assert wam.nq == 7
    assert wam.joint_names == ("j1", "j2", "j3", "j4", "j5", "j6", "j7")
    np.testing.assert_allclose(np.column_stack([wam.lower, wam.upper]), WAM_LIMITS)
    assert wam.end_effector_name == "hand"


def test_wam_kinematics_match_the_dh_table(wam):
    # Straight up at zero: base 0.794 + shoulder 0.346 + upper arm 0.55 + forearm 0.30 + wrist 0.06 + paddle 0.07.
    T = wam.frame_pose("hand", np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.0, 0.794 + 0.346 + 0.55 + 0.30 + 0.13], atol=1e-12)
    # Elbow at 90 degrees: the forearm points back along -x of the upper arm's frame, and the
    # 0.045 m offsets of joints 3 and 4 show up in the elbow position.
    q = np.array([0.0, 0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.0])
    wam.forward(q)
    elbow = wam.data.oMi[4].translation
    np.testing.assert_allclose(elbow, [0.045, 0.0, 0.794 + 0.346 + 0.55], atol=1e-12)
    wrist = wam.data.oMi[6].translation
    np.testing.assert_allclose(wrist, [0.045 + 0.30, 0.0, 0.794 + 0.346 + 0.55 + 0.045], atol=1e-12)


def test_frame_jacobian_matches_finite_differences(wam):
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = wam.random_configuration(rng)
        J = wam.frame_jacobian("hand", q)
        T0 = wam.frame_pose("hand", q)
        eps = 1e-7
        for k in range(7):
            dq = np.zeros(7)
            dq[k] = eps
            T1 = wam.frame_pose("hand", q + dq)
            np.testing.assert_allclose((T1[:3, 3] - T0[:3, 3]) / eps, J[:3, k], atol=1e-5)
            omega = pin.log3(T1[:3, :3] @ T0[:3, :3].T) / eps
            np.testing.assert_allclose(omega, J[3:, k], atol=1e-5)


def test_base_pose_moves_everything(wam):
    moved = Robot.shipped("wam7", base=(1.0, 2.0, 0.5, math.pi / 2))
    q = np.array([0.3, 0.5, -0.2, 1.0, 0.1, -0.4, 0.2])
    T_wb = np.eye(4)
    T_wb[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T_wb[:3, 3] = [1.0, 2.0, 0.5 - 0.794]  # the shipped robot's own base is at z = 0.794
    np.testing.assert_allclose(moved.frame_pose("hand", q), T_wb @ wam.frame_pose("hand", q), atol=1e-12)
    # geometry attached to the root moves too
    base_geom = next(g for g in moved.collision_model.geometryObjects if g.parentJoint == 0)
    assert base_geom.placement.translation[:2] == pytest.approx([1.0, 2.0])


def test_ready_configuration_puts_the_hand_on_the_push_plane_upright(wam):
    description = load_robot_description("wam7")
    T = wam.frame_pose("hand", np.array(description.ready))
    assert T[2, 3] == pytest.approx(0.74 + 0.08, abs=1e-5)
    assert abs(T[2, 0]) == pytest.approx(1.0, abs=1e-5)  # paddle's x axis vertical: its broad face pushes


def test_the_hand_reaches_the_whole_table_on_the_push_plane():
    """Every point of a 7 x 9 grid over the shipped table, edges included, is reachable at
    8 cm above the table with the paddle upright, by a configuration in which the arm
    touches neither the table nor itself."""
    scene = load_scene(SCENES / "low_clutter.yaml")
    world = CollisionWorld(scene)
    robot = world.robot
    rng = np.random.default_rng(0)
    seeds = [np.asarray(scene.robot.start)] + [robot.random_configuration(rng) for _ in range(40)]
    poses = scene.start_poses()  # objects may be touched here: only the table and the arm itself count
    (x0, y0), (sx, sy) = scene.table.position, scene.table.size
    unreached = []
    for x in np.linspace(x0 - sx / 2, x0 + sx / 2, 7):
        for y in np.linspace(y0 - sy / 2, y0 + sy / 2, 9):
            for seed in seeds:
                q, ok = robot.inverse_kinematics("hand", (x, y, scene.push_plane_z), seed, axes=[((1, 0, 0), (0, 0, 1))])
                if ok:
                    kinds = {v.kind for v in world.violations(q, poses)}
                    if not kinds & {"link-table", "link-link", "joint-limit"}:
                        break
            else:
                unreached.append((round(x, 3), round(y, 3)))
    assert unreached == []


def test_inverse_kinematics_reports_failure_for_an_unreachable_point(wam):
    q, ok = wam.inverse_kinematics("hand", (3.0, 0.0, 0.8), wam.ready, max_iterations=50)
    assert not ok
    assert np.all(q >= wam.lower) and np.all(q <= wam.upper)


def test_unknown_frame_and_bad_urdf_are_clear_errors(tmp_path):
    with pytest.raises(RobotModelError, match="no frame named 'palm'"):
        Robot.shipped("wam7", end_effector="palm")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/></joint></robot>")
    with pytest.raises(RobotModelError, match="not a URDF Pinocchio can load"):
        Robot(bad)
    with pytest.raises(RobotModelError, match="URDF file not found"):
        Robot(tmp_path / "missing.urdf")
    with pytest.raises(RobotModelError, match="unknown robot model 'kuka_iiwa'"):
        load_robot_description("kuka_iiwa")


# ------------------------------------------------------------------ a second, different arm
ARM4 = """<?xml version="1.0"?>
<robot name="arm4">
  <link name="base"><collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="turret"><collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0 0 0.2"/><geometry><box size="0.06 0.06 0.3"/></geometry></collision></link>
  <link name="lower"><collision><origin xyz="0 0 0.15"/><geometry><box size="0.05 0.05 0.25"/></geometry></collision></link>
  <link name="tool"><collision><origin xyz="0 0 0.04"/><geometry><sphere radius="0.03"/></geometry></collision></link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="turret"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="turret"/><child link="upper"/><origin xyz="0 0 0.15"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="lower"/><child link="tool"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.fixture
def arm4_scene(tmp_path) -> Path:
    (tmp_path / "arm4.urdf").write_text(ARM4)
    d = base_scene_dict()
    d["robot"] = {"urdf": "arm4.urdf", "base": [0.0, 0.0, 0.74, 0.0], "start": [0.0, 0.0, 0.0, 0.0]}
    import yaml

    path = tmp_path / "arm4_scene.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def test_a_scene_can_name_any_urdf(arm4_scene):
    scene = load_scene(arm4_scene)
    assert scene.robot.model is None and scene.robot.urdf == arm4_scene.parent / "arm4.urdf"
    assert scene.robot.end_effector == "tool"  # the deepest link by default
    world = CollisionWorld(scene)
    robot = world.robot
    assert robot.nq == 4 and robot.joint_names == ("yaw", "shoulder", "elbow", "slide")
    T = robot.frame_pose("tool", np.zeros(4))
    np.testing.assert_allclose(T[:3, 3], [0, 0, 0.74 + 0.1 + 0.15 + 0.4 + 0.3], atol=1e-12)
    J = robot.frame_jacobian("tool", np.zeros(4))
    np.testing.assert_allclose(J[:3, 3], [0, 0, 1], atol=1e-12)  # the prismatic joint slides the tool up
    assert world.is_valid(scene.robot.start, scene.start_poses())
    # bend it down into the table: the check names the link and the table
    q = np.array([0.0, 2.0, 0.0, 0.0])
    kinds = {(v.kind, v.a) for v in world.violations(q, scene.start_poses())}
    assert ("link-table", "lower") in kinds or ("link-table", "upper") in kinds


def test_a_urdf_scene_checks_its_joints(arm4_scene):
    import yaml

    d = yaml.safe_load(arm4_scene.read_text())
    d["robot"]["start"] = [0.0] * 7
    arm4_scene.write_text(yaml.safe_dump(d))
    with pytest.raises(SceneError, match=r"robot\.start: needs 4 joint values, got 7"):
        load_scene(arm4_scene)
    d["robot"]["start"] = [0.0, 0.0, 0.0, 0.2]
    arm4_scene.write_text(yaml.safe_dump(d))
    with pytest.raises(SceneError, match=r"joint slide = 0.2 is outside its limits \[0, 0.1\]"):
        load_scene(arm4_scene)
    d["robot"]["start"] = [0.0] * 4
    d["robot"]["end_effector"] = "gripper"
    arm4_scene.write_text(yaml.safe_dump(d))
    with pytest.raises(SceneError, match=r"robot\.end_effector: no frame named 'gripper' in arm4\.urdf"):
        load_scene(arm4_scene)


def test_a_urdf_that_does_not_parse_is_a_scene_error(tmp_path):
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    d = base_scene_dict()
    d["robot"] = {"urdf": "broken.urdf"}
    with pytest.raises(SceneError, match=r"robot\.urdf: broken\.urdf: not a URDF Pinocchio can load"):
        scene_from_dict(d, source=tmp_path / "s.yaml")
    d["robot"] = {"urdf": "absent.urdf"}
    with pytest.raises(SceneError, match=r"robot\.urdf: file not found"):
        scene_from_dict(d, source=tmp_path / "s.yaml")
