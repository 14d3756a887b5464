"""Collision and contact queries on a state: the arm's configuration plus every object's pose.

:class:`CollisionWorld` (:mod:`.world`) holds one scene's collision geometry and says whether a state is
in the free state space, and which contacts it has. Its broad phase (:mod:`.broad_phase`) is numpy; its
narrow phase is coal through Pinocchio (:mod:`.coal_pairs`, the default :class:`CollisionBackend`), or
python-fcl (:mod:`.fcl_pairs`) for the plan files recorded with it. :mod:`.types` holds the plain values:
settings, contact and violation kinds, contacts, violations.
"""

from .types import (DEFAULT_EDGE_MARGIN, DEFAULT_PENETRATION_TOLERANCE, TOUCHING_DEPTH, CollisionBackend,
                    CollisionSettings, Contact, ContactKind, PatchEnds, Violation, ViolationKind)
from .world import CollisionWorld

__all__ = ["CollisionBackend", "CollisionSettings", "PatchEnds", "ContactKind", "ViolationKind", "Contact", "Violation",
           "CollisionWorld", "DEFAULT_PENETRATION_TOLERANCE", "DEFAULT_EDGE_MARGIN", "TOUCHING_DEPTH"]
