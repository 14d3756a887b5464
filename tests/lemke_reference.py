"""The planner's Lemke method as it was written before it was compiled (issue #13): whole-array numpy.

Kept as the reference that ``planner.physics.lcp``'s compiled kernel must reproduce
(``tests/test_quasistatic.py``): the same pivots and the same lexicographic tie-breaking to the bit
(the same final basis), and the same refinement of that basis, whose solve (LAPACK's, reached from
numpy here and from numba in the kernel) agrees to round-off.
"""

from __future__ import annotations

import numpy as np

from planner.physics.lcp import LCPFailure

__all__ = ["reference_lcp"]


def _lexicographic_row(T, col, positive, basis, z0: int, n: int) -> int:
    rows = np.nonzero(positive)[0]
    ratios = T[rows, -1] / col[rows]
    best = ratios.min()
    keep = ratios <= best + 1e-11 * max(1.0, abs(best))
    if keep.sum() == 1:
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


def reference_lcp(M: np.ndarray, q: np.ndarray, tol: float = 1e-10, basis_out: list | None = None) -> np.ndarray:
    """``z`` of the LCP (M, q) by the numpy Lemke method; raises :class:`LCPFailure` as the planner's does.

    With ``basis_out`` (a list) given, appends the final basis (the basic variable of each row) once the
    pivoting ends with a solution."""
    M = np.asarray(M, dtype=float)
    q_in = np.asarray(q, dtype=float)
    n = len(q_in)
    if n == 0 or q_in.min() >= 0.0:
        return np.zeros(n)
    q_scale = float(np.abs(q_in).max())
    q = q_in / q_scale
    scale = max(1.0, float(np.abs(M).max()))
    T = np.zeros((n, 2 * n + 2))
    T[:, :n] = np.eye(n)
    T[:, n:2 * n] = -M
    T[:, 2 * n] = -1.0
    T[:, -1] = q
    T0 = T.copy()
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
    eps = tol * scale
    for _ in range(50 * (n + 1)):
        entering = leaving + n if leaving < n else leaving - n
        col = T[:, entering]
        positive = col > eps
        if not positive.any():
            raise LCPFailure("ray termination")
        row = _lexicographic_row(T, col, positive, basis, z0, n)
        pivot(row, entering)
        leaving = int(basis[row])
        basis[row] = entering
        if leaving == z0:
            if basis_out is not None:
                basis_out.append(basis.copy())
            x = np.zeros(2 * n + 1)
            try:
                x[basis] = np.linalg.solve(T0[:, basis], q)
            except np.linalg.LinAlgError:
                x[basis] = T[:, -1]
            z = np.maximum(x[n:2 * n], 0.0)
            w = M @ z + q
            size = max(1.0, float(np.abs(M @ z).max(initial=0.0)))
            if (float(z.max(initial=0.0)) > 1e6 or w.min() < -1e-10 * size
                    or abs(z @ w) > 1e-10 * size * max(1.0, float(np.abs(z).max()))):
                raise LCPFailure("not a solution")
            return z * q_scale
    raise LCPFailure("cycling")
