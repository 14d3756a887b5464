r"""The weighted metric on the state space (the paper's Sec. III-D).

.. math:: \mathrm{Dist}(x, x') = w_q \|q - q'\| + \sum_i w_i \|o_i - o'_i\|,

with ``‖o − o′‖ = √(Δx² + Δy² + (s_θ Δθ)²)`` (the heading difference wrapped to [-π, π), ``s_θ``
metres per radian) and the goal object weighted higher, so the search prefers moving it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..util import wrap_angle

__all__ = ["Metric"]


@dataclass(frozen=True, eq=False)
class Metric:
    """Weighted distances between states.

    Attributes:
        weight_arm: ``w_q`` (per radian of joint space).
        weights: ``w_i`` (M,), one per object (per metre).
        angle_scale: ``s_θ``, metres per radian of an object's turn.
    """

    weight_arm: float
    weights: np.ndarray
    angle_scale: float

    def distances(self, Q: np.ndarray, P: np.ndarray, q: np.ndarray, poses: np.ndarray,
                  scratch: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """Return ``Dist`` (n,) from each of the states ``(Q (n, nq), P (n, M, 3))`` to ``(q, poses)``.

        ``scratch``: arrays at least ``(n, nq)`` and ``(n, M, 3)`` to work in, so that a query over
        a large tree allocates only its result (the search tree keeps a pair). Without it the
        work arrays are allocated here; the result is the same to the last bit.
        """
        d = self.arm_distances(Q, q, None if scratch is None else scratch[0])
        if poses.size:
            d += self.object_distances(P, poses, None if scratch is None else scratch[1])
        return d

    def arm_distances(self, Q: np.ndarray, q: np.ndarray, scratch: np.ndarray | None = None) -> np.ndarray:
        """``w_q ‖q − Q_i‖`` (n,) for configurations ``Q`` (n, nq); ``scratch`` at least (n, nq)."""
        n = len(Q)
        dq = np.empty_like(Q) if scratch is None else scratch[:n]
        np.subtract(Q, q, out=dq)
        np.multiply(dq, dq, out=dq)
        d = dq.sum(axis=1)
        np.sqrt(d, out=d)
        d *= self.weight_arm
        return d

    def object_distances(self, P: np.ndarray, poses: np.ndarray, scratch: np.ndarray | None = None) -> np.ndarray:
        """``Σ_i w_i ‖o_i − P_ji‖`` (n,) for object poses ``P`` (n, M, 3); ``scratch`` at least (n, M, 3)."""
        n = len(P)
        dp = np.empty_like(P) if scratch is None else scratch[:n]
        np.subtract(P, poses, out=dp)
        th = dp[:, :, 2]
        wrap_angle(th, out=th)
        th *= self.angle_scale
        np.multiply(dp, dp, out=dp)
        per_object = dp.sum(axis=2)
        np.sqrt(per_object, out=per_object)
        return per_object @ self.weights
