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

__all__ = ["solve_lcp", "LCPFailure"]


class LCPFailure(RuntimeError):
    """Lemke's method ended on a ray (no solution) or did not converge."""


def _lexicographic_row(T: np.ndarray, col: np.ndarray, positive: np.ndarray, basis: np.ndarray, z0: int, n: int) -> int:
    """The leaving row by the lexicographic minimum ratio test (Cottle, Pang & Stone, Sec. 4.9).

    Rows tie on ``rhs / col``; ties are broken on the columns of the initial basis (``B⁻¹``),
    one after another, which makes every pivot strict and rules out cycling on degenerate
    problems (duplicate contacts, zero forces). ``z0`` leaves first whenever it ties.
    """
    rows = np.nonzero(positive)[0]
    ratios = T[rows, -1] / col[rows]
    best = ratios.min()
    keep = ratios <= best + 1e-11 * max(1.0, abs(best))
    if keep.sum() == 1:  # the usual case: no tie
        return int(rows[np.argmax(keep)])
    for j in [-1] + list(range(n)):
        ratios = T[rows, j] / col[rows]
        best = ratios.min()
        keep = ratios <= best + 1e-11 * max(1.0, abs(best))
        rows = rows[keep]
        z0_rows = rows[basis[rows] == z0]
        if len(z0_rows):
            return int(z0_rows[0])
        if len(rows) == 1:
            return int(rows[0])
    return int(rows[0])


def solve_lcp(M: np.ndarray, q: np.ndarray, *, tol: float = 1e-10, max_pivots: int | None = None) -> np.ndarray:
    """Return ``z`` solving the LCP ``(M, q)``.

    Raises:
        LCPFailure: Lemke's method terminated on a secondary ray, or cycled.
    """
    M = np.asarray(M, dtype=float)
    q_in = np.asarray(q, dtype=float)
    n = len(q_in)
    if n == 0 or q_in.min() >= 0.0:
        return np.zeros(n)
    # The solution is homogeneous in q (z(αq) = α z(q), α > 0): solve for q of unit size so
    # that the tolerances below are relative.
    q_scale = float(np.abs(q_in).max())
    q = q_in / q_scale
    scale = max(1.0, float(np.abs(M).max()))
    # Tableau for  I w - M z - e z0 = q ; columns: w (0..n-1), z (n..2n-1), z0 (2n), rhs (2n+1).
    T = np.zeros((n, 2 * n + 2))
    T[:, :n] = np.eye(n)
    T[:, n:2 * n] = -M
    T[:, 2 * n] = -1.0
    T[:, -1] = q
    T0 = T.copy()  # [I, -M, -e, q]: the original columns, for the final refinement
    basis = np.arange(n)
    z0 = 2 * n

    def pivot(row: int, col: int) -> None:
        T[row] /= T[row, col]
        factors = T[:, col].copy()
        factors[row] = 0.0
        T[:] -= np.outer(factors, T[row])

    row = int(np.argmin(T[:, -1]))
    pivot(row, z0)
    leaving = int(basis[row])
    basis[row] = z0
    eps = tol * scale  # pivot entries below this count as zero
    for _ in range(max_pivots or 50 * (n + 1)):
        entering = leaving + n if leaving < n else leaving - n
        col = T[:, entering]
        positive = col > eps
        if not positive.any():
            raise LCPFailure("ray termination: the LCP has no solution")
        row = _lexicographic_row(T, col, positive, basis, z0, n)
        pivot(row, entering)
        leaving = int(basis[row])
        basis[row] = entering
        if leaving == z0:
            # Refine: solve for the final basis from the original data, free of pivoting round-off.
            x = np.zeros(2 * n + 1)
            try:
                x[basis] = np.linalg.solve(T0[:, basis], q)
            except np.linalg.LinAlgError:
                x[basis] = T[:, -1]
            z = np.maximum(x[n:2 * n], 0.0)
            w = M @ z + q
            # q has unit size here: a true solution leaves only round-off. A larger residual is a
            # near-solution of a problem that has none (forces growing without bound: a jam).
            # Likewise a solution of enormous size for a unit q (contact forces 10^6 times what the
            # pusher's motion calls for): the path ran off along a near-ray.
            size = max(1.0, float(np.abs(M @ z).max(initial=0.0)))
            if (float(z.max(initial=0.0)) > 1e6 or w.min() < -1e-10 * size
                    or abs(z @ w) > 1e-10 * size * max(1.0, float(np.abs(z).max()))):
                raise LCPFailure("Lemke's method ended on a point that is not a solution: the problem has none")
            return z * q_scale
    raise LCPFailure("Lemke's method did not terminate (cycling)")
