"""Planar contact geometry from an object's own footprint: the normal a push acts along.

A contact's point and normal come from the collision library in 3-D; for planar pushing what
matters is the footprint the object stands on, the same shape its limit surface is built from:

* a **circle** (a cylinder): the normal is radial, through the centre, wherever the pusher touches;
* a **convex polygon** (a box, a mesh's convex footprint): on an edge, the edge's normal; at a
  corner, any direction of the corner's normal cone, so the collision library's normal (the
  pusher's face normal, when a flat face touches the corner) is kept, clamped into that cone.

Between two objects the feature with one normal wins (an edge over a circle over a corner), so a
box's face pushed against another box's face keeps the face normal, and a corner pushed into a
face takes the face's normal. The collision library's own normal at a paddle's edge on a cylinder
was 23° off the radial direction, which made a frictionless push turn the cylinder.

The physics (:mod:`planner.physics.pushing`) uses it; scene files are checked with it, so a mesh
whose footprint is degenerate is refused at load time rather than giving no normal mid-plan.

Frames: everything here is in the object's frame (its reference point on the table, x along its
heading), metres; normals are unit vectors pointing *into* the object.
"""

from __future__ import annotations

import math
import numpy as np

from ..util import StrEnum
from .shapes import ShapeKind

__all__ = ["Feature", "Footprint", "FootprintError", "MIN_FOOTPRINT_WIDTH"]

MIN_FOOTPRINT_WIDTH = 0.002
"""A footprint narrower than this (m) in some direction is degenerate: no pushing normal is reliable."""
_EDGE_TOLERANCE = 1e-4  # m: a point this close to a corner (along its edge) counts as at the corner


class FootprintError(ValueError):
    """A footprint is degenerate (flat, or a needle): too thin to push."""


class Feature(StrEnum):
    """The part of a footprint a contact is on; an edge has one normal, a corner a cone of them."""

    EDGE = "edge"
    CIRCLE = "circle"
    CORNER = "corner"

    @property
    def rank(self) -> int:
        """How well it determines the normal (higher wins between two objects)."""
        return {Feature.EDGE: 2, Feature.CIRCLE: 1, Feature.CORNER: 0}[self]


class Footprint:
    """A circle of ``radius`` about the origin (``radius > 0``), or a convex counter-clockwise polygon ``vertices`` (N, 2).

    Raises:
        FootprintError: the footprint is thinner than :data:`MIN_FOOTPRINT_WIDTH` somewhere.
    """

    def __init__(self, vertices: np.ndarray, radius: float = 0.0) -> None:
        self.radius = float(radius)
        if self.radius > 0:
            if 2 * self.radius < MIN_FOOTPRINT_WIDTH:
                raise FootprintError(f"its footprint is a circle {2000 * self.radius:.2g} mm wide")
            return
        v = np.asarray(vertices, dtype=float).reshape(-1, 2)
        edges = np.roll(v, -1, axis=0) - v
        lengths = np.linalg.norm(edges, axis=1)
        if len(v) < 3 or np.any(lengths <= 0):
            raise FootprintError("its footprint has fewer than three distinct corners")
        outward = np.column_stack([edges[:, 1], -edges[:, 0]]) / lengths[:, None]  # right of a ccw edge
        # The width: for each edge, how far the polygon reaches inwards from its line (the least is the width).
        depth = -np.einsum("ijk,ik->ij", v[None, :, :] - v[:, None, :], outward)
        width = float(depth.max(axis=1).min())
        if width < MIN_FOOTPRINT_WIDTH:
            raise FootprintError(f"its footprint is {1000 * width:.2g} mm thin (flat or needle-like)")
        self.vertices, self._edges, self._lengths, self._outward = v, edges, lengths, outward
        # Plain floats per edge: a contact's nearest edge is found in a short Python loop, which for
        # the few edges of a box is several times cheaper than numpy's per-call overhead.
        self._rows = [(float(vx), float(vy), float(ex), float(ey), float(length))
                      for (vx, vy), (ex, ey), length in zip(v, edges, lengths)]
        self._outward_rows = [(float(x), float(y)) for x, y in outward]

    @classmethod
    def of(cls, kind: ShapeKind | str, footprint: np.ndarray, radius: float = 0.0) -> Footprint:
        """The footprint of a shape: :attr:`ShapeKind.CYLINDER` gives the circle of ``radius`` (m); others the
        polygon ``footprint`` (N, 2)."""
        if kind == ShapeKind.CYLINDER:
            return cls(np.zeros((0, 2)), float(radius))
        return cls(np.asarray(footprint, dtype=float))

    def reach(self, p: tuple[float, float], d: tuple[float, float]) -> float:
        """How far (m) from the point ``p`` (inside, object frame) the footprint's edge is along the unit direction ``d``.

        0 when ``p`` is on or outside the edge in that direction.
        """
        px, py = float(p[0]), float(p[1])
        dx, dy = float(d[0]), float(d[1])
        if self.radius > 0:   # |p + t d| = r, the positive root
            b = px * dx + py * dy
            c = px * px + py * py - self.radius * self.radius
            disc = b * b - c
            return max(0.0, -b + math.sqrt(disc)) if disc > 0 else 0.0
        best = math.inf
        for (vx, vy, _, _, _), (ox, oy) in zip(self._rows, self._outward_rows):
            towards = ox * dx + oy * dy
            if towards > 1e-12:
                best = min(best, (ox * (vx - px) + oy * (vy - py)) / towards)
        return max(0.0, best) if math.isfinite(best) else 0.0

    def normal(self, p: np.ndarray, hint: np.ndarray, depth: float = 0.0, snap: float = 0.0) -> tuple[float, float, Feature]:
        """The inward unit normal ``(n_x, n_y)`` at the contact point ``p`` (2,), and the feature it is on.

        ``hint`` (2,) is the collision library's normal into the object: kept at a corner (clamped
        into the corner's normal cone), and where the geometry gives no direction (a point at a
        circle's centre). ``depth`` (m) is how far the pusher overlaps the object: a point that far
        from a corner along an edge may be the corner pushed in (an overlap's points lie on both
        faces near a corner), so it counts as at the corner. At a corner, a hint within ``snap`` (rad)
        of one of its edges' normals is that edge's (a face pushed flat on a face whose end is at the
        corner: its normal is the face's, not one a round-off of the pusher's yaw away from it).
        """
        px, py = float(p[0]), float(p[1])
        if self.radius > 0:
            dx, dy = -px, -py
            d = math.hypot(dx, dy)
            if d < 1e-9:
                return float(hint[0]), float(hint[1]), Feature.CIRCLE
            return dx / d, dy / d, Feature.CIRCLE
        best, i, along = math.inf, 0, 0.0
        for k, (vx, vy, ex, ey, length) in enumerate(self._rows):
            t = ((px - vx) * ex + (py - vy) * ey) / (length * length)
            t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
            dx, dy = vx + t * ex - px, vy + t * ey - py
            d2 = dx * dx + dy * dy
            if d2 < best:
                best, i, along = d2, k, t * length
        length = self._rows[i][4]
        outward = self._outward_rows
        slack = _EDGE_TOLERANCE + max(depth, 0.0)
        if slack < along < length - slack:
            return -outward[i][0], -outward[i][1], Feature.EDGE
        corner = i if along <= length / 2 else (i + 1) % len(outward)
        before, after = outward[corner - 1], outward[corner]  # the edges meeting at the corner, ccw
        hx, hy = -float(hint[0]), -float(hint[1])  # the hint, outward
        norm = math.hypot(hx, hy)
        if norm > 1e-9 and snap > 0.0:
            limit = math.sin(snap) * norm
            for e in (before, after):
                if hx * e[0] + hy * e[1] > 0.0 and abs(hx * e[1] - hy * e[0]) <= limit:
                    return float(-e[0]), float(-e[1]), Feature.EDGE
        if norm > 1e-9 and _between(hx, hy, before, after):
            return -hx / norm, -hy / norm, Feature.CORNER
        nearer = before if hx * before[0] + hy * before[1] >= hx * after[0] + hy * after[1] else after
        return float(-nearer[0]), float(-nearer[1]), Feature.CORNER


def _between(hx: float, hy: float, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether direction h lies in the cone from a counter-clockwise to b (a convex corner's: under 180°)."""
    return a[0] * hy - a[1] * hx >= 0 and hx * b[1] - hy * b[0] >= 0
