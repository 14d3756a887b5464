"""The narrow phase of the python-fcl back end (``CollisionBackend.FCL``): python-fcl, pair by pair.

Plan files recorded with it replay with it bit for bit, under the physics they were made with; the
default back end, and that of new plans, is coal (:mod:`.coal_pairs`). The tests' independent
all-pairs reference is python-fcl too, built there on its own.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import fcl
import numpy as np

from ..errors import RobotModelError
from ..scene.link_shapes import LinkShape, PrimitiveKind, link_shape
from ..scene.shapes import load_mesh
from .types import Contact, ContactKind

if TYPE_CHECKING:
    from .world import CollisionWorld

_LINK_OBJECT, _OBJECT_OBJECT, _LINK_TABLE = ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBJECT, ContactKind.LINK_TABLE
_LINK_OBSTACLE, _LINK_LINK = ContactKind.LINK_OBSTACLE, ContactKind.LINK_LINK


def rotz(theta: float) -> np.ndarray:
    """The (3, 3) rotation by ``theta`` (rad) about the world's z axis."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def fcl_link_geometry(shape: LinkShape | None, where: str) -> fcl.CollisionGeometry:
    """Return the python-fcl geometry of a link's shape (meshes as their convex hull)."""
    if shape is None:
        raise RobotModelError(None, f"collision geometry of {where} has an unsupported type")
    if shape.kind is PrimitiveKind.SPHERE:
        return fcl.Sphere(shape.radius)
    if shape.kind is PrimitiveKind.CYLINDER:
        return fcl.Cylinder(shape.radius, 2 * shape.half_length)
    if shape.kind is PrimitiveKind.CAPSULE:
        return fcl.Capsule(shape.radius, 2 * shape.half_length)
    if shape.kind is PrimitiveKind.BOX:
        return fcl.Box(*(2 * np.asarray(shape.half_extents, dtype=float)))
    try:
        mesh = load_mesh(shape.mesh_path)
    except Exception as exc:
        raise RobotModelError(shape.mesh_path, f"cannot load the mesh of {where} ({exc})") from None
    mesh.apply_scale(np.asarray(shape.mesh_scale, dtype=float))
    hull = mesh.convex_hull
    faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).astype(np.int32).ravel()
    return fcl.Convex(np.ascontiguousarray(hull.vertices, dtype=float), len(hull.faces), faces)


class FclPairs:
    """Pair queries of one :class:`~planner.collision.CollisionWorld` through python-fcl."""

    def __init__(self, world: CollisionWorld) -> None:
        self.world = world
        self._request = fcl.CollisionRequest(num_max_contacts=world.settings.max_contacts, enable_contact=True)
        self._distance_request = fcl.DistanceRequest(enable_nearest_points=True)
        model = world.robot.model
        self._links = [fcl.CollisionObject(fcl_link_geometry(link_shape(g), f"link {model.frames[g.parentFrame].name!r}"),
                                           fcl.Transform()) for g in world.robot.collision_model.geometryObjects]
        table = world.scene.table
        sx, sy = table.size
        self._statics = [fcl.CollisionObject(fcl.Box(sx, sy, table.height),
                                             fcl.Transform(np.array([table.position[0], table.position[1], table.height / 2])))]
        for ob in world.scene.obstacles:
            geometry = ob.geometry()
            R = rotz(ob.pose[3])
            centre = R @ geometry.collision_offset + np.asarray(ob.pose[:3], dtype=float)
            self._statics.append(fcl.CollisionObject(geometry.fcl_geometry(), fcl.Transform(R, centre)))
        self._objects = [fcl.CollisionObject(o.geometry().fcl_geometry(), fcl.Transform()) for o in world.scene.objects]

    # ------------------------------------------------------------------ placement
    def moved_arm(self) -> None:
        """The world's forward kinematics changed: links are placed when a pair needs them."""

    def moved_objects(self, changed: list[int]) -> None:
        """Objects ``changed`` have new placements in the world's ``_obj_R`` / ``_obj_t``."""
        w = self.world
        for i in changed:
            obj = self._objects[i]
            obj.setRotation(w._obj_R[i])
            obj.setTranslation(w._obj_t[i])

    def _link(self, g: int) -> fcl.CollisionObject:
        w = self.world
        T = w._H_joint[w._link_joint[g]] @ w._link_placement[g]
        obj = self._links[g]
        obj.setRotation(T[:3, :3])
        obj.setTranslation(T[:3, 3])
        return obj

    def _pair(self, kind: ContactKind, i: int, j: int) -> tuple[fcl.CollisionObject, fcl.CollisionObject]:
        if kind is _LINK_LINK:
            return self._link(i), self._link(j)
        if kind is _LINK_TABLE or kind is _LINK_OBSTACLE:
            return self._link(i), self._statics[j]
        if kind is _LINK_OBJECT:
            return self._link(i), self._objects[j]
        if kind is _OBJECT_OBJECT:
            return self._objects[i], self._objects[j]
        return self._objects[i], self._statics[j]

    # ------------------------------------------------------------------ queries
    def depth(self, kind: ContactKind, i: int, j: int) -> float:
        """The deepest penetration of a pair (m), or -1 when apart."""
        o1, o2 = self._pair(kind, i, j)
        result = fcl.CollisionResult()
        if fcl.collide(o1, o2, self._request, result) == 0:
            return -1.0
        return max(c.penetration_depth for c in result.contacts)

    def contacts(self, kind: ContactKind, i: int, j: int, a: str, b: str, margin: float,
                 patches: bool) -> tuple[float, list[Contact]]:
        """``(depth, contacts)`` of a pair overlapping or within ``margin``; depth -inf and none when farther.

        Overlapping pairs give FCL's contact points; with ``patches``, one that overlaps by no more
        than :data:`~planner.collision.types.TOUCHING_DEPTH` gives its whole patch instead, as a
        pair within the margin does (:meth:`_near`).
        """
        from .types import TOUCHING_DEPTH

        o1, o2 = self._pair(kind, i, j)
        result = fcl.CollisionResult()
        if fcl.collide(o1, o2, self._request, result):
            depth = float(max(c.penetration_depth for c in result.contacts))
            if patches and depth <= TOUCHING_DEPTH and margin > 0:
                return depth, self._near(kind, a, b, o1, o2, margin)
            return depth, [Contact(kind, a, b, np.array(c.pos, dtype=float), np.array(c.normal, dtype=float),
                                   float(c.penetration_depth)) for c in result.contacts]
        if margin > 0:
            found = self._near(kind, a, b, o1, o2, margin)
            return (max(c.depth for c in found) if found else -math.inf), found
        return -math.inf, []

    def _near(self, kind: ContactKind, a: str, b: str, o1: fcl.CollisionObject, o2: fcl.CollisionObject,
              margin: float) -> list[Contact]:
        """Contacts of a pair apart by at most ``margin``: the manifold it would touch along.

        FCL's distance query gives one pair of nearest points, which for two parallel faces is
        an arbitrary corner. To get the whole contact patch, ``o2`` is moved towards ``o1`` along
        the separating direction until they overlap by a sliver, the overlap's contact points
        are taken from FCL, and each point's gap is what it lacked of that overlap.
        """
        dres = fcl.DistanceResult()
        d = fcl.distance(o1, o2, self._distance_request, dres)
        if d > margin:
            return []
        p1, p2 = (np.array(p, dtype=float) for p in dres.nearest_points)
        n = p2 - p1
        norm = float(np.linalg.norm(n))
        sliver = 1e-4
        t2 = np.array(o2.getTranslation(), dtype=float)
        if norm < 1e-9 or d <= 0.0:
            # Touching exactly: the nearest points coincide and give no direction. Probe one:
            # nudge o2 towards o1 along the line between them and read FCL's contact normal.
            guess = t2 - np.array(o1.getTranslation(), dtype=float)
            guess /= max(float(np.linalg.norm(guess)), 1e-12)
            probe = fcl.CollisionResult()
            o2.setTranslation(t2 - guess * sliver)
            try:
                fcl.collide(o1, o2, self._request, probe)
            finally:
                o2.setTranslation(t2)
            if not probe.contacts:
                return []
            n = np.array(probe.contacts[0].normal, dtype=float)
            d = 0.0
        else:
            n /= norm
        shift = n * (d + sliver)
        o2.setTranslation(t2 - shift)
        result = fcl.CollisionResult()
        try:
            touching = fcl.collide(o1, o2, self._request, result)
        finally:
            o2.setTranslation(t2)
        if not touching:
            return [Contact(kind, a, b, (p1 + p2) / 2, n, -float(d))]
        out = []
        for c in result.contacts:
            gap = d + sliver - float(c.penetration_depth)
            if gap <= margin:
                # the point on o1's side, back where o2 really is: half the shift undone
                out.append(Contact(kind, a, b, np.array(c.pos, dtype=float) + shift / 2, n, -gap))
        return out or [Contact(kind, a, b, (p1 + p2) / 2, n, -float(d))]

    def fixed_collides(self, q: np.ndarray) -> bool | None:
        """No all-pairs fast path here (see :meth:`all_collides`)."""
        return None

    def links_near_objects(self, q: np.ndarray, margin: float) -> bool | None:
        """No all-pairs fast path here (see :meth:`all_collides`)."""
        return None

    def all_collides(self, q: np.ndarray) -> bool | None:
        """No all-pairs fast path here: the world tests its candidate pairs one by one."""
        return None
