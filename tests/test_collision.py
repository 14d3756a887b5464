"""Collision and contact: the validity check agrees with brute force, and reads like the paper's X_free."""

from __future__ import annotations

import math

import fcl
import numpy as np
import pinocchio as pin
import pytest

from planner import CollisionSettings, CollisionWorld, load_scene, scene_from_dict
from planner.collision.fcl_pairs import fcl_link_geometry, rotz as _rotz
from planner.scene import ShapeKind
from planner.scene.link_shapes import link_shape

from conftest import SCENES, base_scene_dict

SHIPPED = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]


def brute_force(world: CollisionWorld, q: np.ndarray, poses: np.ndarray) -> dict[tuple[str, str, str], float]:
    """Every violated pair by testing all pairs with python-fcl, geometry placed by Pinocchio itself.

    Independent of the world's collision library (coal), of its broad phase and of its own
    placement arithmetic: it uses pin.updateGeometryPlacements and fresh FCL objects for every pair.
    """
    scene, robot, tol = world.scene, world.robot, world.settings.penetration_tolerance
    model, gm = robot.model, robot.collision_model
    data, gd = model.createData(), pin.GeometryData(gm)
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, gm, gd)
    links = []
    for k, g in enumerate(gm.geometryObjects):
        geom = fcl_link_geometry(link_shape(g), g.name)
        M = gd.oMg[k]
        links.append((model.frames[g.parentFrame].name, g.parentJoint, fcl.CollisionObject(geom, fcl.Transform(M.rotation, M.translation))))
    t = scene.table
    statics = [("table", "table", fcl.CollisionObject(fcl.Box(t.size[0], t.size[1], t.height),
                                                      fcl.Transform(np.array([t.position[0], t.position[1], t.height / 2]))))]
    for ob in scene.obstacles:
        g = ob.geometry()
        R = _rotz(ob.pose[3])
        statics.append(("obstacle", ob.name, fcl.CollisionObject(g.fcl_geometry(), fcl.Transform(R, R @ g.collision_offset + np.array(ob.pose[:3])))))
    objects = []
    for o, (x, y, th) in zip(scene.objects, poses):
        g = o.geometry()
        R = _rotz(th)
        objects.append((o.name, fcl.CollisionObject(g.fcl_geometry(), fcl.Transform(R, R @ g.collision_offset + np.array([x, y, t.height])))))

    def depth(a, b):
        res = fcl.CollisionResult()
        if not fcl.collide(a, b, fcl.CollisionRequest(num_max_contacts=8, enable_contact=True), res):
            return -1.0
        return max(c.penetration_depth for c in res.contacts)

    found: dict[tuple[str, str, str], float] = {}

    def add(key, d):
        if d > tol:
            found[key] = max(found.get(key, 0.0), d)

    for name, _, lo in links:
        for kind, sname, so in statics:
            add((f"link-{kind}", name, sname), depth(lo, so))
        for oname, oo in objects:
            add(("link-object", name, oname), depth(lo, oo))
    parents = model.parents
    for i in range(len(links)):
        for j in range(i + 1, len(links)):
            (na, ja, oa), (nb, jb, ob) = links[i], links[j]
            if ja == jb or parents[ja] == jb or parents[jb] == ja or na == nb:
                continue
            add(("link-link", na, nb), depth(oa, ob))
    for i in range(len(objects)):
        for j in range(i + 1, len(objects)):
            add(("object-object", objects[i][0], objects[j][0]), depth(objects[i][1], objects[j][1]))
        for kind, sname, so in statics[1:]:
            add(("object-obstacle", objects[i][0], sname), depth(objects[i][1], so))
    (x0, y0), (sx, sy) = t.position, t.size
    edge = world.settings.edge_margin
    for o, (x, y, _) in zip(scene.objects, poses):
        if abs(x - x0) > sx / 2 - edge or abs(y - y0) > sy / 2 - edge:
            found[("off-table", o.name, "table")] = 1.0
    return found


def _arm_near_table(world: CollisionWorld, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Configurations with the hand on the push plane at random table points: they touch things."""
    scene, robot = world.scene, world.robot
    out = []
    (x0, y0), (sx, sy) = scene.table.position, scene.table.size
    while len(out) < n:
        target = (x0 + rng.uniform(-sx / 2, sx / 2), y0 + rng.uniform(-sy / 2, sy / 2), scene.push_plane_z + rng.uniform(-0.05, 0.02))
        q, ok = robot.inverse_kinematics("hand", target, robot.random_configuration(rng), max_iterations=60)
        if ok:
            out.append(q)
    return out


@pytest.fixture(scope="module")
def seven() -> CollisionWorld:
    return CollisionWorld(load_scene(SCENES / "seven_objects.yaml"))


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_start_states_are_valid(name):
    scene = load_scene(SCENES / f"{name}.yaml")
    world = CollisionWorld(scene)
    assert world.violations(scene.robot.start, scene.start_poses()) == []
    assert world.is_valid(scene.robot.start, scene.start_poses())


def test_validity_agrees_with_brute_force_on_random_states(seven):
    rng = np.random.default_rng(7)
    scene = seven.scene
    (x0, y0), (sx, sy) = scene.table.position, scene.table.size
    configurations = [seven.robot.random_configuration(rng) for _ in range(60)] + _arm_near_table(seven, rng, 60)
    seen_kinds: set[str] = set()
    boxes = {o.name for o in scene.objects if o.shape == ShapeKind.BOX}
    compared = 0
    for q in configurations:
        # objects scattered at random (some overlap, some hang off the table edge)
        poses = np.column_stack([x0 + rng.uniform(-0.55, 0.55, 7) * sx, y0 + rng.uniform(-0.55, 0.55, 7) * sy,
                                 rng.uniform(-math.pi, math.pi, 7)])
        expected = brute_force(seven, q, poses)
        got = {(v.kind, v.a, v.b): v.depth for v in seven.violations(q, poses)}
        assert set(got) == set(expected), (q, poses)
        # Depths: the world (coal's EPA) and python-fcl define a deep penetration differently
        # (python-fcl's cylinders and hulls go through libccd), but agree where both are exact:
        # box against box, and shallow penetrations (the tolerance's regime) of links in the table.
        for key, d in expected.items():
            if key[0] == "link-table" and d < 0.005 or key[0] == "object-object" and {key[1], key[2]} <= boxes:
                assert got[key] == pytest.approx(d, abs=1e-6)
                compared += 1
        assert seven.is_valid(q, poses) == (not expected)
        seen_kinds |= {k[0] for k in expected}
    # the sample really exercised every kind of pair the scene has, and depths were compared
    assert {"link-table", "link-object", "object-object", "off-table", "link-link"} <= seen_kinds
    assert compared >= 20


def test_brute_force_agreement_with_obstacles():
    d = base_scene_dict()
    d["obstacles"] = [
        {"name": "shelf", "shape": "box", "size": [0.15, 0.3, 0.3], "pose": [0.55, 0.2, 0.89, 0.3]},
        {"name": "post", "shape": "cylinder", "size": [0.03, 0.4], "pose": [0.4, -0.3, 0.94, 0.0]},
    ]
    world = CollisionWorld(scene_from_dict(d, source="obstacles.yaml"))
    rng = np.random.default_rng(11)
    kinds: set[str] = set()
    for q in [world.robot.random_configuration(rng) for _ in range(30)] + _arm_near_table(world, rng, 40):
        poses = np.column_stack([rng.uniform(0.25, 0.75, 2), rng.uniform(-0.35, 0.35, 2), rng.uniform(-3, 3, 2)])
        expected = brute_force(world, q, poses)
        assert {(v.kind, v.a, v.b) for v in world.violations(q, poses)} == set(expected)
        kinds |= {k[0] for k in expected}
    assert {"link-obstacle", "object-obstacle"} <= kinds


def _two_boxes(gap: float) -> tuple[CollisionWorld, np.ndarray]:
    d = base_scene_dict()
    d["objects"] = [
        {"name": "a", "shape": "box", "size": [0.1, 0.1, 0.1], "pose": [0.5, 0.0, 0.0]},
        {"name": "b", "shape": "box", "size": [0.1, 0.1, 0.1], "pose": [0.6 + gap, 0.0, 0.0]},
    ]
    d["goal"]["object"] = "a"
    scene = scene_from_dict(d, source="boxes.yaml")
    return CollisionWorld(scene), scene.start_poses()


def test_touching_is_valid_and_penetration_beyond_tolerance_is_not():
    world, poses = _two_boxes(0.0)
    q = np.asarray(world.scene.robot.start)
    assert world.is_valid(q, poses)                      # faces touching at zero depth
    world, poses = _two_boxes(-0.0005)
    assert world.is_valid(q, poses)                      # 0.5 mm: within the 1 mm tolerance
    world, poses = _two_boxes(-0.003)
    (v,) = world.violations(q, poses)
    assert (v.kind, v.a, v.b) == ("object-object", "a", "b")
    assert v.depth == pytest.approx(0.003, abs=1e-6)
    assert "penetrates object 'b' by 3.0 mm" in v.describe()
    strict = CollisionWorld(world.scene, settings=CollisionSettings(penetration_tolerance=1e-4))
    assert not strict.is_valid(q, _two_boxes(-0.0005)[1])


def _box_in_front_of_the_paddle(world: CollisionWorld, clearance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A pose for object 0 (a 0.08 box) whose face is ``clearance`` in front of the paddle's face."""
    q = np.asarray(world.scene.robot.start)
    T = world.robot.frame_pose("hand", q)
    face_normal = T[:3, 1]  # the paddle is 0.04 thick along its y axis
    centre = T[:3, 3] + face_normal * (0.02 + 0.04 + clearance)
    theta = math.atan2(face_normal[1], face_normal[0])
    poses = world.scene.start_poses()
    poses[0] = [centre[0], centre[1], theta]
    return q, poses, face_normal


def test_contact_between_hand_and_object_has_its_normal_into_the_object():
    world = CollisionWorld(load_scene(SCENES / "low_clutter.yaml"))
    q, poses, n = _box_in_front_of_the_paddle(world, -0.0005)
    assert world.is_valid(q, poses)
    contacts = [c for c in world.contacts(q, poses) if c.kind == "link-object"]
    assert contacts and {(c.a, c.b) for c in contacts} == {("hand", "target")}
    for c in contacts:
        assert c.depth == pytest.approx(0.0005, abs=2e-4)
        assert np.dot(c.normal, n) == pytest.approx(1.0, abs=1e-3)  # from the link into the object
    q, poses, n = _box_in_front_of_the_paddle(world, -0.01)
    (v,) = [v for v in world.violations(q, poses) if v.kind == "link-object"]
    assert (v.a, v.b) == ("hand", "target") and v.depth == pytest.approx(0.01, abs=1e-3)


def test_contacts_within_a_margin_report_the_gap():
    world = CollisionWorld(load_scene(SCENES / "low_clutter.yaml"))
    q, poses, n = _box_in_front_of_the_paddle(world, 0.01)
    assert [c for c in world.contacts(q, poses) if c.kind == "link-object"] == []
    near = [c for c in world.contacts(q, poses, margin=0.02) if c.kind == "link-object"]
    # parallel faces 1 cm apart: the patch they would touch along, each point with its gap
    assert len(near) >= 2 and {(c.a, c.b) for c in near} == {("hand", "target")}
    for c in near:
        assert c.depth == pytest.approx(-0.01, abs=1e-4)
        assert np.dot(c.normal, n) == pytest.approx(1.0, abs=1e-3)
    spread = max(np.linalg.norm(c.point - near[0].point) for c in near)
    assert spread > 0.05  # the points span the face, not one corner
    only = world.contacts(q, poses, margin=0.05, kinds=("object-object",))
    assert all(c.kind == "object-object" for c in only)


def _link_object_distances(world: CollisionWorld, q: np.ndarray, poses: np.ndarray) -> dict[tuple[str, str], float]:
    """Every link-object pair's distance (m) by python-fcl, geometry placed by Pinocchio: independent of coal."""
    robot, scene = world.robot, world.scene
    model, gm = robot.model, robot.collision_model
    data, gd = model.createData(), pin.GeometryData(gm)
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, gm, gd)
    out: dict[tuple[str, str], float] = {}
    for k, g in enumerate(gm.geometryObjects):
        M = gd.oMg[k]
        link = fcl.CollisionObject(fcl_link_geometry(link_shape(g), g.name), fcl.Transform(M.rotation, M.translation))
        name = model.frames[g.parentFrame].name
        for o, (x, y, th) in zip(scene.objects, poses):
            geom = o.geometry()
            R = _rotz(th)
            obj = fcl.CollisionObject(geom.fcl_geometry(), fcl.Transform(R, R @ geom.collision_offset + np.array([x, y, scene.table.height])))
            d = fcl.distance(link, obj, fcl.DistanceRequest(), fcl.DistanceResult())
            out[(name, o.name)] = min(out.get((name, o.name), math.inf), d)
    return out


def test_a_step_query_finds_every_link_near_an_object_and_no_other(seven):
    """The pushing step's query (one C++ call says when no link is near an object, then a numpy broad
    phase and coal per pair) reports link-object contacts for exactly the pairs python-fcl puts
    within the margin: the free-space shortcut never drops a pair."""
    rng = np.random.default_rng(11)
    margin = 0.01
    kinds = ("link-object", "object-object", "object-obstacle")
    near_states = free_states = 0
    for q in _arm_near_table(seven, rng, 80):
        poses = seven.scene.start_poses()
        distances = _link_object_distances(seven, q, poses)
        if min(distances.values()) < 0.0:
            continue  # python-fcl's distance is not signed through an overlap: judge separated states only
        contacts, _ = seven.query(q, poses, margin=margin, kinds=kinds)
        got = {(c.a, c.b) for c in contacts if c.kind == "link-object"}
        # pairs within 0.1 mm of the margin may go either way between the two libraries
        assert {k for k, d in distances.items() if d < margin - 1e-4} <= got
        assert got <= {k for k, d in distances.items() if d < margin + 1e-4}
        near_states += bool(got)
        free_states += not got
    assert near_states >= 5 and free_states >= 5  # both paths ran


def test_an_object_off_the_table_is_invalid(seven):
    poses = seven.scene.start_poses()
    q = np.asarray(seven.scene.robot.start)
    poses[2, :2] = [0.5, 0.41]
    v = seven.first_violation(q, poses)
    assert (v.kind, v.a) == ("off-table", "red_can")
    assert "off the table" in v.describe()


def test_joint_limits_are_part_of_validity(seven):
    q = np.asarray(seven.scene.robot.start).copy()
    q[5] = 2.0
    (v,) = [v for v in seven.violations(q, seven.scene.start_poses()) if v.kind == "joint-limit"]
    assert v.a == "j6"


def test_self_collision_is_found_and_adjacent_links_never_are(seven):
    rng = np.random.default_rng(0)
    adjacent = {frozenset(p) for p in [("wam_base", "link1"), ("link1", "link2"), ("link2", "link3"), ("link3", "link4"),
                                       ("link4", "link5"), ("link5", "link6"), ("link6", "link7"), ("link6", "hand"),
                                       ("link7", "hand")]}
    poses = seven.scene.start_poses()
    self_hits = set()
    for _ in range(3000):
        q = seven.robot.random_configuration(rng)
        for v in seven.violations(q, poses):
            if v.kind == "link-link":
                self_hits.add(frozenset((v.a, v.b)))
    assert self_hits, "3000 random configurations should fold the arm onto itself sometimes"
    assert not self_hits & adjacent


def test_object_cache_follows_the_poses(seven):
    q = np.asarray(seven.scene.robot.start)
    good = seven.scene.start_poses()
    bad = good.copy()
    bad[1, :2] = good[0, :2]  # blue box onto the target
    assert seven.is_valid(q, good)
    assert not seven.is_valid(q, bad)
    assert seven.is_valid(q, good)
    inplace = good.copy()
    assert seven.is_valid(q, inplace)
    inplace[1, :2] = good[0, :2]  # the same array, changed in place
    assert not seven.is_valid(q, inplace)


def test_wrong_shapes_are_rejected(seven):
    with pytest.raises(ValueError, match=r"q needs shape \(7,\)"):
        seven.is_valid(np.zeros(6), seven.scene.start_poses())
    with pytest.raises(ValueError, match=r"poses needs shape \(7, 3\)"):
        seven.is_valid(np.zeros(7), np.zeros((6, 3)))


def test_an_object_balanced_on_the_table_edge_is_invalid_unless_the_paper_s_model_is_asked_for():
    # seven_objects' old plan pushed the target to 0.16 mm inside the edge: valid in the paper's model,
    # and MuJoCo dropped it off the table (benchmarks/mujoco_edge_check.py).
    scene = load_scene(SCENES / "seven_objects.yaml")
    q = np.asarray(scene.robot.start)
    edge = scene.table.position[0] + scene.table.size[0] / 2
    i = scene.object_index("target")
    default, paper = CollisionWorld(scene), CollisionWorld(scene, settings=CollisionSettings(edge_margin=0.0))
    for inside, valid, valid_in_paper in [(0.00016, False, True), (0.02, False, True), (0.03, True, True), (-0.001, False, False)]:
        poses = scene.start_poses()
        poses[i, :2] = [edge - inside, 0.15]
        assert default.is_valid(q, poses) == valid, inside
        assert paper.is_valid(q, poses) == valid_in_paper, inside
        if not valid:
            v = default.first_violation(q, poses)
            assert (v.kind, v.a) == ("off-table", "target")
            assert v.describe() == "object 'target' has its centre of mass off the table or within 2.5 cm of its edge"
