"""Signed distance between two convex solids, compiled: the narrow phase of the compiled engine.

The solids are those of the scene's Pinocchio/coal collision model (:mod:`planner.collision.coal_pairs`),
evaluated here without a call back into Python. A solid is the tuple ``(kind, size, R, t, v0, v1)``:

======== ========================================= =====================================
kind     ``size`` (3 floats)                       core (what the support function spans)
======== ========================================= =====================================
SPHERE   radius, -, -                              its centre (a swept radius)
CAPSULE  radius, half length, -                    its axis segment along local z (swept)
CYLINDER radius, half length along local z, -      the cylinder
BOX      half sides x, y, z                        the box
CONVEX   -, -, -                                   the hull of ``verts[v0:v1]`` (local frame)
======== ========================================= =====================================

``R`` (9 floats, row-major) and ``t`` (3 floats) place it: world = R @ local + t. ``verts`` (V, 3) holds
every convex solid's vertices.

:func:`pair_distance` returns coal's answer for a pair: the signed distance ``sd`` (m; negative
overlapping), the unit normal ``n`` from the first solid into the second, and the witness points
``p1`` on the first and ``p2 = p1 + sd n`` on the second. Pairs coal solves in closed form (sphere
against sphere, box, cylinder and capsule) use the same closed forms, including their conventions
where the minimal translation is not what they return (a sphere centre inside a cylinder's slab is
pushed out radially). Every other pair runs GJK (Gilbert, Johnson & Keerthi 1988; the closest point
of a simplex by Voronoi regions, Ericson, *Real-Time Collision Detection*, 2005, Sec. 5.1) on the
cores, and EPA (van den Bergen 2001) when the cores overlap. Both run to a tolerance tighter than
coal's (GJK: 1e-14 of the squared distance, coal 1e-9; EPA: 1e-9 m, coal 1e-6 m): on curved solids
coal's answers are the less exact of the two (``tests/test_engine_geometry.py`` measures both against
an independent minimisation).

Vectors, rotations, solids and GJK's simplex are tuples inside the kernels: small arrays handed to
the inlined helpers cost tens of nanoseconds each in reference counting (measured: a box's support
point 42 ns with its sizes in an array, 5 ns in a tuple).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["SPHERE", "CAPSULE", "CYLINDER", "BOX", "CONVEX", "pair_distance", "support", "swept_radius", "solid", "workspace"]

SPHERE, CAPSULE, CYLINDER, BOX, CONVEX = 0, 1, 2, 3, 4
"""Solid kinds (``kind`` codes of the kernels)."""

GJK_RELATIVE = 1e-14
"""GJK stops when ``|v|² - v·w <= GJK_RELATIVE |v|²`` (v the closest point of the simplex, w the new support
point), or when ``|v|² - v·w <= GJK_ABSOLUTE |v|``: the distance is then known to ``GJK_ABSOLUTE`` (m)."""
GJK_ABSOLUTE = 1e-13
GJK_MAX_ITERATIONS = 128
EPA_TOLERANCE = 1e-9
"""EPA stops when the support point in the closest face's normal is within this (m) of the face."""
EPA_MAX_ITERATIONS = 96
_EPA_MAX_VERTICES = EPA_MAX_ITERATIONS + 4
_EPA_MAX_FACES = 2 * _EPA_MAX_VERTICES + 64
_TOUCH2 = 1e-30
"""A squared core distance below this (m²) is contact: the cores are taken to overlap."""
INF = math.inf

jit = numba.njit(cache=True, nogil=True)
inline = numba.njit(cache=True, nogil=True, inline="always")
"""One-line helpers (vector arithmetic): inlined by numba where they are called. Each separately compiled
function costs about 0.4 s of compile time on this project's 2-core machines, a real call about 20 ns."""
always_inline = numba.njit(cache=True, nogil=True)
"""Inlined by numba itself: the support function, whose loop over a hull's vertices would otherwise keep
LLVM from inlining it (55 ns a call against 9 ns inlined; numba's own inlining costs compile time)."""

_Z3 = (0.0, 0.0, 0.0)
_ZP = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))   # a simplex point: (w, a, b)


# ---------------------------------------------------------------------- tuple vectors
@inline
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@inline
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@inline
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@inline
def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@inline
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@inline
def rotate(R, v):
    """R @ v for a row-major 9-tuple R."""
    return (R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
            R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
            R[6] * v[0] + R[7] * v[1] + R[8] * v[2])


@inline
def rotate_t(R, v):
    """Rᵀ @ v for a row-major 9-tuple R."""
    return (R[0] * v[0] + R[3] * v[1] + R[6] * v[2],
            R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
            R[2] * v[0] + R[5] * v[1] + R[8] * v[2])


@inline
def column(R, k):
    return (R[k], R[3 + k], R[6 + k])


@jit
def mat9(M):
    """A (3, 3) array as a row-major 9-tuple."""
    return (M[0, 0], M[0, 1], M[0, 2], M[1, 0], M[1, 1], M[1, 2], M[2, 0], M[2, 1], M[2, 2])


@jit
def vec3(v):
    """A (3,) array as a 3-tuple."""
    return (v[0], v[1], v[2])


@jit
def solid(kinds, sizes, v_start, v_end, i, R, t):
    """Solid ``i`` of the solid table (``kinds`` (N,), ``sizes`` (N, 3), vertex ranges) placed at (R (3, 3), t (3,))."""
    return (kinds[i], (sizes[i, 0], sizes[i, 1], sizes[i, 2]), mat9(R), vec3(t), v_start[i], v_end[i])


# ---------------------------------------------------------------------- support functions
@jit
def swept_radius(s):
    """The radius swept around a solid's core: a sphere's or capsule's radius, else 0."""
    if s[0] == SPHERE or s[0] == CAPSULE:
        return s[1][0]
    return 0.0


@jit
def _primitive_support(kind, size, d):
    """A primitive core's support point in the local direction ``d`` (a point of the core farthest along it)."""
    s0, s1, s2 = size
    if kind == SPHERE:
        return (0.0, 0.0, 0.0)
    if kind == CAPSULE:
        return (0.0, 0.0, s1 if d[2] > 0.0 else -s1)
    if kind == CYLINDER:
        r = math.sqrt(d[0] * d[0] + d[1] * d[1])
        z = s1 if d[2] > 0.0 else -s1
        if r > 0.0:
            return (s0 * d[0] / r, s0 * d[1] / r, z)
        return (0.0, 0.0, z)
    return (s0 if d[0] > 0.0 else -s0, s1 if d[1] > 0.0 else -s1, s2 if d[2] > 0.0 else -s2)


@always_inline
def support(s, verts, d):
    """The core's support point (world) in the world direction ``d``: a point of the core farthest along it."""
    R = s[2]
    dl = rotate_t(R, d)
    if s[0] == CONVEX:
        best = -INF
        k = s[4]
        for i in range(s[4], s[5]):
            v = verts[i, 0] * dl[0] + verts[i, 1] * dl[1] + verts[i, 2] * dl[2]
            if v > best:
                best = v
                k = i
        p = (verts[k, 0], verts[k, 1], verts[k, 2])
    else:
        p = _primitive_support(s[0], s[1], dl)
    return add(rotate(R, p), s[3])


@always_inline
def _support_pair(s1, s2, verts, d):
    """The Minkowski difference's support in direction d as a simplex point (w = a - b, a, b)."""
    a = support(s1, verts, d)
    b = support(s2, verts, (-d[0], -d[1], -d[2]))
    return (sub(a, b), a, b)


# ---------------------------------------------------------------------- closed forms (as coal's)
@jit
def _sphere_sphere(r1, c1, r2, c2):
    d = sub(c2, c1)
    dist = math.sqrt(dot(d, d))
    n = (1.0, 0.0, 0.0)
    if dist > 2.220446049250313e-16:
        n = scale(d, 1.0 / dist)
    return dist - r1 - r2, n, add(c1, scale(n, r1)), sub(c2, scale(n, r2))


@jit
def _box_sphere(half, Rb, tb, r, c):
    """(sd, normal box → sphere, witness on the box, witness on the sphere)."""
    o = rotate_t(Rb, sub(c, tb))
    pb = tb
    outside = False
    axis = -1
    min_d = INF
    for i in range(3):
        col = column(Rb, i)
        if o[i] < -half[i]:
            pb = sub(pb, scale(col, half[i]))
            outside = True
        elif o[i] > half[i]:
            pb = add(pb, scale(col, half[i]))
            outside = True
        else:
            pb = add(pb, scale(col, o[i]))
            if not outside:
                face = half[i] - abs(o[i])
                if face < min_d:
                    axis = i
                    min_d = face
    normal = sub(pb, c)
    pdist = math.sqrt(dot(normal, normal))
    if outside:
        dist = pdist - r
        normal = scale(normal, -1.0 / pdist)
    else:
        col = column(Rb, axis)
        normal = col if o[axis] >= 0.0 else scale(col, -1.0)
        dist = -min_d - r
    ps = sub(c, scale(normal, r))
    if not outside or dist <= 0.0:
        pb = sub(ps, scale(normal, dist))
    return dist, normal, pb, ps


@jit
def _sphere_cylinder(r1, S, r2, lz2, Rc, tc):
    """(sd, normal sphere → cylinder, witness on the sphere, witness on the cylinder)."""
    eps = 1.4901161193847656e-08   # sqrt(machine epsilon)
    u = column(Rc, 2)
    A = sub(tc, scale(u, lz2))
    B = add(tc, scale(u, lz2))
    s = dot(u, sub(S, A))
    P = add(A, scale(u, s))
    PS = sub(S, P)
    dPS = math.sqrt(dot(PS, PS))
    v = (0.0, 0.0, 0.0)
    if dPS > eps:
        v = scale(PS, 1.0 / dPS)
    if s <= 0.0 or s > 2.0 * lz2:
        E = A if s <= 0.0 else B
        toward = u if s <= 0.0 else scale(u, -1.0)
        if dPS <= r2:   # the closest point is on the end disc
            dist = (-s if s <= 0.0 else s - 2.0 * lz2) - r1
            return dist, toward, add(S, scale(toward, r1)), add(E, scale(v, dPS))
        p2 = add(E, scale(v, r2))   # on the end circle
        Sp2 = sub(p2, S)
        dSp2 = math.sqrt(dot(Sp2, Sp2))
        if dSp2 > eps:
            normal = scale(Sp2, 1.0 / dSp2)
            return dSp2 - r1, normal, add(S, scale(normal, r1)), p2
        normal = sub(p2, scale(add(A, B), 0.5))
        normal = scale(normal, 1.0 / math.sqrt(dot(normal, normal)))
        return -r1, normal, add(S, scale(normal, r1)), p2
    normal = scale(v, -1.0)
    return dPS - r1 - r2, normal, sub(S, scale(v, r1)), add(P, scale(v, r2))


@jit
def _sphere_capsule(r1, S, r2, hl, Rc, tc):
    """(sd, normal sphere → capsule, witness on the sphere, witness on the capsule)."""
    u = column(Rc, 2)
    p_top = add(tc, scale(u, hl))
    p_bottom = sub(tc, scale(u, hl))
    v = sub(p_bottom, p_top)
    c1 = dot(sub(S, p_top), v)
    c2 = dot(v, v)
    if c1 <= 0.0:
        q = p_top
    elif c2 <= c1:
        q = p_bottom
    else:
        q = add(p_top, scale(v, c1 / c2))
    normal = sub(q, S)
    norm = math.sqrt(dot(normal, normal))
    if norm > 2.220446049250313e-16:
        normal = scale(normal, 1.0 / norm)
    else:
        normal = (1.0, 0.0, 0.0)
    return norm - r1 - r2, normal, add(S, scale(normal, r1)), sub(q, scale(normal, r2))


# ---------------------------------------------------------------------- GJK
@jit
def _closest_on_triangle(a, b, c):
    """Barycentric weights (l_a, l_b, l_c) of the point of triangle abc closest to the origin (Ericson 5.1.5)."""
    ab = sub(b, a)
    ac = sub(c, a)
    d1 = -dot(ab, a)
    d2 = -dot(ac, a)
    if d1 <= 0.0 and d2 <= 0.0:
        return 1.0, 0.0, 0.0
    d3 = -dot(ab, b)
    d4 = -dot(ac, b)
    if d3 >= 0.0 and d4 <= d3:
        return 0.0, 1.0, 0.0
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return 1.0 - v, v, 0.0
    d5 = -dot(ab, c)
    d6 = -dot(ac, c)
    if d6 >= 0.0 and d5 <= d6:
        return 0.0, 0.0, 1.0
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return 1.0 - w, 0.0, w
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 0.0, 1.0 - w, w
    denom = va + vb + vc
    if denom <= 0.0:   # degenerate (a needle): the best vertex
        la = dot(a, a)
        lb = dot(b, b)
        lc = dot(c, c)
        if la <= lb and la <= lc:
            return 1.0, 0.0, 0.0
        return (0.0, 1.0, 0.0) if lb <= lc else (0.0, 0.0, 1.0)
    v = vb / denom
    w = vc / denom
    return 1.0 - v - w, v, w


@jit
def _outside(a, b, c, d):
    """Whether the origin lies on the other side of plane abc than d (a degenerate plane counts as outside)."""
    n = cross(sub(b, a), sub(c, a))
    sp = -dot(a, n)
    sd = dot(sub(d, a), n)
    if sd * sd < 1e-40:
        return True
    return sp * sd < 0.0


@jit
def _with(P, n, p):
    """The simplex with point p in slot n."""
    if n == 0:
        return (p, P[1], P[2], P[3])
    if n == 1:
        return (P[0], p, P[2], P[3])
    if n == 2:
        return (P[0], P[1], p, P[3])
    return (P[0], P[1], P[2], p)


@jit
def _with_weight(L, k, x):
    if k == 0:
        return (x, L[1], L[2], L[3])
    if k == 1:
        return (L[0], x, L[2], L[3])
    if k == 2:
        return (L[0], L[1], x, L[3])
    return (L[0], L[1], L[2], x)


@jit
def _kept(P, lam):
    """The simplex points with a positive weight, packed first: ``(points, weights, size)``."""
    Q = (_ZP, _ZP, _ZP, _ZP)
    L = (0.0, 0.0, 0.0, 0.0)
    k = 0
    for i in range(4):
        if lam[i] > 0.0:
            Q = _with(Q, k, P[i])
            L = _with_weight(L, k, lam[i])
            k += 1
    return Q, L, k


@jit
def _simplex_closest(P, n):
    """The simplex's point closest to the origin. ``P`` holds ``n`` points ``(w, a, b)``.

    Returns ``(points, weights, size, inside)``: the points that carry the closest point with their
    weights; ``inside`` when a tetrahedron holds the origin.
    """
    a = P[0][0]
    if n == 1:
        return P, (1.0, 0.0, 0.0, 0.0), 1, False
    b = P[1][0]
    if n == 2:
        ab = sub(b, a)
        den = dot(ab, ab)
        t = -dot(a, ab) / den if den > 0.0 else 0.0
        if t <= 0.0:
            lam = (1.0, 0.0, 0.0, 0.0)
        elif t >= 1.0:
            lam = (0.0, 1.0, 0.0, 0.0)
        else:
            lam = (1.0 - t, t, 0.0, 0.0)
        Q, L, k = _kept(P, lam)
        return Q, L, k, False
    c = P[2][0]
    if n == 3:
        la, lb, lc = _closest_on_triangle(a, b, c)
        Q, L, k = _kept(P, (la, lb, lc, 0.0))
        return Q, L, k, False
    d = P[3][0]
    best = INF
    lam = (0.0, 0.0, 0.0, 0.0)
    found = False
    # faces (a b c | d), (a c d | b), (a d b | c), (b d c | a)
    if _outside(a, b, c, d):
        x, y, z = _closest_on_triangle(a, b, c)
        p = add(add(scale(a, x), scale(b, y)), scale(c, z))
        dd = dot(p, p)
        if dd < best:
            best, lam, found = dd, (x, y, z, 0.0), True
    if _outside(a, c, d, b):
        x, y, z = _closest_on_triangle(a, c, d)
        p = add(add(scale(a, x), scale(c, y)), scale(d, z))
        dd = dot(p, p)
        if dd < best:
            best, lam, found = dd, (x, 0.0, y, z), True
    if _outside(a, d, b, c):
        x, y, z = _closest_on_triangle(a, d, b)
        p = add(add(scale(a, x), scale(d, y)), scale(b, z))
        dd = dot(p, p)
        if dd < best:
            best, lam, found = dd, (x, z, 0.0, y), True
    if _outside(b, d, c, a):
        x, y, z = _closest_on_triangle(b, d, c)
        p = add(add(scale(b, x), scale(d, y)), scale(c, z))
        dd = dot(p, p)
        if dd < best:
            best, lam, found = dd, (0.0, x, z, y), True
    if not found:
        return P, (0.25, 0.25, 0.25, 0.25), 4, True
    Q, L, k = _kept(P, lam)
    return Q, L, k, False


@jit
def _combine(P, lam, n, part):
    """Σ lam_i P_i[part] over the simplex's n points (part 0: w, 1: a, 2: b)."""
    out = (0.0, 0.0, 0.0)
    for i in range(4):
        if i < n:
            out = add(out, scale(P[i][part], lam[i]))
    return out


@jit
def gjk(s1, s2, verts, upper):
    """GJK on the cores of two solids.

    Returns ``(status, simplex, weights, size)``: status 0 when the cores are apart (the simplex's
    points ``(w, a, b)`` with the weights give the closest points), 1 when they overlap or touch (the
    simplex holds the origin: EPA's start), 2 when they are proved farther apart than ``upper`` (m).
    """
    d = sub(s2[3], s1[3])
    if dot(d, d) < 1e-24:
        d = (1.0, 0.0, 0.0)
    P = (_support_pair(s1, s2, verts, (-d[0], -d[1], -d[2])), _ZP, _ZP, _ZP)
    lam = (1.0, 0.0, 0.0, 0.0)
    n = 1
    v = P[0][0]
    upper2 = upper * upper
    for _ in range(GJK_MAX_ITERATIONS):
        vv = dot(v, v)
        if vv < _TOUCH2:
            return 1, P, lam, n
        p = _support_pair(s1, s2, verts, (-v[0], -v[1], -v[2]))
        w = p[0]
        vw = dot(v, w)
        if vw > 0.0 and vw * vw > upper2 * vv:
            return 2, P, lam, n
        if vv - vw <= GJK_RELATIVE * vv or vv - vw <= GJK_ABSOLUTE * math.sqrt(vv):
            return 0, P, lam, n
        for i in range(4):
            if i < n and P[i][0][0] == w[0] and P[i][0][1] == w[1] and P[i][0][2] == w[2]:
                return 0, P, lam, n
        Q, L, m, inside = _simplex_closest(_with(P, n, p), n + 1)
        if inside:
            return 1, Q, L, 4
        nv = _combine(Q, L, m, 0)
        if dot(nv, nv) >= vv:   # no progress: the last simplex is as close as round-off allows
            return 0, P, lam, n
        P, lam, n, v = Q, L, m, nv
    return 0, P, lam, n


# ---------------------------------------------------------------------- EPA
@jit
def _weights(p, a, b, c):
    """Barycentric weights of p (in the plane of abc) in the triangle abc; negative outside it."""
    v0 = sub(b, a)
    v1 = sub(c, a)
    v2 = sub(p, a)
    d00 = dot(v0, v0)
    d01 = dot(v0, v1)
    d11 = dot(v1, v1)
    d20 = dot(v2, v0)
    d21 = dot(v2, v1)
    den = d00 * d11 - d01 * d01
    if den <= 0.0:
        return -1.0, -1.0, -1.0
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    return 1.0 - v - w, v, w


@jit
def _complete(s1, s2, verts, P, n):
    """Grow a simplex holding the origin to a tetrahedron (EPA's start); returns it and its size (< 4: flat)."""
    if n == 1:
        for axis in range(6):
            sign = 1.0 if axis % 2 == 0 else -1.0
            k = axis // 2
            d = (sign if k == 0 else 0.0, sign if k == 1 else 0.0, sign if k == 2 else 0.0)
            p = _support_pair(s1, s2, verts, d)
            e = sub(p[0], P[0][0])
            if dot(e, e) > 1e-24:
                P = _with(P, 1, p)
                n = 2
                break
        if n == 1:
            return P, 1
    if n == 2:
        u = sub(P[1][0], P[0][0])
        u = scale(u, 1.0 / math.sqrt(dot(u, u)))
        q = (-u[1], u[0], 0.0) if abs(u[0]) > 1e-6 or abs(u[1]) > 1e-6 else (0.0, -u[2], u[1])
        q = scale(q, 1.0 / math.sqrt(dot(q, q)))
        r = cross(u, q)
        for step in range(6):
            ang = step * math.pi / 3.0
            p = _support_pair(s1, s2, verts, add(scale(q, math.cos(ang)), scale(r, math.sin(ang))))
            off = cross(sub(p[0], P[0][0]), u)
            if dot(off, off) > 1e-24:
                P = _with(P, 2, p)
                n = 3
                break
        if n == 2:
            return P, 2
    if n == 3:
        a = P[0][0]
        nrm = cross(sub(P[1][0], a), sub(P[2][0], a))
        for k in range(2):
            p = _support_pair(s1, s2, verts, scale(nrm, 1.0 if k == 0 else -1.0))
            h = dot(sub(p[0], a), nrm)
            if h * h > 1e-30 * dot(nrm, nrm):
                return _with(P, 3, p), 4
        return P, 3
    return P, 4


def workspace() -> tuple:
    """Scratch arrays for :func:`epa` (and :func:`pair_distance`): allocate once, reuse for every query."""
    return (np.empty((_EPA_MAX_VERTICES, 9)), np.empty((_EPA_MAX_FACES, 3), np.int64), np.empty((_EPA_MAX_FACES, 3)),
            np.empty(_EPA_MAX_FACES), np.zeros(_EPA_MAX_FACES, np.bool_), np.empty((3 * _EPA_MAX_FACES, 2), np.int64))


@jit
def epa(s1, s2, verts, P0, n0, ws):
    """EPA on the cores of two solids whose simplex ``P0`` (``n0`` points) holds the origin.

    ``ws`` is a :func:`workspace`. Returns ``(depth, normal, p1, p2)``: the cores' penetration depth (m,
    >= 0), the unit normal from the first into the second (the outward normal of their Minkowski
    difference where it is nearest the origin), and the witness points on each core.
    """
    P, n = _complete(s1, s2, verts, P0, n0)
    if n < 4:   # the Minkowski difference is flat here (a touching contact of zero depth)
        return 0.0, (1.0, 0.0, 0.0), P[0][1], P[0][1]
    V, FI, FN, FD, alive, edges = ws   # V rows: w, a, b
    for i in range(4):
        for j in range(3):
            V[i, j], V[i, 3 + j], V[i, 6 + j] = P[i][0][j], P[i][1][j], P[i][2][j]
    inner = scale(add(add(P[0][0], P[1][0]), add(P[2][0], P[3][0])), 0.25)
    start = ((0, 1, 2), (0, 3, 1), (0, 2, 3), (1, 3, 2))
    for f in range(4):
        i, j, k = start[f]
        a = (V[i, 0], V[i, 1], V[i, 2])
        nn = cross(sub((V[j, 0], V[j, 1], V[j, 2]), a), sub((V[k, 0], V[k, 1], V[k, 2]), a))
        if dot(nn, sub(a, inner)) < 0.0:
            j, k = k, j
            nn = scale(nn, -1.0)
        norm = math.sqrt(dot(nn, nn))
        FI[f, 0], FI[f, 1], FI[f, 2] = i, j, k
        nn = scale(nn, 1.0 / norm) if norm > 0.0 else (0.0, 0.0, 0.0)
        FN[f, 0], FN[f, 1], FN[f, 2] = nn
        FD[f] = dot(nn, a) if norm > 0.0 else INF
        alive[f] = True
    nf = 4
    nv = 4
    best = 0
    for _ in range(EPA_MAX_ITERATIONS):
        best = -1
        dmin = INF
        for f in range(nf):
            if alive[f] and FD[f] < dmin:
                dmin = FD[f]
                best = f
        if best < 0:
            break
        if nv >= V.shape[0]:
            break
        nrm = (FN[best, 0], FN[best, 1], FN[best, 2])
        p = _support_pair(s1, s2, verts, nrm)
        w = p[0]
        if dot(nrm, w) - dmin <= EPA_TOLERANCE:
            break
        # the faces the new point sees, and the horizon: their edges that no other seen face shares
        ne = 0
        for f in range(nf):
            if alive[f]:
                i0 = FI[f, 0]
                if FN[f, 0] * (w[0] - V[i0, 0]) + FN[f, 1] * (w[1] - V[i0, 1]) + FN[f, 2] * (w[2] - V[i0, 2]) > 1e-14:
                    alive[f] = False
                    for e in range(3):
                        edges[ne, 0] = FI[f, e]
                        edges[ne, 1] = FI[f, (e + 1) % 3]
                        ne += 1
        if ne == 0:
            break
        for j in range(3):
            V[nv, j], V[nv, 3 + j], V[nv, 6 + j] = p[0][j], p[1][j], p[2][j]
        slot = 0
        for e in range(ne):
            shared = False
            for g in range(ne):
                if edges[g, 0] == edges[e, 1] and edges[g, 1] == edges[e, 0]:
                    shared = True
                    break
            if shared:
                continue
            while slot < nf and alive[slot]:   # reuse a dead face's slot
                slot += 1
            if slot >= FD.shape[0]:
                break
            if slot == nf:
                nf += 1
            i, j = edges[e, 0], edges[e, 1]
            a = (V[i, 0], V[i, 1], V[i, 2])
            nn = cross(sub((V[j, 0], V[j, 1], V[j, 2]), a), sub(w, a))
            norm = math.sqrt(dot(nn, nn))
            FI[slot, 0], FI[slot, 1], FI[slot, 2] = i, j, nv
            if norm > 0.0:
                nn = scale(nn, 1.0 / norm)
                FN[slot, 0], FN[slot, 1], FN[slot, 2] = nn
                FD[slot] = dot(nn, a)
            else:
                FN[slot, 0], FN[slot, 1], FN[slot, 2] = 0.0, 0.0, 0.0
                FD[slot] = INF
            alive[slot] = True
        nv += 1
    if best < 0:
        return 0.0, (1.0, 0.0, 0.0), P[0][1], P[0][1]
    # The closest face: the origin's projection onto it, in barycentric weights of its corners. Faces in
    # one plane (a box's face split in triangles) tie: the one holding the projection gives the witnesses.
    dmin = FD[best]
    p = scale((FN[best, 0], FN[best, 1], FN[best, 2]), dmin)
    i, j, k = FI[best, 0], FI[best, 1], FI[best, 2]
    lw = _weights(p, (V[i, 0], V[i, 1], V[i, 2]), (V[j, 0], V[j, 1], V[j, 2]), (V[k, 0], V[k, 1], V[k, 2]))
    worst = min(lw[0], min(lw[1], lw[2]))
    if worst < 0.0:
        for f in range(nf):
            if not alive[f] or FD[f] > dmin + 1e-12 or f == best:
                continue
            i, j, k = FI[f, 0], FI[f, 1], FI[f, 2]
            lf = _weights(p, (V[i, 0], V[i, 1], V[i, 2]), (V[j, 0], V[j, 1], V[j, 2]), (V[k, 0], V[k, 1], V[k, 2]))
            if min(lf[0], min(lf[1], lf[2])) > worst:
                best, lw, worst = f, lf, min(lf[0], min(lf[1], lf[2]))
    i, j, k = FI[best, 0], FI[best, 1], FI[best, 2]
    nrm = (FN[best, 0], FN[best, 1], FN[best, 2])
    if worst < 0.0:   # round-off outside the face: its closest point instead
        a = (V[i, 0], V[i, 1], V[i, 2])
        b = (V[j, 0], V[j, 1], V[j, 2])
        c = (V[k, 0], V[k, 1], V[k, 2])
        lw = _closest_on_triangle(sub(a, p), sub(b, p), sub(c, p))
    la, lb, lc = lw
    p1 = add(add(scale((V[i, 3], V[i, 4], V[i, 5]), la), scale((V[j, 3], V[j, 4], V[j, 5]), lb)),
             scale((V[k, 3], V[k, 4], V[k, 5]), lc))
    p2 = add(add(scale((V[i, 6], V[i, 7], V[i, 8]), la), scale((V[j, 6], V[j, 7], V[j, 8]), lb)),
             scale((V[k, 6], V[k, 7], V[k, 8]), lc))
    return max(FD[best], 0.0), nrm, p1, p2


# ---------------------------------------------------------------------- the pair
@jit
def pair_distance(s1, s2, verts, upper, ws):
    """Signed distance of two solids, as coal computes it (see the module docstring); ``ws`` a :func:`workspace`.

    Returns ``(status, sd, normal, p1, p2)``: status 0 with the answer, or 1 when the solids are proved
    farther apart than ``upper`` (m; the rest is then meaningless). ``normal`` points from the first
    solid into the second; ``p2 = p1 + sd * normal``.
    """
    k1, k2 = s1[0], s2[0]
    if k1 == SPHERE or k2 == SPHERE:
        r1, r2 = s1[1][0], s2[1][0]
        if k1 == SPHERE and k2 == SPHERE:
            sd, nrm, p1, p2 = _sphere_sphere(r1, s1[3], r2, s2[3])
            return 0, sd, nrm, p1, p2
        if k1 == SPHERE and k2 == BOX:
            sd, nrm, pb, ps = _box_sphere(s2[1], s2[2], s2[3], r1, s1[3])
            return 0, sd, scale(nrm, -1.0), ps, pb
        if k1 == BOX and k2 == SPHERE:
            sd, nrm, pb, ps = _box_sphere(s1[1], s1[2], s1[3], r2, s2[3])
            return 0, sd, nrm, pb, ps
        if k1 == SPHERE and k2 == CYLINDER:
            sd, nrm, p1, p2 = _sphere_cylinder(r1, s1[3], r2, s2[1][1], s2[2], s2[3])
            return 0, sd, nrm, p1, p2
        if k1 == CYLINDER and k2 == SPHERE:
            sd, nrm, p2, p1 = _sphere_cylinder(r2, s2[3], r1, s1[1][1], s1[2], s1[3])
            return 0, sd, scale(nrm, -1.0), p1, p2
        if k1 == SPHERE and k2 == CAPSULE:
            sd, nrm, p1, p2 = _sphere_capsule(r1, s1[3], r2, s2[1][1], s2[2], s2[3])
            return 0, sd, nrm, p1, p2
        if k1 == CAPSULE and k2 == SPHERE:
            sd, nrm, p2, p1 = _sphere_capsule(r2, s2[3], r1, s1[1][1], s1[2], s1[3])
            return 0, sd, scale(nrm, -1.0), p1, p2
    r1 = swept_radius(s1)
    r2 = swept_radius(s2)
    status, P, lam, n = gjk(s1, s2, verts, upper + r1 + r2)
    if status == 2:
        return 1, INF, (1.0, 0.0, 0.0), s1[3], s2[3]
    if status == 0:
        p1 = _combine(P, lam, n, 1)
        p2 = _combine(P, lam, n, 2)
        d = sub(p2, p1)
        dist = math.sqrt(dot(d, d))
        if dist * dist >= _TOUCH2:
            nrm = scale(d, 1.0 / dist)
            return 0, dist - r1 - r2, nrm, add(p1, scale(nrm, r1)), sub(p2, scale(nrm, r2))
    depth, nrm, p1, p2 = epa(s1, s2, verts, P, n, ws)
    return 0, -depth - r1 - r2, nrm, add(p1, scale(nrm, r1)), sub(p2, scale(nrm, r2))
