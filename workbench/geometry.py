"""Display geometry for the workbench, from the same sources the planner uses.

The arm is drawn from its Pinocchio visual model, one mesh per geometry object, so each link
can be recoloured on its own (contact highlighting), or from its collision model when a visual
mesh cannot be read (a COLLADA file without pycollada, a missing file: one logged line says so); objects and obstacles from
:meth:`planner.MovableObject.geometry`, the planner's own shapes. Also the small conversions
the view and the gizmos share: yaw angles to and from quaternions, colours.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import trimesh

from planner import LinkShape, PrimitiveKind, Robot, link_shape, load_mesh

__all__ = ["LinkMesh", "VisualPlacements", "display_geometry", "hex_to_rgb", "mix", "yaw_of", "yaw_wxyz"]


@dataclass(frozen=True)
class LinkMesh:
    """One visual geometry of the arm: its mesh in the geometry frame, the link it moves with."""

    name: str
    link: str
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple[int, int, int]


def _mesh_of(shape: LinkShape | None) -> trimesh.Trimesh | None:
    """A display mesh of a link's shape (in its geometry frame), or None for one this package does not use."""
    if shape is None:
        return None
    if shape.kind is PrimitiveKind.SPHERE:
        return trimesh.creation.icosphere(subdivisions=2, radius=shape.radius)
    if shape.kind is PrimitiveKind.CYLINDER:
        return trimesh.creation.cylinder(radius=shape.radius, height=2 * shape.half_length, sections=24)
    if shape.kind is PrimitiveKind.CAPSULE:
        return trimesh.creation.capsule(radius=shape.radius, height=2 * shape.half_length, count=[24, 12])
    if shape.kind is PrimitiveKind.BOX:
        return trimesh.creation.box(extents=2 * np.asarray(shape.half_extents, dtype=float))
    mesh = load_mesh(shape.mesh_path).copy()
    mesh.apply_scale(np.asarray(shape.mesh_scale, dtype=float))
    return mesh


def _link_meshes(robot: Robot, model: pin.GeometryModel) -> list[LinkMesh]:
    out = []
    for g in model.geometryObjects:
        mesh = _mesh_of(link_shape(g))
        if mesh is None:
            continue
        rgb = tuple(int(round(255 * c)) for c in np.asarray(g.meshColor)[:3])
        out.append(LinkMesh(g.name, robot.model.frames[g.parentFrame].name, np.asarray(mesh.vertices, dtype=np.float32),
                            np.asarray(mesh.faces, dtype=np.uint32), rgb))  # type: ignore[arg-type]
    return out


def display_geometry(robot: Robot) -> tuple[pin.GeometryModel, list[LinkMesh]]:
    """The geometry model the arm is drawn from and a display mesh per geometry of it (frames: the geometry's own):
    the visual model, or the collision model when a visual mesh cannot be read (logged once, in one line)."""
    try:
        return robot.visual_model, _link_meshes(robot, robot.visual_model)
    except (ValueError, OSError) as exc:   # MeshLoadError, RobotModelError (ValueErrors), a missing file
        logging.getLogger("workbench").warning(f"drawing {robot.name}'s collision geometry: its visual geometry "
                                               f"cannot be drawn ({exc})")
        return robot.collision_model, _link_meshes(robot, robot.collision_model)


class VisualPlacements:
    """World placements of the arm's drawn geometries for a configuration (its own Pinocchio data)."""

    def __init__(self, robot: Robot, model: pin.GeometryModel | None = None) -> None:
        self.robot = robot
        self.model = robot.visual_model if model is None else model
        self.data = robot.model.createData()
        self.geom_data = pin.GeometryData(self.model)
        self.index = {g.name: i for i, g in enumerate(self.model.geometryObjects)}

    def __call__(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """``{geometry name: (wxyz (4,), position (3,))}`` in the world at ``q``."""
        pin.forwardKinematics(self.robot.model, self.data, np.asarray(q, dtype=float))
        pin.updateGeometryPlacements(self.robot.model, self.data, self.model, self.geom_data)
        out = {}
        for name, i in self.index.items():
            M = self.geom_data.oMg[i]
            quat = pin.Quaternion(M.rotation)
            out[name] = (np.array([quat.w, quat.x, quat.y, quat.z]), M.translation.copy())
        return out


def yaw_wxyz(theta: float) -> tuple[float, float, float, float]:
    """The rotation by ``theta`` (rad) about world +z, as a quaternion (w, x, y, z)."""
    return (math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2))


def yaw_of(wxyz: tuple[float, ...] | np.ndarray) -> float:
    """The rotation about +z (rad, in (-π, π]) of the quaternion (w, x, y, z); any tilt is ignored."""
    w, x, y, z = (float(v) for v in wxyz)
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def hex_to_rgb(color: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` as (r, g, b), 0-255."""
    c = color.lstrip("#")
    return int(c[0:2], 16), int(c[2:4], 16), int(c[4:6], 16)


def rgb_to_hex(rgb: tuple[int, int, int]) -> str:
    """(r, g, b), 0-255, as ``"#rrggbb"``."""
    return "#{:02x}{:02x}{:02x}".format(*rgb)


def mix(rgb: tuple[int, int, int], other: tuple[int, int, int], amount: float) -> tuple[int, int, int]:
    """``rgb`` moved ``amount`` (0–1) of the way towards ``other``."""
    return tuple(int(round(a + (b - a) * amount)) for a, b in zip(rgb, other))  # type: ignore[return-value]
