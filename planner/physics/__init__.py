"""Quasistatic planar pushing: the physics inside the planner (the paper's Sec. III-A).

* :class:`LimitSurface`: an object's ellipsoidal limit surface (characteristic length ``c``).
* :class:`Contact`, :func:`object_twist`: one object pushed at any number of contacts, in its
  own frame; :func:`motion_cone_twist`: the closed form for a single contact.
* :func:`solve_quasistatic`: several objects, coupled through object–object contacts.
* :class:`PushingModel`: one physics step of the whole arm (:mod:`.pushing`), under :class:`PhysicsSettings`
  (:mod:`.settings`).
"""

from .lcp import LCPFailure, solve_lcp
from .limit_surface import GRAVITY, LimitSurface, polygon_mean_distance
from ..scene.footprint import Feature, Footprint, FootprintError
from .pushing import PushingModel, StepResult
from .settings import ContactNormals, Engine, PhysicsSettings, Pseudoinverse, TippingCheck, TippingModel
from .support_load import SupportLoad
from .quasistatic import Contact, Jammed, PlanarContact, QuasistaticSolve, motion_cone_twist, object_twist, object_twist_and_forces, solve_quasistatic

__all__ = [
    "GRAVITY",
    "LimitSurface",
    "polygon_mean_distance",
    "Contact",
    "PlanarContact",
    "Jammed",
    "object_twist",
    "object_twist_and_forces",
    "motion_cone_twist",
    "solve_quasistatic",
    "solve_lcp",
    "LCPFailure",
    "PhysicsSettings",
    "ContactNormals",
    "Engine",
    "QuasistaticSolve",
    "TippingCheck",
    "SupportLoad",
    "TippingModel",
    "Pseudoinverse",
    "Footprint",
    "FootprintError",
    "Feature",
    "PushingModel",
    "StepResult",
]
