"""The quasistatic solve of one step, compiled: :func:`planner.physics.quasistatic.solve_quasistatic` without Python.

The same algorithm, in the same order (so that Lemke's method meets the same problems):

1. an active set: the contacts that close or overlap first; a contact the resulting motion would close
   is added and the step solved again;
2. islands of bodies joined by active object–object contacts, each solved on its own: one body with
   one pusher contact by the motion cone's closed form (Lynch, Tanaka & Mason 1992), one body with
   several by one LCP, touching bodies by the gain iteration of :func:`planner.physics.compiled.coupled`.

Contacts are the arrays of :mod:`planner.physics.compiled` (``K`` of them): ``a``, ``b`` (K,) body
indices (``a = -1`` a pusher), ``point``, ``normal``, ``motion`` (K, 2) in the world plane (m), ``mu``,
``gap`` (K,). Twists are per step, about each body's centre of pressure, world axes.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..physics.compiled import coupled, island

__all__ = ["solve_step", "motion_cone"]

jit = numba.njit(cache=True, nogil=True)

MAX_ITERATIONS = 60
TOLERANCE = 1e-7
"""The gain iteration's limits (``solve_quasistatic``'s defaults)."""


@jit
def motion_cone(c, rx, ry, nx, ny, vx, vy, mu):
    """The twist (3-tuple, object frame at the centre of pressure) of one point push (:func:`~planner.physics.quasistatic.motion_cone_twist`).

    ``c``: the limit surface's characteristic length; (rx, ry) the contact point, (nx, ny) its inward
    normal, (vx, vy) the pusher's motion, ``mu`` the friction.
    """
    vn = vx * nx + vy * ny
    if vn <= 0.0:
        return (0.0, 0.0, 0.0)
    c2 = c * c
    half = math.atan(mu)
    # the friction cone's edges: forces f, twists V = A W f, contact velocities v = Wᵀ V
    cs, sn = math.cos(half), math.sin(half)
    fLx, fLy = cs * nx - sn * ny, sn * nx + cs * ny
    cs2, sn2 = math.cos(-half), math.sin(-half)
    fRx, fRy = cs2 * nx - sn2 * ny, sn2 * nx + cs2 * ny
    VL = (fLx, fLy, (-ry * fLx + rx * fLy) / c2)
    VR = (fRx, fRy, (-ry * fRx + rx * fRy) / c2)
    vL = (VL[0] - ry * VL[2], VL[1] + rx * VL[2])
    vR = (VR[0] - ry * VR[2], VR[1] + rx * VR[2])
    cross_lr = vL[0] * vR[1] - vL[1] * vR[0]
    if mu <= 0.0 or abs(cross_lr) <= 1e-14 * math.hypot(vL[0], vL[1]) * math.hypot(vR[0], vR[1]):
        Vn = (nx, ny, (-ry * nx + rx * ny) / c2)
        vnn = (Vn[0] - ry * Vn[2]) * nx + (Vn[1] + rx * Vn[2]) * ny
        k = vn / vnn
        return (k * Vn[0], k * Vn[1], k * Vn[2])
    beyond_l = (vL[0] * vy - vL[1] * vx) * cross_lr < 0.0
    beyond_r = (vR[0] * vy - vR[1] * vx) * -cross_lr < 0.0
    if not (beyond_l or beyond_r):
        d = c2 + rx * rx + ry * ry
        ox = ((c2 + rx * rx) * vx + rx * ry * vy) / d
        oy = (rx * ry * vx + (c2 + ry * ry) * vy) / d
        return (ox, oy, (rx * oy - ry * ox) / c2)
    if beyond_l:
        Vb, vb = VL, vL
    else:
        Vb, vb = VR, vR
    k = vn / (vb[0] * nx + vb[1] * ny)
    return (k * Vb[0], k * Vb[1], k * Vb[2])


@jit
def _closing(a, normal, motion, gap, k):
    """Contact k's normal gap after the step if the bodies stayed put (< 0: it closes)."""
    if a[k] < 0:
        return gap[k] - (normal[k, 0] * motion[k, 0] + normal[k, 1] * motion[k, 1])
    return gap[k]


@jit
def _gap_after(a, b, point, normal, motion, gap, k, centres, twists):
    """Contact k's normal gap after the step with the bodies moving by ``twists`` (first order)."""
    j = b[k]
    rx, ry = point[k, 0] - centres[j, 0], point[k, 1] - centres[j, 1]
    ux = twists[j, 0] - twists[j, 2] * ry
    uy = twists[j, 1] + twists[j, 2] * rx
    i = a[k]
    if i >= 0:
        rx, ry = point[k, 0] - centres[i, 0], point[k, 1] - centres[i, 1]
        ux -= twists[i, 0] - twists[i, 2] * ry
        uy -= twists[i, 1] + twists[i, 2] * rx
    else:
        ux -= motion[k, 0]
        uy -= motion[k, 1]
    return gap[k] + normal[k, 0] * ux + normal[k, 1] * uy


@jit
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@jit
def _gather(idx, m, local, a, b, point, normal, mu, motion, gap):
    """Contacts ``idx[:m]`` as kernel arrays, their bodies renumbered through ``local`` (a pusher stays -1)."""
    ka = np.empty(m, np.int64)
    kb = np.empty(m, np.int64)
    kp = np.empty((m, 2))
    kn = np.empty((m, 2))
    kmu = np.empty(m)
    km = np.empty((m, 2))
    kg = np.empty(m)
    for r in range(m):
        k = idx[r]
        ka[r] = -1 if a[k] < 0 else local[a[k]]
        kb[r] = local[b[k]]
        kp[r, 0], kp[r, 1] = point[k, 0], point[k, 1]
        kn[r, 0], kn[r, 1] = normal[k, 0], normal[k, 1]
        kmu[r] = mu[k]
        km[r, 0], km[r, 1] = motion[k, 0], motion[k, 1]
        kg[r] = gap[k]
    return ka, kb, kp, kn, kmu, km, kg


@jit
def _solve_active(centres, adiag, ls_c, a, b, point, normal, mu, motion, gap, active, na, twists):
    """Twists (into ``twists``, zeroed first) for contacts ``active[:na]`` all taken as active; a status (0: solved)."""
    n = centres.shape[0]
    twists[:, :] = 0.0
    parent = np.arange(n)
    for r in range(na):
        k = active[r]
        if a[k] >= 0:
            parent[_find(parent, a[k])] = _find(parent, b[k])
    root = np.empty(n, np.int64)
    for i in range(n):
        root[i] = _find(parent, i)
    done = np.zeros(n, np.bool_)
    members = np.empty(n, np.int64)
    local = np.full(n, -1, np.int64)
    idx = np.empty(na, np.int64)
    for first in range(n):   # islands in the order of their first body
        if done[root[first]]:
            continue
        done[root[first]] = True
        nm = 0
        for i in range(first, n):
            if root[i] == root[first]:
                members[nm] = i
                local[i] = nm
                nm += 1
        m = 0
        closes = False
        for r in range(na):
            k = active[r]
            if root[b[k]] == root[first]:
                idx[m] = k
                m += 1
                if _closing(a, normal, motion, gap, k) < 0.0:
                    closes = True
        if m == 0 or not closes:
            continue   # nothing closes or overlaps: no force, no motion
        if nm == 1:
            j = members[0]
            if m == 1:   # one pusher contact: the motion cone's closed form
                k = idx[0]
                nx, ny = normal[k, 0], normal[k, 1]
                tx, ty = -ny, nx
                closing = _closing(a, normal, motion, gap, k)
                along = tx * motion[k, 0] + ty * motion[k, 1]
                V = motion_cone(ls_c[j], point[k, 0] - centres[j, 0], point[k, 1] - centres[j, 1], nx, ny,
                                -closing * nx + along * tx, -closing * ny + along * ty, mu[k])
                twists[j, 0], twists[j, 1], twists[j, 2] = V
                continue
            ka, kb, kp, kn, kmu, km, kg = _gather(idx, m, local, a, b, point, normal, mu, motion, gap)
            status, Vs, _, _, _ = island(centres[j:j + 1].copy(), adiag[j:j + 1].copy(), np.ones(1), ka, kb, kp, kn,
                                         kmu, km, kg)
            if status != 0:
                return status
            twists[j, 0], twists[j, 1], twists[j, 2] = Vs[0, 0], Vs[0, 1], Vs[0, 2]
            continue
        sub_c = np.empty((nm, 2))
        sub_a = np.empty((nm, 3))
        for i in range(nm):
            sub_c[i, 0], sub_c[i, 1] = centres[members[i], 0], centres[members[i], 1]
            sub_a[i, 0], sub_a[i, 1], sub_a[i, 2] = adiag[members[i], 0], adiag[members[i], 1], adiag[members[i], 2]
        ka, kb, kp, kn, kmu, km, kg = _gather(idx, m, local, a, b, point, normal, mu, motion, gap)
        status, Vs = coupled(sub_c, sub_a, ka, kb, kp, kn, kmu, km, kg, MAX_ITERATIONS, TOLERANCE)
        if status != 0:
            return status
        for i in range(nm):
            twists[members[i], 0], twists[members[i], 1], twists[members[i], 2] = Vs[i, 0], Vs[i, 1], Vs[i, 2]
    return 0


@jit
def solve_step(centres, adiag, ls_c, a, b, point, normal, mu, motion, gap, K, twists):
    """The bodies' twists for one step into ``twists`` (n, 3), from contacts ``[:K]``; returns a status (0: solved).

    ``centres`` (n, 2): the bodies' centres of pressure (world); ``adiag`` (n, 3) their limit surfaces'
    ``A`` diagonals and ``ls_c`` (n,) their characteristic lengths. A nonzero status is a jam (the
    kernels' status codes, :data:`planner.physics.compiled.SOLVED` and after).
    """
    active = np.empty(K, np.int64)
    pending = np.empty(K, np.int64)
    na = 0
    npend = 0
    for k in range(K):
        if _closing(a, normal, motion, gap, k) < 0.0:
            active[na] = k
            na += 1
        else:
            pending[npend] = k
            npend += 1
    for _ in range(npend + 1):
        status = _solve_active(centres, adiag, ls_c, a, b, point, normal, mu, motion, gap, active, na, twists)
        if status != 0:
            return status
        kept = 0
        closed = 0
        for r in range(npend):
            k = pending[r]
            if _gap_after(a, b, point, normal, motion, gap, k, centres, twists) < -1e-12:
                active[na + closed] = k
                closed += 1
            else:
                pending[kept] = k
                kept += 1
        if closed == 0:
            return 0
        na += closed
        npend = kept
    return 0
