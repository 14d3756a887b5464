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
Pinocchio's collision API (coal, C++: :mod:`.coal_pairs`), the default back end; plans recorded with
python-fcl replay with python-fcl (:mod:`.fcl_pairs`), as they were made (:class:`CollisionBackend`).

Which pairs are tested: validity of the arm is one C++ call over all its pairs (coal); contact
queries, the description of violations and the object-only pairs go through a vectorised broad
phase (:mod:`.broad_phase`: numpy bounding spheres against axis-aligned boxes) that sends only pairs
that may touch to the narrow phase, one pair per call.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..scene import Scene
from ..scene.robot import Robot
from .broad_phase import BroadPhase
from .types import CollisionBackend, CollisionSettings, Contact, ContactKind, Violation, ViolationKind

__all__ = ["CollisionWorld"]

_LINK_OBJECT, _LINK_TABLE = ContactKind.LINK_OBJECT, ContactKind.LINK_TABLE
_LINK_OBSTACLE, _LINK_LINK = ContactKind.LINK_OBSTACLE, ContactKind.LINK_LINK
_OBJECT_ONLY = (ContactKind.OBJECT_OBJECT, ContactKind.OBJECT_OBSTACLE)


class CollisionWorld(BroadPhase):
    """The collision geometry of one scene, answering validity and contact queries on states.

    A state is ``(q, poses)``: ``q`` the arm configuration ``(nq,)``, ``poses`` the movable
    objects' poses ``(M, 3)`` as ``[x, y, θ]`` in the world, in the scene's object order.

    The narrow phase holds one solid per arm collision geometry, movable object, obstacle and
    the table (a solid box from the floor to the table top). Queries move them; the scene
    itself is never changed.
    """

    def __init__(self, scene: Scene, robot: Robot | None = None, settings: CollisionSettings = CollisionSettings()) -> None:
        super().__init__(scene, robot, settings)
        if settings.backend == CollisionBackend.FCL:
            from .fcl_pairs import FclPairs

            self._pairs = FclPairs(self)
        else:
            from .coal_pairs import CoalPairs

            self._pairs = CoalPairs(self)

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
        face-on-face contact would turn a centrally pushed box into the pusher); with python-fcl, a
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
