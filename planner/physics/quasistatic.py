r"""Quasistatic planar pushing with Coulomb friction: object twists from pusher contacts.

Objects move only while pushed and stop at once (Lynch & Mason 1995; the paper's Sec. III-A).
An object's twist ``V = (v_x, v_y, ω)`` at its centre of pressure is normal to its limit
surface (:mod:`.limit_surface`): ``V = λ A w`` with ``w`` the wrench of its contact forces.

Contact ``i`` at ``r_i`` (from the centre of pressure), unit normal ``n_i`` into the object,
tangent ``t_i = perp(n_i)``, pusher velocity ``v_i``, friction ``μ_i``; ``J_i = [n_x, n_y, r_i × n_i]``
maps a twist to the object's normal velocity at the contact. Unknowns per contact: normal force
``f_n ≥ 0``, tangential parts ``f_+, f_- ≥ 0``, slip speed ``λ ≥ 0`` (Stewart & Trinkle 1996;
Zhou, Bagnell & Mason 2017 for the ellipsoid). The Coulomb conditions are the linear
complementarity problem

* ``g_i + n_i·(u_i − v_i) ≥ 0 ⊥ f_n ≥ 0``: the contact separates, or it pushes;
* ``λ_i ± t_i·(u_i − v_i) ≥ 0 ⊥ f_± ≥ 0`` and ``μ_i f_n − f_+ − f_- ≥ 0 ⊥ λ_i ≥ 0``: it sticks, or
  it slides with its force on the friction cone's edge, opposing the slip;

with ``u_i`` the object's velocity at the contact and ``g_i`` a gap (time-stepping at the
position level: a contact ``g`` apart closes before it pushes). Solved exactly by Lemke's
method; a problem with no solution (two links squeezing an object: a jam) raises
:class:`Jammed`, never invented motion.

Several objects touching each other (beyond the paper) couple through object–object contacts:
the same conditions, with the force acting on both objects. Each object's wrench must then lie
*on* its own limit surface when it moves (magnitude matters, not only direction), so the
problem is solved as a sequence of LCPs: each object ``j`` gets a gain ``s_j`` in
``V_j = s_j A_j w_j``, and the gains are rescaled until every moving object's wrench has
``w_jᵀ A_j w_j = 1`` and every resting one ``≤ 1``. The converged answer satisfies all the
exact conditions (checked); one that does not converge raises :class:`Jammed`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .lcp import FAILURES
from ..util import StrEnum
from .limit_surface import LimitSurface

__all__ = ["Contact", "PlanarContact", "Jammed", "QuasistaticSolve", "object_twist", "object_twist_and_forces",
           "motion_cone_twist", "solve_quasistatic"]


class QuasistaticSolve(StrEnum):
    """How the reference engine solves a step's LCPs and the touching objects' gain iteration.

    Both solve the same problems by the same algorithm and differ in round-off only (the compiled
    engine has a solve of its own, in C++).
    """

    COMPILED = "compiled"
    """The kernels of :mod:`.compiled` (numba), element by element: the default."""
    NUMPY = "numpy"
    """:mod:`.quasistatic_numpy`: the matrices assembled with numpy's products. Plan files that record
    neither this nor a ``resting_overlaps`` setting replay with it, bit for bit."""


class Jammed(RuntimeError):
    """The contacts admit no quasistatic motion (e.g. an object squeezed by two links)."""


@dataclass(frozen=True)
class Contact:
    """A pusher contact on one object, in the object's frame (origin at the centre of pressure).

    Attributes:
        point: (2,) contact point relative to the centre of pressure (m).
        normal: (2,) unit normal pointing into the object.
        velocity: (2,) the pusher's velocity at the point (m/s, or m per step).
        mu: pusher–object Coulomb friction coefficient.
    """

    point: Sequence[float]
    normal: Sequence[float]
    velocity: Sequence[float]
    mu: float


@dataclass(frozen=True)
class PlanarContact:
    """A contact in the world plane between body ``a`` and body ``b`` (indices), for :func:`solve_quasistatic`.

    ``a = -1`` is a kinematic pusher (an arm link, or a static obstacle with zero motion)
    whose point moves by ``pusher_motion`` over the step. ``normal`` points from ``a`` into
    ``b``; ``gap`` is their separation along it before the step (negative when overlapping).
    """

    a: int
    b: int
    point: np.ndarray
    normal: np.ndarray
    mu: float
    pusher_motion: np.ndarray
    gap: float = 0.0


def cross(r: np.ndarray, v: np.ndarray) -> float:
    """The planar cross product ``r × v`` (2,) × (2,): ``r_x v_y − r_y v_x``."""
    return float(r[0] * v[1] - r[1] * v[0])


def motion_cone_twist(ls: LimitSurface, contact: Contact) -> np.ndarray:
    """Return the twist of a single point push, by the motion cone (Lynch, Tanaka & Mason 1992).

    Sticking when the pusher's velocity lies inside the motion cone, else sliding on the
    violated edge; zero when the pusher moves away from the object.
    """
    r = np.asarray(contact.point, dtype=float)
    n = np.asarray(contact.normal, dtype=float)
    v = np.asarray(contact.velocity, dtype=float)
    if v @ n <= 0.0:
        return np.zeros(3)
    c2 = ls.c ** 2
    x, y = r
    W = np.array([[1.0, 0.0], [0.0, 1.0], [-y, x]])
    A = np.diag([1.0, 1.0, 1.0 / c2])
    half = math.atan(contact.mu)
    edges = []
    for sign in (+1.0, -1.0):
        cs, sn = math.cos(sign * half), math.sin(sign * half)
        f = np.array([cs * n[0] - sn * n[1], sn * n[0] + cs * n[1]])
        V = A @ (W @ f)
        edges.append((V, W.T @ V))
    (VL, vL), (VR, vR) = edges
    cross_lr = cross(vL, vR)
    if contact.mu <= 0.0 or abs(cross_lr) <= 1e-14 * np.linalg.norm(vL) * np.linalg.norm(vR):
        # The cone is the normal alone: the object moves along the twist of a normal force.
        Vn = A @ (W @ n)
        return (v @ n) / ((W.T @ Vn) @ n) * Vn
    beyond_l = cross(vL, v) * cross_lr < 0.0   # v is on the far side of v_L from v_R
    beyond_r = cross(vR, v) * -cross_lr < 0.0  # v is on the far side of v_R from v_L
    if not (beyond_l or beyond_r):
        d = c2 + x * x + y * y
        vx = ((c2 + x * x) * v[0] + x * y * v[1]) / d
        vy = (x * y * v[0] + (c2 + y * y) * v[1]) / d
        return np.array([vx, vy, (x * vy - y * vx) / c2])
    Vb, vb = (VL, vL) if beyond_l else (VR, vR)
    return (v @ n) / (vb @ n) * Vb


_KERNELS = None


def _kernels():
    """:mod:`.compiled` (numba), imported on first use: ``import planner`` does not pay for it."""
    global _KERNELS
    if _KERNELS is None:
        from . import compiled

        _KERNELS = compiled
    return _KERNELS


_JAMS = {4: "no consistent quasistatic motion found for the touching objects"}
"""Messages of the compiled kernels' failing statuses beyond the LCP's (:data:`.lcp.FAILURES`)."""


def _jammed(status: int) -> Jammed:
    return Jammed(FAILURES.get(status) or _JAMS.get(status, f"status {status}"))


def _contact_arrays(contacts: Sequence[PlanarContact], local: dict[int, int] | None = None) -> tuple[np.ndarray, ...]:
    """The contacts as the kernels' arrays ``(a, b, point, normal, mu, motion, gap)`` (see :mod:`.compiled`),
    body indices mapped through ``local`` when given (a pusher stays ``-1``)."""
    K = len(contacts)
    a = np.empty(K, np.int64)
    b = np.empty(K, np.int64)
    point = np.empty((K, 2))
    normal = np.empty((K, 2))
    mu = np.empty(K)
    motion = np.empty((K, 2))
    gap = np.empty(K)
    for k, c in enumerate(contacts):
        a[k] = -1 if c.a < 0 else (c.a if local is None else local[c.a])
        b[k] = c.b if local is None else local[c.b]
        point[k] = c.point
        normal[k] = c.normal
        mu[k] = c.mu
        motion[k] = c.pusher_motion
        gap[k] = c.gap
    return a, b, point, normal, mu, motion, gap


def _a_diagonals(surfaces: Sequence[LimitSurface]) -> np.ndarray:
    """(n, 3) the diagonals of the surfaces' ``A``: ``(1/f_max², 1/f_max², 1/m_max²)``."""
    return np.array([s.a_diagonal for s in surfaces], dtype=float).reshape(-1, 3)


def _solve_island(centres: np.ndarray, surfaces: Sequence[LimitSurface], contacts: Sequence[PlanarContact],
                  gains: np.ndarray, forces: list | None = None, bodies: Sequence[int] | None = None,
                  solve: QuasistaticSolve = QuasistaticSolve.COMPILED) -> tuple[np.ndarray, np.ndarray]:
    """One LCP for the bodies of an island with fixed gains; returns (twists (n, 3), wrenches (n, 3)).

    ``bodies`` lists the global indices of the island's bodies (default: all, in order); the
    contacts' ``a``/``b`` are global indices, ``-1`` a pusher. ``centres``, ``surfaces`` and
    ``gains`` are indexed globally. With ``forces`` (a list) given, appends the contact forces
    ``(f_n, f_t)``, each (K,). Solved by the compiled :func:`.compiled.island`, or by
    :func:`.quasistatic_numpy.numpy_island` with ``solve`` numpy.
    """
    if solve is QuasistaticSolve.NUMPY:
        from .quasistatic_numpy import numpy_island

        return numpy_island(centres, surfaces, contacts, gains, forces, bodies)
    bodies = list(range(len(surfaces))) if bodies is None else list(bodies)
    local = {j: i for i, j in enumerate(bodies)}
    centres = np.ascontiguousarray(np.asarray(centres, dtype=float).reshape(-1, 2)[bodies])
    status, V, W, f_n, f_t = _kernels().island(centres, _a_diagonals([surfaces[j] for j in bodies]),
                                               np.asarray(gains, dtype=float)[bodies],
                                               *_contact_arrays(contacts, local))
    if status:
        raise _jammed(status)
    if forces is not None:
        forces.extend([f_n, f_t])
    return V, W


def _islands(n: int, contacts: Sequence[PlanarContact]) -> list[list[int]]:
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for c in contacts:
        if c.a >= 0:
            parent[find(c.a)] = find(c.b)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return list(groups.values())


def closing_gap(c: PlanarContact) -> float:
    """The contact's normal gap after the step if the bodies stayed put (< 0: it closes)."""
    return c.gap - float(c.normal @ c.pusher_motion) if c.a < 0 else c.gap


def _gap_after(c: PlanarContact, centres: np.ndarray, twists: np.ndarray) -> float:
    """The contact's normal gap after the step with the bodies moving by ``twists`` (first order)."""
    def motion(body: int) -> np.ndarray:
        r = c.point - centres[body]
        V = twists[body]
        return np.array([V[0] - V[2] * r[1], V[1] + V[2] * r[0]])

    rel = motion(c.b) - (motion(c.a) if c.a >= 0 else c.pusher_motion)
    return c.gap + float(c.normal @ rel)


def _solve_active(centres: np.ndarray, surfaces: Sequence[LimitSurface], contacts: list[PlanarContact],
                  max_iterations: int, tolerance: float, solve: QuasistaticSolve) -> np.ndarray:
    """Twists for a set of contacts all taken as active, island by island."""
    n = len(surfaces)
    twists = np.zeros((n, 3))
    for island in _islands(n, contacts):
        members = set(island)
        cs = [c for c in contacts if c.b in members]
        if not cs or all(closing_gap(c) >= 0.0 for c in cs):
            continue  # nothing closes or overlaps: no force, no motion
        if len(island) == 1:
            j = island[0]
            if len(cs) == 1:  # one pusher contact: the motion cone's closed form
                c = cs[0]
                t = np.array([-c.normal[1], c.normal[0]])
                push = -closing_gap(c) * c.normal + float(t @ c.pusher_motion) * t
                twists[j] = motion_cone_twist(surfaces[j], Contact(c.point - centres[j], c.normal, push, c.mu))
            else:
                twists[j] = _solve_island(centres, surfaces, cs, np.ones(n), bodies=island, solve=solve)[0][0]
            continue
        local = {j: i for i, j in enumerate(island)}
        cs = [PlanarContact(-1 if c.a < 0 else local[c.a], local[c.b], c.point, c.normal, c.mu, c.pusher_motion, c.gap)
              for c in cs]
        surf = [surfaces[j] for j in island]
        cen = centres[island]
        twists[island] = _coupled(cen, surf, cs, max_iterations, tolerance, solve)
    return twists


def solve_quasistatic(centres: np.ndarray, surfaces: Sequence[LimitSurface], contacts: Sequence[PlanarContact],
                      *, max_iterations: int = 60, tolerance: float = 1e-7,
                      solve: QuasistaticSolve = QuasistaticSolve.COMPILED) -> np.ndarray:
    """Return the bodies' twists ``(n, 3)`` (world axes, about each centre of pressure) for one step.

    Args:
        centres: (n, 2) world positions of the bodies' centres of pressure.
        surfaces: the bodies' limit surfaces (``f_max`` in newtons matters when bodies touch).
        contacts: pusher–body, static–body and body–body contacts. Pusher motions and the
            returned twists are in the same unit (per step, or per second).
        solve: how the LCPs and the gain iteration are computed (:class:`QuasistaticSolve`).

    Contacts that are apart and would stay apart if nothing moved are left out at first; a
    contact that the resulting motion would close is added and the step solved again (an
    active set), so bodies that merely lie near each other are solved separately.

    Raises:
        Jammed: no quasistatic motion satisfies the contacts.
    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    active = [c for c in contacts if closing_gap(c) < 0.0]
    pending = [c for c in contacts if closing_gap(c) >= 0.0]
    for _ in range(len(pending) + 1):
        twists = _solve_active(centres, surfaces, active, max_iterations, tolerance, solve)
        closed = [c for c in pending if _gap_after(c, centres, twists) < -1e-12]
        if not closed:
            return twists
        active += closed
        closed_ids = {id(c) for c in closed}
        pending = [c for c in pending if id(c) not in closed_ids]
    return twists


def _coupled(centres: np.ndarray, surfaces: list[LimitSurface], contacts: list[PlanarContact],
             max_iterations: int, tolerance: float, solve: QuasistaticSolve = QuasistaticSolve.COMPILED) -> np.ndarray:
    """Twists of touching bodies: every moving body's wrench on its limit surface, every resting one's inside.

    Moving bodies get gains ``s_j`` (``V_j = s_j A_j w_j``), rescaled by ``‖w_j‖_A`` until it is 1.
    A body whose wrench stays well inside its limit surface is taken to rest: it becomes an
    obstacle for the others, and the wrench they then put on it is checked against its limit
    surface (a body pushed beyond it, or pushed by a pusher that closes on it, moves again).
    Contacts' ``a``/``b`` index ``centres`` and ``surfaces`` (the island's own bodies). Run compiled
    (:func:`.compiled.coupled`), or in numpy (:func:`.quasistatic_numpy.numpy_coupled`) with ``solve`` numpy.
    """
    if solve is QuasistaticSolve.NUMPY:
        from .quasistatic_numpy import numpy_coupled

        return numpy_coupled(centres, surfaces, contacts, max_iterations, tolerance)
    status, V = _kernels().coupled(np.ascontiguousarray(centres, dtype=float), _a_diagonals(surfaces),
                                   *_contact_arrays(contacts), int(max_iterations), float(tolerance))
    if status:
        raise _jammed(status)
    return V


def object_twist_and_forces(limit_surface: LimitSurface, contacts: Sequence[Contact]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(twist (3,), f_n (K,), f_t (K,))``: :func:`object_twist` and the contact forces.

    Forces are in the scale of ``A = diag(1, 1, 1/c²)`` (only their ratios are physical):
    ``f_n`` along each contact's normal, ``f_t`` along its tangent ``perp(n) = (-n_y, n_x)``.
    """
    pcs = [PlanarContact(-1, 0, np.asarray(c.point, float), np.asarray(c.normal, float), float(c.mu),
                         np.asarray(c.velocity, float)) for c in contacts]
    if not pcs:
        return np.zeros(3), np.zeros(0), np.zeros(0)
    forces: list = []
    V, _ = _solve_island(np.zeros((1, 2)), [LimitSurface(limit_surface.c)], pcs, np.ones(1), forces)
    return V[0], forces[0], forces[1]


def object_twist(limit_surface: LimitSurface, contacts: Sequence[Contact]) -> np.ndarray:
    """Return the twist ``(v_x, v_y, ω)`` of one object pushed at ``contacts`` (object frame).

    All inputs are in the object's frame with its origin at the centre of pressure. A contact
    whose pusher moves away (``velocity · normal ≤ 0``) transmits nothing. With one contact the
    result equals :func:`motion_cone_twist`; with several it solves the Coulomb complementarity
    problem exactly.

    Raises:
        Jammed: the contacts admit no motion (e.g. an opposed squeeze).
    """
    return object_twist_and_forces(limit_surface, contacts)[0]
