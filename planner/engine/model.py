"""The compiled engine's model: the numbers of one problem, read once from Pinocchio, coal and the scene.

:func:`build_model` turns a :class:`~planner.physics.PushingModel` (its scene, its collision world and
the Pinocchio model inside) and the propagator's constants into :class:`EngineModel`, a named tuple of
arrays and numbers that the kernels read and never change. Everything the reference engine computes
with comes from the same objects:

* kinematics: each joint's placement, kind and axis from ``pin.Model`` (the base already folded in);
* solids: the coal geometry of the world's ``pin.GeometryModel`` (:mod:`planner.collision.coal_pairs`),
  in its order: the arm's geometries, then the objects, then the table and the obstacles; a mesh is
  the convex hull coal collides, its vertices in coal's order;
* objects: limit surfaces, footprints, friction and centres of mass as :class:`~planner.physics.PushingModel`
  holds them.

Units: metres, radians, seconds; frames as the docstring of each field says.
"""

from __future__ import annotations

from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from ..util import sin_cos


__all__ = ["EngineModel", "build_model", "EngineUnsupported", "SPHERE", "CAPSULE", "CYLINDER", "BOX", "CONVEX"]

SPHERE, CAPSULE, CYLINDER, BOX, CONVEX = 0, 1, 2, 3, 4
"""Solid kinds, as ``src/geometry.hpp`` numbers them."""

MAX_FOOTPRINT = 64
"""Most corners a polygonal footprint may have here (the shipped meshes have under 40)."""


class EngineUnsupported(ValueError):
    """The compiled engine does not implement this model: the reference engine must run it (the message says why)."""


class EngineModel(NamedTuple):
    """One problem's constants for the kernels (arrays are C-contiguous float64 / int64 unless noted).

    Kinematics (``kin``): ``(jR (J,3,3), jp (J,3), jkind (J,), jaxis (J,3), parent (J,), qidx (J,), lower (nq,),
    upper (nq,), ee_joint, ee_R (3,3), ee_p (3,))``: joint placements in their parents, kinds (0 revolute,
    1 prismatic), unit axes in their own frames, parents, coordinates; joint limits; the hand frame's joint
    and placement.
    """

    kin: tuple
    # the solid table: arm geometries [0, G), objects [G, G + M), statics [G + M, G + M + S) (the table first)
    skind: np.ndarray
    ssize: np.ndarray
    sv0: np.ndarray
    sv1: np.ndarray
    verts: np.ndarray
    G: int
    M: int
    S: int
    # arm geometries
    gjoint: np.ndarray
    """(G,) parent joint of each arm geometry."""
    gR: np.ndarray
    gp: np.ndarray
    """(G,3,3), (G,3): each geometry's placement in its joint's frame."""
    gradius: np.ndarray
    """(G,) radius of a sphere about the geometry's origin that holds it (the broad phase)."""
    glink: np.ndarray
    """(G,) index of the geometry's link (its body frame) in ``link_names``."""
    ljoint: np.ndarray
    lR: np.ndarray
    lp: np.ndarray
    """(L,), (L,3,3), (L,3): each link's body frame: parent joint and placement (a contact point's motion)."""
    self_pairs: np.ndarray
    """(P, 2) arm geometry pairs checked for self-collision."""
    # objects, in the scene's order
    obj_offset: np.ndarray
    """(M,3) where the object's solid is centred in its frame (origin on the table below its reference point)."""
    obj_box_centre: np.ndarray
    obj_half: np.ndarray
    """(M,3) its axis-aligned bounding box in its frame: centre and half sizes (the broad phase)."""
    obj_com: np.ndarray
    """(M,2) its centre of mass projected on the table, object frame."""
    cop: np.ndarray
    """(M,2) its centre of pressure (the limit surface's centre), object frame."""
    adiag: np.ndarray
    """(M,3) the diagonal of its limit surface's A: (1/f_max², 1/f_max², 1/m_max²)."""
    ls_c: np.ndarray
    """(M,) the limit surface's characteristic length c (m)."""
    mu: np.ndarray
    """(M,) pusher–object friction."""
    fp_radius: np.ndarray
    """(M,) a circular footprint's radius, 0 for a polygon."""
    fp_count: np.ndarray
    fp_verts: np.ndarray
    fp_edges: np.ndarray
    fp_len: np.ndarray
    fp_out: np.ndarray
    """(M,), (M,K,2), (M,K,2), (M,K), (M,K,2): a polygonal footprint's corners (counter-clockwise), edge vectors,
    edge lengths and outward unit edge normals, object frame."""
    # statics (world frame)
    stat_R: np.ndarray
    stat_t: np.ndarray
    stat_lo: np.ndarray
    stat_hi: np.ndarray
    table_z: float
    com_lo: np.ndarray
    com_hi: np.ndarray
    """(2,) where an object's centre of mass may be: the table top shrunk by the edge margin."""
    table_lo: np.ndarray
    table_hi: np.ndarray
    """(2,) the table top's corners."""
    # physics settings
    tol: float
    margin: float
    sin_max: float
    object_contact: bool
    resting: bool
    patch_mean: bool
    """A patch's shared ends are their points' mean (``PatchEnds.MEAN``), else the first."""
    corner_snap: float
    """At a footprint's corner, a pusher's normal this near (rad) an edge's normal is that edge's."""
    portable_math: bool
    """sin, cos, atan and hypot computed the same on every CPU (``portable_math.hpp``), else libm's."""
    coal_touch: bool
    """Cores within 1e-9 m touch (coal's GJK tolerance), else within 1e-15 m."""
    epa_repair: bool
    """A broken EPA expansion is undone, else kept."""
    # tipping (PhysicsSettings.tipping): zeros and empty footprints when it is off
    tipping: bool
    judge_objects: bool
    """Pushes by other objects are judged too (the support model)."""
    tip_table: bool
    """The support ends at the table's edge (the support model)."""
    table_pos: np.ndarray
    table_size: np.ndarray
    mu_support: np.ndarray
    tip_safety: np.ndarray
    heights: np.ndarray
    gbox_lo: np.ndarray
    gbox_hi: np.ndarray
    """(G, 3) each arm geometry's local bounding box (a link's push height)."""
    tfp: tuple
    """The footprints an object pivots on: ``(radius, count, verts, edges, len, out)`` as the ``fp_*`` fields."""
    # the push's moment on the supports (PhysicsSettings.support_load): no samples when it is off
    support_load: bool
    load_refinements: int
    ls_count: np.ndarray
    """(M,) how many support samples each object has."""
    ls_samples: np.ndarray
    """(M, K, 2) each object's support samples (:func:`~planner.physics.support_load.support_samples`), object frame."""


def _solid_of(geometry) -> tuple[int, tuple[float, float, float], np.ndarray]:
    """(kind, size, local hull vertices (V, 3)) of a coal geometry."""
    if isinstance(geometry, coal.Sphere):
        return SPHERE, (float(geometry.radius), 0.0, 0.0), np.zeros((0, 3))
    if isinstance(geometry, coal.Capsule):
        return CAPSULE, (float(geometry.radius), float(geometry.halfLength), 0.0), np.zeros((0, 3))
    if isinstance(geometry, coal.Cylinder):
        return CYLINDER, (float(geometry.radius), float(geometry.halfLength), 0.0), np.zeros((0, 3))
    if isinstance(geometry, coal.Box):
        h = np.asarray(geometry.halfSide, dtype=float)
        return BOX, (float(h[0]), float(h[1]), float(h[2])), np.zeros((0, 3))
    if isinstance(geometry, coal.ConvexBase):
        verts = np.array([np.asarray(geometry.point(i), dtype=float) for i in range(geometry.num_points)])
        return CONVEX, (0.0, 0.0, 0.0), verts.reshape(-1, 3)
    raise EngineUnsupported(f"a collision geometry of kind {type(geometry).__name__}")


def _joint_axis(joint) -> tuple[int, np.ndarray]:
    name = joint.shortname()
    axes = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
    if name.startswith("JointModelR") and name[-1] in axes and name[len("JointModelR"):] in axes:
        return 0, np.array(axes[name[-1]])
    if name.startswith("JointModelP") and name[-1] in axes and name[len("JointModelP"):] in axes:
        return 1, np.array(axes[name[-1]])
    if name == "JointModelRevoluteUnaligned":
        return 0, np.asarray(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
    if name == "JointModelPrismaticUnaligned":
        return 1, np.asarray(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
    raise EngineUnsupported(f"a joint of kind {name}")


def _footprints(objects, footprints) -> tuple[np.ndarray, ...]:
    M = len(objects)
    radius = np.zeros(M)
    count = np.zeros(M, np.int64)
    V = np.zeros((M, MAX_FOOTPRINT, 2))
    E = np.zeros((M, MAX_FOOTPRINT, 2))
    L = np.zeros((M, MAX_FOOTPRINT))
    O = np.zeros((M, MAX_FOOTPRINT, 2))
    for i, fp in enumerate(footprints):
        if fp.radius > 0:
            radius[i] = fp.radius
            continue
        n = len(fp.vertices)
        if n > MAX_FOOTPRINT:
            raise EngineUnsupported(f"object {objects[i].name!r}'s footprint has {n} corners (at most {MAX_FOOTPRINT})")
        count[i] = n
        V[i, :n] = fp.vertices
        E[i, :n] = fp._edges
        L[i, :n] = fp._lengths
        O[i, :n] = fp._outward
    return radius, count, V, E, L, O


def _ints(a) -> np.ndarray:
    """``a`` as a C-contiguous int64 array."""
    return np.ascontiguousarray(np.asarray(a, dtype=np.int64))


def _floats(a, shape) -> np.ndarray:
    """``a`` as a C-contiguous float64 array of ``shape``."""
    return np.ascontiguousarray(np.asarray(a, dtype=float).reshape(shape))


def _kinematics(robot) -> tuple:
    """The ``kin`` field of :class:`EngineModel`, from the robot's ``pin.Model``.

    Raises:
        EngineUnsupported: a joint with other than one coordinate, or of a kind the kernels lack.
    """
    model: pin.Model = robot.model
    J = model.njoints
    jR = np.zeros((J, 3, 3))
    jp = np.zeros((J, 3))
    jkind = np.zeros(J, np.int64)
    jaxis = np.zeros((J, 3))
    parent = np.zeros(J, np.int64)
    qidx = np.zeros(J, np.int64)
    jR[0] = np.eye(3)
    for j in range(1, J):
        joint = model.joints[j]
        if joint.nq != 1 or joint.nv != 1:
            raise EngineUnsupported(f"joint {model.names[j]!r} has {joint.nq} coordinates")
        jkind[j], jaxis[j] = _joint_axis(joint)
        M = model.jointPlacements[j]
        jR[j], jp[j] = M.rotation, M.translation
        parent[j] = model.parents[j]
        qidx[j] = joint.idx_q
    ee = model.frames[robot.end_effector]
    return (jR, jp, jkind, jaxis, parent, qidx, np.asarray(robot.lower, float).copy(), np.asarray(robot.upper, float).copy(),
            int(ee.parentJoint), np.ascontiguousarray(ee.placement.rotation), np.ascontiguousarray(ee.placement.translation))


def _solids(gm: pin.GeometryModel) -> tuple[list, list, list, list, np.ndarray]:
    """``(kinds, sizes, v0, v1, verts)``: each solid of the coal geometry model in its order, its hull vertices
    ``verts[v0:v1]`` of all of them (V, 3), a row of zeros when none has any.

    Raises:
        EngineUnsupported: a geometry of a kind the kernels lack.
    """
    kinds, sizes, v0, v1, chunks = [], [], [], [], []
    count = 0
    for g in gm.geometryObjects:
        kind, size, verts = _solid_of(g.geometry)
        kinds.append(kind)
        sizes.append(size)
        v0.append(count)
        count += len(verts)
        v1.append(count)
        chunks.append(verts)
    verts = np.ascontiguousarray(np.vstack(chunks)) if count else np.zeros((1, 3))
    return kinds, sizes, v0, v1, verts


def _link_frames(model: pin.Model, geometry_links: tuple[str, ...]) -> tuple[list[str], list, list, list]:
    """``(link_names, ljoint, lR, lp)``: the links of the arm geometries (first seen first), each body frame's
    parent joint and placement in it."""
    link_names = sorted(set(geometry_links), key=geometry_links.index)
    ljoint, lR, lp = [], [], []
    for name in link_names:
        f = model.frames[model.getFrameId(name)]
        ljoint.append(int(f.parentJoint))
        lR.append(f.placement.rotation)
        lp.append(f.placement.translation)
    return link_names, ljoint, lR, lp


def _tipping_fields(physics, G: int, M: int) -> dict:
    """The tipping fields of :class:`EngineModel` (``PhysicsSettings.tipping``): zeros and empty footprints
    when it is off.

    Raises:
        EngineUnsupported: a footprint an object pivots on has too many corners.
    """
    scene, robot = physics.scene, physics.world.robot
    tipping = bool(physics.settings.tipping)
    load = physics._load is not None
    gbox_lo, gbox_hi = np.zeros((G, 3)), np.zeros((G, 3))
    tfp = _footprints(scene.objects, physics._tip_footprints) if tipping else _footprints([], [])
    table = physics._tip_table if tipping else None
    tip = dict(mu_support=np.zeros(M), tip_safety=np.zeros(M), heights=np.zeros(M))
    if tipping or load:   # what push heights need
        for k, g in enumerate(robot.collision_model.geometryObjects):
            geo = g.geometry
            geo.computeLocalAABB()
            gbox_lo[k], gbox_hi[k] = np.asarray(geo.aabb_local.min_), np.asarray(geo.aabb_local.max_)
        tip.update(mu_support=np.asarray(physics._mu_support, float), heights=np.asarray(physics._heights, float))
    if tipping:
        tip.update(tip_safety=np.asarray(physics._tip_safety, float))
    samples = physics._load or []
    kmax = max((len(x) for x in samples), default=1)
    ls_samples = np.zeros((M, kmax, 2))
    for i, x in enumerate(samples):
        ls_samples[i, :len(x)] = x
    return dict(
        support_load=load, load_refinements=int(physics.settings.load_refinements) if load else 0,
        ls_count=np.array([len(x) for x in samples] if load else [0] * M, dtype=np.int64), ls_samples=ls_samples,
        tipping=tipping, judge_objects=bool(tipping and physics._judge_object_pushes), tip_table=table is not None,
        table_pos=_floats(table.position if table is not None else (0.0, 0.0), (2,)),
        table_size=_floats(table.size if table is not None else (0.0, 0.0), (2,)),
        gbox_lo=gbox_lo, gbox_hi=gbox_hi, tfp=tfp, **{k: _floats(v, (M,)) for k, v in tip.items()})


def build_model(physics) -> EngineModel:
    """The :class:`EngineModel` of a :class:`~planner.physics.PushingModel`.

    Raises:
        EngineUnsupported: the world does not collide with coal, or holds a joint or geometry the kernels lack.
    """
    world = physics.world
    pairs = getattr(world, "_pairs", None)
    if pairs is None or not hasattr(pairs, "gm"):
        raise EngineUnsupported("the collision world does not use coal")
    robot = world.robot
    model: pin.Model = robot.model
    kin = _kinematics(robot)
    gm = pairs.gm
    G = len(world.link_geometry_names)
    M = len(world.object_names)
    S = len(world.static_names)
    if gm.ngeoms != G + M + S:
        raise EngineUnsupported("the coal geometry model does not have the expected layout")
    kinds, sizes, v0, v1, verts = _solids(gm)
    link_names, ljoint, lR, lp = _link_frames(model, world.link_geometry_names)
    arm = gm.geometryObjects[:G]
    gjoint = [int(g.parentJoint) for g in arm]
    gR = [g.placement.rotation for g in arm]
    gp = [g.placement.translation for g in arm]
    scene = physics.scene
    settings = physics.settings
    footprints = physics._footprints
    if footprints is None:
        raise EngineUnsupported("contact normals from the collision library (contact_normals=collision)")
    fp = _footprints(scene.objects, footprints)
    tipping = _tipping_fields(physics, G, M)
    static_R = [np.asarray(gm.geometryObjects[G + M + s].placement.rotation) for s in range(S)]
    static_t = [np.asarray(gm.geometryObjects[G + M + s].placement.translation) for s in range(S)]
    return EngineModel(
        kin=kin,
        skind=_ints(kinds), ssize=_floats(sizes, (-1, 3)), sv0=_ints(v0), sv1=_ints(v1), verts=verts, G=G, M=M, S=S,
        gjoint=_ints(gjoint), gR=_floats(gR, (G, 3, 3)), gp=_floats(gp, (G, 3)),
        gradius=_floats(world._link_radius, (G,)),
        glink=_ints([link_names.index(n) for n in world.link_geometry_names]),
        ljoint=_ints(ljoint), lR=_floats(lR, (-1, 3, 3)), lp=_floats(lp, (-1, 3)),
        self_pairs=_ints(world._self_pairs).reshape(-1, 2),
        obj_offset=_floats(world._obj_offset, (M, 3)), obj_box_centre=_floats(world._obj_box_center, (M, 3)),
        obj_half=_floats(world._obj_half, (M, 3)), obj_com=_floats(world._obj_com, (M, 2)),
        cop=_floats(physics._cop, (M, 2)), adiag=_floats([s.a_diagonal for s in physics.surfaces], (M, 3)),
        ls_c=_floats([s.c for s in physics.surfaces], (M,)), mu=_floats(physics._mu_robot, (M,)),
        fp_radius=fp[0], fp_count=fp[1], fp_verts=fp[2], fp_edges=fp[3], fp_len=fp[4], fp_out=fp[5],
        stat_R=_floats(static_R, (S, 3, 3)), stat_t=_floats(static_t, (S, 3)),
        stat_lo=_floats(world._static_lo, (S, 3)), stat_hi=_floats(world._static_hi, (S, 3)),
        table_z=float(scene.table.height), com_lo=_floats(world._table_lo, (2,)), com_hi=_floats(world._table_hi, (2,)),
        table_lo=_floats(world._table_edge_lo, (2,)), table_hi=_floats(world._table_edge_hi, (2,)),
        tol=float(world.settings.penetration_tolerance), margin=float(settings.margin),
        sin_max=float(sin_cos(settings.max_push_angle, settings.portable_math)[0]), object_contact=bool(settings.object_contact),
        resting=bool(settings.resting_overlaps), patch_mean=settings.patch_ends.value == "mean",
        corner_snap=float(settings.corner_snap), portable_math=bool(settings.portable_math),
        coal_touch=bool(settings.coal_touch), epa_repair=bool(settings.epa_repair), **tipping,
    )
