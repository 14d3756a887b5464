"""The narrow phase through Pinocchio's own collision API (coal, C++).

Every body of the scene is one ``pin.GeometryObject`` of a single ``pin.GeometryModel``:

* the arm's collision geometries, on their joints (meshes as their convex hull, as in MuJoCo);
* the movable objects, on the universe, placed by their ``placement`` when their pose changes;
* the table (a solid box from the floor to the table top) and the obstacles, on the universe.

Geometry indices: the arm's ``[0, G)``, the objects' ``[G, G + M)``, the statics' after them
(the table first), so that every pair's first geometry is the first body of its
:class:`~.types.ContactKind` and coal's normals point from it into the second.

Two kinds of ``pin.GeometryData`` answer the queries:

* validity: every pair's ``security_margin`` is ``-penetration_tolerance``, so coal reports a
  collision exactly when a pair penetrates by more than the tolerance. Only the arm's pairs are
  active, so one ``pin.computeCollisions`` call judges the whole arm in C++;
* contacts within a margin (one data per margin): ``security_margin = margin``, so a pair closer
  than the margin is reported with its signed distance, normal and nearest points, and
  ``pin.computeContactPatch`` gives the patch it touches along (a box face on a box face: the
  overlap polygon; a box face on a cylinder's side: a segment).

coal's signed distance (``Contact.penetration_depth``) is positive apart and negative overlapping;
the :class:`~.types.Contact` depth here is its negative.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import coal
import numpy as np
import pinocchio as pin

from ..errors import RobotModelError
from ..scene.link_shapes import PrimitiveKind, link_hull, link_shape
from ..scene.shapes import ShapeKind
from ..util import sin_cos
from .types import Contact, ContactKind, PatchEnds

if TYPE_CHECKING:
    from .world import CollisionWorld

GJK_TOLERANCE = 1e-9
"""coal's GJK convergence tolerance (m) for separated pairs: distances and normals to about this (its
default, 1e-6, turns a face normal by 1e-6 rad and puts distances 1e-7 m off)."""
EPA_TOLERANCE = 1e-6
"""coal's EPA tolerance (m) for overlapping pairs, its default: tighter, it can fail to converge on a box against a
cylinder's side and return the vertical direction with the whole height as depth. Between polytopes it then stops
up to 1e-6 m short of the exact face."""
EPA_TOLERANCE_POLYTOPES = EPA_TOLERANCE
"""The same for pairs with no cylinder (boxes, hulls, spheres, capsules), where EPA converges at any tolerance. The
engine cross-checks (tests/test_engine_crosscheck.py) set it to 1e-9, the compiled engine's."""


_GUESS = np.array([1.0, 0.0, 0.0])
"""GJK's starting direction for every pair query from Python (see :meth:`CoalPairs._fresh`)."""


def _hull(vertices: np.ndarray) -> coal.ConvexBase:
    points = coal.StdVec_Vec3s()
    for v in np.asarray(vertices, dtype=float):
        points.append(v)
    return coal.Convex.convexHull(points, False, "")


def _link_geometry(g: pin.GeometryObject, where: str):
    shape = link_shape(g)
    if shape is None:
        raise RobotModelError(None, f"collision geometry of {where} has an unsupported type")
    if shape.kind is not PrimitiveKind.MESH:
        return g.geometry.clone()
    try:
        hull = link_hull(shape)
    except Exception as exc:
        raise RobotModelError(shape.mesh_path, f"cannot load the mesh of {where} ({exc})") from None
    return _hull(hull.vertices)


def _mean(points: list[np.ndarray]) -> np.ndarray:
    """The mean of world points (3,), in the order given."""
    if len(points) == 1:
        return points[0]
    total = np.zeros(3)
    for p in points:
        total = total + p
    return total / len(points)


def shape_geometry(kind: str, *args):
    """coal's solid for a scene shape's ``(kind, *args)``: a box's sides, a cylinder's radius and height, a hull's vertices."""
    if kind is ShapeKind.BOX:
        return coal.Box(*args)
    if kind is ShapeKind.CYLINDER:
        return coal.Cylinder(*args)
    return _hull(args[0])


class CoalPairs:
    """Pair queries of one :class:`~planner.collision.CollisionWorld` through Pinocchio and coal."""

    def __init__(self, world: CollisionWorld) -> None:
        self.world = world
        robot, scene = world.robot, world.scene
        model = robot.model
        gm = pin.GeometryModel()
        for g in robot.collision_model.geometryObjects:
            where = f"link {model.frames[g.parentFrame].name!r}"
            gm.addGeometryObject(pin.GeometryObject(g.name, g.parentJoint, g.parentFrame, g.placement, _link_geometry(g, where)))
        G = gm.ngeoms
        self._object_ids = []
        for o in scene.objects:
            geometry = o.geometry()
            self._object_ids.append(gm.addGeometryObject(
                pin.GeometryObject(f"object:{o.name}", 0, 0, pin.SE3.Identity(), shape_geometry(*geometry.shape_args))))
        table = scene.table
        sx, sy = table.size
        self._static_ids = [gm.addGeometryObject(pin.GeometryObject(
            "static:table", 0, 0, pin.SE3(np.eye(3), np.array([table.position[0], table.position[1], table.height / 2])),
            coal.Box(sx, sy, table.height)))]
        for ob in scene.obstacles:
            geometry = ob.geometry()
            s, c = sin_cos(ob.pose[3], world.settings.portable_math)
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            centre = R @ geometry.collision_offset + np.asarray(ob.pose[:3], dtype=float)
            self._static_ids.append(gm.addGeometryObject(pin.GeometryObject(
                f"static:{ob.name}", 0, 0, pin.SE3(R, centre), shape_geometry(*geometry.shape_args))))
        # Every pair a query may ask for, by (kind, i, j) in the world's numbering.
        M, S = len(self._object_ids), len(self._static_ids)
        pairs: list[tuple[ContactKind, int, int, int, int]] = []
        for g in range(G):
            pairs += [(ContactKind.LINK_TABLE if s == 0 else ContactKind.LINK_OBSTACLE, g, s, g, self._static_ids[s])
                      for s in range(S)]
            pairs += [(ContactKind.LINK_OBJECT, g, m, g, self._object_ids[m]) for m in range(M)]
        pairs += [(ContactKind.LINK_LINK, int(i), int(j), int(i), int(j)) for i, j in world._self_pairs]
        pairs += [(ContactKind.OBJECT_OBJECT, a, b, self._object_ids[a], self._object_ids[b])
                  for a in range(M) for b in range(a + 1, M)]
        pairs += [(ContactKind.OBJECT_OBSTACLE, m, s, self._object_ids[m], self._static_ids[s])
                  for m in range(M) for s in range(1, S)]
        self.pair_id: dict[tuple[ContactKind, int, int], int] = {}
        self._curved: list[bool] = []
        for k, (kind, i, j, gi, gj) in enumerate(pairs):
            gm.addCollisionPair(pin.CollisionPair(gi, gj))
            self.pair_id[(kind, i, j)] = k
            self._curved.append(any(isinstance(gm.geometryObjects[g].geometry, coal.Cylinder) for g in (gi, gj)))
        self.model, self.gm = model, gm
        self._data = world._data
        self._objects = [gm.geometryObjects[k] for k in self._object_ids]
        self._tol = float(world.settings.penetration_tolerance)
        self._patch_mean = world.settings.patch_ends == PatchEnds.MEAN
        self._requests: dict[int, list] = {}
        self._valid = self._geometry_data(-self._tol)  # pair by pair (computeCollision ignores activity)
        # Validity in one call: every pair, with a data and a broad phase of its own (sweep and
        # prune: of coal's managers the fastest on these scenes, ahead of the dynamic AABB tree and
        # of all pairs without one).
        self._all = self._geometry_data(-self._tol)
        self._all_data = model.createData()
        self._all_manager = pin.BroadPhaseManager_SSaPCollisionManager(model, gm, self._all)
        # The same for the arm's pairs that pushing does not resolve: against the table, the
        # obstacles and itself (a pushing step's query needs these judged, and contacts only
        # between links and objects).
        self._fixed = self._geometry_data(-self._tol, (ContactKind.LINK_TABLE, ContactKind.LINK_OBSTACLE,
                                                        ContactKind.LINK_LINK))
        self._fixed_data = model.createData()
        self._fixed_manager = pin.BroadPhaseManager_SSaPCollisionManager(model, gm, self._fixed)
        self._near: dict[float, pin.GeometryData] = {}
        self._links_near: dict[float, tuple] = {}
        self._synced: dict[int, int] = {}
        self._version = 0

    def _geometry_data(self, security_margin: float, kinds: tuple[ContactKind, ...] | None = None) -> pin.GeometryData:
        """A data whose requests have ``security_margin``; with ``kinds``, only their pairs active (for the managers)."""
        gd = pin.GeometryData(self.gm)
        if kinds is not None:
            for (kind, _, _), k in self.pair_id.items():
                if kind not in kinds:
                    gd.deactivateCollisionPair(k)
        for request, curved in zip(gd.collisionRequests, self._curved):
            request.security_margin = security_margin
            request.enable_contact = True
            request.num_max_contacts = 1
            request.gjk_tolerance = GJK_TOLERANCE
            request.epa_tolerance = EPA_TOLERANCE if curved else EPA_TOLERANCE_POLYTOPES
        self._requests[id(gd)] = list(gd.collisionRequests)
        return gd

    def _fresh(self, gd: pin.GeometryData, k: int) -> None:
        """Forget what pair ``k`` cached from its last query: its GJK starting guess.

        Pinocchio keeps each pair's last separating direction in its request, and GJK starts from it
        (whatever ``gjk_initial_guess`` says); GJK stops within its tolerance, so where it stops
        depends on where it started, and the answer (to ~1e-10 m) on the pair's history. Plans must
        replay to the bit: every Python-side query starts from the same guess.
        """
        self._requests[id(gd)][k].cached_gjk_guess = _GUESS

    def _sync(self, gd: pin.GeometryData) -> pin.GeometryData:
        """Bring a data's placements up to the world's state (one C++ call when it changed)."""
        if self._synced.get(id(gd)) != self._version:
            pin.updateGeometryPlacements(self.model, self._data, self.gm, gd)
            self._synced[id(gd)] = self._version
        return gd

    # ------------------------------------------------------------------ placement
    def moved_arm(self) -> None:
        """The world's forward kinematics (its own ``pin.Data``) changed."""
        self._version += 1

    def moved_objects(self, changed: list[int]) -> None:
        """Objects ``changed`` have new placements in the world's ``_obj_R`` / ``_obj_t``."""
        w = self.world
        for i in changed:
            self._objects[i].placement = pin.SE3(w._obj_R[i], w._obj_t[i])
        self._version += 1

    # ------------------------------------------------------------------ queries
    def all_collides(self, q: np.ndarray) -> bool:
        """Whether any pair (the arm against everything and itself, objects against objects and
        obstacles) penetrates beyond the tolerance at ``q``, the objects where they were last placed.

        One C++ call: forward kinematics into a data of its own, placements, coal's sweep-and-prune
        broad phase and the narrow phase of the pairs it passes, stopping at the first collision.
        """
        return pin.computeCollisions(self.model, self._all_data, self._all_manager, q, True)

    def fixed_collides(self, q: np.ndarray) -> bool:
        """Whether the arm penetrates the table, an obstacle or itself beyond the tolerance at ``q`` (one C++ call)."""
        return pin.computeCollisions(self.model, self._fixed_data, self._fixed_manager, q, True)

    def links_near_objects(self, q: np.ndarray, margin: float) -> bool:
        """Whether any arm geometry comes within ``margin`` (m, >= 0) of any object at ``q`` (one C++ call).

        The objects where they were last placed. coal's sweep-and-prune manager honours each pair's
        security margin, as ``distance < margin`` from ``pin.computeDistances`` would judge it. A step
        in free space needs nothing more: no link-object pair can give a contact.
        """
        entry = self._links_near.get(margin)
        if entry is None:
            gd = self._geometry_data(margin, (ContactKind.LINK_OBJECT,))
            entry = self._links_near[margin] = (self.model.createData(), pin.BroadPhaseManager_SSaPCollisionManager(
                self.model, self.gm, gd), gd)
        data, manager, _ = entry
        return pin.computeCollisions(self.model, data, manager, q, True)

    def depth(self, kind: ContactKind, i: int, j: int) -> float:
        """The penetration of a pair (m) when it exceeds the tolerance, else -1."""
        k = self.pair_id[(kind, i, j)]
        gd = self._sync(self._valid)
        self._fresh(gd, k)
        if not pin.computeCollision(self.gm, gd, k):
            return -1.0
        return -gd.collisionResults[k].getContact(0).penetration_depth

    def contacts(self, kind: ContactKind, i: int, j: int, a: str, b: str, margin: float,
                 patches: bool) -> tuple[float, list[Contact]]:
        """``(depth, contacts)`` of a pair overlapping or within ``margin``; depth -inf and none when farther.

        Each contact is a point of the pair's contact patch on the first body, with the pair's
        normal and depth; without ``patches``, an overlapping pair gives coal's one contact point.
        """
        gd = self._near.get(margin)
        if gd is None:
            gd = self._near[margin] = self._geometry_data(margin)
        k = self.pair_id[(kind, i, j)]
        self._sync(gd)
        self._fresh(gd, k)
        if not pin.computeCollision(self.gm, gd, k):
            return -math.inf, []
        c = gd.collisionResults[k].getContact(0)
        depth = -c.penetration_depth
        normal = c.normal
        if not patches and depth > 0.0:
            return depth, [Contact(kind, a, b, c.pos, normal, depth)]
        pin.computeContactPatch(self.gm, gd, k)
        result = gd.contactPatchResults[k]
        patch = result.getContactPatch(0) if result.numContactPatches() else None
        if patch is None or patch.size() == 0:
            return depth, [Contact(kind, a, b, c.pos, normal, depth)]
        points = [patch.getPointShape1(p) for p in range(patch.size())]
        if len(points) > 1:
            # In the table plane the patch of two upright solids is a segment (a face on a face: the
            # overlap polygon seen from above) or a point: its two ends carry every planar wrench the
            # patch can, so the other points only enlarge the quasistatic problem. Ends closer than a
            # micron (a vertical segment on a cylinder's side) are one point. Points that share an end
            # (a face's vertical edge) give their mean, or the first of them (PatchEnds).
            tx, ty = -float(normal[1]), float(normal[0])
            along = [tx * p[0] + ty * p[1] for p in points]
            lo, hi = along.index(min(along)), along.index(max(along))
            if self._patch_mean:
                ends = [_mean([p for p, t in zip(points, along) if abs(t - along[k]) <= 1e-9]) for k in (lo, hi)]
            else:
                ends = [points[lo], points[hi]]
            points = [ends[0]] if along[hi] - along[lo] < 1e-6 else ends
        return depth, [Contact(kind, a, b, p, normal, depth) for p in points]
