"""Planar contact geometry from the objects' own footprints (issue #12): normals, corners, chains, bad footprints."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

import planner
from planner import CollisionBackend, ContactNormals, MovableObject, ObjectGoal, PhysicsSettings, PlannerSettings, PlanningProblem
from planner.physics import Engine, Feature, Footprint, FootprintError
from planner.scene import ShapeKind

from conftest import base_scene_dict

SQUARE = np.array([[-0.04, -0.04], [0.04, -0.04], [0.04, 0.04], [-0.04, 0.04]])


# ---------------------------------------------------------------------- the footprint alone
def test_a_box_face_gives_its_own_normal_whatever_the_hint():
    box = Footprint.of(ShapeKind.BOX, SQUARE)
    nx, ny, feature = box.normal(np.array([-0.04, 0.01]), np.array([0.9, 0.43]))
    assert (nx, ny, feature) == (1.0, 0.0, Feature.EDGE)


def test_a_box_corner_keeps_the_pusher_normal_inside_its_cone_and_clamps_it_outside():
    box = Footprint.of(ShapeKind.BOX, SQUARE)
    corner = np.array([-0.04, 0.04])          # top left: inward normals (1, 0) and (0, -1) bound its cone
    assert box.normal(corner, np.array([0.8, -0.6]))[:2] == pytest.approx((0.8, -0.6))
    assert box.normal(corner, np.array([0.6, 0.8]))[:2] == pytest.approx((1.0, 0.0))
    assert box.normal(corner, np.array([0.8, -0.6]))[2] is Feature.CORNER


def test_an_overlap_near_a_corner_counts_as_the_corner():
    # A pusher 5 mm into the box's left face gives points on the top and bottom edges, 2.5 mm in:
    # with the overlap's depth they are the corner's, not the top edge's (whose normal is (0, -1)).
    box = Footprint.of(ShapeKind.BOX, SQUARE)
    p = np.array([-0.0375, 0.04])
    assert box.normal(p, np.array([1.0, 0.0]))[:2] == pytest.approx((0.0, -1.0))  # taken as on the top edge...
    assert box.normal(p, np.array([1.0, 0.0]), depth=0.005)[:2] == pytest.approx((1.0, 0.0))  # ...the corner it is


def test_a_cylinder_gives_the_radial_normal():
    can = Footprint.of(ShapeKind.CYLINDER, np.zeros((0, 2)), 0.04)
    nx, ny, feature = can.normal(np.array([-0.032, -0.024]), np.array([0.51, -0.86]))
    assert (nx, ny) == pytest.approx((0.8, 0.6)) and feature is Feature.CIRCLE


@pytest.mark.parametrize("vertices, words", [
    (np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.001], [0.0, 0.001]]), "thin"),
    (np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.0]]), "three distinct corners"),
])
def test_a_degenerate_footprint_is_refused(vertices, words):
    with pytest.raises(FootprintError, match=words):
        Footprint.of(ShapeKind.MESH, vertices)


def test_a_scene_with_a_flat_mesh_object_is_refused_at_load_time(write_scene, scene_dict, tmp_path):
    flat = trimesh.Trimesh(vertices=[[0, 0, 0], [0.1, 0, 0], [0.1, 0.0005, 0], [0, 0.0005, 0], [0, 0, 0.1], [0.1, 0, 0.1],
                                     [0.1, 0.0005, 0.1], [0, 0.0005, 0.1]],
                           faces=trimesh.creation.box().faces)
    flat.export(tmp_path / "flat.stl")
    scene_dict["objects"][1] = {"name": "sheet", "shape": "mesh", "mesh": "flat.stl", "pose": [0.7, -0.2, 0.0]}
    with pytest.raises(planner.SceneError, match=r"objects\[1\]\.mesh: cannot be pushed: its footprint is 0.5 mm thin"):
        planner.load_scene(write_scene(scene_dict))


# ---------------------------------------------------------------------- in the physics
def _paddle_push(objects, offset: float, settings: PhysicsSettings, length: float = 0.08):
    """The paddle 1 cm behind the first object, ``offset`` m to its side, pushing along +x for ``length``."""
    base = planner.scene_from_dict(base_scene_dict(), source="base.yaml")
    scene = planner.Scene("push", base.robot, base.table, tuple(objects), ObjectGoal(objects[0].name, (0.3, 0.3), 0.02))
    first = objects[0]
    half = first.size[0] / 2 if first.shape == ShapeKind.BOX else first.size[0]
    problem = PlanningProblem(scene, PlannerSettings(physics=settings))
    q0, ok = problem.propagator.place_paddle(np.asarray(scene.robot.start), (first.pose[0] - half - 0.03, first.pose[1] + offset),
                                             (1.0, 0.0))
    assert ok
    action = planner.Action((0.1, 0.0), 0.0, (length + 0.01) / 0.1, (0.0,) * len(q0))
    q, poses, contacts = q0, problem.start.poses, []
    for _ in range(problem.propagator.steps_of(action)):
        q_new, on_plane = problem.propagator.next_configuration(q, action)
        assert on_plane
        contacts.append(problem.physics.planar_contacts(q, q_new, poses))
        step = problem.physics.step(q, q_new, poses)
        assert step.valid, step.reason
        q, poses = q_new, step.poses
    return problem, poses, contacts


def test_a_paddle_edge_on_a_cylinder_pushes_along_the_radius():
    can = MovableObject("can", ShapeKind.CYLINDER, (0.04, 0.15), (0.5, 0.0, 0.0), contact_friction=0.3)
    problem, poses, contacts = _paddle_push([can], 0.09, PhysicsSettings())
    assert any(c.a < 0 for cs in contacts for c in cs), "the paddle's edge touched the can"
    # Checked at the first contact, where the can has not moved yet: the normal is radial.
    first = next(cs for cs in contacts if cs)
    for c in first:
        radial = np.array([0.5, 0.0]) - c.point
        assert c.normal == pytest.approx(radial / np.linalg.norm(radial), abs=1e-9)


@pytest.mark.parametrize("normals, backend, turns", [(ContactNormals.FOOTPRINT, CollisionBackend.COAL, False),
                                                      (ContactNormals.COLLISION, CollisionBackend.COAL, False),
                                                      (ContactNormals.COLLISION, CollisionBackend.FCL, True)])
def test_a_frictionless_paddle_edge_turns_a_cylinder_less_than_a_degree(normals, backend, turns):
    # With no friction at the contact, the push acts along the normal: radial, so no torque about the
    # can's centre. python-fcl's normal (libccd's, 23° off at the paddle's edge) turned it 13.7°; coal's
    # own normal is radial too, and the footprint's is radial by construction.
    can = MovableObject("can", ShapeKind.CYLINDER, (0.04, 0.15), (0.5, 0.0, 0.0), contact_friction=0.0)
    reference = normals != ContactNormals.FOOTPRINT or backend != CollisionBackend.COAL   # the compiled engine's is coal's
    _, poses, _ = _paddle_push([can], 0.09, PhysicsSettings(contact_normals=normals, collision_backend=backend,
                                                          engine=Engine.REFERENCE if reference else Engine.COMPILED))
    assert (abs(math.degrees(poses[0, 2])) > 1.0) == turns, math.degrees(poses[0, 2])
    assert poses[0, 0] - 0.5 > 0.005  # it was pushed (off the edge, it slides aside: 9 mm with the old normals)


@pytest.mark.parametrize("engine", [Engine.REFERENCE, Engine.COMPILED])
def test_a_chain_of_boxes_keeps_face_normals_and_moves_straight(engine):
    # The paddle (10 cm) is wider than the first box (8 cm): its patch ends at the box's corners, where the paddle's
    # normal, a round-off of its yaw off the face's, becomes the face's (corner_snap). Without that the two pusher
    # contacts are so nearly parallel that Lemke's method calls the step a jam (both engines did, at the sixth step).
    boxes = [MovableObject(f"box{i}", ShapeKind.BOX, (0.08, 0.08, 0.15), (0.45 + 0.085 * i, 0.01 * i, 0.0)) for i in range(3)]
    _, poses, contacts = _paddle_push(boxes, 0.0, PhysicsSettings(engine=engine), length=0.08)
    between = [c for cs in contacts for c in cs if c.a >= 0]
    assert {(c.a, c.b) for c in between} == {(0, 1), (1, 2)}          # the push went down the chain
    for c in between:
        assert abs(c.normal[0]) == pytest.approx(1.0, abs=1e-6)       # face to face: the faces' normal
    assert poses[2, 0] - 0.45 - 2 * 0.085 > 0.05                        # the last box moved on
    assert np.degrees(np.abs(poses[:, 2])).max() < 0.5                  # and nothing turned
