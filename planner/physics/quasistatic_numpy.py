"""The quasistatic solve of touching objects in Python and numpy (``QuasistaticSolve.NUMPY``).

The same LCPs (solved by :func:`.lcp.solve_lcp`) and the same gain iteration as the compiled kernels of
:mod:`.compiled`, assembled with numpy's matrix products instead of element by element, so the twists
differ from the kernels' by round-off only. Plan files made with it replay with it to the bit (over a
few hundred steps that round-off can flip a discrete outcome, a contact that closes or not, a body that
rests or moves, and part a replay from its plan by millimetres). It is also the reference the kernels
are tested against (``tests/test_quasistatic.py``).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .lcp import LCPFailure, solve_lcp
from .limit_surface import LimitSurface
from .quasistatic import Jammed, PlanarContact, closing_gap, cross

__all__ = ["numpy_coupled", "numpy_island"]


def _lcp_matrices(B_n: np.ndarray, B_t: np.ndarray, Atil: np.ndarray, mu: np.ndarray, c_n: np.ndarray, c_t: np.ndarray):
    """Assemble the LCP (M, q) in z = [f_n, f_+, f_-, λ] for K contacts."""
    K = len(mu)
    B = np.vstack([B_n, B_t])
    P = B @ Atil @ B.T  # [[P_nn, P_nt], [P_tn, P_tt]]
    M = np.zeros((4 * K, 4 * K))
    M[:2 * K, :2 * K] = P
    M[:2 * K, 2 * K:3 * K] = -P[:, K:]
    M[2 * K:3 * K, :2 * K] = -P[K:, :]
    M[2 * K:3 * K, 2 * K:3 * K] = P[K:, K:]
    idx = np.arange(K)
    M[K + idx, 3 * K + idx] = 1.0
    M[2 * K + idx, 3 * K + idx] = 1.0
    M[3 * K + idx, idx] = mu
    M[3 * K + idx, K + idx] = -1.0
    M[3 * K + idx, 2 * K + idx] = -1.0
    q = np.zeros(4 * K)
    q[:K] = c_n
    q[K:2 * K] = c_t
    q[2 * K:3 * K] = -c_t
    return M, q


def numpy_island(centres: np.ndarray, surfaces: Sequence[LimitSurface], contacts: Sequence[PlanarContact],
                  gains: np.ndarray, forces: list | None = None, bodies: Sequence[int] | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """One LCP for the bodies of an island with fixed gains; returns (twists (n, 3), wrenches (n, 3)).

    ``bodies`` lists the global indices of the island's bodies (default: all, in order); the
    contacts' ``a``/``b`` are global indices, ``-1`` a pusher. ``centres``, ``surfaces`` and
    ``gains`` are indexed globally. With ``forces`` (a list) given, appends the contact forces
    ``(f_n, f_t)``, each (K,).
    """
    bodies = list(range(len(surfaces))) if bodies is None else list(bodies)
    local = {j: i for i, j in enumerate(bodies)}
    n, K = len(bodies), len(contacts)
    B_n = np.zeros((K, 3 * n))
    B_t = np.zeros((K, 3 * n))
    c_n = np.zeros(K)
    c_t = np.zeros(K)
    mu = np.zeros(K)
    for k, c in enumerate(contacts):
        nx, ny = c.normal.tolist()
        px, py = c.point.tolist()
        tx, ty = -ny, nx
        for body, sign in ((c.b, 1.0), (c.a, -1.0)):
            if body < 0:
                continue
            j = 3 * local[body]
            cx, cy = centres[body].tolist()
            rx, ry = px - cx, py - cy
            B_n[k, j:j + 3] += (sign * nx, sign * ny, sign * (rx * ny - ry * nx))
            B_t[k, j:j + 3] += (sign * tx, sign * ty, sign * (rx * ty - ry * tx))
        if c.a < 0:
            mx, my = c.pusher_motion.tolist()
            c_n[k] = c.gap - (nx * mx + ny * my)
            c_t[k] = -(tx * mx + ty * my)
        else:
            c_n[k] = c.gap
        mu[k] = c.mu
    if c_n.min() >= 0.0:  # no contact closes: no force, no motion (exactly)
        if forces is not None:
            forces.extend([np.zeros(K), np.zeros(K)])
        return np.zeros((n, 3)), np.zeros((n, 3))
    Atil = np.zeros((3 * n, 3 * n))
    for i, j in enumerate(bodies):
        Atil[3 * i:3 * i + 3, 3 * i:3 * i + 3] = gains[j] * surfaces[j].A
    M, q = _lcp_matrices(B_n, B_t, Atil, mu, c_n, c_t)
    try:
        z = solve_lcp(M, q)
    except LCPFailure as exc:
        raise Jammed(str(exc)) from None
    f_n, f_t = z[:K], z[K:2 * K] - z[2 * K:3 * K]
    if forces is not None:
        forces.extend([f_n, f_t])
    wrench = B_n.T @ f_n + B_t.T @ f_t
    return (Atil @ wrench).reshape(n, 3), wrench.reshape(n, 3)


def numpy_coupled(centres: np.ndarray, surfaces: list[LimitSurface], contacts: list[PlanarContact],
             max_iterations: int, tolerance: float) -> np.ndarray:
    """Twists of touching bodies: every moving body's wrench on its limit surface, every resting one's inside.

    Moving bodies get gains ``s_j`` (``V_j = s_j A_j w_j``), rescaled by ``‖w_j‖_A`` until it is 1.
    A body whose wrench stays well inside its limit surface is taken to rest: it becomes an
    obstacle for the others, and the wrench they then put on it is checked against its limit
    surface (a body pushed beyond it, or pushed by a pusher that closes on it, moves again).
    """
    n = len(surfaces)
    gains = np.ones(n)
    static = np.zeros(n, dtype=bool)
    calibrated = np.zeros(n, dtype=bool)  # gain rescaled at least once: its e is meaningful
    for _ in range(max_iterations):
        active = np.nonzero(~static)[0]
        V = np.zeros((n, 3))
        if not len(active):
            return V
        remap = {j: i for i, j in enumerate(active)}
        cs: list[PlanarContact] = []
        on_static: list[tuple[int, int]] = []  # (index into cs, static body it pushes on)
        pushed_static = set()
        for c in contacts:
            if static[c.b]:
                if c.a < 0:
                    if closing_gap(c) < 0.0:
                        pushed_static.add(c.b)  # a pusher closes on a resting body: it cannot rest
                    continue
                if static[c.a]:
                    continue
                # the moving body a runs against the resting body b: b acts as an obstacle for a
                on_static.append((len(cs), c.b))
                cs.append(PlanarContact(-1, remap[c.a], c.point, -c.normal, c.mu, np.zeros(2), c.gap))
                continue
            if c.a >= 0 and static[c.a]:
                on_static.append((len(cs), c.a))
                cs.append(PlanarContact(-1, remap[c.b], c.point, c.normal, c.mu, np.zeros(2), c.gap))
                continue
            cs.append(PlanarContact(-1 if c.a < 0 else remap[c.a], remap[c.b], c.point, c.normal, c.mu, c.pusher_motion, c.gap))
        forces: list = []
        Va, wa = numpy_island(centres[active], [surfaces[j] for j in active], cs, gains[active], forces)
        V[active] = Va
        f_n, f_t = forces
        # The wrench each resting body receives: the reaction to what it exerts on the moving ones.
        w_static = {j: np.zeros(3) for j in np.nonzero(static)[0]}
        for k, j in on_static:
            nrm = cs[k].normal
            tan = np.array([-nrm[1], nrm[0]])
            F = -(f_n[k] * nrm + f_t[k] * tan)
            r = cs[k].point - centres[j]
            w_static[j] += np.array([F[0], F[1], cross(r, F)])
        e = np.array([math.sqrt(max(w @ surfaces[j].A @ w, 0.0)) for j, w in zip(active, wa)])
        e_static = {j: math.sqrt(max(w @ surfaces[j].A @ w, 0.0)) for j, w in w_static.items()}
        moving = np.linalg.norm(Va, axis=1) > 1e-15
        released = [j for j, ej in e_static.items() if ej > 1.0 + tolerance or j in pushed_static]
        if (not released and np.all(np.abs(e[moving] - 1.0) < tolerance) and np.all(e[~moving] <= 1.0 + tolerance)):
            return V
        for j in released:
            static[j] = False
            gains[j] = 1.0 / max(e_static[j], 1e-12) if e_static[j] > 0 else 1.0
        for i, j in enumerate(active):
            if calibrated[j] and moving[i] and e[i] < 0.5 and len(active) > 1:
                static[j] = True  # well inside its limit surface after calibration: try it at rest
            elif e[i] > 0:
                gains[j] *= e[i]
                calibrated[j] = True
            if gains[j] < 1e-9:
                static[j] = True
    raise Jammed("no consistent quasistatic motion found for the touching objects")
