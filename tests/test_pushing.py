"""The arm pushes: scripted arm motions through PushingModel.step, with the real WAM, FCL and Pinocchio."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import CollisionWorld, scene_from_dict
from planner.physics import PhysicsSettings, PushingModel, TippingModel

from conftest import base_scene_dict

# The paddle upright (its x axis vertical) with its broad face towards +x (its y axis along +x).
FACE_PLUS_X = [((1, 0, 0), (0, 0, 1)), ((0, 1, 0), (1, 0, 0))]
PADDLE_HALF_THICKNESS = 0.02


def make_scene(objects, obstacles=(), goal_object=None):
    d = base_scene_dict()
    d["objects"] = list(objects)
    if obstacles:
        d["obstacles"] = list(obstacles)
    d["goal"]["object"] = goal_object or objects[0]["name"]
    return scene_from_dict(d, source="pushing-test.yaml")


def hand_at(model: PushingModel, position, axes=FACE_PLUS_X, poses=None) -> np.ndarray:
    """A collision-free configuration with the paddle centre at ``position``."""
    robot, scene = model.robot, model.scene
    poses = scene.start_poses() if poses is None else poses
    rng = np.random.default_rng(0)
    for seed in [np.asarray(scene.robot.start)] + [robot.random_configuration(rng) for _ in range(60)]:
        q, ok = robot.inverse_kinematics("hand", position, seed, axes=axes, tolerance=1e-10, max_iterations=400)
        if ok and model.world.is_valid(q, poses):
            return q
    raise AssertionError(f"no configuration puts the hand at {position}")


def push(model: PushingModel, q, poses, direction, distance, axes=FACE_PLUS_X, step=0.004):
    """Move the paddle in a straight line, orientation held, one physics step at a time."""
    robot = model.robot
    start = robot.frame_pose("hand", q)[:3, 3]
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    results = []
    n = int(round(distance / step))
    assert abs(n * step - distance) < 1e-12, "distance must be a whole number of steps"
    for k in range(1, n + 1):
        q_new, ok = robot.inverse_kinematics("hand", start + direction * step * k, q, axes=axes, tolerance=1e-10)
        assert ok, f"the arm cannot follow the line at step {k}"
        r = model.step(q, q_new, poses)
        results.append(r)
        if not r.valid:
            return q, poses, results
        q, poses = q_new, r.poses
    return q, poses, results


def test_a_central_push_with_the_hand_moves_a_box_by_the_hand_travel_after_contact():
    scene = make_scene([{"name": "box", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.5, 0.1, 0.0]},
                        {"name": "far", "shape": "cylinder", "size": [0.03, 0.1], "pose": [0.7, -0.3, 0.0]}])
    model = PushingModel(scene)
    gap = 0.006
    q = hand_at(model, (0.5 - 0.04 - PADDLE_HALF_THICKNESS - gap, 0.1, scene.push_plane_z))
    poses0 = scene.start_poses()
    q, poses, results = push(model, q, poses0, (1, 0, 0), 0.04)
    assert all(r.valid for r in results), results[-1].reason
    # A flat face on a flat face, through the centre: pure translation by travel - gap.
    assert poses[0, 0] - 0.5 == pytest.approx(0.04 - gap, abs=1e-6)
    assert poses[0, 1] == pytest.approx(0.1, abs=1e-6)
    assert poses[0, 2] == pytest.approx(0.0, abs=1e-6)
    # the untouched object keeps its pose bit for bit
    assert poses[1].tobytes() == poses0[1].tobytes()
    assert ("hand", "box") in results[-1].contacts
    assert all(r.moved == () for r in results[:1])  # the first step only closes part of the gap


def test_a_pushed_cylinder_turns_nothing_and_follows_the_face():
    scene = make_scene([{"name": "can", "shape": "cylinder", "size": [0.04, 0.12], "pose": [0.5, 0.05, 0.0]}])
    model = PushingModel(scene)
    q = hand_at(model, (0.5 - 0.04 - PADDLE_HALF_THICKNESS - 0.002, 0.05 - 0.03, scene.push_plane_z))  # wrist well clear
    q, poses, results = push(model, q, scene.start_poses(), (1, 0, 0), 0.032)
    assert all(r.valid for r in results), results[-1].reason
    # contact at the can's nearest point: the normal passes through its centre, so it translates
    assert poses[0, 0] - 0.5 == pytest.approx(0.032 - 0.002, abs=1e-6)
    assert poses[0, 1] == pytest.approx(0.05, abs=1e-6)


def test_penetration_never_grows_during_a_push():
    scene = make_scene([{"name": "box", "shape": "box", "size": [0.1, 0.06, 0.18], "pose": [0.5, 0.0, 0.4]}])
    model = PushingModel(scene)
    q = hand_at(model, (0.5 - 0.08, -0.02, scene.push_plane_z))
    world = model.world
    poses = scene.start_poses()
    deepest = 0.0
    robot = model.robot
    start = robot.frame_pose("hand", q)[:3, 3]
    for k in range(1, 15):
        q_new, ok = robot.inverse_kinematics("hand", start + np.array([0.004 * k, 0, 0]), q, axes=FACE_PLUS_X, tolerance=1e-10)
        r = model.step(q, q_new, poses)
        assert r.valid, r.reason
        q, poses = q_new, r.poses
        depth = max([c.depth for c in world.contacts(q, poses, kinds=("link-object",))], default=0.0)
        deepest = max(deepest, depth)
    assert poses[0, 0] > 0.52 and abs(poses[0, 2] - 0.4) > 1e-3  # it moved, and an oblique box turns
    assert deepest <= model.settings.penetration_tolerance


def _forearm_point(model: PushingModel, q) -> np.ndarray:
    """World centre of the forearm's cylinder (link5)."""
    world = model.world
    g = next(i for i, name in enumerate(world.link_geometry_names) if name == "link5")
    model.robot.forward(q)
    T = model.robot.data.oMi[int(world._link_joint[g])].homogeneous @ world._link_placement[g]
    return T[:3, 3]


def test_the_forearm_and_the_hand_push_two_objects_at_once():
    base = [{"name": "box", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.5, -0.1, 0.0]}]
    scene = make_scene(base)
    model = PushingModel(scene)
    q = hand_at(model, (0.5 - 0.04 - PADDLE_HALF_THICKNESS - 0.001, -0.1, scene.push_plane_z))
    q2, _ = model.robot.inverse_kinematics("hand", model.robot.frame_pose("hand", q)[:3, 3] + [0.004, 0, 0], q, axes=FACE_PLUS_X)
    p, p2 = _forearm_point(model, q), _forearm_point(model, q2)
    motion = (p2 - p)[:2] / np.linalg.norm((p2 - p)[:2])
    # a bottle just ahead of the forearm: the nearest placement along its motion that is free
    for offset in np.arange(0.077, 0.2, 0.001):
        xy = p[:2] + motion * offset
        scene = make_scene(base + [{"name": "bottle", "shape": "cylinder", "size": [0.035, 0.25],
                                    "pose": [float(xy[0]), float(xy[1]), 0.0]}])
        model = PushingModel(scene)
        poses0 = scene.start_poses()
        if model.world.is_valid(q, poses0):
            break
    assert offset < 0.15
    _, poses, results = push(model, q, poses0, (1, 0, 0), 0.032)
    assert all(r.valid for r in results), results[-1].reason
    touched = {pair for r in results for pair in r.contacts}
    assert ("hand", "box") in touched
    assert any(obj == "bottle" and link in ("link5", "link4", "link6") for link, obj in touched)
    assert np.linalg.norm(poses[0, :2] - poses0[0, :2]) > 0.02
    assert np.linalg.norm(poses[1, :2] - poses0[1, :2]) > 0.005
    assert any(len(r.moved) == 2 for r in results)  # both at once, in one step


def _box_behind_box(gap_between: float):
    return make_scene([
        {"name": "a", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.45, 0.1, 0.0]},
        {"name": "b", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.45 + 0.08 + gap_between, 0.1, 0.0]},
        {"name": "c", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.45 + 0.16 + 2 * gap_between, 0.1, 0.0]},
    ])


def test_with_object_contact_a_pushed_box_pushes_a_chain_of_boxes():
    scene = _box_behind_box(0.004)
    model = PushingModel(scene, settings=PhysicsSettings(object_contact=True))
    q = hand_at(model, (0.45 - 0.04 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z))
    poses0 = scene.start_poses()
    _, poses, results = push(model, q, poses0, (1, 0, 0), 0.032)
    assert all(r.valid for r in results), results[-1].reason
    moved = poses[:, 0] - poses0[:, 0]
    assert moved[0] == pytest.approx(0.031, abs=1e-3)
    assert moved[1] == pytest.approx(0.031 - 0.004, abs=1.5e-3)
    assert moved[2] == pytest.approx(0.031 - 0.008, abs=2e-3)
    assert np.abs(poses[:, 1] - 0.1).max() < 2e-3


def test_without_object_contact_a_box_pushed_into_another_is_invalid():
    scene = _box_behind_box(0.004)
    model = PushingModel(scene, settings=PhysicsSettings(object_contact=False))
    q = hand_at(model, (0.45 - 0.04 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z))
    _, poses, results = push(model, q, scene.start_poses(), (1, 0, 0), 0.032)
    assert not results[-1].valid
    assert "object 'a' penetrates object 'b'" in results[-1].reason
    assert poses[0, 0] - 0.45 == pytest.approx(0.004 + 0.001 - 0.001, abs=0.0045)  # stopped near where it met b


def test_pushing_an_object_off_the_table_edge_is_invalid():
    scene = make_scene([{"name": "box", "shape": "box", "size": [0.06, 0.06, 0.18], "pose": [0.75, 0.1, 0.0]}])
    model = PushingModel(scene)
    q = hand_at(model, (0.75 - 0.03 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z))
    _, poses, results = push(model, q, scene.start_poses(), (1, 0, 0), 0.08)
    assert not results[-1].valid
    assert "off the table" in results[-1].reason
    assert poses[0, 0] <= 0.8  # the last valid pose still has the centre of mass over the table


def test_a_link_pressing_an_object_from_above_is_invalid():
    scene = make_scene([{"name": "tile", "shape": "box", "size": [0.2, 0.2, 0.02], "pose": [0.5, 0.1, 0.0]}])
    model = PushingModel(scene)
    q = hand_at(model, (0.5, 0.1, scene.push_plane_z))  # the paddle's lower edge 1 cm above the tile
    _, _, results = push(model, q, scene.start_poses(), (0, 0, -1), 0.02)
    assert not results[-1].valid
    assert "from above" in results[-1].reason


def test_a_box_pushed_into_a_wall_jams():
    scene = make_scene([{"name": "box", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.5, 0.1, 0.0]}],
                       obstacles=[{"name": "wall", "shape": "box", "size": [0.04, 0.4, 0.3], "pose": [0.5 + 0.04 + 0.02 + 0.003, 0.1, 0.89, 0.0]}])
    model = PushingModel(scene)
    q = hand_at(model, (0.5 - 0.04 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z))
    _, poses, results = push(model, q, scene.start_poses(), (1, 0, 0), 0.02)
    assert not results[-1].valid
    assert "jammed" in results[-1].reason or "penetrates" in results[-1].reason
    assert poses[0, 0] - 0.5 <= 0.003 + 1e-3  # it reached the wall and went no further


def test_free_space_steps_leave_every_object_alone():
    scene = make_scene([{"name": "box", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.7, 0.2, 0.0]}])
    model = PushingModel(scene)
    q = np.asarray(scene.robot.start)
    poses0 = scene.start_poses()
    q2 = q + 0.01
    r = model.step(q, q2, poses0)
    assert r.valid and r.moved == () and r.contacts == ()
    assert r.poses.tobytes() == poses0.tobytes()


def test_settings_have_documented_defaults():
    s = PhysicsSettings()
    assert s.step_length == 0.005 and s.step_duration == 0.05
    assert s.penetration_tolerance == 1e-3 and s.object_contact is True
    assert s.max_push_angle == pytest.approx(math.radians(60)) and s.margin == pytest.approx(0.01)


def test_every_valid_step_passes_the_full_validity_check():
    """The step's shortcuts (one query before the objects move, a re-check of the moved ones only)
    never call a state valid that the full check of CollisionWorld rejects."""
    from planner import load_scene
    from planner.planning.propagation import Propagator
    from planner.planning.settings import ActionBounds

    from conftest import SCENES

    scene = load_scene(SCENES / "high_clutter.yaml")
    prop = Propagator(scene)
    world = CollisionWorld(scene)  # a separate world: no shared caches
    rng = np.random.default_rng(5)
    q0 = hand_at(prop.model, (0.42, 0.15, scene.push_plane_z))  # in front of the blue box and the red can
    checked = moved = 0
    for _ in range(40):
        q, poses = q0, scene.start_poses()
        action = prop.sample_action(rng, ActionBounds(duration=(0.5, 1.5)))
        for _ in range(prop.steps_of(action)):
            q_new, ok = prop.next_configuration(q, action)
            if not ok:
                break
            r = prop.model.step(q, q_new, poses)
            if not r.valid:
                break
            assert world.violations(q_new, r.poses) == [], r
            checked += 1
            moved += bool(r.moved)
            q, poses = q_new, r.poses
    assert checked > 200 and moved > 0


def test_no_step_moves_a_joint_faster_than_its_velocity_limit():
    # High clutter, seed 0: near the wrist's singularity the pseudoinverse asked for 12 rad/s of joint 7
    # (0.62 rad in one 0.05 s step), which MuJoCo's servos could not follow (0.17 rad tracking error).
    # Random actions from the nodes of a search: no step may exceed the limit; without it some do.
    import planner

    scene = planner.load_scene(planner.scenes_dir() / "high_clutter.yaml")
    tree = planner.plan(scene, "pc_rrt", seed=0, time_budget=600, max_iterations=150).tree
    fastest = {}
    for settings in (planner.PlannerSettings(), planner.LEGACY_SETTINGS):
        problem = planner.PlanningProblem(scene, settings)
        rng = np.random.default_rng(1)
        worst = 0.0
        for node in rng.choice(len(tree), size=60):
            action = problem.propagator.sample_action(rng, settings.actions)
            prop = problem.propagator.propagate(tree.q[node], tree.poses[node], action)
            qs = np.array([tree.q[node]] + [s.q for s in prop.steps])
            if len(qs) > 1:
                worst = max(worst, float((np.abs(np.diff(qs, axis=0)) / problem.robot.model.velocityLimit).max()))
        fastest[settings.physics.joint_speed_limits] = worst / problem.propagator.dt  # as a fraction of the limit
    assert fastest[True] <= 1.0 + 1e-9
    assert fastest[False] > 1.0, "the old model should have stepped faster than the limit somewhere"


@pytest.mark.parametrize("width, tips", [(0.05, True), (0.12, False)])
def test_the_tipping_check_refuses_a_push_high_on_a_narrow_object_only(width, tips):
    # The paddle spans 3..13 cm above the table: its push acts 8 cm up. A box tips (quasistatically, support
    # friction mu = 0.4) when 0.4 * 8 cm exceeds half its width: the 5 cm box does, the 12 cm box does not.
    box = {"name": "box", "shape": "box", "size": [width, width, 0.3], "pose": [0.5, 0.1, 0.0], "friction": 0.4}
    scene = make_scene([box])
    start = (0.5 - width / 2 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z)
    for tipping in (False, True):
        model = PushingModel(scene, settings=PhysicsSettings(tipping=tipping))
        _, poses, results = push(model, hand_at(model, start), scene.start_poses(), (1, 0, 0), 0.02)
        refused = not results[-1].valid
        assert refused == (tipping and tips), results[-1].reason
        if refused:
            assert "link 'hand' would tip object 'box' over (pushed 8.0 cm above the table; it tips above 6.2 cm)" \
                in results[-1].reason
            assert poses[0, 0] == pytest.approx(0.5, abs=1e-9)   # refused at the first step that moves it
            assert results[-1].tipped
        else:
            assert poses[0, 0] - 0.5 > 0.015


def _tipping_case(case: str):
    """A scene and a paddle push (start, distance) that tips an object only by the support model's reckoning."""
    import planner

    if case == "bowl":   # stands on its 4.1 cm base ring, not its 8 cm rim: 0.9 * 4.8 cm > 4.1 cm
        mesh = str(planner.scenes_dir().parent / "static" / "meshes" / "bowl.stl")
        objects = [{"name": "bowl", "shape": "mesh", "mesh": mesh, "pose": [0.5, 0.1, 0.0], "friction": 0.9}]
        start = (0.5 - 0.08 - PADDLE_HALF_THICKNESS - 0.001, 0.1, None)   # (x, y, poses: None for the scene's)
    elif case == "edge":   # 12 cm box, pushed over to 3.5 cm from the table's edge: 0.5 * 8 cm > 3.5 cm (own reach 6 cm)
        objects = [{"name": "box", "shape": "box", "size": [0.12, 0.12, 0.3], "pose": [0.7, 0.1, 0.0], "friction": 0.5}]
        start = (0.765 - 0.06 - PADDLE_HALF_THICKNESS - 0.001, 0.1, np.array([[0.765, 0.1, 0.0]]))
    else:   # the paddle pushes a wide box into a narrow one: their 30 cm patch, 15 cm up: 0.4 * 15 cm > 2.5 cm
        objects = [{"name": "wide", "shape": "box", "size": [0.1, 0.1, 0.3], "pose": [0.45, 0.1, 0.0], "friction": 0.4},
                   {"name": "narrow", "shape": "box", "size": [0.05, 0.05, 0.3], "pose": [0.525, 0.1, 0.0], "friction": 0.4}]
        start = (0.45 - 0.05 - PADDLE_HALF_THICKNESS - 0.001, 0.1, None)
    return make_scene(objects), start


@pytest.mark.parametrize("case, why", [
    ("bowl", "link 'hand' would tip object 'bowl' over (pushed 4.8 cm above the table; it tips above 4.6 cm)"),
    ("edge", "link 'hand' would tip object 'box' over (pushed 8.0 cm above the table; it tips above 7.0 cm)"),
    ("object", "object 'wide' would tip object 'narrow' over (pushed 15.0 cm above the table; it tips above 6.2 cm)")])
def test_the_support_tipping_model_pivots_on_the_base_on_the_table_and_judges_object_pushes(case, why):
    # TippingModel.SUPPORT refuses each of these pushes; LINKS (the first check: links only, the whole projection)
    # lets them through.
    scene, (x, y, poses0) = _tipping_case(case)
    poses0 = scene.start_poses() if poses0 is None else poses0
    for model_kind in (TippingModel.LINKS, TippingModel.SUPPORT):
        model = PushingModel(scene, settings=PhysicsSettings(tipping=True, tipping_model=model_kind))
        q0 = hand_at(model, (x, y, scene.push_plane_z), poses=poses0)
        distance = 0.008 if case == "edge" else 0.02   # the edge margin (2.5 cm) stops the box 1 cm on
        _, poses, results = push(model, q0, poses0, (1, 0, 0), distance)
        if model_kind is TippingModel.LINKS:
            assert all(r.valid for r in results), results[-1].reason
            assert poses[0, 0] - poses0[0, 0] > distance - 0.005
        else:
            assert not results[-1].valid and results[-1].tipped, results[-1].reason
            assert why in results[-1].reason


@pytest.mark.parametrize("safety, own, refused", [(1.5, (), False), (2.0, (), True), (2.0, (("box", 1.5),), False),
                                                   (1.0, (("box", 2.0),), True)])
def test_the_tipping_safety_factor_refuses_pushes_nearer_the_condition(safety, own, refused):
    # The 12 cm box pushed 8 cm up: mu h / reach = 0.4 * 8 / 6 = 0.53. Safety 1.5 keeps it (0.8), 2 refuses it (1.07);
    # an object's own factor (tipping_safety_of) takes the place of the common one.
    box = {"name": "box", "shape": "box", "size": [0.12, 0.12, 0.3], "pose": [0.5, 0.1, 0.0], "friction": 0.4}
    scene = make_scene([box])
    start = (0.5 - 0.06 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z)
    model = PushingModel(scene, settings=PhysicsSettings(tipping=True, tipping_safety=safety, tipping_safety_of=own))
    _, poses, results = push(model, hand_at(model, start), scene.start_poses(), (1, 0, 0), 0.02)
    assert (not results[-1].valid) == refused, results[-1].reason
    if refused:
        assert ("would tip object 'box' over (pushed 8.0 cm above the table; it tips above 15.0 cm, "
                "pushes kept below 7.5 cm)") in results[-1].reason
    else:
        assert poses[0, 0] - 0.5 > 0.015


def test_a_footprint_reach_is_the_distance_to_its_edge_along_a_direction():
    from planner.scene.footprint import Footprint

    square = Footprint(np.array([[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]))
    assert square.reach((0.0, 0.0), (1.0, 0.0)) == pytest.approx(0.05)
    assert square.reach((0.0, 0.0), (math.sqrt(0.5), math.sqrt(0.5))) == pytest.approx(0.05 * math.sqrt(2))
    assert square.reach((0.02, 0.0), (-1.0, 0.0)) == pytest.approx(0.07)
    circle = Footprint(np.zeros((0, 2)), 0.03)
    assert circle.reach((0.0, 0.0), (0.0, 1.0)) == pytest.approx(0.03)
    assert circle.reach((0.01, 0.0), (1.0, 0.0)) == pytest.approx(0.02)


def test_objects_resting_inside_each_other_are_left_as_they_are_when_taken_as_touching():
    # MuJoCo leaves resting objects a fraction of a millimetre inside each other. The model before
    # ``resting_overlaps`` had every step near them push them apart: with nothing driving them it either moved
    # them anyway (here: 0.25 mm each, no force on them) or jammed (the mug and the can of a seven_objects
    # replan, from which no action could start: issue #14).
    a = {"name": "a", "shape": "box", "size": [0.06, 0.06, 0.1], "pose": [0.5, 0.1, 0.0]}
    b = {"name": "b", "shape": "box", "size": [0.06, 0.06, 0.1], "pose": [0.5595, 0.1, 0.0]}   # 0.5 mm inside a
    scene = make_scene([a, b])
    poses = scene.start_poses()
    for resting in (False, True):
        model = PushingModel(scene, settings=PhysicsSettings(resting_overlaps=resting))
        # The paddle 6 mm from a (within the contact margin: the pair enters the step) moves away from it; the
        # state is valid (the overlap is within the tolerance).
        q = hand_at(model, (0.5 - 0.03 - PADDLE_HALF_THICKNESS - 0.006, 0.1, scene.push_plane_z))
        _, after, results = push(model, q, poses, (-1, 0, 0), 0.012)
        if not resting:
            assert not results[0].valid or results[0].moved, "the old model resolved the overlap: it should not have"
            continue
        assert all(r.valid and not r.moved for r in results), results[-1]
        np.testing.assert_array_equal(after, poses)   # the overlap is neither undone nor deepened
        # Pushing a into b moves both, b ahead of a, the overlap no deeper than it was.
        q = hand_at(model, (0.5 - 0.03 - PADDLE_HALF_THICKNESS - 0.001, 0.1, scene.push_plane_z))
        _, pushed, results = push(model, q, poses, (1, 0, 0), 0.02)
        assert all(r.valid for r in results), results[-1].reason
        assert pushed[0, 0] - 0.5 > 0.015 and pushed[1, 0] - 0.5595 > 0.015
        assert pushed[1, 0] - pushed[0, 0] >= 0.0595 - 1e-6
