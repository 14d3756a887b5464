"""Plain values of the collision queries: settings, contact and violation kinds, contacts, violations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..util import StrEnum

__all__ = ["CollisionBackend", "CollisionSettings", "PatchEnds", "ContactKind", "ViolationKind", "Contact", "Violation",
           "DEFAULT_PENETRATION_TOLERANCE", "DEFAULT_EDGE_MARGIN", "TOUCHING_DEPTH"]

DEFAULT_PENETRATION_TOLERANCE = 1e-3
"""Largest penetration depth (m) still counted as contact rather than collision."""
DEFAULT_EDGE_MARGIN = 0.025
"""How far (m) inside the table's edge an object's centre of mass must stay. Nearer, objects
tip over the edge in MuJoCo (``benchmarks/mujoco_edge_check.py`` finds where); 2.5 cm leaves room
for the 5 mm start-pose perturbation of the MuJoCo table. With the paper's model (margin 0) a plan
may park an object a fraction of a millimetre inside the edge, where MuJoCo drops it."""
TOUCHING_DEPTH = 1e-5
"""An overlap this shallow (m) counts as touching: :meth:`CollisionWorld.query` can give its whole patch."""


class CollisionBackend(StrEnum):
    """Which collision library answers the pair queries."""

    COAL = "coal"
    """Pinocchio's own collision API (coal, C++): the arm's geometries, the objects, the table and the
    obstacles in one ``pin.GeometryModel``; validity over every arm pair in one call, contacts with
    coal's contact patches. The default."""
    FCL = "fcl"
    """python-fcl, pair by pair from Python: the back end of plan files that record none, kept so
    that they replay bit for bit."""


class PatchEnds(StrEnum):
    """Which points stand for a contact patch's ends in the table plane, where several share one.

    The patch of two upright solids seen from above is a segment; its two ends carry every planar wrench it can.
    Where a face touches a face, each end is a vertical edge: several patch points at one plane point, at
    different heights (which matter for a link's motion there and for the height of an object's push).
    """

    MEAN = "mean"
    """Their mean: the middle of the edge's height, where a push over the face puts its resultant. Continuous in
    the state, so the same on every machine. The default."""
    FIRST = "first"
    """The first in coal's patch order (which of them is first turns on round-off): plan files of the
    reference engine that record no setting replay with it."""


@dataclass(frozen=True)
class CollisionSettings:
    """Settings of the validity check.

    Attributes:
        penetration_tolerance: penetration depth in metres up to which two bodies count as
            touching, not colliding (default 1 mm). Pushing steps leave small overlaps; the
            tolerance keeps them from making every contact state invalid.
        max_contacts: contact points python-fcl returns per pair (:attr:`CollisionBackend.FCL`).
        backend: the collision library (:class:`CollisionBackend`; coal by default).
        edge_margin: metres an object's centre of mass must stay inside the table's edge
            (:data:`DEFAULT_EDGE_MARGIN`); 0: anywhere over the table (the paper, and plan files
            that record no setting).
        patch_ends: the points that stand for a contact patch's ends (:class:`PatchEnds`).
        portable_math: obstacles placed with :func:`planner.util.sin_cos` (the same on every CPU), else libm's
            (``PhysicsSettings.portable_math``).
    """

    penetration_tolerance: float = DEFAULT_PENETRATION_TOLERANCE
    max_contacts: int = 4
    backend: CollisionBackend = CollisionBackend.COAL
    edge_margin: float = DEFAULT_EDGE_MARGIN
    patch_ends: PatchEnds = PatchEnds.MEAN
    portable_math: bool = True


class ContactKind(StrEnum):
    """Which kinds of bodies a contact (or a penetration) is between; the first body first."""

    LINK_OBJECT = "link-object"
    OBJECT_OBJECT = "object-object"
    LINK_TABLE = "link-table"
    LINK_OBSTACLE = "link-obstacle"
    OBJECT_OBSTACLE = "object-obstacle"
    LINK_LINK = "link-link"


class ViolationKind(StrEnum):
    """Why a state is not in the free state space, when it is not a penetration (which a
    :class:`Violation` gives as the :class:`ContactKind` of the pair)."""

    JOINT_LIMIT = "joint-limit"
    OFF_TABLE = "off-table"


@dataclass(frozen=True)
class Contact:
    """A contact between two bodies, in the world frame.

    Attributes:
        kind: the kinds of the two bodies.
        a, b: names of the two bodies (for ``link-object``: the link, then the object).
        point: (3,) a point of the contact.
        normal: (3,) unit normal pointing from ``a`` into ``b``.
        depth: penetration depth in metres (> 0 overlapping, 0 touching, < 0 the gap of a
            near pair within the query's margin).
    """

    kind: ContactKind
    a: str
    b: str
    point: np.ndarray
    normal: np.ndarray
    depth: float


@dataclass(frozen=True)
class Violation:
    """Why a state is not valid.

    Attributes:
        kind: what is wrong: the :class:`ContactKind` of a penetrating pair, or a :class:`ViolationKind`.
        a, b: the penetrating bodies' names (link, object, obstacle, ``"table"``); for a joint
            limit ``a`` is the joint and ``b`` empty; for an object off the table ``b`` is ``"table"``.
        depth: the penetration depth (m), for penetrations.
        detail: for a joint limit, its value and limits.
    """

    kind: ContactKind | ViolationKind
    a: str
    b: str
    depth: float = 0.0
    detail: str = ""

    def describe(self, tolerance: float = DEFAULT_PENETRATION_TOLERANCE) -> str:
        """Return a one-line, human-readable reason."""
        if self.kind == ViolationKind.JOINT_LIMIT:
            return f"joint {self.a} is outside its limits ({self.detail})"
        if self.kind == ViolationKind.OFF_TABLE:
            return f"object {self.a!r} has its centre of mass off the table" + (f" {self.detail}" if self.detail else "")
        names = {"link": "link", "object": "object", "table": "the table", "obstacle": "obstacle"}
        ka, kb = self.kind.split("-")
        left = f"{names[ka]} {self.a!r}"
        right = "the table" if kb == "table" else f"{names[kb]} {self.b!r}"
        return f"{left} penetrates {right} by {self.depth * 1000:.1f} mm (tolerance {tolerance * 1000:.1f} mm)"
