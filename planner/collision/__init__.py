"""Collision and contact queries on a state: the arm's configuration plus every object's pose.

A state is valid (in the free state space X_free of the paper, Sec. II-A) when

* the arm is within its joint limits,
* nothing penetrates anything else by more than ``penetration_tolerance``: arm links
  against the table, static obstacles and movable objects; movable objects against each
  other and against obstacles; arm links against non-adjacent arm links;
* every movable object's centre of mass is over the table top, ``edge_margin`` (2.5 cm) inside
  its edge: an object balanced on the edge tips over it.

Touching (zero depth) is valid: manipulation needs contact. Movable objects stand on the
table, so object–table contact is not a collision.

Geometry: arm links come from the robot's Pinocchio collision model (primitive shapes, or
meshes as their convex hull), objects and obstacles from the scene. The pair queries run in
Pinocchio's collision API (coal, C++: :mod:`.coal_pairs`); plans recorded with python-fcl replay
with python-fcl (:mod:`.fcl_pairs`), as they were made (:class:`CollisionBackend`).

Which pairs are tested: validity of the arm is one C++ call over all its pairs (coal); contact
queries, the description of violations and the object-only pairs go through a vectorised broad
phase (numpy bounding spheres against axis-aligned boxes) that sends only pairs that may touch to
the narrow phase, one pair per call.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import pinocchio as pin

from ..errors import RobotModelError
from ..scene import Scene, build_robot
from ..scene.robot import LinkShape, PrimitiveKind, Robot, link_shape
from ..scene.shapes import load_mesh
from ..util import sin_cos
from .types import (DEFAULT_EDGE_MARGIN, DEFAULT_PENETRATION_TOLERANCE, TOUCHING_DEPTH, CollisionBackend,
                    CollisionSettings, Contact, ContactKind, PatchEnds, Violation, ViolationKind)

__all__ = ["CollisionBackend", "CollisionSettings", "PatchEnds", "ContactKind", "ViolationKind", "Contact", "Violation",
           "CollisionWorld", "DEFAULT_PENETRATION_TOLERANCE", "DEFAULT_EDGE_MARGIN", "TOUCHING_DEPTH"]

_LINK_OBJECT, _OBJECT_OBJECT, _LINK_TABLE = ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBJECT, ContactKind.LINK_TABLE
_LINK_OBSTACLE, _OBJECT_OBSTACLE, _LINK_LINK = ContactKind.LINK_OBSTACLE, ContactKind.OBJECT_OBSTACLE, ContactKind.LINK_LINK
_OBJECT_ONLY = (_OBJECT_OBJECT, _OBJECT_OBSTACLE)


def _bounding_radius(shape: LinkShape | None, where: str) -> float:
    """The radius (m) of a sphere about a link geometry's origin that holds it, for the broad phase."""
    if shape is None:
        raise RobotModelError(None, f"collision geometry of {where} has an unsupported type")
    if shape.kind is PrimitiveKind.SPHERE:
        return shape.radius
    if shape.kind is PrimitiveKind.CYLINDER:
        return math.hypot(shape.radius, shape.half_length)
    if shape.kind is PrimitiveKind.CAPSULE:
        return shape.radius + shape.half_length
    if shape.kind is PrimitiveKind.BOX:
        return float(np.linalg.norm(np.asarray(shape.half_extents, dtype=float)))
    try:
        mesh = load_mesh(shape.mesh_path)
    except Exception as exc:
        raise RobotModelError(shape.mesh_path, f"cannot load the mesh of {where} ({exc})") from None
    return float(np.max(np.linalg.norm(mesh.vertices * np.asarray(shape.mesh_scale, dtype=float), axis=1)))


class CollisionWorld:
    """The collision geometry of one scene, answering validity and contact queries on states.

    A state is ``(q, poses)``: ``q`` the arm configuration ``(nq,)``, ``poses`` the movable
    objects' poses ``(M, 3)`` as ``[x, y, θ]`` in the world, in the scene's object order.

    The narrow phase holds one solid per arm collision geometry, movable object, obstacle and
    the table (a solid box from the floor to the table top). Queries move them; the scene
    itself is never changed.
    """

    def __init__(self, scene: Scene, robot: Robot | None = None, settings: CollisionSettings = CollisionSettings()) -> None:
        self.scene = scene
        self.robot = robot if robot is not None else build_robot(scene)
        self.settings = settings
        self._tol = float(settings.penetration_tolerance)
        self._data = self.robot.model.createData()  # the world's own: other users of robot.data cannot move it
        self._build_robot_geometry()
        self._build_statics()
        self._build_objects()
        if settings.backend == CollisionBackend.FCL:
            from .fcl_pairs import FclPairs

            self._pairs: FclPairs | CoalPairs = FclPairs(self)
        else:
            from .coal_pairs import CoalPairs

            self._pairs = CoalPairs(self)

    # ------------------------------------------------------------------ construction
    def _build_robot_geometry(self) -> None:
        robot = self.robot
        model = robot.model
        joints, placements, radii, links = [], [], [], []
        for g in robot.collision_model.geometryObjects:
            link = model.frames[g.parentFrame].name
            radii.append(_bounding_radius(link_shape(g), f"link {link!r}"))
            joints.append(g.parentJoint)
            placements.append(g.placement.homogeneous)
            links.append(link)
        self.link_geometry_names: tuple[str, ...] = tuple(links)
        self._link_joint = np.array(joints, dtype=int)
        self._link_placement = np.array(placements).reshape(-1, 4, 4)
        self._link_radius = np.array(radii, dtype=float)
        # Self-collision pairs: geometries on different, non-adjacent bodies not disabled.
        parents = list(model.parents)
        disabled = {frozenset(p) for p in robot.disable_collisions}
        pairs = []
        for i in range(len(links)):
            for j in range(i + 1, len(links)):
                ji, jj = joints[i], joints[j]
                if ji == jj or parents[ji] == jj or parents[jj] == ji:
                    continue
                if frozenset((links[i], links[j])) in disabled or links[i] == links[j]:
                    continue
                pairs.append((i, j))
        self._self_pairs = np.array(pairs, dtype=int).reshape(-1, 2)

    def _build_statics(self) -> None:
        scene = self.scene
        table = scene.table
        sx, sy = table.size
        names, lo, hi = ["table"], [], []
        lo.append([table.position[0] - sx / 2, table.position[1] - sy / 2, 0.0])
        hi.append([table.position[0] + sx / 2, table.position[1] + sy / 2, table.height])
        for ob in scene.obstacles:
            geometry = ob.geometry()
            s, c = sin_cos(ob.pose[3], self.settings.portable_math)
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            t = np.asarray(ob.pose[:3], dtype=float)
            corners = geometry.mesh.vertices @ R.T + t
            lo.append(corners.min(axis=0))
            hi.append(corners.max(axis=0))
            names.append(ob.name)
        self.static_names: tuple[str, ...] = tuple(names)
        self._static_lo = np.array(lo, dtype=float)
        self._static_hi = np.array(hi, dtype=float)

    def _build_objects(self) -> None:
        scene = self.scene
        geoms = [o.geometry() for o in scene.objects]
        self.object_names: tuple[str, ...] = scene.object_names
        M = len(geoms)
        self._obj_offset = np.array([g.collision_offset for g in geoms], dtype=float).reshape(M, 3)
        self._obj_box_center = np.array([g.box_center for g in geoms], dtype=float).reshape(M, 3)
        self._obj_half = np.array([g.half_extents for g in geoms], dtype=float).reshape(M, 3)
        self._obj_com = np.array([g.com_xy for g in geoms], dtype=float).reshape(M, 2)
        self._obj_pairs = np.array([(i, j) for i in range(M) for j in range(i + 1, M)], dtype=int).reshape(-1, 2)
        self._table_z = scene.table.height
        # Where an object's centre of mass may be: over the table, the edge margin inside its edge.
        self._table_edge_lo = np.asarray(scene.table.position) - np.asarray(scene.table.size) / 2
        self._table_edge_hi = np.asarray(scene.table.position) + np.asarray(scene.table.size) / 2
        margin = float(self.settings.edge_margin)
        self._table_lo, self._table_hi = self._table_edge_lo + margin, self._table_edge_hi - margin
        # Preallocated hot-path arrays: joint poses, bounding boxes of statics then objects.
        self._H_joint = np.tile(np.eye(4), (self.robot.model.njoints, 1, 1))
        self._H_joint[0] = self._data.oMi[0].homogeneous
        self._link_centre_h = self._link_placement[:, :, 3].copy()
        self._link_radius2 = self._link_radius ** 2
        # Self-collision reach as a (G, G) matrix; -1 where a pair is never checked.
        G = len(self.link_geometry_names)
        self._self_mask = np.zeros((G, G), dtype=bool)
        self._self_mask[self._self_pairs[:, 0], self._self_pairs[:, 1]] = True
        self._self_reach = np.where(self._self_mask, (self._link_radius[:, None] + self._link_radius[None]) ** 2, -1.0)
        self._lower_list = (self.robot.lower - 1e-9).tolist()
        self._upper_list = (self.robot.upper + 1e-9).tolist()
        self._box_lo = np.vstack([self._static_lo, np.zeros((M, 3))])
        self._box_hi = np.vstack([self._static_hi, np.zeros((M, 3))])
        self._box_centre = (self._box_lo + self._box_hi) / 2
        self._box_half = (self._box_hi - self._box_lo) / 2
        self._poses_key: bytes | None = None
        self._q_key: bytes | None = None
        self._inflated: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self._centres = np.zeros((G, 3))
        self._centres_key: bytes | None = None
        self._last_poses: np.ndarray | None = None
        self._obj_R = np.tile(np.eye(3), (M, 1, 1))
        self._obj_base = np.zeros((M, 3))
        self._obj_base[:, 2] = self._table_z
        self._obj_t = np.zeros((M, 3))
        self._object_pairs_near: list[tuple[ContactKind, int, int]] | None = []
        self._object_pairs_margin: dict[float, list[tuple[str, int, int]]] = {}
        # (kind, i, j, margin, patches) -> (depth, contacts) of object-only pairs at the current poses
        self._object_contacts: dict[tuple, tuple[float, list[Contact]]] = {}
        self._object_violations: list[Violation] | None = None
        self._off_table = np.zeros(0, dtype=int)
        self._com = np.zeros((M, 2))  # the objects' centres of mass in the world (m)

    # ------------------------------------------------------------------ state update
    def _update_robot(self, q: np.ndarray) -> None:
        """Run forward kinematics into the world's own data (cached on the value of ``q``).

        A validity check right after a contact query at the same configuration (a pushing step)
        runs it once.
        """
        key = q.tobytes()
        if key == self._q_key:
            return
        pin.forwardKinematics(self.robot.model, self._data, q)
        self._q_key = key
        self._pairs.moved_arm()

    def _link_centres(self) -> np.ndarray:
        """The arm geometries' bounding-sphere centres (G, 3) at the current configuration (and the joint poses)."""
        if self._centres_key != self._q_key:
            oMi = self._data.oMi
            H = self._H_joint
            H[1:] = [oMi[j].homogeneous for j in range(1, len(H))]
            self._centres = np.einsum("gij,gj->gi", H[self._link_joint], self._link_centre_h)[:, :3]
            self._centres_key = self._q_key
        return self._centres

    def _update_objects(self, poses: np.ndarray) -> None:
        """Place the objects' geometry and bounding boxes for ``poses`` (cached on their value).

        Only objects whose pose changed since the last call are recomputed and moved: a
        pushing step usually moves one or two objects and leaves the rest bit for bit.
        """
        key = poses.tobytes()
        if key == self._poses_key:
            return
        S = len(self.static_names)
        if self._last_poses is None or self._last_poses.shape != poses.shape:
            changed = list(range(len(poses)))
        else:
            changed = np.nonzero((poses != self._last_poses).any(axis=1))[0].tolist()
        # With python-fcl (plans recorded with it, replayed bit for bit) many moved objects are
        # placed in numpy, as then. With coal every object is placed from its own pose in plain
        # floats: numpy's arithmetic differs from it in the last bit, and which path ran depended
        # on how many objects the previous query had moved, so a plan's replay could part from its
        # search (coal's GJK turns a last-bit difference into 1e-10 m, and chaos does the rest).
        if len(changed) > 2 and self.settings.backend == CollisionBackend.FCL:
            self._place_objects_vectorised(poses, S)
        else:
            self._place_objects_one_by_one(poses, changed, S)
        self._pairs.moved_objects(changed)
        self._last_poses = poses.copy()
        self._object_pairs_near = None  # found when first asked for (a valid state never asks)
        self._object_pairs_margin = {}
        self._object_contacts = {}
        self._object_violations = None
        self._poses_key = key

    def _near_object_pairs(self) -> list[tuple[ContactKind, int, int]]:
        """Object-object and object-obstacle pairs whose boxes overlap at the current poses (once per poses)."""
        if self._object_pairs_near is None:
            S, lo, hi = len(self.static_names), self._box_lo, self._box_hi
            pairs: list[tuple[ContactKind, int, int]] = []
            if len(self._obj_pairs):
                a, b = self._obj_pairs[:, 0], self._obj_pairs[:, 1]
                olo, ohi = lo[S:], hi[S:]
                overlap = ((olo[a] <= ohi[b]) & (olo[b] <= ohi[a])).all(axis=1)
                pairs += [(_OBJECT_OBJECT, int(a[k]), int(b[k])) for k in np.nonzero(overlap)[0]]
            if S > 1:
                overlap = ((lo[S:, None] <= hi[None, 1:S]) & (lo[None, 1:S] <= hi[S:, None])).all(axis=2)
                pairs += [(_OBJECT_OBSTACLE, int(m), int(k) + 1) for m, k in zip(*np.nonzero(overlap))]
            self._object_pairs_near = pairs
        return self._object_pairs_near

    def _place_objects_vectorised(self, poses: np.ndarray, S: int) -> None:
        """Boxes, placements and the table-edge test of every object, in numpy (many moved)."""
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        R = self._obj_R
        R[:, 0, 0] = c
        R[:, 0, 1] = -s
        R[:, 1, 0] = s
        R[:, 1, 1] = c
        base = self._obj_base
        base[:, :2] = poses[:, :2]
        centre = np.einsum("mij,mj->mi", R, self._obj_box_center) + base
        half = np.einsum("mij,mj->mi", np.abs(R), self._obj_half)
        self._box_centre[S:] = centre
        self._box_half[S:] = half
        np.subtract(centre, half, out=self._box_lo[S:])
        np.add(centre, half, out=self._box_hi[S:])
        com = np.einsum("mij,mj->mi", R[:, :2, :2], self._obj_com) + poses[:, :2]
        self._com[:] = com
        self._off_table = np.nonzero(((com < self._table_lo) | (com > self._table_hi)).any(axis=1))[0]
        self._obj_t[:] = np.einsum("mij,mj->mi", R, self._obj_offset) + base

    def _place_objects_one_by_one(self, poses: np.ndarray, changed: list[int], S: int) -> None:
        """The same for the moved objects, each from its own pose in plain floats, stored row by row at once."""
        z = self._table_z
        off = set(self._off_table.tolist())
        (tx0, ty0), (tx1, ty1) = self._table_lo.tolist(), self._table_hi.tolist()
        if not changed:
            return
        box_centre, obj_half, obj_com, obj_offset = self._obj_box_center, self._obj_half, self._obj_com, self._obj_offset
        rot, centres, halves, los, his, coms, ts = [], [], [], [], [], [], []
        for i, (x, y, th) in zip(changed, poses[changed].tolist()):
            c, s = math.cos(th), math.sin(th)
            rot.append(((c, -s), (s, c)))
            bx, by, bz = box_centre[i].tolist()
            hx, hy, hz = obj_half[i].tolist()
            ac, as_ = abs(c), abs(s)
            cx, cy, cz = c * bx - s * by + x, s * bx + c * by + y, bz + z
            ex, ey = ac * hx + as_ * hy, as_ * hx + ac * hy
            centres.append((cx, cy, cz))
            halves.append((ex, ey, hz))
            los.append((cx - ex, cy - ey, cz - hz))
            his.append((cx + ex, cy + ey, cz + hz))
            mx, my = obj_com[i].tolist()
            com_x, com_y = x + c * mx - s * my, y + s * mx + c * my
            coms.append((com_x, com_y))
            inside = tx0 <= com_x <= tx1 and ty0 <= com_y <= ty1
            (off.discard if inside else off.add)(i)
            ox, oy, oz = obj_offset[i].tolist()
            ts.append((c * ox - s * oy + x, s * ox + c * oy + y, oz + z))
        rows = np.asarray(changed, dtype=int)
        self._obj_R[rows, :2, :2] = rot
        self._box_centre[S + rows] = centres
        self._box_half[S + rows] = halves
        self._box_lo[S + rows] = los
        self._box_hi[S + rows] = his
        self._com[rows] = coms
        self._obj_t[rows] = ts
        self._off_table = np.array(sorted(off), dtype=int)

    def _names(self, kind: ContactKind, i: int, j: int) -> tuple[str, str]:
        """The two bodies' names of a pair."""
        if kind is _LINK_LINK:
            return self.link_geometry_names[i], self.link_geometry_names[j]
        if kind is _LINK_TABLE or kind is _LINK_OBSTACLE:
            return self.link_geometry_names[i], self.static_names[j]
        if kind is _LINK_OBJECT:
            return self.link_geometry_names[i], self.object_names[j]
        if kind is _OBJECT_OBJECT:
            return self.object_names[i], self.object_names[j]
        return self.object_names[i], self.static_names[j]

    def _off_table_violations(self, edge_margin: float | None = None) -> list[Violation]:
        """Objects whose centre of mass is off the table or within the edge margin (the world's, or ``edge_margin``)."""
        if edge_margin is None or edge_margin == self.settings.edge_margin:
            off, margin = self._off_table, self.settings.edge_margin
        else:
            off, margin = self._outside(edge_margin), edge_margin
        detail = f"or within {margin * 100:g} cm of its edge" if margin > 0 else ""
        return [Violation(ViolationKind.OFF_TABLE, self.object_names[m], "table", detail=detail) for m in off]

    def _outside(self, edge_margin: float) -> np.ndarray:
        """Indices of the objects whose centre of mass is off the table shrunk by ``edge_margin``."""
        lo, hi = self._table_edge_lo + edge_margin, self._table_edge_hi - edge_margin
        return np.nonzero(((self._com < lo) | (self._com > hi)).any(axis=1))[0]

    def _object_only_violations(self) -> list[Violation]:
        """Violations among objects and obstacles for the current poses (cached)."""
        if self._object_violations is None:
            found = []
            for kind, i, j in self._near_object_pairs():
                depth = self._pairs.depth(kind, i, j)
                if depth > self._tol:
                    found.append(Violation(kind, *self._names(kind, i, j), float(depth)))
            self._object_violations = found
        return self._object_violations

    # ------------------------------------------------------------------ candidate pairs
    def _links_near_boxes(self, cols, r2: np.ndarray) -> tuple[list[int], list[int]]:
        """``(g, b)`` index lists: arm geometry ``g``'s bounding sphere (radius² ``r2[g]``) meets box ``cols[b]``."""
        d = np.abs(self._link_centres()[:, None] - self._box_centre[cols])
        d -= self._box_half[cols]
        np.maximum(d, 0.0, out=d)
        near_g, near_b = np.nonzero(np.einsum("gbk,gbk->gb", d, d) < r2[:, None])
        return near_g.tolist(), near_b.tolist()

    def _robot_candidates(self, margin: float, objects_only: bool = False) -> list[tuple[ContactKind, int, int]]:
        """Return (kind, i, j) pairs involving the arm whose bounding volumes come within ``margin``.

        Each arm geometry's bounding sphere is tested against the axis-aligned boxes of the
        table, the obstacles and the objects, and against the spheres of the other geometries;
        with ``objects_only``, against the objects' boxes alone.
        """
        S = len(self.static_names)
        if objects_only:
            r2 = self._link_radius2 if margin == 0.0 else (self._link_radius + margin) ** 2
            return [(_LINK_OBJECT, g, m) for g, m in zip(*self._links_near_boxes(slice(S, None), r2))]
        if margin == 0.0:
            r2, reach = self._link_radius2, self._self_reach
        else:
            cached = self._inflated.get(margin)
            if cached is None:
                r = self._link_radius + margin
                cached = (r * r, np.where(self._self_mask, (r[:, None] + r[None] - margin) ** 2, -1.0))
                self._inflated[margin] = cached
            r2, reach = cached
        out = [(_LINK_TABLE if b == 0 else _LINK_OBSTACLE if b < S else _LINK_OBJECT, g, b if b < S else b - S)
               for g, b in zip(*self._links_near_boxes(slice(None), r2))]
        if len(self._self_pairs):
            centres = self._link_centres()
            d = centres[:, None] - centres[None]
            ga, gb = np.nonzero(np.einsum("abk,abk->ab", d, d) < reach)
            out += [(_LINK_LINK, a, b) for a, b in zip(ga.tolist(), gb.tolist())]
        return out

    def _candidates(self, q: np.ndarray, poses: np.ndarray, margin: float, objects_only: bool = False,
                    no_links: bool = False) -> list[tuple[ContactKind, int, int]]:
        """Pairs whose bounding volumes come within ``margin``: the arm's (with ``objects_only``,
        against the objects alone; with ``no_links``, none), then those among objects and obstacles."""
        self._update_objects(poses)
        self._update_robot(q)
        out = [] if no_links else self._robot_candidates(margin, objects_only)
        if margin == 0.0:
            return out + self._near_object_pairs()
        cached = self._object_pairs_margin.get(margin)
        if cached is None:
            # Object-only pairs within a margin: widen the boxes (once per poses and margin).
            S, lo, hi = len(self.static_names), self._box_lo, self._box_hi
            olo, ohi = lo[S:] - margin, hi[S:] + margin
            cached = []
            if len(self._obj_pairs):
                a, b = self._obj_pairs[:, 0], self._obj_pairs[:, 1]
                overlap = np.all((olo[a] <= ohi[b]) & (olo[b] <= ohi[a]), axis=1)
                cached += [(_OBJECT_OBJECT, int(a[k]), int(b[k])) for k in np.nonzero(overlap)[0]]
            if S > 1:
                overlap = np.all((olo[:, None] <= hi[None, 1:S]) & (lo[None, 1:S] <= ohi[:, None]), axis=2)
                cached += [(_OBJECT_OBSTACLE, int(m), int(k) + 1) for m, k in zip(*np.nonzero(overlap))]
            self._object_pairs_margin[margin] = cached
        return out + cached

    # ------------------------------------------------------------------ public queries
    def _checked(self, q: Sequence[float], poses: Sequence[Sequence[float]]) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(q, dtype=float)
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        if q.shape != (self.robot.nq,):
            raise ValueError(f"q needs shape ({self.robot.nq},), got {q.shape}")
        if len(poses) != len(self.object_names):
            raise ValueError(f"poses needs shape ({len(self.object_names)}, 3), got {poses.shape}")
        return q, poses

    def _within_limits(self, q: np.ndarray) -> bool:
        """Whether every joint is within its limits (to 1e-9 rad), in plain floats."""
        return all(lo <= v <= hi for lo, v, hi in zip(self._lower_list, q.tolist(), self._upper_list))

    def violations(self, q: Sequence[float], poses: Sequence[Sequence[float]], *, first: bool = False,
                   edge_margin: float | None = None) -> list[Violation]:
        """Return every reason the state is invalid (empty when it is valid).

        With ``first=True`` return at the first reason found: the fast path of :meth:`is_valid`.
        Pairs are reported once per pair of bodies (links, objects), with the deepest penetration.
        ``edge_margin`` replaces the world's own (``CollisionSettings.edge_margin``) for this query.
        """
        q, poses = self._checked(q, poses)
        robot = self.robot
        found: dict[tuple[str, str, str], Violation] = {}
        if not self._within_limits(q):
            for k in np.nonzero((q < robot.lower - 1e-9) | (q > robot.upper + 1e-9))[0]:
                v = Violation(ViolationKind.JOINT_LIMIT, robot.joint_names[k], "",
                              detail=f"{q[k]:g} not in [{robot.lower[k]:g}, {robot.upper[k]:g}]")
                if first:
                    return [v]
                found[(v.kind, v.a, v.b)] = v
        self._update_objects(poses)
        for v in self._off_table_violations(edge_margin):
            if first:
                return [v]
            found[(v.kind, v.a, v.b)] = v
        if self._pairs.all_collides(q) is False:  # no pair penetrates: every pair at once, in C++ (coal)
            return list(found.values())
        for v in self._object_only_violations():
            if first:
                return [v]
            found[(v.kind, v.a, v.b)] = v
        self._update_robot(q)
        for kind, i, j in self._robot_candidates(0.0):
            depth = self._pairs.depth(kind, i, j)
            if depth > self._tol:
                a, b = self._names(kind, i, j)
                v = Violation(kind, a, b, float(depth))
                if first:
                    return [v]
                key = (kind, a, b)
                if key not in found or found[key].depth < depth:
                    found[key] = v
        return list(found.values())

    def arm_is_valid(self, q: Sequence[float]) -> bool:
        """Whether the arm alone is valid at ``q`` (nq,): within its joint limits, clear of the table,
        the obstacles and itself. The objects are not looked at (they stand at their start poses for
        the query, and penetrations with them are left out)."""
        arm_only = (ViolationKind.JOINT_LIMIT, ContactKind.LINK_TABLE, ContactKind.LINK_OBSTACLE, ContactKind.LINK_LINK)
        return not any(v.kind in arm_only for v in self.violations(q, self.scene.start_poses()))

    def edge_clearance(self, poses: Sequence[Sequence[float]]) -> float:
        """How far (m) inside the table's edge the centre of mass nearest it is, for objects at ``poses`` (M, 3);
        negative beyond the edge, infinite with no objects."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        if not len(poses):
            return math.inf
        self._update_objects(poses)
        return float(np.min(np.minimum(self._com - self._table_edge_lo, self._table_edge_hi - self._com)))

    def is_valid(self, q: Sequence[float], poses: Sequence[Sequence[float]], *, edge_margin: float | None = None) -> bool:
        """Return whether the state is in the free state space (see the module docstring).

        ``edge_margin`` replaces the world's own for this check (the planner's sampler asks with 0).
        """
        q, poses = self._checked(q, poses)
        if self._within_limits(q):
            self._update_objects(poses)
            if not len(self._off_table if edge_margin is None else self._outside(edge_margin)) \
                    and self._pairs.all_collides(q) is False:
                return True  # the common case, in one C++ call; anything else is judged as violations() does
        return not self.violations(q, poses, first=True, edge_margin=edge_margin)

    def first_violation(self, q: Sequence[float], poses: Sequence[Sequence[float]]) -> Violation | None:
        """Return one reason the state is invalid, or ``None`` when it is valid."""
        v = self.violations(q, poses, first=True)
        return v[0] if v else None

    def query(self, q: Sequence[float], poses: Sequence[Sequence[float]], *, margin: float,
              kinds: Sequence[ContactKind], touching_patches: bool = False) -> tuple[list[Contact], list[Violation]]:
        """Return ``(contacts, violations)`` of a state in one pass: what a physics step needs.

        ``contacts`` as :meth:`contacts` for the given ``kinds`` and ``margin``; ``violations``
        as :meth:`violations` (all of them). One forward kinematics, one broad phase.

        ``touching_patches``: pairs that touch give their whole contact patch instead of the
        collision library's points, of which there is often one: two boxes face to face then touch
        at a corner only, and the one pushed turns. With coal every pair within the margin gives
        its patch, whatever ``touching_patches`` says (coal computes patches itself; one point of a
        face-on-face contact made a central push turn the box and run into it); with python-fcl, a
        pair that overlaps by no more than :data:`TOUCHING_DEPTH` does when it is asked for.
        """
        q, poses = self._checked(q, poses)
        robot = self.robot
        found: list[Violation] = []
        if not self._within_limits(q):
            found += [Violation(ViolationKind.JOINT_LIMIT, robot.joint_names[k], "", detail=f"{q[k]:g}")
                      for k in np.nonzero((q < robot.lower - 1e-9) | (q > robot.upper + 1e-9))[0]]
        self._update_objects(poses)
        found += self._off_table_violations() + self._object_only_violations()
        out: list[Contact] = []
        deepest: dict[tuple[str, str, str], float] = {}
        margin = float(margin)
        pairs = self._pairs
        # With coal, the arm's pairs with the table, the obstacles and itself are judged in one C++
        # call first; when they are clear (nearly always), only link-object pairs need a broad phase.
        objects_only = (not any(k in kinds for k in (_LINK_TABLE, _LINK_OBSTACLE, _LINK_LINK))
                        and pairs.fixed_collides(q) is False)
        # And when no link comes within the margin of an object (a step in free space), in a second
        # C++ call: no arm pair is left to look at, and the numpy broad phase is skipped.
        no_links = objects_only and margin >= 0.0 and pairs.links_near_objects(q, margin) is False
        patches = touching_patches or self.settings.backend == CollisionBackend.COAL
        for kind, i, j in self._candidates(q, poses, margin, objects_only, no_links):
            wanted = kind in kinds
            if not wanted:
                if kind in _OBJECT_ONLY:
                    continue  # already in the object-only violations
                depth = pairs.depth(kind, i, j)
                if depth > self._tol:
                    key = (kind, *self._names(kind, i, j))
                    deepest[key] = max(deepest.get(key, 0.0), float(depth))
                continue
            a, b = self._names(kind, i, j)
            if kind in _OBJECT_ONLY:  # the poses alone decide them: once per poses (steps in free space)
                key = (kind, i, j, margin, patches)
                cached = self._object_contacts.get(key)
                if cached is None:
                    cached = self._object_contacts[key] = pairs.contacts(kind, i, j, a, b, margin, patches)
                out += cached[1]
                continue
            depth, contacts = pairs.contacts(kind, i, j, a, b, margin, patches)
            if depth > self._tol:
                key = (kind, a, b)
                deepest[key] = max(deepest.get(key, 0.0), float(depth))
            out += contacts
        found += [Violation(k[0], k[1], k[2], d) for k, d in deepest.items()]
        return out, found

    def moved_objects_violation(self, q: np.ndarray, poses: np.ndarray, moved: Sequence[int]) -> Violation | None:
        """Return a violation involving the objects in ``moved``, or ``None``.

        For the end of a physics step: the arm's own pairs (table, obstacles, itself, joint limits)
        at ``q`` were judged by :meth:`query` before the objects moved and cannot have changed;
        what remains are the moved objects against the arm, against each other, the obstacles
        and the table edge.
        """
        q, poses = self._checked(q, poses)
        self._update_objects(poses)
        if len(self._off_table):
            return self._off_table_violations()[0]
        # Nothing penetrates anywhere (one C++ call, coal): links left in objects that did not move
        # were judged before the step, so nothing involving the moved objects does either.
        if self._pairs.all_collides(q) is False:
            return None
        for v in self._object_only_violations():
            return v
        self._update_robot(q)
        cols = np.asarray(moved, dtype=int) + len(self.static_names)
        for g, m in zip(*self._links_near_boxes(cols, self._link_radius2)):
            i = int(moved[m])
            depth = self._pairs.depth(_LINK_OBJECT, g, i)
            if depth > self._tol:
                return Violation(_LINK_OBJECT, self.link_geometry_names[g], self.object_names[i], float(depth))
        return None

    def contacts(self, q: Sequence[float], poses: Sequence[Sequence[float]], *, margin: float = 0.0,
                 kinds: Sequence[ContactKind] | None = None) -> list[Contact]:
        """Return the contacts of a state: every pair touching, overlapping, or within ``margin``.

        An overlapping pair gives the collision library's contact points (coal: one; python-fcl: up
        to ``max_contacts``), each a :class:`Contact`; a pair apart by at most ``margin`` gives the
        points of the patch it would touch along, each with its (negative) gap as depth. ``kinds``
        limits the query to some contact kinds (e.g. ``(ContactKind.LINK_OBJECT,
        ContactKind.OBJECT_OBJECT)`` for pushing).
        """
        q, poses = self._checked(q, poses)
        out: list[Contact] = []
        for kind, i, j in self._candidates(q, poses, float(margin)):
            if kinds is not None and kind not in kinds:
                continue
            a, b = self._names(kind, i, j)
            out += self._pairs.contacts(kind, i, j, a, b, float(margin), False)[1]
        return out
