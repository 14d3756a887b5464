"""Lemke's complementary pivoting algorithm for linear complementarity problems.

Find ``z ≥ 0`` with ``w = M z + q ≥ 0`` and ``zᵀ w = 0``. Lemke's method (Cottle, Pang & Stone,
*The Linear Complementarity Problem*, 1992, Sec. 4.4) follows a path of almost-complementary
basic solutions from an artificial variable ``z0``; it ends with a solution, or on a ray.
For the copositive-plus matrices of frictional contact (Stewart & Trinkle 1996; Anitescu &
Potra 1997), ending on a ray means the problem has no solution: here, a jammed contact
configuration.

No maintained Python package offers an LCP solver, so this is our own, small and dense
(problems here have 4 variables per contact). Every returned solution is checked against
the complementarity conditions before it is returned.
"""

from __future__ import annotations

import numpy as np

__all__ = ["solve_lcp", "LCPFailure", "lemke", "SOLVED", "RAY", "CYCLING", "NOT_A_SOLUTION", "FAILURES"]


class LCPFailure(RuntimeError):
    """Lemke's method ended on a ray (no solution) or did not converge."""


SOLVED, RAY, CYCLING, NOT_A_SOLUTION = 0, 1, 2, 3
"""Statuses of Lemke's method (:func:`lemke`, :func:`.compiled.lcp`): solved; it ended on a ray; it cycled; its end
point is not a solution (the checks of :func:`.compiled.lcp`)."""


def lemke(T: np.ndarray, basis: np.ndarray, n: int, eps: float, max_pivots: int) -> int:
    """Lemke's pivoting on the tableau ``T`` (n, 2n + 2) in place, from the basis of the slacks ``w``.

    Columns of ``T``: ``w`` (0..n-1), ``z`` (n..2n-1), ``z0`` (2n), right-hand side (2n+1);
    ``basis`` (n,) holds the basic variable of each row and is updated in place. Returns
    ``SOLVED`` when ``z0`` leaves the basis, ``RAY`` on ray termination (no entry of the entering
    column above ``eps``), ``CYCLING`` after ``max_pivots`` pivots.

    The leaving row is chosen by the lexicographic minimum ratio test (Cottle, Pang & Stone,
    Sec. 4.9): rows tie on ``rhs / col``, ties are broken on the columns of the initial basis
    (``B⁻¹``), one after another, which makes every pivot strict and rules out cycling on
    degenerate problems (duplicate contacts, zero forces); ``z0`` leaves first whenever it ties.

    Written element by element, in the order numpy's whole-array operations would take, and run
    compiled (:data:`.compiled.lemke`): its results are those of the same algorithm in numpy to the
    bit (``tests/test_quasistatic.py`` checks it against such a numpy version).
    """
    z0 = 2 * n
    last = 2 * n + 1
    width = 2 * n + 2
    rows = np.empty(n, np.int64)
    ratios = np.empty(n)

    def pivot(row: int, column: int) -> None:
        p = T[row, column]
        for j in range(width):
            T[row, j] /= p
        factors = T[:, column].copy()
        factors[row] = 0.0
        for i in range(n):
            f = factors[i]
            for j in range(width):
                T[i, j] -= f * T[row, j]

    row = 0
    for i in range(1, n):
        if T[i, last] < T[row, last]:
            row = i
    pivot(row, z0)
    leaving = basis[row]
    basis[row] = z0
    for _ in range(max_pivots):
        entering = leaving + n if leaving < n else leaving - n
        m = 0
        for i in range(n):
            if T[i, entering] > eps:
                rows[m] = i
                m += 1
        if m == 0:
            return RAY
        # the leaving row: the smallest ratio on the right-hand side, then on columns 0..n-1 among ties
        chosen = -1
        for j in range(-1, n):
            column = last if j < 0 else j
            best = np.inf
            for r in range(m):
                ratios[r] = T[rows[r], column] / T[rows[r], entering]
                if ratios[r] < best:
                    best = ratios[r]
            bound = best + 1e-11 * max(1.0, abs(best))
            kept = 0
            for r in range(m):
                if ratios[r] <= bound:
                    rows[kept] = rows[r]
                    kept += 1
            m = kept
            for r in range(m):
                if basis[rows[r]] == z0:
                    chosen = rows[r]
                    break
            if chosen >= 0:
                break
            if m == 1:  # the usual case, on the right-hand side already: no tie
                chosen = rows[0]
                break
        if chosen < 0:
            chosen = rows[0]
        pivot(chosen, entering)
        leaving = basis[chosen]
        basis[chosen] = entering
        if leaving == z0:
            return SOLVED
    return CYCLING


FAILURES = {
    RAY: "ray termination: the LCP has no solution",
    CYCLING: "Lemke's method did not terminate (cycling)",
    NOT_A_SOLUTION: "Lemke's method ended on a point that is not a solution: the problem has none",
}
"""The message of each failing status of :func:`.compiled.lcp` (``NOT_A_SOLUTION`` is its own: the checks run there)."""


def solve_lcp(M: np.ndarray, q: np.ndarray, *, tol: float = 1e-10, max_pivots: int | None = None) -> np.ndarray:
    """Return ``z`` solving the LCP ``(M, q)`` (M (n, n), q (n,)).

    ``q`` is scaled to unit size first (the solution is homogeneous in ``q``) so that the
    tolerances are relative; Lemke's pivoting (:func:`lemke`) runs compiled
    (:func:`.compiled.lcp`, numba, compiled on first use and cached beside the module), and the
    final basis is refined from the original data, free of pivoting round-off. A solution is
    returned only when its residual is round-off: a larger one, or forces of enormous size for a
    unit ``q``, is a near-solution of a problem that has none (a jam).

    Raises:
        LCPFailure: Lemke's method terminated on a secondary ray, cycled, or ended on a point
            that is not a solution.
    """
    from . import compiled   # numba is imported on first use only: ``import planner`` does not pay for it

    M = np.ascontiguousarray(M, dtype=float)
    q = np.ascontiguousarray(q, dtype=float).reshape(-1)
    status, z = compiled.lcp(M, q, float(tol), int(max_pivots or 0))
    if status != SOLVED:
        raise LCPFailure(FAILURES[status])
    return z
