r"""The ellipsoidal limit surface of an object sliding on the table.

Goyal, Ruina & Papadopoulos (1991) define the limit surface: the set of friction wrenches
``w = (f_x, f_y, m)`` the table can apply to a sliding object. Howe & Cutkosky (1996)
approximate it by an ellipsoid

.. math:: \frac{f_x^2}{f_{max}^2} + \frac{f_y^2}{f_{max}^2} + \frac{m^2}{m_{max}^2} = 1,

about the centre of pressure, with ``f_max = μ m g`` and ``m_max = c f_max``. By the maximum
dissipation principle the object's twist ``V = (v_x, v_y, ω)`` is normal to it:
``V ∝ A w`` with ``A = diag(1/f_max², 1/f_max², 1/m_max²)``. Only the characteristic length
``c`` matters for the direction of motion under kinematic pushing.

``c`` is the mean distance of the support pressure from the centre of pressure, ``c = ∫ p‖r‖ / ∫ p``:

* uniform pressure over a disc of radius R: ``c = 2R/3``;
* uniform over a rectangle a × b (P = a/2, Q = b/2, D = √(P²+Q²)):
  ``c = 2/(3ab) · [2PQD + P³ ln((Q+D)/P) + Q³ ln((P+D)/Q)]``;
* uniform over any polygon: the sum over its edges in :func:`polygon_mean_distance`;
* ``rim``: pressure along the footprint's outline (a ring support: ``c = R`` for a disc);
* ``corners``: pressure at the footprint's corners (``c = ½√(a²+b²)`` for a box's four feet).

Known limits: the ellipsoid is an approximation of the true limit surface (within a few per
cent of it for uniform pressure, Howe & Cutkosky); pressure is assumed known and constant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..scene.shapes import ShapeKind
from ..scene.types import Pressure

__all__ = ["LimitSurface", "polygon_mean_distance", "GRAVITY"]

GRAVITY = 9.81
"""Gravitational acceleration, m/s²."""


def _polygon_area_centroid(vertices: np.ndarray) -> tuple[float, np.ndarray]:
    x, y = vertices[:, 0], vertices[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2
    cx = ((x + xn) * cross).sum() / (6 * area)
    cy = ((y + yn) * cross).sum() / (6 * area)
    return float(area), np.array([cx, cy])


def polygon_mean_distance(vertices: np.ndarray, origin: np.ndarray | None = None) -> float:
    """Return ``(1/Area) ∫‖r‖ dA`` over a counter-clockwise polygon, ``r`` from ``origin`` (default: centroid).

    Per edge ``p → p'`` with unit direction ``u``, signed distance ``h = (p × p')/|p' − p|`` and
    ``t_a = p·u``, ``t_b = p'·u``: ``∫‖r‖dA = Σ sign(h) [F(t_b) − F(t_a)]`` with
    ``F(t) = (|h| t √(h² + t²) + |h|³ asinh(t/|h|)) / 6``. Valid for non-convex polygons.
    """
    v = np.asarray(vertices, dtype=float)
    area, centroid = _polygon_area_centroid(v)
    if area <= 0:
        raise ValueError("the polygon must be counter-clockwise with a positive area")
    p = v - (centroid if origin is None else np.asarray(origin, dtype=float))
    total = 0.0
    for a, b in zip(p, np.roll(p, -1, axis=0)):
        edge = b - a
        length = math.hypot(edge[0], edge[1])
        if length == 0.0:
            continue
        u = edge / length
        h = (a[0] * b[1] - a[1] * b[0]) / length
        if abs(h) < 1e-15:
            continue
        ah = abs(h)

        def F(t: float) -> float:
            return (ah * t * math.sqrt(h * h + t * t) + ah ** 3 * math.asinh(t / ah)) / 6

        total += math.copysign(1.0, h) * (F(float(b @ u)) - F(float(a @ u)))
    return total / area


def _outline_mean_distance(vertices: np.ndarray) -> tuple[float, np.ndarray]:
    """Mean distance of a polygon's outline from the outline's centroid: ``(1/L)∮‖r‖ds``."""
    a = np.asarray(vertices, dtype=float)
    b = np.roll(a, -1, axis=0)
    lengths = np.linalg.norm(b - a, axis=1)
    centre = ((a + b) / 2 * lengths[:, None]).sum(axis=0) / lengths.sum()
    total = 0.0
    for p, q, L in zip(a - centre, b - centre, lengths):
        if L == 0.0:
            continue
        u = (q - p) / L
        h = abs(p[0] * q[1] - p[1] * q[0]) / L

        def G(t: float) -> float:  # ∫ √(h² + t²) dt
            if h < 1e-15:
                return 0.5 * t * abs(t)
            return 0.5 * (t * math.sqrt(h * h + t * t) + h * h * math.asinh(t / h))

        total += G(float(q @ u)) - G(float(p @ u))
    return total / lengths.sum(), centre


@dataclass(frozen=True)
class LimitSurface:
    """An object's ellipsoidal limit surface.

    Attributes:
        c: characteristic length ``m_max / f_max`` in metres.
        f_max: largest friction force (N), ``μ m g``; 1 when only the direction of motion matters.
        centre: (2,) centre of pressure in the object's frame (m).
    """

    c: float
    f_max: float = 1.0
    centre: tuple[float, float] = (0.0, 0.0)

    @property
    def m_max(self) -> float:
        """Largest friction moment (N m)."""
        return self.c * self.f_max

    @property
    def a_diagonal(self) -> tuple[float, float, float]:
        """``(1/f_max², 1/f_max², 1/m_max²)``: the diagonal of :attr:`A` (what the compiled kernels take)."""
        return (1 / self.f_max ** 2, 1 / self.f_max ** 2, 1 / self.m_max ** 2)

    @property
    def A(self) -> np.ndarray:
        """(3, 3) ``diag(1/f_max², 1/f_max², 1/m_max²)``: ``V ∝ A w`` (normality)."""
        return np.diag(self.a_diagonal)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def disc(cls, radius: float, f_max: float = 1.0) -> "LimitSurface":
        """Uniform pressure over a disc: ``c = 2R/3``."""
        return cls(2.0 * radius / 3.0, f_max)

    @classmethod
    def rectangle(cls, a: float, b: float, f_max: float = 1.0) -> "LimitSurface":
        """Uniform pressure over an ``a × b`` rectangle (closed form)."""
        P, Q = a / 2, b / 2
        D = math.hypot(P, Q)
        c = 2.0 / (3.0 * a * b) * (2 * P * Q * D + P ** 3 * math.log((Q + D) / P) + Q ** 3 * math.log((P + D) / Q))
        return cls(c, f_max)

    @classmethod
    def from_polygon(cls, vertices: np.ndarray, f_max: float = 1.0) -> "LimitSurface":
        """Uniform pressure over a counter-clockwise footprint polygon ``(N, 2)``; centre at its centroid."""
        v = np.asarray(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ValueError(f"vertices needs shape (N >= 3, 2), got {v.shape}")
        _, centroid = _polygon_area_centroid(v)
        return cls(polygon_mean_distance(v), f_max, (float(centroid[0]), float(centroid[1])))

    @classmethod
    def from_outline(cls, vertices: np.ndarray, f_max: float = 1.0) -> "LimitSurface":
        """Pressure along a footprint's outline (``rim``)."""
        c, centre = _outline_mean_distance(np.asarray(vertices, dtype=float))
        return cls(c, f_max, (float(centre[0]), float(centre[1])))

    @classmethod
    def from_points(cls, points: np.ndarray, f_max: float = 1.0) -> "LimitSurface":
        """Equal pressure at a few support points (``corners``)."""
        p = np.asarray(points, dtype=float)
        centre = p.mean(axis=0)
        return cls(float(np.linalg.norm(p - centre, axis=1).mean()), f_max, (float(centre[0]), float(centre[1])))

    @classmethod
    def for_object(cls, obj: object, gravity: float = GRAVITY) -> "LimitSurface":
        """Return the limit surface of a scene's :class:`~planner.scene.MovableObject`.

        Uses the object's footprint, its ``pressure`` model (uniform, rim, corners), its mass
        and its object–table friction (``f_max = friction · mass · g``).
        """
        shape, size, pressure = obj.shape, obj.size, obj.pressure  # type: ignore[attr-defined]
        f_max = max(obj.friction * obj.mass * gravity, 1e-12)  # type: ignore[attr-defined]
        if pressure == Pressure.UNIFORM and shape == ShapeKind.BOX:
            return cls.rectangle(size[0], size[1], f_max)
        if pressure == Pressure.UNIFORM and shape == ShapeKind.CYLINDER:
            return cls.disc(size[0], f_max)
        if pressure in (Pressure.RIM, Pressure.CORNERS) and shape == ShapeKind.CYLINDER:
            return cls(float(size[0]), f_max)  # a ring; a disc has no corners, its rim is the support
        footprint = obj.geometry().footprint  # type: ignore[attr-defined]
        if pressure == Pressure.UNIFORM:
            return cls.from_polygon(footprint, f_max)
        if pressure == Pressure.RIM:
            return cls.from_outline(footprint, f_max)
        return cls.from_points(footprint, f_max)
