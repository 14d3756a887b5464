"""An arm link's geometry as plain values: what each consumer (collision, MuJoCo, the workbench) builds its solid from.

Only :func:`link_shape` knows Pinocchio's (coal's) geometry classes; :func:`link_hull` is the one convex hull of a
mesh link that coal collides in planning and MuJoCo in execution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..util import StrEnum

__all__ = ["PrimitiveKind", "LinkShape", "link_shape", "link_hull"]


class PrimitiveKind(StrEnum):
    """The kinds of solid a link's geometry is made of."""

    SPHERE = "sphere"
    CYLINDER = "cylinder"
    CAPSULE = "capsule"
    BOX = "box"
    MESH = "mesh"


@dataclass(frozen=True)
class LinkShape:
    """One geometry of an arm link as plain values, in its geometry frame (cylinders and capsules along z).

    Each consumer (collision, MuJoCo, the workbench's display) builds its own solid from this;
    only :func:`link_shape` knows Pinocchio's (coal's) geometry classes.

    Attributes:
        kind: the solid.
        radius: sphere, cylinder, capsule (m).
        half_length: half the height of a cylinder or a capsule's cylindrical part (m).
        half_extents: a box's half sides (m).
        mesh_path: a mesh's file; ``mesh_scale`` its (3,) scale.
    """

    kind: PrimitiveKind
    radius: float = 0.0
    half_length: float = 0.0
    half_extents: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mesh_path: str = ""
    mesh_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


def link_shape(geometry_object: pin.GeometryObject) -> LinkShape | None:
    """The plain description of a Pinocchio geometry object, or None for a kind this package does not use."""
    import coal

    g = geometry_object.geometry
    if isinstance(g, coal.Sphere):
        return LinkShape(PrimitiveKind.SPHERE, radius=float(g.radius))
    if isinstance(g, coal.Cylinder):
        return LinkShape(PrimitiveKind.CYLINDER, radius=float(g.radius), half_length=float(g.halfLength))
    if isinstance(g, coal.Capsule):
        return LinkShape(PrimitiveKind.CAPSULE, radius=float(g.radius), half_length=float(g.halfLength))
    if isinstance(g, coal.Box):
        return LinkShape(PrimitiveKind.BOX, half_extents=tuple(float(v) for v in g.halfSide))  # type: ignore[arg-type]
    if geometry_object.meshPath:
        return LinkShape(PrimitiveKind.MESH, mesh_path=str(geometry_object.meshPath),
                         mesh_scale=tuple(float(v) for v in np.asarray(geometry_object.meshScale)))  # type: ignore[arg-type]
    return None


def link_hull(shape: LinkShape):
    """The convex hull (a ``trimesh.Trimesh``, metres, link frame) of a mesh link's scaled mesh: the solid coal
    collides in planning and MuJoCo in execution."""
    from .shapes import load_mesh

    mesh = load_mesh(shape.mesh_path).copy()
    mesh.apply_scale(np.asarray(shape.mesh_scale, dtype=float))
    return mesh.convex_hull
