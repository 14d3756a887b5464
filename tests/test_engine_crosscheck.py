"""The compiled engine against the reference engine, on every shipped scene (the arms of the extra 'arms' too).

Two questions, each at the level where its answer is exact:

1. **The geometry**: on 10,000 random states per scene with the arm near an object (more until 9,500 had a
   contact), the engine finds coal's contact pairs within the contact margin (a pair within 1e-6 m of the margin
   may be on either side), the same validity verdict (a penetration within 2e-6 m of the tolerance may be judged
   either way: coal's EPA stops at 1e-6 m), and for each pair no deeper than :data:`DEEP` a depth within 2e-6 m of
   coal's and a normal near coal's (to 1e-5 between polytopes;
   with a cylinder to 0.05: coal's EPA answers a curved penetration to 1e-6 m in depth, which the normal's
   direction only bounds loosely, see test_engine_parts.py).
2. **The physics on those contacts**: along realistic pushes, each step's raw contacts from the engine are given
   to the reference physics (its planar projection, footprint normals, link motions, the quasistatic solve and
   its SE(2) update); the planar contacts and the poses after the step must be the engine's to 1e-9.

A wrong normal fails (1) (and (2) if it is made in the planar projection); a missed pair fails (1).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from planner import ContactKind, PlannerSettings, PlanningProblem, load_scene, scenes_dir, shipped_scenes
from planner.collision import Contact, coal_pairs
from planner.physics import Engine, PhysicsSettings, PushingModel, SupportLoad
from planner.physics.pushing import KINDS_COUPLED as _KINDS_COUPLED
from planner.planning.settings import ActionBounds
from planner.planning.pushes import ObjectPushes
from planner.scene import ShapeKind

from conftest import ARMS_INSTALLED, ARMS_MISSING

ARM_SCENES = [f"{p.parent.name}/{p.stem}" for arm in ("panda", "ur5") for p in sorted((scenes_dir() / arm).glob("*.yaml"))]
"""The shipped scenes of the arms of the extra 'arms' (their own folders under scenes/)."""
SCENES = [p.stem for p in shipped_scenes()] + [
    pytest.param(name, marks=pytest.mark.skipif(not ARMS_INSTALLED, reason=ARMS_MISSING)) for name in ARM_SCENES]
STATES = 10_000
KIND = {0: ContactKind.LINK_OBJECT, 1: ContactKind.OBJECT_OBJECT, 4: ContactKind.OBJECT_OBSTACLE}
CYLINDER = 2
DEEP = 0.01
"""m: pairs deeper than this (ten times the penetration tolerance) make a state invalid, so no physics uses their
depth and normal; the test compares those of shallower pairs. An object placed inside an arm's base (the Panda's
stands beside the table) overlaps it by up to its height, and there the minimum translation of coal's EPA and the
engine's may differ by centimetres."""
MIN_COMPARED = 1_000
"""Fewest pairs no deeper than :data:`DEEP` whose depth and normal a scene compares (measured: WAM low_clutter 1,119,
high_clutter 4,147; Panda low_clutter 5,208; UR5 low_clutter 9,053)."""


@pytest.fixture(autouse=True)
def _exact_coal(monkeypatch):
    """coal's EPA to 1e-9 m between polytopes, as the engine's (at its default, 1e-6, coal's own normal of two boxes
    8 mm into each other tilts 2e-4 out of the table plane; the engine's is the exact face's)."""
    monkeypatch.setattr(coal_pairs, "EPA_TOLERANCE_POLYTOPES", 1e-9)


def _reference(scene) -> PushingModel:
    return PushingModel(scene, settings=PhysicsSettings(engine=Engine.REFERENCE))


def near_contact_states(model: PushingModel, rng: np.random.Generator, n: int | None):
    """``n`` states ``(q, poses)`` (None: without end): the arm anywhere in its limits, the objects jittered about
    their start, one of them moved to within a few cm of an arm geometry that is at its height."""
    world, scene = model.world, model.scene
    robot = world.robot
    gm = robot.collision_model
    gd, data = gm.createData(), robot.model.createData()
    start = scene.start_poses()
    M = len(start)
    reach = np.array([float(np.max(np.hypot(*o.geometry().footprint.T))) for o in scene.objects])
    heights = np.array([o.geometry().height for o in scene.objects])
    table_z = scene.table.height
    count = 0
    while n is None or count < n:
        count += 1
        q = robot.random_configuration(rng)
        pin.forwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, gm, gd)
        centres = np.array([gd.oMg[g].translation for g in range(gm.ngeoms)])
        poses = start + np.column_stack([rng.normal(scale=0.01, size=(M, 2)), rng.normal(scale=0.2, size=M)])
        m = int(rng.integers(M))
        level = [g for g in range(gm.ngeoms) if table_z - 0.05 < centres[g, 2] < table_z + heights[m] + 0.05]
        if level:
            g = level[int(rng.integers(len(level)))]
            angle = rng.uniform(-math.pi, math.pi)
            distance = 0.6 * world._link_radius[g] + 0.8 * reach[m] + rng.uniform(-0.01, 0.02)
            poses[m, :2] = centres[g, :2] + distance * np.array([math.cos(angle), math.sin(angle)])
        yield q, poses


def _names(world, kind: int, i: int, j: int) -> tuple[ContactKind, str, str]:
    if kind == 0:
        return ContactKind.LINK_OBJECT, world.link_geometry_names[i], world.object_names[j]
    if kind == 1:
        return ContactKind.OBJECT_OBJECT, world.object_names[i], world.object_names[j]
    return ContactKind.OBJECT_OBSTACLE, world.object_names[i], world.static_names[j]


@pytest.mark.parametrize("scene_name", SCENES)
def test_the_engine_finds_coals_contacts_and_verdicts_on_near_contact_states(scene_name):
    scene = load_scene(scenes_dir() / f"{scene_name}.yaml")
    reference = _reference(scene)
    engine = PushingModel(scene).engine
    world, margin = reference.world, reference.settings.margin
    tol = world.settings.penetration_tolerance
    curved_geometry = {n for g, n in enumerate(world.link_geometry_names) if engine.model.skind[g] == CYLINDER}
    curved_object = {o.name for o in scene.objects if o.shape == ShapeKind.CYLINDER}
    missed, extra, verdicts, excused = [], [], [], 0
    worst_depth = worst_polytope_normal = worst_curved_normal = 0.0
    with_contacts = states = compared = 0
    # STATES states, and more until 95% of STATES had contacts (an arm of long, thin hulls misses more often).
    for q, poses in near_contact_states(reference, np.random.default_rng(0), None):
        if states >= STATES and with_contacts > 0.95 * STATES or states >= 3 * STATES:
            break
        states += 1
        raw, _ = world.query(q, poses, margin=margin, kinds=_KINDS_COUPLED, touching_patches=True)
        theirs: dict[tuple, Contact] = {}
        for c in raw:
            theirs.setdefault((c.kind, c.a, c.b), c)
        ours: dict[tuple, tuple] = {}
        for kind, i, j, point, normal, depth in engine.contacts(q, poses):
            ours.setdefault(_names(world, kind, i, j), (normal, depth))
        with_contacts += bool(theirs or ours)
        for key in set(theirs) - set(ours):
            if abs(-theirs[key].depth - margin) > 1e-6:
                missed.append((key, theirs[key].depth))
        for key in set(ours) - set(theirs):
            if abs(-ours[key][1] - margin) > 1e-6:
                extra.append((key, ours[key][1]))
        for key in set(ours) & set(theirs):
            normal, depth = ours[key]
            c = theirs[key]
            if c.depth > DEEP:   # an object inside a link: such a state is invalid to both (the verdicts below)
                continue
            compared += 1
            worst_depth = max(worst_depth, abs(depth - c.depth))
            curved = key[1] in curved_geometry or key[1] in curved_object or key[2] in curved_object
            dn = float(np.linalg.norm(normal - c.normal))
            if curved:
                worst_curved_normal = max(worst_curved_normal, dn)
            else:
                worst_polytope_normal = max(worst_polytope_normal, dn)
        if world.is_valid(q, poses) != engine.is_valid(q, poses):
            depths = [v.depth for v in world.violations(q, poses) if v.depth]
            if any(abs(d - tol) < 2e-6 for d in depths):
                excused += 1
            else:
                verdicts.append((q, poses, world.first_violation(q, poses)))
    assert with_contacts > 0.95 * STATES and compared >= MIN_COMPARED, (with_contacts, compared)
    assert not missed and not extra, (missed[:3], extra[:3])
    assert not verdicts and excused <= 5, (len(verdicts), excused, verdicts[:1])
    assert worst_depth < 2e-6, worst_depth
    assert worst_polytope_normal < 1e-5 and worst_curved_normal < 0.05, (worst_polytope_normal, worst_curved_normal)


@pytest.mark.parametrize("scene_name", SCENES)
def test_the_engine_judges_the_arm_alone_as_the_collision_world_does(scene_name):
    scene = load_scene(scenes_dir() / f"{scene_name}.yaml")
    reference = _reference(scene)
    engine = PushingModel(scene).engine
    verdicts = [(engine.arm_is_valid(q), reference.world.arm_is_valid(q))
                for q, _ in near_contact_states(reference, np.random.default_rng(1), 300)]
    assert all(a == b for a, b in verdicts), [i for i, (a, b) in enumerate(verdicts) if a != b][:5]
    assert 0 < sum(a for a, _ in verdicts) < len(verdicts)  # both verdicts occur


def _pushing_steps(problem: PlanningProblem, pushes: int, seed: int):
    """``(q, q_new, poses)`` of every physics step of ``pushes`` object-centric push sequences from the start (the
    compiled engine's propagation), restarting from the start every few pushes."""
    prop = problem.propagator
    rng = np.random.default_rng(seed)
    sampler = ObjectPushes(problem)
    out = []
    q, poses = problem.start.q, problem.start.poses
    for k in range(pushes):
        if k % 4 == 0:
            q, poses = problem.start.q, problem.start.poses
        for action in sampler.actions(rng, q, poses, ActionBounds()):
            for _ in range(prop.steps_of(action)):
                q_new, ok = prop.next_configuration(q, action)
                if not ok:
                    break
                result = problem.physics.step(q, q_new, poses)
                out.append((q, q_new, poses))
                if not result.valid:
                    break
                q, poses = q_new, result.poses
    return out


class _EngineContacts:
    """The reference world, with the raw contacts of its queries taken from the compiled engine."""

    def __init__(self, world, engine) -> None:
        self._world, self._engine = world, engine

    def __getattr__(self, name):
        return getattr(self._world, name)

    def query(self, q, poses, *, margin, kinds, touching_patches=False):
        _, violations = self._world.query(q, poses, margin=margin, kinds=kinds, touching_patches=touching_patches)
        raw = [Contact(*_names(self._world, kind, i, j), point, normal, depth)
               for kind, i, j, point, normal, depth in self._engine.contacts(q, poses)]
        return [c for c in raw if c.kind in kinds], violations


LOADED = PhysicsSettings(support_load=SupportLoad.PUSH_MOMENT)
"""The push's moment on the supports (robust_push_rrt's physics): the engines must compute it alike too."""


def _with_physics(name, physics: PhysicsSettings):
    """A scene of :data:`SCENES` (a name, or a ``pytest.param`` of one with its marks) paired with ``physics``."""
    if isinstance(name, str):
        return pytest.param(name, physics, id=name)
    return pytest.param(name.values[0], physics, marks=name.marks, id=name.values[0])


@pytest.mark.parametrize("scene_name,physics", [_with_physics(name, PhysicsSettings()) for name in SCENES] + [
    pytest.param("high_clutter", LOADED, id="high_clutter-push_moment"),
    pytest.param("seven_objects", LOADED, id="seven_objects-push_moment")])
def test_the_engine_computes_the_reference_physics_on_the_same_contacts(scene_name, physics):
    scene = load_scene(scenes_dir() / f"{scene_name}.yaml")
    problem = PlanningProblem(scene, PlannerSettings(physics=physics))
    engine = problem.physics.engine
    reference = PushingModel(scene, settings=replace(physics, engine=Engine.REFERENCE))
    reference.world = _EngineContacts(reference.world, engine)
    steps = _pushing_steps(problem, 40, seed=1)
    moved = verdicts = roundoff_moved = 0
    worst_planar = worst_poses = 0.0
    for q, q_new, poses in steps:
        ours, theirs = engine.planar_contacts(q, q_new, poses), reference.planar_contacts(q, q_new, poses)
        assert len(ours) == len(theirs)
        for a, b in zip(ours, theirs):
            assert (a.a, a.b) == (b.a, b.b)
            worst_planar = max(worst_planar, np.abs(a.point - b.point).max(), np.abs(a.normal - b.normal).max(),
                               np.abs(a.pusher_motion - b.pusher_motion).max(), abs(a.gap - b.gap), abs(a.mu - b.mu))
        e, r = engine.step(q, q_new, poses), reference.step(q, q_new, poses)
        if e.valid != r.valid:   # the final check is coal's: a penetration at the tolerance may be judged either way
            verdicts += 1
            continue
        # A refused step's pairs are for its message only, and the reference stops listing them at the first problem.
        assert not e.valid or e.contacts == r.contacts
        if e.moved != r.moved:
            # An object of a coupled solve whose twist one engine computes as exactly 0 and the other as round-off
            # (1e-17 rad on twelve_objects) moves in neither: its pose stays the same to the bit in both.
            odd = sorted(set(e.moved) ^ set(r.moved))
            assert all(np.array_equal(e.poses[i], poses[i]) and np.array_equal(r.poses[i], poses[i]) for i in odd), \
                (e.moved, r.moved)
            roundoff_moved += 1
        moved += bool(e.moved)
        worst_poses = max(worst_poses, np.abs(e.poses - r.poses).max())
    assert len(steps) > 500 and moved > 100 and roundoff_moved <= 0.01 * len(steps), (len(steps), moved, roundoff_moved)
    assert worst_planar < 1e-12 and worst_poses < 1e-9 and verdicts <= 0.01 * len(steps), (worst_planar, worst_poses,
                                                                                          verdicts)


def test_an_arm_with_a_mesh_link_runs_on_the_engine_as_its_convex_hull(tmp_path):
    """A URDF arm whose collision model has a mesh: both engines hold the mesh as its convex hull (as MuJoCo does),
    so the compiled engine runs it, and its verdicts are the collision world's."""
    from pathlib import Path

    from planner import scene_from_dict
    from planner.resources import static_dir

    urdf = (Path(__file__).resolve().parents[1] / "examples" / "data" / "gantry.urdf").read_text(encoding="utf-8")
    paddle = '<collision><geometry><box size="0.10 0.04 0.14"/></geometry></collision>'
    assert paddle in urdf
    (tmp_path / "bowl.stl").write_bytes((static_dir() / "meshes" / "bowl.stl").read_bytes())
    (tmp_path / "arm.urdf").write_text(urdf.replace(paddle, '<collision><geometry><mesh filename="bowl.stl" '
                                                            'scale="0.6 0.3 1.5"/></geometry></collision>'), encoding="utf-8")
    scene = scene_from_dict({
        "format": "rearrangement-scene/1", "name": "mesh_arm",
        "robot": {"urdf": "arm.urdf", "end_effector": "paddle", "base": [0.2, 0.0, 1.5, 0.0],
                  "start": [0.1, -0.1, -0.68, 0.0]},
        "table": {"position": [0.5, 0.0], "size": [0.6, 0.8], "height": 0.74}, "push_height": 0.08,
        "objects": [{"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.45, 0.0, 0.0]},
                    {"name": "can", "shape": "cylinder", "size": [0.033, 0.12], "pose": [0.6, -0.2, 0.0]}],
        "goal": {"object": "target", "position": [0.6, 0.2], "radius": 0.08}}, base_dir=tmp_path)
    problem = PlanningProblem(scene)
    engine, world = problem.physics.engine, problem.world
    assert engine is not None
    rng = np.random.default_rng(3)
    verdicts, paddle_hits = [], 0
    for _ in range(2000):
        q = rng.uniform(problem.robot.lower, problem.robot.upper)
        poses = scene.start_poses()
        poses[:, :2] = rng.uniform([0.3, -0.35], [0.75, 0.35], size=(len(poses), 2))
        verdicts.append((engine.is_valid(q, poses), world.is_valid(q, poses)))
        paddle_hits += any("paddle" in (v.a, v.b) for v in world.violations(q, poses))
    assert all(a == b for a, b in verdicts), [i for i, (a, b) in enumerate(verdicts) if a != b][:5]
    assert 0 < sum(b for _, b in verdicts) < len(verdicts)
    assert paddle_hits > 20   # the mesh link itself decides many verdicts
