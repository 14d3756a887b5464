"""Solid shapes of scene objects and obstacles: display meshes, FCL geometry, footprints.

A shape is described by plain values (a :class:`ShapeKind`, ``size``, ``mesh`` path, ``scale``) as
in a scene file; sizes in metres. This module turns them into geometry, in the shape's own frame:

* movable objects stand on the table, so their frame has its origin **on the table top**
  below the object's reference point, z up: a box of height h spans z in [0, h];
* a mesh keeps its own x, y origin and is lifted so its lowest vertex is at z = 0
  (after scaling); collision uses its convex hull, as FCL's GJK needs convex shapes.

Static obstacles use the same geometry with the origin at the shape's centre instead
(see :func:`shape_geometry`'s ``centred``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import fcl
import numpy as np
import trimesh

from ..errors import _NotFound
from ..util import StrEnum

__all__ = ["SHAPES", "MeshLoadError", "MissingMeshFile", "ShapeGeometry", "ShapeKind", "load_mesh", "shape_geometry"]


class ShapeKind(StrEnum):
    """The kinds of solid a scene's objects and obstacles are; a scene file names one by value (``shape: box``)."""

    BOX = "box"
    """A box of size ``(sx, sy, sz)`` (m), its sides along the shape frame's axes."""
    CYLINDER = "cylinder"
    """An upright cylinder of size ``(radius, height)`` (m), its axis along the shape frame's z."""
    MESH = "mesh"
    """A triangle mesh from a file, scaled; its convex hull is what collides."""


SHAPES = tuple(ShapeKind)
"""Every shape kind, in the order scene files list them."""


class MeshLoadError(ValueError):
    """A mesh file is missing, unreadable or holds no triangles."""


class MissingMeshFile(MeshLoadError, _NotFound):
    """A mesh file that does not exist: a :class:`MeshLoadError` and a :class:`FileNotFoundError`."""

    def __init__(self, message: str, filename: str | Path) -> None:
        super().__init__(message)
        self._not_found(filename)

    def __reduce__(self):
        return type(self), (self.args[0], self.filename)


@dataclass(frozen=True, eq=False)
class ShapeGeometry:
    """Geometry of one solid, in its own frame.

    Attributes:
        mesh: a triangle mesh for display (and the hull for meshes), in the shape frame.
        collision_offset: (3,) where FCL's geometry is centred in the shape frame (FCL boxes
            and cylinders are centred on their origin).
        footprint: (N, 2) counter-clockwise polygon of the shape's projection on the table.
        height: extent along z.
        com_xy: (2,) centre of mass projected on the table, in the shape frame.
        box_center, half_extents: (3,) centre and half sizes of the shape's axis-aligned
            bounding box in its own frame.
    """

    kind: ShapeKind
    mesh: trimesh.Trimesh
    collision_offset: np.ndarray
    footprint: np.ndarray
    height: float
    com_xy: np.ndarray
    box_center: np.ndarray
    half_extents: np.ndarray
    _fcl_args: tuple

    @property
    def shape_args(self) -> tuple:
        """The solid as ``(kind, *args)``, ``kind`` a :class:`ShapeKind`: ``(BOX, sx, sy, sz)``, ``(CYLINDER, r, h)`` or
        ``(MESH, vertices, faces)`` of the convex hull, centred at ``collision_offset``, in metres; each collision
        library builds its own from it."""
        return self._fcl_args

    def base(self, tolerance: float = 1e-3) -> np.ndarray:
        """(N, 2) counter-clockwise polygon, shape frame: the part of the shape that stands on the table. A box's
        or cylinder's footprint; for a mesh the hull of its convex hull's vertices (the hull the collision
        libraries use) within ``tolerance`` (m) of its bottom, or its footprint when those span no area (a bowl
        stands on its 4.1 cm base ring, its footprint is its 8 cm rim)."""
        if self.kind != ShapeKind.MESH:
            return self.footprint
        vertices = self._fcl_args[1]
        low = vertices[vertices[:, 2] <= vertices[:, 2].min() + tolerance, :2]
        if len(low) < 3:
            return self.footprint
        from scipy.spatial import ConvexHull

        try:
            return _ccw(low[ConvexHull(low).vertices])
        except RuntimeError:   # scipy's QhullError: the low vertices are collinear
            return self.footprint

    def fcl_geometry(self) -> fcl.CollisionGeometry:
        """Return a new FCL geometry of the shape, centred at ``collision_offset``."""
        kind, args = self._fcl_args[0], self._fcl_args[1:]
        if kind == ShapeKind.BOX:
            return fcl.Box(*args)
        if kind == ShapeKind.CYLINDER:
            return fcl.Cylinder(*args)
        vertices, faces = args
        flat = np.hstack([np.full((len(faces), 1), 3), faces]).astype(np.int32).ravel()
        return fcl.Convex(vertices, len(faces), flat)


@lru_cache(maxsize=64)
def _load_mesh_cached(path: str, mtime: float) -> trimesh.Trimesh:
    try:
        mesh = trimesh.load(path, force="mesh")
    except ImportError as exc:  # a format whose reader trimesh imports on demand (COLLADA: pycollada)
        raise MeshLoadError(f"trimesh cannot read {Path(path).suffix} files here ({exc})") from None
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise MeshLoadError(f"not a mesh file trimesh can read ({type(exc).__name__})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshLoadError("the file holds no triangles")
    return mesh


def load_mesh(path: str | Path) -> trimesh.Trimesh:
    """Return the triangle mesh in ``path`` (cached by path and modification time)."""
    p = Path(path)
    if not p.is_file():
        raise MissingMeshFile("mesh file not found", p)
    return _load_mesh_cached(str(p.resolve()), p.stat().st_mtime).copy()


def _ccw(poly: np.ndarray) -> np.ndarray:
    area2 = np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1])
    return poly if area2 > 0 else poly[::-1].copy()


def shape_geometry(
    shape: ShapeKind | str, size: tuple[float, ...] | None = None, mesh: str | Path | None = None, scale: float = 1.0,
    *, centred: bool = False,
) -> ShapeGeometry:
    """Return the geometry of a box, cylinder or mesh (:func:`_shape_geometry`; computed once per shape, size, mesh
    file and scale, and handed out as a copy, so that a caller may change what it gets)."""
    try:
        key_size = None if size is None else tuple(float(v) for v in size)
        kind = ShapeKind(shape)
        key_mesh: tuple[str, float] | None = None
        if kind == ShapeKind.MESH:
            p = Path(mesh)  # type: ignore[arg-type]
            if not p.is_file():
                raise MissingMeshFile("mesh file not found", p)
            key_mesh = (str(p.resolve()), p.stat().st_mtime)
        hash((key_size, key_mesh, float(scale)))
    except (TypeError, ValueError):   # not a shape this caches: the uncached function gives its own error
        return _shape_geometry(shape, size, mesh, scale, centred=centred)
    g = _cached_geometry(kind, key_size, key_mesh, float(scale), bool(centred))
    return ShapeGeometry(g.kind, g.mesh.copy(), g.collision_offset.copy(), g.footprint.copy(), g.height, g.com_xy.copy(),
                         g.box_center.copy(), g.half_extents.copy(), g._fcl_args)


@lru_cache(maxsize=256)
def _cached_geometry(kind: ShapeKind, size: tuple[float, ...] | None, mesh: tuple[str, float] | None, scale: float,
                     centred: bool) -> ShapeGeometry:
    return _shape_geometry(kind, size, None if mesh is None else mesh[0], scale, centred=centred)


def _shape_geometry(
    shape: ShapeKind | str, size: tuple[float, ...] | None = None, mesh: str | Path | None = None, scale: float = 1.0,
    *, centred: bool = False,
) -> ShapeGeometry:
    """Return the geometry of a box, cylinder or mesh.

    Args:
        shape: :attr:`ShapeKind.BOX` (size: sx, sy, sz), :attr:`ShapeKind.CYLINDER` (size: radius, height) or
            :attr:`ShapeKind.MESH`, or its value.
        size: the shape's dimensions in metres (not used for meshes).
        mesh: path of the mesh file (meshes only).
        scale: uniform scale applied to the mesh's vertices.
        centred: put the origin at the shape's centre (obstacles) instead of on its base.
    """
    if shape == ShapeKind.BOX:
        sx, sy, sz = (float(v) for v in size)  # type: ignore[union-attr]
        display = trimesh.creation.box(extents=(sx, sy, sz))
        offset = np.array([0.0, 0.0, 0.0 if centred else sz / 2])
        display.apply_translation(offset)
        hx, hy = sx / 2, sy / 2
        footprint = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return ShapeGeometry(ShapeKind.BOX, display, offset, footprint, sz, np.zeros(2), offset, np.array([hx, hy, sz / 2]),
                             (ShapeKind.BOX, sx, sy, sz))
    if shape == ShapeKind.CYLINDER:
        r, h = (float(v) for v in size)  # type: ignore[union-attr]
        display = trimesh.creation.cylinder(radius=r, height=h, sections=48)
        offset = np.array([0.0, 0.0, 0.0 if centred else h / 2])
        display.apply_translation(offset)
        angles = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
        footprint = np.column_stack([r * np.cos(angles), r * np.sin(angles)])
        return ShapeGeometry(ShapeKind.CYLINDER, display, offset, footprint, h, np.zeros(2), offset,
                             np.array([r, r, h / 2]), (ShapeKind.CYLINDER, r, h))
    if shape == ShapeKind.MESH:
        source = load_mesh(mesh)  # type: ignore[arg-type]
        source.apply_scale(float(scale))
        hull = source.convex_hull
        lo, hi = hull.bounds
        if centred:
            shift = -(lo + hi) / 2
        else:
            shift = np.array([0.0, 0.0, -lo[2]])
        source.apply_translation(shift)
        hull.apply_translation(shift)
        lo, hi = hull.bounds
        centre = (lo + hi) / 2
        from scipy.spatial import ConvexHull  # trimesh's convex hull needs scipy too

        xy = hull.vertices[:, :2]
        footprint = _ccw(xy[ConvexHull(xy).vertices])
        com = hull.center_mass if hull.is_volume else hull.vertices.mean(axis=0)
        # FCL's Convex keeps its vertices in the shape frame: no offset.
        return ShapeGeometry(ShapeKind.MESH, source, np.zeros(3), footprint, float(hi[2] - lo[2]), np.asarray(com[:2]),
                             centre, (hi - lo) / 2,
                             (ShapeKind.MESH, np.ascontiguousarray(hull.vertices, dtype=float),
                              np.ascontiguousarray(hull.faces, dtype=np.int64)))
    raise ValueError(f"unknown shape {shape!r}")
