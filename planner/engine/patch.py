"""Contact patches, compiled: the points along which two solids touch, as coal's ``computeContactPatch`` gives them.

Given a pair's normal ``n`` (from the first solid into the second), its signed distance ``sd`` and the
midpoint ``pos`` of its witness points (:func:`.geometry.pair_distance`), the patch lies in the plane
through ``pos`` normal to ``n``:

1. each solid's support set in that plane: the points of the first solid within ``PATCH_TOLERANCE``
   (1 mm) of its support plane in direction ``n``, of the second in direction ``-n``, projected into the
   plane (a box: its corners there; a cylinder's side: two points on its end circles; its end: 12
   points of the circle; a hull: its vertices there), each made a counter-clockwise polygon by a
   Graham scan;
2. the intersection of the two polygons (Sutherland–Hodgman clipping, the polygon with more corners
   clipping the other; two segments: the overlap of their ends' projections);
3. each point moved onto the first solid (by ``-sd/2`` along ``n``), in world coordinates.

A solid that is strictly convex (a sphere), a support set of one point, or an empty intersection,
give the first solid's witness point alone. The steps, thresholds and orders are coal's (coal 3.0,
``contact_patch/contact_patch_solver.hxx`` and ``narrowphase/support_functions.cpp``), so that the
planar contacts of the compiled engine are the reference engine's: including coal's two-segment case,
which returns one point whenever the segments' cross product is not negative (parallel segments
included).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .geometry import BOX, CAPSULE, CONVEX, CYLINDER, SPHERE, add, cross, dot, rotate_t, scale, sub

__all__ = ["PATCH_TOLERANCE", "CURVED_SAMPLES", "MAX_PATCH", "contact_patch", "patch_workspace"]

PATCH_TOLERANCE = 1e-3
"""coal's default ``ContactPatchRequest`` patch tolerance (m): how thick the contact plane is."""
CURVED_SAMPLES = 12
"""coal's default number of points sampled on a cylinder's end circle."""
MAX_PATCH = 64
"""Room for a support set or a patch (a hull's support set can have many points)."""
_DUMMY = 1e-12
"""Eigen's ``dummy_precision`` for double, coal's threshold for signs and colinearity here."""
_EPS = 2.220446049250313e-16

jit = numba.njit(cache=True, nogil=True)


def patch_workspace() -> tuple:
    """Scratch arrays for :func:`contact_patch`: four (MAX_PATCH, 2) polygons and a flag array."""
    return (np.empty((MAX_PATCH, 2)), np.empty((MAX_PATCH, 2)), np.empty((MAX_PATCH, 2)), np.empty((MAX_PATCH, 2)),
            np.zeros(2 * MAX_PATCH, np.bool_))


@jit
def _unit_orthogonal(v):
    """Eigen's ``unitOrthogonal`` of a 3-vector."""
    if not (abs(v[0]) <= abs(v[2]) * _DUMMY) or not (abs(v[1]) <= abs(v[2]) * _DUMMY):
        inv = 1.0 / math.sqrt(v[0] * v[0] + v[1] * v[1])
        return (-v[1] * inv, v[0] * inv, 0.0)
    inv = 1.0 / math.sqrt(v[1] * v[1] + v[2] * v[2])
    return (0.0, -v[2] * inv, v[1] * inv)


@jit
def _frame(n):
    """The patch frame's axes (x, y) in the plane normal to ``n`` (coal's ``constructOrthonormalBasisFromVector``)."""
    y = scale(_unit_orthogonal(n), -1.0)
    return cross(y, n), y


@jit
def _project(p, pos, ex, ey, out, k):
    d = sub(p, pos)
    out[k, 0] = dot(d, ex)
    out[k, 1] = dot(d, ey)


@jit
def _cylinder_support_value(r, hl, d):
    """coal's cylinder support point, dotted with the local direction d."""
    aligned = abs(d[0]) <= _DUMMY and abs(d[1]) <= _DUMMY
    if aligned:
        hl = hl * (1.0 + 1e-10)
    if d[2] > _DUMMY:
        z = hl
    elif d[2] < -_DUMMY:
        z = -hl
    else:
        z = 0.0
        r = r * (1.0 + 1e-10)
    if aligned:
        return d[2] * z
    return r * math.sqrt(d[0] * d[0] + d[1] * d[1]) + d[2] * z


@jit
def _hull(cloud, m, hull):
    """The counter-clockwise convex hull of the 2-D points ``cloud[:m]`` into ``hull`` (coal's Graham scan); its size."""
    if m <= 2:
        for i in range(m):
            hull[i, 0], hull[i, 1] = cloud[i, 0], cloud[i, 1]
        return m
    if m == 3:
        for k in (1, 2):
            if cloud[0, 1] > cloud[k, 1]:
                for j in range(2):
                    cloud[0, j], cloud[k, j] = cloud[k, j], cloud[0, j]
        det = (cloud[1, 0] - cloud[0, 0]) * (cloud[2, 1] - cloud[0, 1]) - (cloud[1, 1] - cloud[0, 1]) * (cloud[2, 0] - cloud[0, 0])
        if det < 0.0:
            for j in range(2):
                cloud[1, j], cloud[2, j] = cloud[2, j], cloud[1, j]
        for i in range(3):
            hull[i, 0], hull[i, 1] = cloud[i, 0], cloud[i, 1]
        return 3
    low = 0
    for i in range(1, m):
        if cloud[i, 1] < cloud[low, 1]:
            low = i
    for j in range(2):
        cloud[0, j], cloud[low, j] = cloud[low, j], cloud[0, j]
    vx, vy = cloud[0, 0], cloud[0, 1]
    # stable insertion sort of cloud[1:m] by angle about v (colinear: nearer first)
    for i in range(2, m):
        px, py = cloud[i, 0], cloud[i, 1]
        j = i
        while j > 1:
            qx, qy = cloud[j - 1, 0], cloud[j - 1, 1]
            det = (px - vx) * (qy - vy) - (py - vy) * (qx - vx)
            if abs(det) <= _DUMMY:
                before = (px - vx) ** 2 + (py - vy) ** 2 < (qx - vx) ** 2 + (qy - vy) ** 2
            else:
                before = det > 0.0
            if not before:
                break
            cloud[j, 0], cloud[j, 1] = qx, qy
            j -= 1
        cloud[j, 0], cloud[j, 1] = px, py
    hull[0, 0], hull[0, 1] = vx, vy
    h = 1
    i = 1
    while h < 3 and i < m:
        dx = hull[h - 1, 0] - cloud[i, 0]
        dy = hull[h - 1, 1] - cloud[i, 1]
        if dx * dx + dy * dy > _EPS:
            hull[h, 0], hull[h, 1] = cloud[i, 0], cloud[i, 1]
            h += 1
        i += 1
    for k in range(i, m):
        px, py = cloud[k, 0], cloud[k, 1]
        while h > 1:
            ax, ay = hull[h - 2, 0], hull[h - 2, 1]
            bx, by = hull[h - 1, 0], hull[h - 1, 1]
            if (bx - ax) * (py - ay) - (by - ay) * (px - ax) > _DUMMY:
                break
            h -= 1
        hull[h, 0], hull[h, 1] = px, py
        h += 1
    return h


@jit
def _support_set(s, verts, d, pos, ex, ey, cloud, out):
    """The solid's support set in world direction ``d`` as a 2-D polygon of the patch frame into ``out``; its size."""
    kind = s[0]
    R = s[2]
    t = s[3]
    dl = rotate_t(R, d)
    if kind == SPHERE:
        c = add(t, scale(d, s[1][0]))
        _project(c, pos, ex, ey, out, 0)
        return 1
    m = 0
    if kind == BOX:
        hx, hy, hz = s[1]
        value = abs(dl[0]) * hx + abs(dl[1]) * hy + abs(dl[2]) * hz
        for k in range(8):
            x = hx if k in (0, 3, 4, 7) else -hx
            y = hy if k in (0, 1, 4, 5) else -hy
            z = hz if k < 4 else -hz
            if value - (x * dl[0] + y * dl[1] + z * dl[2]) < PATCH_TOLERANCE:
                p = add(t, (R[0] * x + R[1] * y + R[2] * z, R[3] * x + R[4] * y + R[5] * z, R[6] * x + R[7] * y + R[8] * z))
                _project(p, pos, ex, ey, cloud, m)
                m += 1
        return _hull(cloud, m, out)
    if kind == CYLINDER:
        r, hl = s[1][0], s[1][1]
        value = _cylinder_support_value(r, hl, dl)
        z = -hl if dl[2] <= 0.0 else hl
        p1 = (r * dl[0], r * dl[1], z)
        p2 = (-r * dl[0], -r * dl[1], z)
        if value - dot(dl, p1) <= PATCH_TOLERANCE and value - dot(dl, p2) <= PATCH_TOLERANCE:
            step = 2.0 * math.pi / CURVED_SAMPLES
            for i in range(CURVED_SAMPLES):
                q = (r * math.cos(i * step), r * math.sin(i * step), z)
                p = add(t, (R[0] * q[0] + R[1] * q[1] + R[2] * q[2], R[3] * q[0] + R[4] * q[1] + R[5] * q[2],
                            R[6] * q[0] + R[7] * q[1] + R[8] * q[2]))
                _project(p, pos, ex, ey, out, m)
                m += 1
            return m
        for zz in (-hl, hl):
            q = (r * dl[0], r * dl[1], zz)
            if value - dot(dl, q) <= PATCH_TOLERANCE:
                p = add(t, (R[0] * q[0] + R[1] * q[1] + R[2] * q[2], R[3] * q[0] + R[4] * q[1] + R[5] * q[2],
                            R[6] * q[0] + R[7] * q[1] + R[8] * q[2]))
                _project(p, pos, ex, ey, out, m)
                m += 1
        return m
    if kind == CAPSULE:
        r, hl = s[1][0], s[1][1]
        zs = hl if dl[2] > 0.0 else -hl
        value = dl[2] * zs + r * dot(dl, dl)
        both = True
        for zz in (hl, -hl):
            q = (r * dl[0], r * dl[1], zz)
            if value - dot(dl, q) > PATCH_TOLERANCE:
                both = False
        if both:
            for zz in (hl, -hl):
                q = (r * dl[0], r * dl[1], zz)
                p = add(t, (R[0] * q[0] + R[1] * q[1] + R[2] * q[2], R[3] * q[0] + R[4] * q[1] + R[5] * q[2],
                            R[6] * q[0] + R[7] * q[1] + R[8] * q[2]))
                _project(p, pos, ex, ey, out, m)
                m += 1
            return m
        q = (r * dl[0], r * dl[1], zs + r * dl[2])
        p = add(t, (R[0] * q[0] + R[1] * q[1] + R[2] * q[2], R[3] * q[0] + R[4] * q[1] + R[5] * q[2],
                    R[6] * q[0] + R[7] * q[1] + R[8] * q[2]))
        _project(p, pos, ex, ey, out, 0)
        return 1
    # a convex hull: its vertices within the tolerance of its support plane
    value = -math.inf
    for i in range(s[4], s[5]):
        v = verts[i, 0] * dl[0] + verts[i, 1] * dl[1] + verts[i, 2] * dl[2]
        if v > value:
            value = v
    for i in range(s[4], s[5]):
        if m >= cloud.shape[0]:
            break
        v = verts[i, 0] * dl[0] + verts[i, 1] * dl[1] + verts[i, 2] * dl[2]
        if value - v <= PATCH_TOLERANCE:
            q = (verts[i, 0], verts[i, 1], verts[i, 2])
            p = add(t, (R[0] * q[0] + R[1] * q[1] + R[2] * q[2], R[3] * q[0] + R[4] * q[1] + R[5] * q[2],
                        R[6] * q[0] + R[7] * q[1] + R[8] * q[2]))
            _project(p, pos, ex, ey, cloud, m)
            m += 1
    return _hull(cloud, m, out)


@jit
def _line_segment(ax, ay, bx, by, cx, cy, dx, dy):
    """Where the line through a, b meets the segment c-d (coal's ``computeLineSegmentIntersection``)."""
    nx, ny = -(by - ay), bx - ax
    den = nx * (cx - dx) + ny * (cy - dy)
    if abs(den) < _EPS:
        return dx, dy
    alpha = (nx * (ax - dx) + ny * (ay - dy)) / den
    alpha = min(1.0, max(0.0, alpha))
    return alpha * cx + (1.0 - alpha) * dx, alpha * cy + (1.0 - alpha) * dy


@jit
def _clip(clipper, nc, current, n, other, added):
    """Sutherland–Hodgman: ``current[:n]`` clipped by the polygon ``clipper[:nc]``. Returns (result array, size)."""
    prev, cur = current, other
    size = n
    for i in range(nc):
        prev, cur = cur, prev   # prev holds the last iterate
        if i == 0:
            prev, cur = current, other
        m = 0
        ax, ay = clipper[i, 0], clipper[i, 1]
        bx, by = clipper[(i + 1) % nc, 0], clipper[(i + 1) % nc, 1]
        abx, aby = bx - ax, by - ay
        if size == 2:
            p1x, p1y, p2x, p2y = prev[0, 0], prev[0, 1], prev[1, 0], prev[1, 1]
            det1 = abx * (p1y - ay) - aby * (p1x - ax)
            det2 = abx * (p2y - ay) - aby * (p2x - ax)
            if det1 < 0.0 and det2 < 0.0:
                return cur, 0
            if det1 >= 0.0 and det2 >= 0.0:
                for k in range(2):
                    cur[k, 0], cur[k, 1] = prev[k, 0], prev[k, 1]
                size = 2
                continue
            if det1 >= 0.0:
                if det1 > _DUMMY:
                    qx, qy = _line_segment(ax, ay, bx, by, p1x, p1y, p2x, p2y)
                    cur[0, 0], cur[0, 1], cur[1, 0], cur[1, 1] = p1x, p1y, qx, qy
                    size = 2
                    continue
                cur[0, 0], cur[0, 1] = p1x, p1y
                return cur, 1
            if det2 > _DUMMY:
                qx, qy = _line_segment(ax, ay, bx, by, p1x, p1y, p2x, p2y)
                cur[0, 0], cur[0, 1], cur[1, 0], cur[1, 1] = p2x, p2y, qx, qy
                size = 2
                continue
            cur[0, 0], cur[0, 1] = p2x, p2y
            return cur, 1
        for j in range(size):
            added[j] = False
        for j in range(size):
            if m + 2 > cur.shape[0]:
                break
            j2 = (j + 1) % size
            p1x, p1y, p2x, p2y = prev[j, 0], prev[j, 1], prev[j2, 0], prev[j2, 1]
            det1 = abx * (p1y - ay) - aby * (p1x - ax)
            det2 = abx * (p2y - ay) - aby * (p2x - ax)
            if det1 < 0.0 and det2 < 0.0:
                continue
            if det1 >= 0.0 and det2 >= 0.0:
                if not added[j]:
                    cur[m, 0], cur[m, 1] = p1x, p1y
                    m += 1
                    added[j] = True
                continue
            if det1 >= 0.0:
                if not added[j]:
                    cur[m, 0], cur[m, 1] = p1x, p1y
                    m += 1
                    added[j] = True
                if det1 > _DUMMY:
                    qx, qy = _line_segment(ax, ay, bx, by, p1x, p1y, p2x, p2y)
                    cur[m, 0], cur[m, 1] = qx, qy
                    m += 1
            else:
                if det2 > _DUMMY:
                    qx, qy = _line_segment(ax, ay, bx, by, p1x, p1y, p2x, p2y)
                    cur[m, 0], cur[m, 1] = qx, qy
                    m += 1
                elif not added[j2]:
                    cur[m, 0], cur[m, 1] = p2x, p2y
                    m += 1
                    added[j2] = True
        size = m
        if size <= 1:
            return cur, size
    return cur, size


@jit
def contact_patch(s1, s2, verts, normal, p1, sd, out, pws):
    """The contact patch of a pair (see the module docstring) into ``out`` (MAX_PATCH, 3): world points on ``s1``.

    ``normal`` (from s1 into s2), ``p1`` (the witness point on s1) and ``sd`` (the signed distance) are
    :func:`.geometry.pair_distance`'s; ``pws`` a :func:`patch_workspace`. Returns the number of points.
    """
    n = normal
    if s1[0] == SPHERE or s2[0] == SPHERE:
        out[0, 0], out[0, 1], out[0, 2] = p1
        return 1
    pos = add(p1, scale(n, 0.5 * sd))
    ex, ey = _frame(n)
    A, B, C, D, added = pws
    n1 = _support_set(s1, verts, n, pos, ex, ey, C, A)
    n2 = _support_set(s2, verts, scale(n, -1.0), pos, ex, ey, D, B)
    poly = A
    size = 0
    if n1 <= 1 or n2 <= 1:
        size = 0
    elif n1 == 2 and n2 == 2:
        ax, ay, bx, by = A[0, 0], A[0, 1], A[1, 0], A[1, 1]
        cx, cy, dx, dy = B[0, 0], B[0, 1], B[1, 0], B[1, 1]
        flag = (bx - ax) * (dy - cy) >= (by - ay) * (dx - cx)   # coal compares instead of subtracting: a flag
        if flag or (cx - dx) ** 2 + (cy - dy) ** 2 < _DUMMY or (bx - ax) ** 2 + (by - ay) ** 2 < _DUMMY:
            size = 0
        else:
            ux, uy = dx - cx, dy - cy
            length = ux * ux + uy * uy
            t1 = (ax - cx) * ux + (ay - cy) * uy
            t1 = 1.0 if t1 >= length else (0.0 if t1 <= 0.0 else t1 / length)
            t2 = (bx - cx) * ux + (by - cy) * uy
            t2 = 1.0 if t2 >= length else (0.0 if t2 <= 0.0 else t2 / length)
            C[0, 0], C[0, 1] = cx + t1 * ux, cy + t1 * uy
            C[1, 0], C[1, 1] = cx + t2 * ux, cy + t2 * uy
            size = 2 if (C[0, 0] - C[1, 0]) ** 2 + (C[0, 1] - C[1, 1]) ** 2 >= _DUMMY else 1
            poly = C
    else:
        if n1 < n2:   # the clipper is the support set with more points
            poly, size = _clip(B, n2, A, n1, C, added)
        else:
            poly, size = _clip(A, n1, B, n2, C, added)
    if size <= 1:
        out[0, 0], out[0, 1], out[0, 2] = p1
        return 1
    base = add(pos, scale(n, -0.5 * sd))
    for k in range(size):
        q = add(base, add(scale(ex, poly[k, 0]), scale(ey, poly[k, 1])))
        out[k, 0], out[k, 1], out[k, 2] = q
    return size
