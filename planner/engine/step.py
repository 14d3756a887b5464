"""One physics step of the whole arm, compiled: :meth:`planner.physics.PushingModel.step` without Python.

:func:`physics_step` takes an arm step ``q → q_new`` and the objects' poses and writes the poses after it,
in the reference engine's order:

1. the state's own problems, which pushing cannot resolve: joint limits at ``q_new``, an object's centre
   of mass beyond the table's edge margin, objects in each other or in obstacles, and the arm in the
   table, an obstacle or itself;
2. the contacts within the contact margin: arm geometries against objects, objects against objects and
   against obstacles, each a pair's contact patch reduced to its two ends along the table plane
   (:mod:`.geometry`, :mod:`.patch`);
3. each projected into the plane with its footprint normal, a link's motion over the step at its point
   (tangential only), pairs at the same planar point merged (the deeper kept);
4. the objects' twists (:mod:`.solve`), each moved object along its SE(2) exponential about its centre
   of pressure (an untouched object keeps its pose bit for bit);
5. the moved objects checked: the edge margin, objects in each other and in obstacles, links in them.

Broad phases (a link's bounding sphere against an axis-aligned box, two links' spheres) only skip pairs
that cannot be within the margin: the pairs that reach the narrow phase, and so the answers, do not
depend on them.

The result is a status code (:data:`OK` or why the step is invalid) with the indices that name the
culprits; :mod:`planner.engine` turns it into the reference engine's one-line reason.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from .geometry import pair_distance, workspace as epa_workspace
from .kinematics import forward
from .patch import MAX_PATCH, contact_patch, patch_workspace
from .solve import solve_step

__all__ = ["Workspace", "make_workspace", "physics_step", "place_arm", "place_objects", "OK", "JOINT_LIMIT",
           "OFF_TABLE", "PENETRATION", "PRESSES", "JAMMED", "LINK_OBJECT", "OBJECT_OBJECT", "LINK_TABLE",
           "LINK_OBSTACLE", "OBJECT_OBSTACLE", "LINK_LINK", "MAX_CONTACTS"]

jit = numba.njit(cache=True, nogil=True)

OK, JOINT_LIMIT, OFF_TABLE, PENETRATION, PRESSES, JAMMED = 0, 1, 2, 3, 4, 5
"""Step statuses: valid; a joint outside its limits (``a``: the joint); an object's centre of mass off the
table (``a``: the object); a penetration beyond the tolerance (``kind``, ``a``, ``b``, ``depth``); a link
pressing an object from above (``a``: the link geometry, ``b``: the object); a jam (``a``: the solver's status)."""
LINK_OBJECT, OBJECT_OBJECT, LINK_TABLE, LINK_OBSTACLE, OBJECT_OBSTACLE, LINK_LINK = 0, 1, 2, 3, 4, 5
"""Pair kinds of a penetration (:class:`planner.collision.ContactKind`, in its order). A static's index is
its index among the statics (0: the table)."""
MAX_CONTACTS = 128
"""Room for a step's contacts (raw and planar)."""
_TOUCH = 1e-6
_THRESHOLD = 1e-12
"""coal's ``collision_distance_threshold``: a pair is in contact when ``sd - margin`` is at most this."""
_EDGE_TOLERANCE = 1e-4


class Workspace(NamedTuple):
    """Scratch arrays of one engine (allocated once; the kernels write them)."""

    oR: np.ndarray
    op: np.ndarray
    oR0: np.ndarray
    op0: np.ndarray
    Jac: np.ndarray
    sR: np.ndarray
    st: np.ndarray
    box_lo: np.ndarray
    box_hi: np.ndarray
    com: np.ndarray
    epa: tuple
    pws: tuple
    patch: np.ndarray
    raw_kind: np.ndarray
    raw_i: np.ndarray
    raw_j: np.ndarray
    raw_point: np.ndarray
    raw_normal: np.ndarray
    raw_depth: np.ndarray
    ca: np.ndarray
    cb: np.ndarray
    cpoint: np.ndarray
    cnormal: np.ndarray
    cmu: np.ndarray
    cmotion: np.ndarray
    cgap: np.ndarray
    touching: np.ndarray
    deep: np.ndarray
    twists: np.ndarray
    centres: np.ndarray
    moved: np.ndarray
    info: np.ndarray
    """(4,) float: the status's ``kind``, ``a``, ``b``, ``depth``."""


def make_workspace(m) -> Workspace:
    """A :class:`Workspace` for an :class:`~.model.EngineModel`."""
    J = m.kin[0].shape[0]
    nq = m.kin[6].shape[0]
    N = m.G + m.M + m.S
    K = MAX_CONTACTS
    ws = Workspace(
        oR=np.zeros((J, 3, 3)), op=np.zeros((J, 3)), oR0=np.zeros((J, 3, 3)), op0=np.zeros((J, 3)), Jac=np.zeros((6, nq)),
        sR=np.zeros((N, 3, 3)), st=np.zeros((N, 3)), box_lo=np.zeros((m.M, 3)), box_hi=np.zeros((m.M, 3)),
        com=np.zeros((m.M, 2)), epa=epa_workspace(), pws=patch_workspace(), patch=np.zeros((MAX_PATCH, 3)),
        raw_kind=np.zeros(K, np.int64), raw_i=np.zeros(K, np.int64), raw_j=np.zeros(K, np.int64),
        raw_point=np.zeros((K, 3)), raw_normal=np.zeros((K, 3)), raw_depth=np.zeros(K),
        ca=np.zeros(K, np.int64), cb=np.zeros(K, np.int64), cpoint=np.zeros((K, 2)), cnormal=np.zeros((K, 2)),
        cmu=np.zeros(K), cmotion=np.zeros((K, 2)), cgap=np.zeros(K), touching=np.zeros((K, 2), np.int64),
        deep=np.zeros((m.G, max(m.M, 1))), twists=np.zeros((max(m.M, 1), 3)), centres=np.zeros((max(m.M, 1), 2)),
        moved=np.zeros(max(m.M, 1), np.bool_), info=np.zeros(4))
    for s in range(m.S):   # the statics never move
        ws.sR[m.G + m.M + s] = m.stat_R[s]
        ws.st[m.G + m.M + s] = m.stat_t[s]
    return ws


# ---------------------------------------------------------------------- placing solids
@jit
def place_arm(m, ws, q, oR, op):
    """Forward kinematics at ``q`` into (oR, op), and the arm geometries' world poses into the workspace."""
    jR, jp, jkind, jaxis, parent, qidx = m.kin[0], m.kin[1], m.kin[2], m.kin[3], m.kin[4], m.kin[5]
    forward(jR, jp, jkind, jaxis, parent, qidx, q, oR, op)
    for g in range(m.G):
        j = m.gjoint[g]
        for a in range(3):
            for b in range(3):
                ws.sR[g, a, b] = oR[j, a, 0] * m.gR[g, 0, b] + oR[j, a, 1] * m.gR[g, 1, b] + oR[j, a, 2] * m.gR[g, 2, b]
            ws.st[g, a] = oR[j, a, 0] * m.gp[g, 0] + oR[j, a, 1] * m.gp[g, 1] + oR[j, a, 2] * m.gp[g, 2] + op[j, a]


@jit
def place_objects(m, ws, poses):
    """The objects' world poses, bounding boxes and centres of mass for ``poses`` (M, 3) into the workspace;
    returns the first object whose centre of mass is off the table (edge margin included), or -1."""
    off = -1
    z = m.table_z
    for i in range(m.M):
        x, y, th = poses[i, 0], poses[i, 1], poses[i, 2]
        c, s = math.cos(th), math.sin(th)
        k = m.G + i
        ws.sR[k, 0, 0], ws.sR[k, 0, 1], ws.sR[k, 0, 2] = c, -s, 0.0
        ws.sR[k, 1, 0], ws.sR[k, 1, 1], ws.sR[k, 1, 2] = s, c, 0.0
        ws.sR[k, 2, 0], ws.sR[k, 2, 1], ws.sR[k, 2, 2] = 0.0, 0.0, 1.0
        ox, oy, oz = m.obj_offset[i, 0], m.obj_offset[i, 1], m.obj_offset[i, 2]
        ws.st[k, 0], ws.st[k, 1], ws.st[k, 2] = c * ox - s * oy + x, s * ox + c * oy + y, oz + z
        bx, by, bz = m.obj_box_centre[i, 0], m.obj_box_centre[i, 1], m.obj_box_centre[i, 2]
        hx, hy, hz = m.obj_half[i, 0], m.obj_half[i, 1], m.obj_half[i, 2]
        cx, cy, cz = c * bx - s * by + x, s * bx + c * by + y, bz + z
        ex, ey = abs(c) * hx + abs(s) * hy, abs(s) * hx + abs(c) * hy
        ws.box_lo[i, 0], ws.box_lo[i, 1], ws.box_lo[i, 2] = cx - ex, cy - ey, cz - hz
        ws.box_hi[i, 0], ws.box_hi[i, 1], ws.box_hi[i, 2] = cx + ex, cy + ey, cz + hz
        mx, my = m.obj_com[i, 0], m.obj_com[i, 1]
        px, py = x + c * mx - s * my, y + s * mx + c * my
        ws.com[i, 0], ws.com[i, 1] = px, py
        if off < 0 and not (m.com_lo[0] <= px <= m.com_hi[0] and m.com_lo[1] <= py <= m.com_hi[1]):
            off = i
    return off


@jit
def _solid(m, ws, k):
    return (m.skind[k], (m.ssize[k, 0], m.ssize[k, 1], m.ssize[k, 2]),
            (ws.sR[k, 0, 0], ws.sR[k, 0, 1], ws.sR[k, 0, 2], ws.sR[k, 1, 0], ws.sR[k, 1, 1], ws.sR[k, 1, 2],
             ws.sR[k, 2, 0], ws.sR[k, 2, 1], ws.sR[k, 2, 2]),
            (ws.st[k, 0], ws.st[k, 1], ws.st[k, 2]), m.sv0[k], m.sv1[k])


@jit
def _sphere_box(cx, cy, cz, r, lo, hi):
    """Whether a sphere meets an axis-aligned box (lo, hi 3-tuples)."""
    dx = max(lo[0] - cx, 0.0, cx - hi[0])
    dy = max(lo[1] - cy, 0.0, cy - hi[1])
    dz = max(lo[2] - cz, 0.0, cz - hi[2])
    return dx * dx + dy * dy + dz * dz < r * r


@jit
def _boxes_meet(lo1, hi1, lo2, hi2, margin):
    return (lo1[0] - margin <= hi2[0] + margin and lo2[0] - margin <= hi1[0] + margin and
            lo1[1] - margin <= hi2[1] + margin and lo2[1] - margin <= hi1[1] + margin and
            lo1[2] - margin <= hi2[2] + margin and lo2[2] - margin <= hi1[2] + margin)


@jit
def _depth(m, ws, i, j):
    """The penetration (m) of solids i and j when it exceeds the tolerance, else -1 (validity, coal's margin -tol)."""
    st, sd, n, p1, p2 = pair_distance(_solid(m, ws, i), _solid(m, ws, j), m.verts, 0.0, ws.epa)
    if st == 0 and sd + m.tol <= _THRESHOLD:
        return -sd
    return -1.0


@jit
def _object_box(ws, i):
    return (ws.box_lo[i, 0], ws.box_lo[i, 1], ws.box_lo[i, 2]), (ws.box_hi[i, 0], ws.box_hi[i, 1], ws.box_hi[i, 2])


@jit
def _static_box(m, s):
    return (m.stat_lo[s, 0], m.stat_lo[s, 1], m.stat_lo[s, 2]), (m.stat_hi[s, 0], m.stat_hi[s, 1], m.stat_hi[s, 2])


@jit
def _fail(ws, code, kind, a, b, depth):
    ws.info[0], ws.info[1], ws.info[2], ws.info[3] = kind, a, b, depth
    return code


@jit
def _object_violation(m, ws, only_moved):
    """The first penetration among objects and obstacles (code and info), or OK. With ``only_moved``, only pairs
    with a moved object (``ws.moved``) are judged."""
    for i in range(m.M):
        lo_i, hi_i = _object_box(ws, i)
        for j in range(i + 1, m.M):
            if only_moved and not (ws.moved[i] or ws.moved[j]):
                continue
            lo_j, hi_j = _object_box(ws, j)
            if _boxes_meet(lo_i, hi_i, lo_j, hi_j, 0.0):
                d = _depth(m, ws, m.G + i, m.G + j)
                if d > m.tol:
                    return _fail(ws, PENETRATION, OBJECT_OBJECT, i, j, d)
    for i in range(m.M):
        if only_moved and not ws.moved[i]:
            continue
        lo_i, hi_i = _object_box(ws, i)
        for s in range(1, m.S):
            lo_s, hi_s = _static_box(m, s)
            if _boxes_meet(lo_i, hi_i, lo_s, hi_s, 0.0):
                d = _depth(m, ws, m.G + i, m.G + m.M + s)
                if d > m.tol:
                    return _fail(ws, PENETRATION, OBJECT_OBSTACLE, i, s, d)
    return OK


@jit
def _fixed_violation(m, ws):
    """The first penetration of the arm into the table, an obstacle or itself (code and info), or OK."""
    for g in range(m.G):
        cx, cy, cz, r = ws.st[g, 0], ws.st[g, 1], ws.st[g, 2], m.gradius[g]
        for s in range(m.S):
            lo_s, hi_s = _static_box(m, s)
            if _sphere_box(cx, cy, cz, r, lo_s, hi_s):
                d = _depth(m, ws, g, m.G + m.M + s)
                if d > m.tol:
                    return _fail(ws, PENETRATION, LINK_TABLE if s == 0 else LINK_OBSTACLE, g, s, d)
    for p in range(m.self_pairs.shape[0]):
        g, h = m.self_pairs[p, 0], m.self_pairs[p, 1]
        dx, dy, dz = ws.st[g, 0] - ws.st[h, 0], ws.st[g, 1] - ws.st[h, 1], ws.st[g, 2] - ws.st[h, 2]
        reach = m.gradius[g] + m.gradius[h]
        if dx * dx + dy * dy + dz * dz < reach * reach:
            d = _depth(m, ws, g, h)
            if d > m.tol:
                return _fail(ws, PENETRATION, LINK_LINK, g, h, d)
    return OK


# ---------------------------------------------------------------------- contacts
@jit
def _add_contacts(m, ws, kind, i, j, si, sj, nraw):
    """The contacts of solids si, sj if within the margin: appended to the raw contacts (their patch's ends along
    the table plane). Returns ``(nraw, depth)`` (depth -inf when the pair is farther apart)."""
    st, sd, n, p1, p2 = pair_distance(_solid(m, ws, si), _solid(m, ws, sj), m.verts, m.margin, ws.epa)
    if st != 0 or sd - m.margin > _THRESHOLD:
        return nraw, -math.inf
    np_ = contact_patch(_solid(m, ws, si), _solid(m, ws, sj), m.verts, n, p1, sd, ws.patch, ws.pws)
    P = ws.patch
    lo = 0
    hi = 0
    if np_ > 1:
        tx, ty = -n[1], n[0]
        best_lo, best_hi = math.inf, -math.inf
        for k in range(np_):
            along = tx * P[k, 0] + ty * P[k, 1]
            if along < best_lo:
                best_lo, lo = along, k
            if along > best_hi:
                best_hi, hi = along, k
        if best_hi - best_lo < 1e-6:
            hi = lo
    for c in range(1 if hi == lo else 2):
        if nraw >= MAX_CONTACTS:
            break
        k = lo if c == 0 else hi
        ws.raw_kind[nraw], ws.raw_i[nraw], ws.raw_j[nraw] = kind, i, j
        ws.raw_point[nraw, 0], ws.raw_point[nraw, 1], ws.raw_point[nraw, 2] = P[k, 0], P[k, 1], P[k, 2]
        ws.raw_normal[nraw, 0], ws.raw_normal[nraw, 1], ws.raw_normal[nraw, 2] = n
        ws.raw_depth[nraw] = -sd
        nraw += 1
    return nraw, -sd


@jit
def _link_object_contacts(m, ws, nraw):
    """Raw contacts of the arm's geometries with the objects (geometry-major, as the reference's candidates); the
    depth of each pair deeper than the tolerance into ``ws.deep`` (G, M), else 0."""
    margin = m.margin
    for g in range(m.G):
        cx, cy, cz, r = ws.st[g, 0], ws.st[g, 1], ws.st[g, 2], m.gradius[g] + margin
        for i in range(m.M):
            ws.deep[g, i] = 0.0
            lo_i, hi_i = _object_box(ws, i)
            if not _sphere_box(cx, cy, cz, r, lo_i, hi_i):
                continue
            nraw, depth = _add_contacts(m, ws, LINK_OBJECT, g, i, g, m.G + i, nraw)
            if depth > m.tol:
                ws.deep[g, i] = depth
    return nraw


@jit
def _object_contacts(m, ws, nraw):
    """Raw contacts among objects (when objects push objects) and of objects with obstacles, within the margin."""
    margin = m.margin
    if m.object_contact:
        for i in range(m.M):
            lo_i, hi_i = _object_box(ws, i)
            for j in range(i + 1, m.M):
                lo_j, hi_j = _object_box(ws, j)
                if _boxes_meet(lo_i, hi_i, lo_j, hi_j, margin):
                    nraw, _ = _add_contacts(m, ws, OBJECT_OBJECT, i, j, m.G + i, m.G + j, nraw)
    for i in range(m.M):
        lo_i, hi_i = _object_box(ws, i)
        for s in range(1, m.S):
            lo_s, hi_s = _static_box(m, s)
            if _boxes_meet(lo_i, hi_i, lo_s, hi_s, margin):
                nraw, _ = _add_contacts(m, ws, OBJECT_OBSTACLE, i, s, m.G + i, m.G + m.M + s, nraw)
    return nraw


# ---------------------------------------------------------------------- footprint normals
@jit
def _between(hx, hy, ax, ay, bx, by):
    """Whether direction h lies in the cone from a counter-clockwise to b (a convex corner's)."""
    return ax * hy - ay * hx >= 0.0 and hx * by - hy * bx >= 0.0


@jit
def _footprint_normal_local(m, i, px, py, hx, hy, depth):
    """Object i's inward unit footprint normal at its local point (px, py), hint (hx, hy) into it: (nx, ny, rank)
    with rank 2 on an edge, 1 on a circle, 0 at a corner (:meth:`planner.scene.footprint.Footprint.normal`)."""
    r = m.fp_radius[i]
    if r > 0.0:
        d = math.hypot(-px, -py)
        if d < 1e-9:
            return hx, hy, 1
        return -px / d, -py / d, 1
    n = m.fp_count[i]
    best = math.inf
    e = 0
    along = 0.0
    for k in range(n):
        vx, vy = m.fp_verts[i, k, 0], m.fp_verts[i, k, 1]
        ex, ey = m.fp_edges[i, k, 0], m.fp_edges[i, k, 1]
        length = m.fp_len[i, k]
        t = ((px - vx) * ex + (py - vy) * ey) / (length * length)
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        dx, dy = vx + t * ex - px, vy + t * ey - py
        d2 = dx * dx + dy * dy
        if d2 < best:
            best, e, along = d2, k, t * length
    length = m.fp_len[i, e]
    slack = _EDGE_TOLERANCE + max(depth, 0.0)
    if slack < along < length - slack:
        return -m.fp_out[i, e, 0], -m.fp_out[i, e, 1], 2
    corner = e if along <= length / 2 else (e + 1) % n
    prev = corner - 1 if corner > 0 else n - 1
    bx, by = m.fp_out[i, prev, 0], m.fp_out[i, prev, 1]
    ax, ay = m.fp_out[i, corner, 0], m.fp_out[i, corner, 1]
    ox, oy = -hx, -hy   # the hint, outward
    norm = math.hypot(ox, oy)
    if norm > 1e-9 and _between(ox, oy, bx, by, ax, ay):
        return -ox / norm, -oy / norm, 0
    if ox * bx + oy * by >= ox * ax + oy * ay:
        return -bx, -by, 0
    return -ax, -ay, 0


@jit
def _local_normal(m, i, px, py, nx, ny, depth, poses):
    """Object i's inward footprint normal at world point (px, py), in world axes, and its rank."""
    x, y, th = poses[i, 0], poses[i, 1], poses[i, 2]
    c, s = math.cos(th), math.sin(th)
    dx, dy = px - x, py - y
    lx, ly, rank = _footprint_normal_local(m, i, c * dx + s * dy, -s * dx + c * dy, c * nx + s * ny, -s * nx + c * ny,
                                           depth)
    return c * lx - s * ly, s * lx + c * ly, rank


@jit
def _footprint_normal(m, a, b, px, py, nx, ny, depth, poses):
    """The planar normal from ``a`` (-1: a link or an obstacle) into object ``b`` at world (px, py), from the footprints."""
    bx, by, rb = _local_normal(m, b, px, py, nx, ny, depth, poses)
    if a < 0:
        return bx, by
    ax, ay, ra = _local_normal(m, a, px, py, -nx, -ny, depth, poses)
    if ra > rb:
        return -ax, -ay
    return bx, by


# ---------------------------------------------------------------------- planar contacts
@jit
def _link_motion(m, ws, link, px, py, pz):
    """How far the point of ``link`` now at world (px, py, pz) moved over the step (its position at q_new minus at q)."""
    j = m.ljoint[link]
    # frame placements at q (0) and q_new: R_f = oR[j] lR, t_f = oR[j] lp + op[j]; the point was at
    # R0 R1ᵀ (p - t1) + t0
    R0 = np.empty((3, 3))
    R1 = np.empty((3, 3))
    t0 = np.empty(3)
    t1 = np.empty(3)
    for a in range(3):
        for b in range(3):
            R0[a, b] = ws.oR0[j, a, 0] * m.lR[link, 0, b] + ws.oR0[j, a, 1] * m.lR[link, 1, b] + ws.oR0[j, a, 2] * m.lR[link, 2, b]
            R1[a, b] = ws.oR[j, a, 0] * m.lR[link, 0, b] + ws.oR[j, a, 1] * m.lR[link, 1, b] + ws.oR[j, a, 2] * m.lR[link, 2, b]
        t0[a] = ws.oR0[j, a, 0] * m.lp[link, 0] + ws.oR0[j, a, 1] * m.lp[link, 1] + ws.oR0[j, a, 2] * m.lp[link, 2] + ws.op0[j, a]
        t1[a] = ws.oR[j, a, 0] * m.lp[link, 0] + ws.oR[j, a, 1] * m.lp[link, 1] + ws.oR[j, a, 2] * m.lp[link, 2] + ws.op[j, a]
    dx, dy, dz = px - t1[0], py - t1[1], pz - t1[2]
    lx = R1[0, 0] * dx + R1[1, 0] * dy + R1[2, 0] * dz
    ly = R1[0, 1] * dx + R1[1, 1] * dy + R1[2, 1] * dz
    lz = R1[0, 2] * dx + R1[1, 2] * dy + R1[2, 2] * dz
    ox = R0[0, 0] * lx + R0[0, 1] * ly + R0[0, 2] * lz + t0[0]
    oy = R0[1, 0] * lx + R0[1, 1] * ly + R0[1, 2] * lz + t0[1]
    oz = R0[2, 0] * lx + R0[2, 1] * ly + R0[2, 2] * lz + t0[2]
    return px - ox, py - oy, pz - oz


@jit
def _planar_contacts(m, ws, nraw, poses):
    """The raw contacts projected into the table plane (``ws.c*``) and the touching (link, object) pairs.

    Returns ``(code, K, T)``: a status (OK, or PRESSES when a link presses an object from above), the planar
    contacts' and the touching pairs' counts.
    """
    K = 0
    T = 0
    for r in range(nraw):
        px, py, pz = ws.raw_point[r, 0], ws.raw_point[r, 1], ws.raw_point[r, 2]
        nx, ny, nz = ws.raw_normal[r, 0], ws.raw_normal[r, 1], ws.raw_normal[r, 2]
        gap = -ws.raw_depth[r]
        kind = ws.raw_kind[r]
        tangential = False
        mx = 0.0
        my = 0.0
        if kind == LINK_OBJECT:
            g, b = ws.raw_i[r], ws.raw_j[r]
            link = m.glink[g]
            mx, my, mz = _link_motion(m, ws, link, px, py, pz)
            a = -1
            mu = m.mu[b]
            pushing_in = gap <= _TOUCH
            if abs(nz) > m.sin_max:
                if pushing_in and mx * nx + my * ny + mz * nz > 0.0:
                    return _fail(ws, PRESSES, 0, g, b, 0.0), 0, T
                continue
            if pushing_in:
                seen = False
                for t in range(T):
                    if ws.touching[t, 0] == link and ws.touching[t, 1] == b:
                        seen = True
                if not seen and T < ws.touching.shape[0]:
                    ws.touching[T, 0], ws.touching[T, 1] = link, b
                    T += 1
            tangential = True
        elif kind == OBJECT_OBJECT:
            a, b = ws.raw_i[r], ws.raw_j[r]
            mu = (m.mu[a] + m.mu[b]) / 2
        else:   # an object against an obstacle: the obstacle is a pusher that does not move
            a, b = -1, ws.raw_i[r]
            nx, ny = -nx, -ny
            mu = m.mu[b]
        norm = math.hypot(nx, ny)
        if norm < 1e-9:
            continue
        nx, ny = nx / norm, ny / norm
        nx, ny = _footprint_normal(m, a, b, px, py, nx, ny, -gap, poses)
        if m.resting and not tangential and gap < 0.0:
            gap = 0.0
        if tangential:
            along = -ny * mx + nx * my   # keep only the tangential part of the motion
            mx, my = -ny * along, nx * along
        key2, key3, key4, key5 = int(px * 1000.0), int(py * 1000.0), int(nx * 100.0), int(ny * 100.0)
        found = -1
        for k in range(K):
            if (ws.ca[k] == a and ws.cb[k] == b and int(ws.cpoint[k, 0] * 1000.0) == key2
                    and int(ws.cpoint[k, 1] * 1000.0) == key3 and int(ws.cnormal[k, 0] * 100.0) == key4
                    and int(ws.cnormal[k, 1] * 100.0) == key5):
                found = k
                break
        if found >= 0:
            if gap >= ws.cgap[found]:
                continue
            k = found
        else:
            if K >= MAX_CONTACTS:
                continue
            k = K
            K += 1
        ws.ca[k], ws.cb[k] = a, b
        ws.cpoint[k, 0], ws.cpoint[k, 1] = px, py
        ws.cnormal[k, 0], ws.cnormal[k, 1] = nx, ny
        ws.cmu[k] = mu
        ws.cmotion[k, 0], ws.cmotion[k, 1] = mx, my
        ws.cgap[k] = gap
    return OK, K, T


# ---------------------------------------------------------------------- the step
@jit
def _se2(vx, vy, omega):
    """Displacement of a point moving for unit time with a constant body twist (v in world axes at t = 0)."""
    if abs(omega) < 1e-9:
        k = 1.0 - omega * omega / 6.0
        return vx * k - vy * (omega / 2.0), vy * k + vx * (omega / 2.0)
    s, c = math.sin(omega), math.cos(omega)
    return (s * vx - (1.0 - c) * vy) / omega, ((1.0 - c) * vx + s * vy) / omega


@jit
def physics_step(m, ws, q, q_new, poses, new):
    """One physics step (see the module docstring): the poses after it into ``new`` (M, 3).

    Returns ``(status, T)``: :data:`OK` or why the step is invalid (details in ``ws.info``), and the number
    of touching (link, object) pairs in ``ws.touching``. ``ws.moved`` flags the objects that moved. When the
    step is invalid, ``new`` holds the poses it computed before its final check refused them (``poses``
    when it refused before anything moved).
    """
    M = m.M
    for i in range(M):
        new[i, 0], new[i, 1], new[i, 2] = poses[i, 0], poses[i, 1], poses[i, 2]
        ws.moved[i] = False
    lower, upper = m.kin[6], m.kin[7]
    for k in range(q_new.shape[0]):
        if not (lower[k] - 1e-9 <= q_new[k] <= upper[k] + 1e-9):
            return _fail(ws, JOINT_LIMIT, 0, k, 0, q_new[k]), 0
    off = place_objects(m, ws, poses)
    if off >= 0:
        return _fail(ws, OFF_TABLE, 0, off, 0, 0.0), 0
    code = _object_violation(m, ws, False)
    if code != OK:
        return code, 0
    place_arm(m, ws, q_new, ws.oR, ws.op)
    code = _fixed_violation(m, ws)
    if code != OK:
        return code, 0
    nraw = _link_object_contacts(m, ws, 0)
    nlinks = nraw
    nraw = _object_contacts(m, ws, nraw)
    if nraw == 0:
        return OK, 0
    if nlinks > 0:
        forward(m.kin[0], m.kin[1], m.kin[2], m.kin[3], m.kin[4], m.kin[5], q, ws.oR0, ws.op0)
    code, K, T = _planar_contacts(m, ws, nraw, poses)
    if code != OK:
        return code, T
    any_moved = False
    overlap = False
    for k in range(K):
        if ws.cgap[k] < 0.0:
            overlap = True
    if overlap:   # something overlaps: something must move
        for i in range(M):
            x, y, th = poses[i, 0], poses[i, 1], poses[i, 2]
            c, s = math.cos(th), math.sin(th)
            ws.centres[i, 0] = x + c * m.cop[i, 0] - s * m.cop[i, 1]
            ws.centres[i, 1] = y + s * m.cop[i, 0] + c * m.cop[i, 1]
        status = solve_step(ws.centres[:M], m.adiag, m.ls_c, ws.ca, ws.cb, ws.cpoint, ws.cnormal, ws.cmu, ws.cmotion,
                            ws.cgap, K, ws.twists[:M])
        if status != 0:
            return _fail(ws, JAMMED, 0, status, 0, 0.0), T
        for i in range(M):
            vx, vy, om = ws.twists[i, 0], ws.twists[i, 1], ws.twists[i, 2]
            if vx == 0.0 and vy == 0.0 and om == 0.0:
                continue
            ws.moved[i] = True
            any_moved = True
            dx, dy = _se2(vx, vy, om)
            cx, cy = ws.centres[i, 0] + dx, ws.centres[i, 1] + dy
            theta = poses[i, 2] + om
            c, s = math.cos(theta), math.sin(theta)
            new[i, 0] = cx - (c * m.cop[i, 0] - s * m.cop[i, 1])
            new[i, 1] = cy - (s * m.cop[i, 0] + c * m.cop[i, 1])
            new[i, 2] = theta
    # links left inside objects that did not move are not resolved by this step
    for g in range(m.G):
        for i in range(M):
            if ws.deep[g, i] > 0.0 and not ws.moved[i]:
                return _fail(ws, PENETRATION, LINK_OBJECT, g, i, ws.deep[g, i]), T
    if not any_moved:
        return OK, T
    return _moved_violation(m, ws, new), T


@jit
def _moved_violation(m, ws, new):
    """What is wrong with the moved objects at their new poses ``new``: off the table, in each other or in
    obstacles, links in them; OK when nothing is."""
    off = place_objects(m, ws, new)
    if off >= 0:
        return _fail(ws, OFF_TABLE, 0, off, 0, 0.0)
    code = _object_violation(m, ws, True)
    if code != OK:
        return code
    for g in range(m.G):
        cx, cy, cz, r = ws.st[g, 0], ws.st[g, 1], ws.st[g, 2], m.gradius[g]
        for i in range(m.M):
            if not ws.moved[i]:
                continue
            lo_i, hi_i = _object_box(ws, i)
            if _sphere_box(cx, cy, cz, r, lo_i, hi_i):
                d = _depth(m, ws, g, m.G + i)
                if d > m.tol:
                    return _fail(ws, PENETRATION, LINK_OBJECT, g, i, d)
    return OK
