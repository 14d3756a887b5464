"""Exact nearest-neighbour queries under the weighted metric, in the compiled library's k-d tree.

The metric (:class:`~.metric.Metric`) is a sum of norms over groups of coordinates (the arm's
joints, each object's ``(x, y, s_θ θ)``), so a k-d tree over the single coordinates bounds it
from below on every cell and prunes exactly: a query returns the node a scan over every node
would (the lowest index among equal distances). Nodes are added one at a time as the tree grows:
a full leaf splits at its widest coordinate's median, and the whole tree is rebuilt from all its
nodes each time it has grown 1.2 times. See ``engine/src/nearest.hpp``.

Measured at 50,000 nodes of ``push_rrt`` trees (``benchmarks/nearest.py``): see ``docs/benchmarks.md``.
"""

from __future__ import annotations

import numpy as np

from ..engine import ptr  # a buffer's address, as the engine passes them
from ..engine.native import library
from .metric import Metric

__all__ = ["MetricTree"]




class MetricTree:
    """States ``(q (nq,), poses (M, 3))`` added one by one; :meth:`nearest` under ``metric``.

    Raises :class:`~planner.engine.native.NativeUnavailable` where the compiled library cannot be built.
    """

    def __init__(self, metric: Metric, nq: int, m: int) -> None:
        self._lib = library()
        self.nq, self.m = int(nq), int(m)
        weights = np.ascontiguousarray(metric.weights, dtype=float).reshape(self.m)
        self._handle = self._lib.nn_new(self.nq, self.m, float(metric.weight_arm), ptr(weights),
                                        float(metric.angle_scale))
        self._q = np.zeros(self.nq)
        self._p = np.zeros((self.m, 3))
        self._qp, self._pp = ptr(self._q), ptr(self._p)
        self._visited = np.zeros(2, dtype=np.int64)
        self._visited_p = ptr(self._visited)
        self.size = 0

    def __del__(self) -> None:
        handle, self._handle = getattr(self, "_handle", None), None
        if handle:
            self._lib.nn_free(handle)

    def __len__(self) -> int:
        return self.size

    def add(self, q: np.ndarray, poses: np.ndarray) -> int:
        """Add one state; return its index (the count of states added before it)."""
        self._q[:] = q
        self._p[:] = poses
        self._lib.nn_add(self._handle, self._qp, self._pp, 1)
        self.size += 1
        return self.size - 1

    def nearest(self, q: np.ndarray, poses: np.ndarray) -> int:
        """The index of the state nearest ``(q, poses)`` (the lowest of equals); -1 when empty."""
        self._q[:] = q
        self._p[:] = poses
        return int(self._lib.nn_nearest(self._handle, self._qp, self._pp, self._visited_p))

    @property
    def visited(self) -> int:
        """How many states the last :meth:`nearest` evaluated (a scan evaluates them all)."""
        return int(self._visited[0])

    @property
    def bounded(self) -> int:
        """How many cells of the k-d tree the last :meth:`nearest` bounded."""
        return int(self._visited[1])

    def distances(self, q: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """The metric (n,) from every state to ``(q, poses)``, as :meth:`nearest` evaluates it."""
        self._q[:] = q
        self._p[:] = poses
        out = np.empty(self.size)
        self._lib.nn_distances(self._handle, self._qp, self._pp, ptr(out))
        return out
