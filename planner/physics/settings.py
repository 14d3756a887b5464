"""The pushing physics' settings: :class:`PhysicsSettings` and the enums its fields take.

Plan files record a :class:`PhysicsSettings` field by field, by name and in order (``dataclasses.asdict``), so
that a plan replays under the physics it was made with: a field's name, type, default and place are part of
the plan file format.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..collision import (
    DEFAULT_EDGE_MARGIN,
    DEFAULT_PENETRATION_TOLERANCE,
    CollisionBackend,
    CollisionSettings,
    PatchEnds,
)
from ..util import StrEnum
from .limit_surface import GRAVITY
from .quasistatic import QuasistaticSolve
from .support_load import SupportLoad

__all__ = ["ContactNormals", "Engine", "PhysicsSettings", "Pseudoinverse", "SupportLoad", "TippingModel"]


class Engine(StrEnum):
    """Which implementation computes the pushing physics and the propagation of actions."""

    COMPILED = "compiled"
    """The compiled engine (:mod:`planner.engine`, C++): the same model as the reference, a whole action in one
    call. The default for new plans."""
    REFERENCE = "reference"
    """:class:`~planner.physics.PushingModel` on coal (or python-fcl) and
    :class:`~planner.planning.propagation.Propagator` in Python, step by step: the model's reference, and the
    engine of plan files that name none."""


class ContactNormals(StrEnum):
    """Where a planar contact's normal comes from."""

    FOOTPRINT = "footprint"
    """The object's footprint: a box's face normal, radial on a cylinder, a convex footprint's edge
    normal; at a corner, the collision normal clamped into the corner's cone
    (:mod:`planner.scene.footprint`). Pairs that touch give their whole contact patch. The default."""
    COLLISION = "collision"
    """The collision library's 3-D normals projected into the plane. With python-fcl these can be off by
    tens of degrees at a paddle's edge on a cylinder, and two boxes face to face touch at one corner;
    coal's agree with the footprints' and come with the whole patch. Plan files that record no setting
    replay with it and python-fcl."""


class TippingModel(StrEnum):
    """What the tipping check (``PhysicsSettings.tipping``) judges, and on what it lets an object pivot."""

    SUPPORT = "support"
    """Pushes by links and by other objects; the pivot is the edge of the object's support, the part of
    its base on the table (for a mesh the hull of its lowest vertices: a bowl stands on its 4.1 cm base
    ring, not its 8 cm rim), cut by the table's edge. An object pushed by another object is pushed at the
    mean height of their contact patch."""
    LINKS = "links"
    """Pushes by links only, pivoting on the edge of the object's whole projection (the default; plans
    that record no tipping model replay with it)."""


class Pseudoinverse(StrEnum):
    """How a propagation step applies the hand Jacobian's pseudoinverse (Alg. 2, line 5).

    Both give ``q̇ = J⁺ẋ + (I − J⁺J) z = z + J⁺(ẋ − J z)`` with singular values below 1e-4 of the
    largest dropped; they differ in round-off only (near a singularity ``J Jᵀ`` squares the condition
    number), after which the projection onto the push plane may stop one iteration apart (configurations
    within its tolerance).
    """

    EIGH = "eigh"
    """``J⁺ v = Jᵀ U Λ⁻¹ Uᵀ v`` from the eigen-decomposition ``J Jᵀ = U Λ Uᵀ`` (6 × 6), applied to the
    one vector ``ẋ − J z``; eigenvalues below 1e-8 of the largest (singular values below 1e-4) dropped.
    The default: less work than the SVD of ``J`` (6 × nq) and the projector ``I − J⁺J`` (nq × nq)."""
    SVD = "svd"
    """``numpy.linalg.pinv(J, rcond=1e-4)`` and the nullspace projector ``I − J⁺J``: plan files that record
    no pseudoinverse replay with it bit for bit."""


@dataclass(frozen=True)
class TippingCheck:
    """The tipping check's parameters (:attr:`PhysicsSettings.tipping`): what turns it on in a settings object
    (:meth:`PhysicsSettings.with_tipping`), and the defaults of the fields that record it there."""

    safety: float = 1.0
    """a push is refused already when ``safety · μ h`` exceeds the distance to the footprint's edge (1: the tipping
    condition itself); :attr:`PhysicsSettings.tipping_safety`."""
    model: TippingModel = TippingModel.LINKS
    """what the check judges and where an object pivots; :attr:`PhysicsSettings.tipping_model`."""


@dataclass(frozen=True)
class PhysicsSettings:
    """Named settings of the pushing physics.

    Where a plan file records no value of a field, it replays with the value it was made under
    (:mod:`planner.planning.plan_file`); the "older plans" below are those.

    Attributes:
        step_length: metres of end-effector travel per physics step (default 0.005 m). Smaller
            steps track the continuous motion better; keep it well under the smallest object
            (a few mm for objects of a few cm) and above the penetration tolerance's scale.
        step_duration: seconds per physics step (default 0.05 s: a push speed of 0.1 m/s,
            slow enough to be quasistatic for the shipped objects).
        penetration_tolerance: penetration depth (m) still counted as contact (default 0.001 m,
            :data:`~planner.collision.DEFAULT_PENETRATION_TOLERANCE`).
        object_contact: with ``True`` (the default) a pushed object pushes the objects it touches; with
            ``False`` the paper's model: a pushed object that runs into another is invalid.
        max_push_angle: a contact whose normal is steeper than this angle (rad; default 60°) from the table
            plane, while the link moves into the object, presses it from above: invalid.
        contact_margin: pairs this far apart (m) enter the step with their gap; ``None`` (the default)
            gives twice ``step_length``, so a contact that closes within a step is seen.
        gravity: m/s², for the objects' friction forces ``μ m g`` (default 9.81, :data:`.GRAVITY`).
        contact_normals: where planar contact normals come from (:class:`ContactNormals`; default footprint).
        joint_speed_limits: a step that would move a joint faster than the URDF's velocity limit
            is refused (the arm cannot follow it: near a wrist singularity the pseudoinverse asks for
            12 rad/s); default ``True``. ``False``: no joint speed limits (older plans).
        collision_backend: the collision library of the contact and validity queries
            (:class:`~planner.collision.CollisionBackend`): coal (the default), or python-fcl, with which
            older plans replay bit for bit.
        edge_margin: metres an object's centre of mass must stay inside the table's edge (default
            0.025 m, :data:`~planner.collision.DEFAULT_EDGE_MARGIN`); 0: anywhere over the table (the
            paper's X_free, and older plans).
        pseudoinverse: how propagation applies the hand Jacobian's pseudoinverse (:class:`Pseudoinverse`;
            default eigh).
        tipping: refuse a step in which a link pushes an object that moves at a height ``h`` above the
            table with ``μ h`` greater than the distance from the object's centre of mass to its
            footprint's edge in the push direction (``μ``: its support friction). That is the quasistatic
            tipping condition with the largest support friction force, ``μ m g``: the push's moment
            about the leading edge beats the weight's. The planar model cannot tip an object; MuJoCo
            tips tall ones pushed high. ``False`` (the default): the paper's model, and older plans.
        tipping_safety: with ``tipping``, a push is refused already when ``tipping_safety · μ h`` exceeds
            that distance (a factor, default 1: the condition itself). Above 1 it leaves room for what the
            condition does not see: a support friction larger than the scene's (a perturbed world), and the
            push's dynamics (in MuJoCo a link's push exceeds ``μ m g``, most as it sets the object moving).
        tipping_safety_of: objects' own safety factors, ``(object name, factor)`` pairs, in place of
            ``tipping_safety`` for those objects (default none; closed-loop replans use it for an object
            MuJoCo showed tilting: ``ClosedLoopSettings.tilt_safety``).
        tipping_model: what the check judges and where an object pivots (:class:`TippingModel`; default links).
        resting_overlaps: objects that overlap each other (or an obstacle) within the penetration
            tolerance before a step are taken as touching (gap 0): the step must not deepen the overlap
            but need not undo it. ``False`` (the default, and older plans): the step must push them apart,
            which jams when no link drives them, so every action from such a state fails. The planner's
            own steps rarely leave such an overlap; states observed in MuJoCo, where resting objects sink
            into each other by a fraction of a millimetre, often do: closed-loop corrections plan with it.
        patch_ends: the points that stand for a contact patch's ends where several share one (a face's vertical
            edge, :class:`~planner.collision.PatchEnds`): their mean (the default), or the first in coal's order
            (older plans).
        corner_snap: at a footprint's corner, a pusher's normal within this angle (rad; default 0.1°) of an
            edge's normal is that edge's (:meth:`~planner.scene.footprint.Footprint.normal`): a paddle pushed
            flat on a box whose patch ends at the box's corner pushes along the face's normal, not one its yaw's
            round-off away, and two such nearly parallel contacts do not make a near-degenerate problem that
            Lemke's method calls a jam. 0: older plans.
        engine: which implementation computes the physics (:class:`Engine`): the compiled engine (the default)
            or the reference, :class:`~planner.physics.PushingModel` (older plans).
        quasistatic_solve: with the reference engine, how a step's LCPs and the touching objects' gain iteration
            are computed (:class:`~planner.physics.quasistatic.QuasistaticSolve`): compiled kernels (the
            default), or numpy, with which older plans replay bit for bit. The compiled engine has its own solve.
        portable_math: the compiled engine computes sin, cos, atan and hypot from IEEE arithmetic alone, the
            same on every CPU (glibc's libm picks other code on CPUs without FMA, and its last bits differ);
            default ``True``. ``False``: libm's (older plans, which replay with it bit for bit).
        coal_touch: in the compiled engine, solids whose cores are within 1e-9 m touch (coal's GJK stops there
            and lets EPA give the depth): picometre gaps the quasistatic step leaves between objects it put in
            contact are contact, not closing gaps of round-off size; default ``True``. ``False``: within
            1e-15 m (older plans).
        epa_repair: in the compiled engine, an EPA expansion that round-off breaks (a new face turning its back
            on the origin) is undone and tried again on the connected faces, else EPA stops at the last
            polytope, whose depth can be far off; default ``True``. ``False``: kept (older plans).
        support_load: how a pushed object's support pressure responds to the push
            (:class:`~planner.physics.support_load.SupportLoad`): fixed, the pressure model's own (the default: the
            paper's model, and older plans); or tipped towards the push by its moment about the table, the centre
            of pressure moving by ``F h / (m g)`` (:mod:`planner.physics.support_load`), as MuJoCo's and Drake's
            objects do.
        load_refinements: with the push moment, how many times a step is solved again with the supports loaded
            by its last twists (default 2).
    """

    step_length: float = 0.005
    step_duration: float = 0.05
    penetration_tolerance: float = DEFAULT_PENETRATION_TOLERANCE
    object_contact: bool = True
    max_push_angle: float = math.radians(60.0)
    contact_margin: float | None = None
    gravity: float = GRAVITY
    contact_normals: ContactNormals = ContactNormals.FOOTPRINT
    joint_speed_limits: bool = True
    collision_backend: CollisionBackend = CollisionBackend.COAL
    edge_margin: float = DEFAULT_EDGE_MARGIN
    pseudoinverse: Pseudoinverse = Pseudoinverse.EIGH
    tipping: bool = False
    tipping_safety: float = TippingCheck.safety
    tipping_safety_of: tuple[tuple[str, float], ...] = ()
    tipping_model: TippingModel = TippingCheck.model
    resting_overlaps: bool = False
    patch_ends: PatchEnds = PatchEnds.MEAN
    corner_snap: float = math.radians(0.1)
    engine: Engine = Engine.COMPILED
    quasistatic_solve: QuasistaticSolve = QuasistaticSolve.COMPILED
    portable_math: bool = True
    coal_touch: bool = True
    epa_repair: bool = True
    support_load: SupportLoad = SupportLoad.FIXED
    load_refinements: int = 2

    def with_tipping(self, check: TippingCheck) -> PhysicsSettings:
        """These settings with the tipping check on, as ``check`` says."""
        return replace(self, tipping=True, tipping_safety=check.safety, tipping_model=check.model)

    @property
    def collision(self) -> CollisionSettings:
        """The collision world's settings these physics need."""
        return CollisionSettings(penetration_tolerance=self.penetration_tolerance, backend=self.collision_backend,
                                 edge_margin=self.edge_margin, patch_ends=self.patch_ends,
                                 portable_math=self.portable_math)

    @property
    def margin(self) -> float:
        """The contact margin in metres."""
        return 2.0 * self.step_length if self.contact_margin is None else self.contact_margin
