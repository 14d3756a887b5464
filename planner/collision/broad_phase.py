"""The collision world's broad phase: its bounding volumes placed at a state, and the pairs they may bring together.

Every arm collision geometry has a bounding sphere about its origin; the table, the obstacles and the
movable objects have axis-aligned boxes in the world. :class:`BroadPhase` places them for a state
``(q, poses)`` (forward kinematics into its own Pinocchio data; only the objects whose pose changed) and
lists the pairs whose volumes come within a margin, in numpy, for the narrow phase
(:mod:`.coal_pairs`, :mod:`.fcl_pairs`) to judge one by one. It also holds which objects' centres of mass
are off the table or within its edge margin at the current poses.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import RobotModelError
from ..scene import Scene, build_robot
from ..scene.link_shapes import LinkShape, PrimitiveKind, link_shape
from ..scene.robot import Robot
from ..scene.shapes import load_mesh
from ..util import sin_cos
from .types import CollisionBackend, CollisionSettings, Contact, ContactKind, Violation, ViolationKind

if TYPE_CHECKING:
    from .coal_pairs import CoalPairs
    from .fcl_pairs import FclPairs

__all__ = ["BroadPhase"]

_LINK_OBJECT, _OBJECT_OBJECT, _LINK_TABLE = ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBJECT, ContactKind.LINK_TABLE
_LINK_OBSTACLE, _OBJECT_OBSTACLE, _LINK_LINK = ContactKind.LINK_OBSTACLE, ContactKind.OBJECT_OBSTACLE, ContactKind.LINK_LINK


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


class BroadPhase:
    """The bounding volumes of one scene's bodies, placed at a state, and the candidate pairs they give.

    The base of :class:`~planner.collision.CollisionWorld`, which sets :attr:`_pairs`, the narrow phase: it is
    told when the arm or the objects move (``moved_arm``, ``moved_objects``) and reads the placements kept here
    (joint poses ``_H_joint``, object rotations ``_obj_R`` and translations ``_obj_t``).
    """

    _pairs: FclPairs | CoalPairs

    def __init__(self, scene: Scene, robot: Robot | None, settings: CollisionSettings) -> None:
        self.scene = scene
        self.robot = robot if robot is not None else build_robot(scene)
        self.settings = settings
        self._tol = float(settings.penetration_tolerance)
        self._data = self.robot.model.createData()  # the world's own: other users of robot.data cannot move it
        self._build_robot_geometry()
        self._build_statics()
        self._build_objects()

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
        pairs = robot.self_collision_pairs()   # on different, non-adjacent bodies, not disabled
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
        # With python-fcl, more than two moved objects are placed in numpy, the arithmetic its plan files
        # replay with bit for bit. With coal every moved object is placed from its own pose in plain floats,
        # however many moved: numpy's arithmetic differs from it in the last bit, coal's GJK turns a last-bit
        # difference into 1e-10 m, and a placement that hung on how many objects the previous query moved
        # would part a plan's replay from its search.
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
