"""The pushing physics' compiled kernels (numba): the LCP solve and the touching objects' gain iteration.

Imported only when a pushing step first needs them (numba compiles them on first use and caches
them beside this module: a few seconds once per machine, a fraction of a second per later process),
so ``import planner`` does not import numba.

* :func:`lcp`: Lemke's method (:func:`.lcp.lemke`) with the scaling, the refinement of the final
  basis and the checks of :func:`.lcp.solve_lcp`, which calls it.
* :func:`island`: one LCP for the bodies of an island of touching bodies with fixed gains
  (the twists and wrenches of :func:`.quasistatic._solve_island`, which calls it).
* :func:`coupled`: the gain iteration of touching bodies (:func:`.quasistatic._coupled`, which calls
  it): every moving body's wrench on its limit surface, every resting one's inside.

Contacts cross as arrays (``K`` contacts): ``a``, ``b`` (K,) int64 body indices (``a = -1`` a pusher),
``point``, ``normal``, ``motion`` (K, 2) in metres in the world plane (``normal`` from ``a`` into
``b``, ``motion`` the pusher's displacement over the step), ``mu``, ``gap`` (K,). A body's limit
surface crosses as the diagonal of its ``A`` (3,): ``(1/f_max², 1/f_max², 1/m_max²)``. The kernels
return a status instead of raising (:data:`SOLVED` or one of the failures of :data:`INCONSISTENT`); the callers raise.
Written out element by element: the problems are small (a few bodies, a handful of contacts), where
Python's and numpy's overhead per call would be most of a coupled step's time.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .lcp import CYCLING, NOT_A_SOLUTION, RAY, SOLVED
from .lcp import lemke as lemke_python

__all__ = ["CYCLING", "INCONSISTENT", "NOT_A_SOLUTION", "RAY", "SOLVED", "coupled", "island", "lcp", "lemke", "warm_up"]

INCONSISTENT = 4
"""Kernel statuses: those of Lemke's method (:data:`.lcp.SOLVED`: solved; :data:`.lcp.RAY`: it ended on a ray;
:data:`.lcp.CYCLING`: it cycled; :data:`.lcp.NOT_A_SOLUTION`: its end point is not a solution, forces without
bound: a jam), and this one: the gain iteration found no consistent motion within its iterations."""

lemke = numba.njit(cache=True, nogil=True)(lemke_python)
"""Lemke's pivoting (:func:`.lcp.lemke`), compiled."""


@numba.njit(cache=True, nogil=True)
def lcp(M, q, tol, max_pivots):
    """``(status, z)`` for the LCP ``(M (n, n), q (n,))``: :func:`.lcp.solve_lcp`'s algorithm."""
    n = len(q)
    z = np.zeros(n)
    if n == 0 or q.min() >= 0.0:
        return SOLVED, z
    # The solution is homogeneous in q: solve for q of unit size so that the tolerances are relative.
    q_scale = np.abs(q).max()
    qs = q / q_scale
    scale = max(1.0, np.abs(M).max())
    width = 2 * n + 2
    T = np.zeros((n, width))
    for i in range(n):
        T[i, i] = 1.0
        for j in range(n):
            T[i, n + j] = -M[i, j]
        T[i, 2 * n] = -1.0
        T[i, width - 1] = qs[i]
    T0 = T.copy()   # [I, -M, -e, q]: the original columns, for the final refinement
    basis = np.arange(n)
    status = lemke(T, basis, n, tol * scale, max_pivots if max_pivots > 0 else 50 * (n + 1))
    if status != SOLVED:
        return status, z
    # Refine: solve for the final basis from the original data, free of pivoting round-off.
    x = np.zeros(2 * n + 1)
    B = np.empty((n, n))
    for k in range(n):
        for i in range(n):
            B[i, k] = T0[i, basis[k]]
    singular = False
    try:
        sol = np.linalg.solve(B, qs)
    except Exception:   # noqa: BLE001 (numba catches only this form)
        singular = True
        sol = np.zeros(n)
    for k in range(n):
        x[basis[k]] = T[k, width - 1] if singular else sol[k]
    for i in range(n):
        z[i] = max(x[n + i], 0.0)
    Mz = np.zeros(n)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += M[i, j] * z[j]
        Mz[i] = s
    # A larger residual than round-off is a near-solution of a problem that has none (a jam); so is
    # a solution of enormous size for a unit q (the path ran off along a near-ray).
    size = max(1.0, np.abs(Mz).max())
    w_min = np.inf
    zw = 0.0
    for i in range(n):
        w = Mz[i] + qs[i]
        w_min = min(w_min, w)
        zw += z[i] * w
    z_max = z.max()
    if z_max > 1e6 or w_min < -1e-10 * size or abs(zw) > 1e-10 * size * max(1.0, z_max):
        return NOT_A_SOLUTION, z
    return SOLVED, z * q_scale


@numba.njit(cache=True, nogil=True)
def island(centres, Adiag, gains, a, b, point, normal, mu, motion, gap):
    """``(status, twists (n, 3), wrenches (n, 3), f_n (K,), f_t (K,))`` of ``n`` bodies with fixed gains.

    ``V_j = gains_j A_j w_j`` about each body's centre of pressure ``centres`` (n, 2); ``f_n`` along each
    contact's normal, ``f_t`` along its tangent ``(-n_y, n_x)``, in the scale of the ``A``s.
    """
    n = centres.shape[0]
    K = len(a)
    V = np.zeros((n, 3))
    W = np.zeros((n, 3))
    f_n = np.zeros(K)
    f_t = np.zeros(K)
    B = np.zeros((2 * K, 3 * n))   # rows 0..K-1: normal directions, K..2K-1: tangents
    c_n = np.zeros(K)
    c_t = np.zeros(K)
    closes = False
    for k in range(K):
        nx, ny = normal[k, 0], normal[k, 1]
        px, py = point[k, 0], point[k, 1]
        tx, ty = -ny, nx
        for side in range(2):
            body = b[k] if side == 0 else a[k]
            sign = 1.0 if side == 0 else -1.0
            if body < 0:
                continue
            j = 3 * body
            rx, ry = px - centres[body, 0], py - centres[body, 1]
            B[k, j] += sign * nx
            B[k, j + 1] += sign * ny
            B[k, j + 2] += sign * (rx * ny - ry * nx)
            B[K + k, j] += sign * tx
            B[K + k, j + 1] += sign * ty
            B[K + k, j + 2] += sign * (rx * ty - ry * tx)
        if a[k] < 0:
            mx, my = motion[k, 0], motion[k, 1]
            c_n[k] = gap[k] - (nx * mx + ny * my)
            c_t[k] = -(tx * mx + ty * my)
        else:
            c_n[k] = gap[k]
        if c_n[k] < 0.0:
            closes = True
    if not closes:   # no contact closes: no force, no motion (exactly)
        return SOLVED, V, W, f_n, f_t
    At = np.empty(3 * n)
    for i in range(n):
        for d in range(3):
            At[3 * i + d] = gains[i] * Adiag[i, d]
    # P = B Atil Bᵀ, then the LCP in z = [f_n, f_+, f_-, λ]
    P = np.zeros((2 * K, 2 * K))
    for r in range(2 * K):
        for s in range(r, 2 * K):
            acc = 0.0
            for d in range(3 * n):
                acc += B[r, d] * At[d] * B[s, d]
            P[r, s] = acc
            P[s, r] = acc
    M = np.zeros((4 * K, 4 * K))
    for r in range(2 * K):
        for s in range(2 * K):
            M[r, s] = P[r, s]
        for s in range(K):
            M[r, 2 * K + s] = -P[r, K + s]
    for r in range(K):
        for s in range(2 * K):
            M[2 * K + r, s] = -P[K + r, s]
        for s in range(K):
            M[2 * K + r, 2 * K + s] = P[K + r, K + s]
    for k in range(K):
        M[K + k, 3 * K + k] = 1.0
        M[2 * K + k, 3 * K + k] = 1.0
        M[3 * K + k, k] = mu[k]
        M[3 * K + k, K + k] = -1.0
        M[3 * K + k, 2 * K + k] = -1.0
    q = np.zeros(4 * K)
    for k in range(K):
        q[k] = c_n[k]
        q[K + k] = c_t[k]
        q[2 * K + k] = -c_t[k]
    status, z = lcp(M, q, 1e-10, 0)
    if status != SOLVED:
        return status, V, W, f_n, f_t
    for k in range(K):
        f_n[k] = z[k]
        f_t[k] = z[K + k] - z[2 * K + k]
    for d in range(3 * n):
        w = 0.0
        for k in range(K):
            w += B[k, d] * f_n[k] + B[K + k, d] * f_t[k]
        W[d // 3, d % 3] = w
        V[d // 3, d % 3] = At[d] * w
    return SOLVED, V, W, f_n, f_t


@numba.njit(cache=True, nogil=True)
def coupled(centres, Adiag, a, b, point, normal, mu, motion, gap, max_iterations, tolerance):
    """``(status, twists (n, 3))`` of the touching bodies of one island (:func:`.quasistatic._coupled`).

    Moving bodies get gains ``s_j`` (``V_j = s_j A_j w_j``), rescaled by ``‖w_j‖_A`` until it is 1. A
    body whose wrench stays well inside its limit surface after calibration is taken to rest: it
    becomes an obstacle for the others, and the wrench they put on it is checked against its limit
    surface (pushed beyond it, or pushed by a pusher that closes on it, it moves again).
    """
    n = centres.shape[0]
    K0 = len(a)
    gains = np.ones(n)
    static = np.zeros(n, np.bool_)
    calibrated = np.zeros(n, np.bool_)   # gain rescaled at least once: its e is meaningful
    V = np.zeros((n, 3))
    remap = np.empty(n, np.int64)
    active = np.empty(n, np.int64)
    ka = np.empty(K0, np.int64)
    kb = np.empty(K0, np.int64)
    kp = np.empty((K0, 2))
    kn = np.empty((K0, 2))
    kmu = np.empty(K0)
    km = np.empty((K0, 2))
    kg = np.empty(K0)
    on = np.empty(K0, np.int64)   # the resting body a contact pushes on (-1: none)
    pushed = np.zeros(n, np.bool_)
    w_static = np.zeros((n, 3))
    for _ in range(max_iterations):
        na = _moving_bodies(static, remap, active)
        V[:] = 0.0
        if na == 0:
            return SOLVED, V
        K = _island_contacts(static, remap, a, b, point, normal, mu, motion, gap, ka, kb, kp, kn, kmu, km, kg, on,
                             pushed)
        status, Va, wa, f_n, f_t = _moving_island(centres, Adiag, gains, active, na, ka[:K], kb[:K], kp[:K], kn[:K],
                                                  kmu[:K], km[:K], kg[:K])
        if status != SOLVED:
            return status, V
        for i in range(na):
            for d in range(3):
                V[active[i], d] = Va[i, d]
        _resting_wrenches(centres, on, kp, kn, f_n, f_t, K, w_static)
        e, moving, converged = _calibration(Adiag, active, na, Va, wa, tolerance)
        released = _release(Adiag, static, gains, pushed, w_static, tolerance)
        if converged and not released:
            return SOLVED, V
        _rescale(static, gains, calibrated, active, na, e, moving)
    return INCONSISTENT, V


@numba.njit(cache=True, nogil=True)
def _moving_bodies(static, remap, active):
    """How many bodies of :func:`coupled` move (``na``): their indices into ``active[:na]``, each body's place
    among them into ``remap``."""
    na = 0
    for j in range(len(static)):
        if not static[j]:
            remap[j] = na
            active[na] = j
            na += 1
    return na


@numba.njit(cache=True, nogil=True)
def _island_contacts(static, remap, a, b, point, normal, mu, motion, gap, ka, kb, kp, kn, kmu, km, kg, on, pushed):
    """The contacts among :func:`coupled`'s moving bodies, into ``ka`` .. ``kg`` (bodies as ``remap`` numbers them);
    returns how many (``K``).

    A resting body is an obstacle: its contact with a moving body becomes a pusher's that does not move, and
    ``on`` records the resting body it pushes on (-1: none). ``pushed`` marks the resting bodies a pusher closes on.
    """
    pushed[:] = False
    K = 0
    for c in range(len(a)):
        ca, cb = a[c], b[c]
        if static[cb]:
            if ca < 0:
                if gap[c] - (normal[c, 0] * motion[c, 0] + normal[c, 1] * motion[c, 1]) < 0.0:
                    pushed[cb] = True   # a pusher closes on a resting body: it cannot rest
                continue
            if static[ca]:
                continue
            # the moving body a runs against the resting body b: b acts as an obstacle for a
            ka[K], kb[K], on[K] = -1, remap[ca], cb
            kn[K, 0], kn[K, 1] = -normal[c, 0], -normal[c, 1]
            km[K, 0], km[K, 1] = 0.0, 0.0
        elif ca >= 0 and static[ca]:
            ka[K], kb[K], on[K] = -1, remap[cb], ca
            kn[K, 0], kn[K, 1] = normal[c, 0], normal[c, 1]
            km[K, 0], km[K, 1] = 0.0, 0.0
        else:
            ka[K] = -1 if ca < 0 else remap[ca]
            kb[K], on[K] = remap[cb], -1
            kn[K, 0], kn[K, 1] = normal[c, 0], normal[c, 1]
            km[K, 0], km[K, 1] = motion[c, 0], motion[c, 1]
        kp[K, 0], kp[K, 1] = point[c, 0], point[c, 1]
        kmu[K], kg[K] = mu[c], gap[c]
        K += 1
    return K


@numba.njit(cache=True, nogil=True)
def _moving_island(centres, Adiag, gains, active, na, a, b, point, normal, mu, motion, gap):
    """:func:`island` of the moving bodies ``active[:na]`` (their centres, limit surfaces and gains) and their contacts."""
    sub_centres = np.empty((na, 2))
    sub_A = np.empty((na, 3))
    sub_gains = np.empty(na)
    for i in range(na):
        j = active[i]
        sub_centres[i, 0], sub_centres[i, 1] = centres[j, 0], centres[j, 1]
        sub_A[i, 0], sub_A[i, 1], sub_A[i, 2] = Adiag[j, 0], Adiag[j, 1], Adiag[j, 2]
        sub_gains[i] = gains[j]
    return island(sub_centres, sub_A, sub_gains, a, b, point, normal, mu, motion, gap)


@numba.njit(cache=True, nogil=True)
def _resting_wrenches(centres, on, kp, kn, f_n, f_t, K, w_static):
    """The wrench each resting body receives, into ``w_static`` (n, 3): the reaction to what it exerts on the
    moving ones through the first ``K`` contacts (``on``: the resting body of each, -1 none)."""
    w_static[:] = 0.0
    for k in range(K):
        j = on[k]
        if j < 0:
            continue
        nx, ny = kn[k, 0], kn[k, 1]
        Fx = -(f_n[k] * nx + f_t[k] * -ny)
        Fy = -(f_n[k] * ny + f_t[k] * nx)
        rx, ry = kp[k, 0] - centres[j, 0], kp[k, 1] - centres[j, 1]
        w_static[j, 0] += Fx
        w_static[j, 1] += Fy
        w_static[j, 2] += rx * Fy - ry * Fx


@numba.njit(cache=True, nogil=True)
def _calibration(Adiag, active, na, Va, wa, tolerance):
    """``(e (na,), moving (na,), converged)`` of the moving bodies: each wrench's size ``‖w‖_A``, whether the body
    moves, and whether every moving one's wrench is on its limit surface and every other's inside, to ``tolerance``."""
    e = np.empty(na)
    moving = np.empty(na, np.bool_)
    converged = True
    for i in range(na):
        j = active[i]
        s = 0.0
        for d in range(3):
            s += wa[i, d] * Adiag[j, d] * wa[i, d]
        e[i] = math.sqrt(max(s, 0.0))
        moving[i] = math.sqrt(Va[i, 0] ** 2 + Va[i, 1] ** 2 + Va[i, 2] ** 2) > 1e-15
        if moving[i] and not abs(e[i] - 1.0) < tolerance:
            converged = False
        if not moving[i] and not e[i] <= 1.0 + tolerance:
            converged = False
    return e, moving, converged


@numba.njit(cache=True, nogil=True)
def _release(Adiag, static, gains, pushed, w_static, tolerance):
    """Set moving again each resting body pushed beyond its limit surface (or ``pushed`` by a pusher), its gain
    from the wrench it received; returns whether any was."""
    released = False
    for j in range(len(static)):
        if not static[j]:
            continue
        s = 0.0
        for d in range(3):
            s += w_static[j, d] * Adiag[j, d] * w_static[j, d]
        e_j = math.sqrt(max(s, 0.0))
        if e_j > 1.0 + tolerance or pushed[j]:
            released = True
            static[j] = False
            gains[j] = 1.0 / max(e_j, 1e-12) if e_j > 0 else 1.0
    return released


@numba.njit(cache=True, nogil=True)
def _rescale(static, gains, calibrated, active, na, e, moving):
    """Rescale each moving body's gain by its wrench's size ``e``, or take it to rest when, calibrated, it stays
    well inside its limit surface (or its gain vanishes)."""
    for i in range(na):
        j = active[i]
        if calibrated[j] and moving[i] and e[i] < 0.5 and na > 1:
            static[j] = True   # well inside its limit surface after calibration: try it at rest
        elif e[i] > 0:
            gains[j] *= e[i]
            calibrated[j] = True
        if gains[j] < 1e-9:
            static[j] = True


COMPILE_NOTICE = "compiling the reference physics kernels once (about 15 s; numba caches them)"
"""The one line logged (``planner.physics``, level WARNING) before :func:`warm_up` compiles kernels numba has not
cached."""

_warm = False


def _cached() -> bool:
    """Whether numba's cache holds this module's kernels (an index file per kernel beside the module, or under
    ``NUMBA_CACHE_DIR``)."""
    import os
    from pathlib import Path

    here = Path(__file__).resolve()
    folders = [here.parent / "__pycache__"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        folders.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    return any(any(f.rglob(f"{here.stem}.*.nbi")) for f in folders if f.is_dir())


def warm_up() -> None:
    """Compile (or load from numba's cache) every kernel now, on a problem of one contact; once per process.

    The first call on a machine compiles them (seconds) and says so in one line; later processes load them in a
    fraction of a second. Without it, the first pushing step pays that, inside whatever time budget runs then.
    """
    global _warm
    if _warm:
        return
    if not _cached():
        import logging

        logging.getLogger("planner.physics").warning(COMPILE_NOTICE)
    centres = np.zeros((2, 2))
    A = np.ones((2, 3))
    a = np.array([-1, 0], np.int64)
    b = np.array([0, 1], np.int64)
    point = np.array([[-0.05, 0.0], [0.05, 0.0]])
    normal = np.array([[1.0, 0.0], [1.0, 0.0]])
    mu = np.array([0.5, 0.5])
    motion = np.array([[0.001, 0.0], [0.0, 0.0]])
    gap = np.zeros(2)
    island(centres[:1], A[:1], np.ones(1), a[:1], b[:1], point[:1], normal[:1], mu[:1], motion[:1], gap[:1])
    coupled(centres, A, a, b, point, normal, mu, motion, gap, 60, 1e-7)
    _warm = True
