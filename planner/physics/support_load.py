r"""The push's moment on an object's support: where a pushed object's weight rests while it slides.

The planar model puts each object's friction on the table under a fixed pressure (its ``pressure`` model). A
real push acts at a height ``h`` above the table, while the table's friction acts at the table's surface: their
moment ``F h`` about the table tips the support pressure towards the push. For a rigid object on a table that
gives a little (an elastic support, as MuJoCo's and Drake's soft contacts are), the pressure stays linear across
the support, the rear lifting off when it must, and its centre moves by

.. math:: d = F h / (m g)

along the pushing force ``F`` (moment balance about the table point below the centre of mass). The ellipsoidal
limit surface then has that loaded support's centre of pressure and characteristic length ``c``.

``F`` comes from the step's own solve: by the ellipsoid's normality the friction force of a twist ``(v, ω)``
about the centre of pressure is ``f_max v / √(v·v + c² ω²)``, so ``d = μ h v / √(v·v + c² ω²)`` (``μ`` the
support friction). A step is solved, the supports loaded by its twists, and solved again
(``PhysicsSettings.load_refinements`` times).

The support is represented by sample points in the object's frame (:func:`support_samples`, equal weights when
unloaded: a grid over the footprint for ``uniform`` pressure, points along its outline for ``rim``, its corners
for ``corners``); :func:`loaded_support` gives the loaded centre and ``c``'s ratio to the unloaded one. The
compiled engine computes the same from the same samples (``planner/engine/src/support_load.hpp``).

Measured against MuJoCo and Drake (``benchmarks/mujoco_model_check.py``): see the benchmark pages. Lengths in
metres, angles in radians.
"""

from __future__ import annotations

import math

import numpy as np

from ..scene.shapes import ShapeKind
from ..scene.types import Pressure
from ..util import StrEnum

__all__ = ["GRID", "RIM_POINTS", "SupportLoad", "load_shift", "loaded_support", "support_samples"]

GRID = 11
"""Uniform pressure: the centres of a GRID × GRID grid of cells over the footprint's bounding box, those inside kept
(each stands for its cell's area)."""
RIM_POINTS = 40
"""Rim pressure: this many points along the outline (a circle's, or spread over a polygon's edges)."""
BISECTIONS = 52
"""Steps of the bisection for the loaded pressure's slope (to round-off of its unit interval)."""


class SupportLoad(StrEnum):
    """How an object's support pressure responds to a push (``PhysicsSettings.support_load``)."""

    FIXED = "fixed"
    """The pressure model's own pressure, whatever pushes (the paper's model)."""
    PUSH_MOMENT = "push_moment"
    """Tipped linearly towards the push by its moment about the table (this module)."""


def support_samples(obj) -> np.ndarray:
    """(K, 2) points standing for a :class:`~planner.scene.MovableObject`'s support in its frame (m), with equal
    weights: its pressure model's distribution (``uniform``: a grid over the footprint; ``rim``: the outline;
    ``corners``: the footprint's corners, a cylinder's rim)."""
    if obj.shape == ShapeKind.CYLINDER:
        r = float(obj.size[0])
        if obj.pressure == Pressure.UNIFORM:
            xs = -r + (np.arange(GRID) + 0.5) * (2 * r / GRID)
            return np.array([(x, y) for y in xs for x in xs if x * x + y * y <= r * r])
        a = 2 * math.pi * np.arange(RIM_POINTS) / RIM_POINTS
        return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    fp = np.asarray(obj.geometry().footprint, dtype=float)
    if obj.pressure == Pressure.CORNERS:
        return fp.copy()
    if obj.pressure == Pressure.RIM:
        edges = np.roll(fp, -1, axis=0) - fp
        lengths = np.linalg.norm(edges, axis=1)
        per = np.maximum(1, np.round(RIM_POINTS * lengths / lengths.sum()).astype(int))
        return np.concatenate([fp[k] + (np.arange(n) / n)[:, None] * edges[k] for k, n in enumerate(per)])
    lo, hi = fp.min(axis=0), fp.max(axis=0)
    xs, ys = (lo[k] + (np.arange(GRID) + 0.5) * ((hi[k] - lo[k]) / GRID) for k in (0, 1))
    pts = np.array([(x, y) for y in ys for x in xs])
    inside = np.ones(len(pts), dtype=bool)
    for a, b in zip(fp, np.roll(fp, -1, axis=0)):
        e = b - a
        inside &= e[0] * (pts[:, 1] - a[1]) - e[1] * (pts[:, 0] - a[0]) >= -1e-12 * float(np.hypot(*e))
    return pts[inside]


def load_shift(twist: np.ndarray, c: float, h: float, mu: float) -> np.ndarray:
    """(2,) how far (m, the twist's axes) the centre of pressure moves under the push that gives ``twist`` (v_x, v_y,
    ω about the centre of pressure), pushed ``h`` m above the table, support friction ``mu``, limit surface ``c``."""
    vx, vy, om = float(twist[0]), float(twist[1]), float(twist[2])
    norm = math.sqrt(vx * vx + vy * vy + c * c * om * om)
    if norm <= 0.0 or h <= 0.0:
        return np.zeros(2)
    k = mu * h / norm
    return np.array([k * vx, k * vy])


def loaded_support(samples: np.ndarray, shift: np.ndarray) -> tuple[np.ndarray, float]:
    """The loaded support's centre of pressure (2,) in the samples' frame and its ``c`` over the unloaded one.

    The weights are ``max(0, 1 + k x_j)``, ``x_j`` each sample's position along ``shift`` from the samples' mean,
    with the slope ``k ≥ 0`` found by bisection so that the weighted mean of ``x`` is ``|shift|``; past the
    largest shift a linear pressure gives, the pressure that gives it (the object is about to tip).
    """
    p = np.asarray(samples, dtype=float)
    mean = p.mean(axis=0)
    c0 = float(np.linalg.norm(p - mean, axis=1).mean())
    s = math.hypot(float(shift[0]), float(shift[1]))
    if s <= 0.0 or c0 <= 0.0:
        return mean, 1.0
    ux, uy = float(shift[0]) / s, float(shift[1]) / s
    x = (p[:, 0] - mean[0]) * ux + (p[:, 1] - mean[1]) * uy
    span = float(x.max() - x.min())
    if span <= 0.0:
        return mean, 1.0

    def weights(u: float) -> np.ndarray:   # u in [0, 1): the slope k = u / ((1 - u) span)
        return np.maximum(0.0, 1.0 + (u / ((1.0 - u) * span)) * x)

    lo, hi = 0.0, 1.0 - 1e-9
    w = weights(hi)
    if float((w * x).sum() / w.sum()) > s:
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            w = weights(mid)
            if float((w * x).sum() / w.sum()) < s:
                lo = mid
            else:
                hi = mid
        w = weights(0.5 * (lo + hi))
    total = float(w.sum())
    centre = np.array([float((w * p[:, 0]).sum()) / total, float((w * p[:, 1]).sum()) / total])
    c = float((w * np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1])).sum()) / total
    return centre, c / c0


def push_heights(model, touching) -> np.ndarray:
    """(M,) each object's push height (m above the table) in the step being taken by ``model`` (a
    :class:`~.pushing.PushingModel` whose planar contacts were just found): the mean over what pushes it of
    each pusher's height, 0 where nothing does. A link's is :meth:`~.pushing.PushingModel._push_height`; another
    object's the mean height of their contact patch's points (both ways)."""
    m = len(model.scene.objects)
    sums, counts = np.zeros(m), np.zeros(m)
    index = model._object_index
    for link, name in touching:
        b = index[name]
        sums[b] += model._push_height(link, b)
        counts[b] += 1
    patches: dict[tuple[int, int], list[float]] = {}
    for a, b, _, _, z in model._object_pushes:
        patches.setdefault((a, b), []).append(z)
    for (a, b), zs in patches.items():
        h = max(0.0, sum(zs) / len(zs) - model._table_z)
        for i in (a, b):
            sums[i] += h
            counts[i] += 1
    return np.where(counts > 0, sums / np.maximum(counts, 1), 0.0)


def loaded_solve(model, poses: np.ndarray, contacts, touching, twists: np.ndarray):
    """The step's twists solved again with every pushed object's support loaded by its push (``load_refinements``
    times, each from the last solve's twists): ``(twists (M, 3), centres of pressure (M, 2) world, the same (M, 2)
    in each object's frame)``. Raises :class:`~.quasistatic.Jammed` as a solve does."""
    from dataclasses import replace

    from .quasistatic import solve_quasistatic

    heights = push_heights(model, touching)
    samples = model._load
    base = model._cop
    surfaces = list(model.surfaces)
    centres, cops = model.centres_of_pressure(poses), base.copy()
    for _ in range(model.settings.load_refinements):
        cops = base.copy()
        loaded = list(model.surfaces)
        for i in range(len(samples)):
            if heights[i] <= 0.0 or not np.any(twists[i] != 0.0):
                continue
            d = load_shift(twists[i], surfaces[i].c, float(heights[i]), model._mu_support[i])
            c, s = math.cos(poses[i, 2]), math.sin(poses[i, 2])
            centre, ratio = loaded_support(samples[i], np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]]))
            cops[i] = base[i] + (centre - samples[i].mean(axis=0))
            loaded[i] = replace(model.surfaces[i], c=model.surfaces[i].c * ratio)
        surfaces = loaded
        cos, sin = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        centres = poses[:, :2] + np.column_stack([cos * cops[:, 0] - sin * cops[:, 1], sin * cops[:, 0] + cos * cops[:, 1]])
        twists = solve_quasistatic(centres, surfaces, contacts, solve=model.settings.quasistatic_solve)
    return twists, centres, cops
