"""The arm pushes: one physics step of the whole arm against the movable objects.

:meth:`PushingModel.step` takes an arm step ``q → q_new`` and the current object poses and
returns the poses after it, or why the step is invalid:

1. contacts between every arm link and every object, between objects and between objects
   and obstacles, found by the collision world (coal) at ``q_new`` with the objects where they were (pairs
   up to ``contact_margin`` apart count, with their gap);
2. each contact projected into the table plane; the pusher's motion at the contact point from
   the link's motion between ``q`` and ``q_new`` (Pinocchio frame placements);
3. the objects' twists from the quasistatic model (:func:`.quasistatic.solve_quasistatic`):
   any link may push (whole arm), several objects may move at once, and with
   ``object_contact`` a pushed object pushes the objects it touches;
4. each touched object moved along its twist (the SE(2) exponential about its centre of
   pressure); an untouched object keeps its pose bit for bit;
5. the new state checked by :class:`~planner.collision.CollisionWorld`: a penetration above
   the tolerance, an object's centre of mass off the table, a jam, or a link pressing an
   object from above makes the step invalid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..collision import (DEFAULT_EDGE_MARGIN, DEFAULT_PENETRATION_TOLERANCE, CollisionBackend, CollisionSettings, PatchEnds,
                         CollisionWorld, ContactKind)
from ..scene import Scene
from ..util import StrEnum
from ..scene.footprint import Footprint, FootprintError
from .limit_surface import GRAVITY, LimitSurface
from .quasistatic import Jammed, PlanarContact, QuasistaticSolve, solve_quasistatic

__all__ = ["ContactNormals", "Engine", "PhysicsSettings", "Pseudoinverse", "PushingModel", "StepResult", "TippingModel"]


class Engine(StrEnum):
    """Which implementation computes the pushing physics and the propagation of actions."""

    COMPILED = "compiled"
    """The compiled engine (:mod:`planner.engine`, C++): the same model as the reference, a whole action in one
    call. The default for new plans."""
    REFERENCE = "reference"
    """This module on coal (or python-fcl) and :class:`~planner.planning.propagation.Propagator` in Python, step by
    step: the model's reference, and the engine of plan files that name none."""


class ContactNormals(StrEnum):
    """Where a planar contact's normal comes from."""

    FOOTPRINT = "footprint"
    """The object's footprint: a box's face normal, radial on a cylinder, a convex footprint's edge
    normal; at a corner, the collision normal clamped into the corner's cone
    (:mod:`planner.scene.footprint`). Pairs that touch give their whole contact patch."""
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
    largest dropped; they differ in round-off only: at most 1e-9 of ``|q̇|`` over 2,000 random arm
    configurations (near a singularity ``J Jᵀ`` squares the condition number), after which the
    projection onto the push plane may stop one iteration apart (configurations within its tolerance).
    """

    EIGH = "eigh"
    """``J⁺ v = Jᵀ U Λ⁻¹ Uᵀ v`` from the eigen-decomposition ``J Jᵀ = U Λ Uᵀ`` (6 × 6), applied to the
    one vector ``ẋ − J z``; eigenvalues below 1e-8 of the largest (singular values below 1e-4) dropped.
    About 15 us a step less than SVD (measured by ``benchmarks/propagation.py``)."""
    SVD = "svd"
    """``numpy.linalg.pinv(J, rcond=1e-4)`` and the nullspace projector ``I − J⁺J``: plans made before
    it was a setting replay with it bit for bit."""


@dataclass(frozen=True)
class PhysicsSettings:
    """Named settings of the pushing physics.

    Attributes:
        step_length: metres of end-effector travel per physics step (default 5 mm). Smaller
            steps track the continuous motion better; keep it well under the smallest object
            (a few mm for objects of a few cm) and above the penetration tolerance's scale.
        step_duration: seconds per physics step (default 0.05 s: a push speed of 0.1 m/s,
            slow enough to be quasistatic for the shipped objects).
        penetration_tolerance: penetration depth (m) still counted as contact (default 1 mm).
        object_contact: with ``True`` a pushed object pushes the objects it touches; with
            ``False`` the paper's model: a pushed object that runs into another is invalid.
        max_push_angle: a contact whose normal is steeper than this angle (rad) from the table
            plane, while the link moves into the object, presses it from above: invalid.
        contact_margin: pairs this far apart (m) enter the step with their gap; ``None``
            gives twice ``step_length``, so a contact that closes within a step is seen.
        gravity: m/s², for the objects' friction forces ``μ m g``.
        contact_normals: where planar contact normals come from (:class:`ContactNormals`).
        joint_speed_limits: a step that would move a joint faster than the URDF's velocity limit
            is refused (the arm cannot follow it: near a wrist singularity the pseudoinverse asks for
            12 rad/s). ``False``: no joint speed limits (plans recorded without the setting).
        collision_backend: the collision library of the contact and validity queries
            (:class:`~planner.collision.CollisionBackend`): coal, or python-fcl for plans made
            before the footprint normals, which replay with it bit for bit.
        edge_margin: metres an object's centre of mass must stay inside the table's edge (default
            2.5 cm, :data:`~planner.collision.DEFAULT_EDGE_MARGIN`); 0: anywhere over the table (the
            paper's X_free, and plans recorded without the setting).
        pseudoinverse: how propagation applies the hand Jacobian's pseudoinverse (:class:`Pseudoinverse`).
        tipping: refuse a step in which a link pushes an object that moves at a height ``h`` above the
            table with ``μ h`` greater than the distance from the object's centre of mass to its
            footprint's edge in the push direction (``μ``: its support friction). That is the quasistatic
            tipping condition with the largest support friction force, ``μ m g``: the push's moment
            about the leading edge beats the weight's. The planar model cannot tip an object; MuJoCo
            tips tall ones pushed high. ``False``: the paper's model, and plans made before.
        tipping_safety: with ``tipping``, a push is refused already when ``tipping_safety · μ h`` exceeds
            that distance (1: the condition itself). Above 1 it leaves room for what the condition does not
            see: a support friction larger than the scene's (a perturbed world), and the push's dynamics
            (in MuJoCo a link reaching a 0.35 kg can 8 cm up pushed it with 2.4 N at first and 1.4-1.55 N
            after, against μ m g = 1.34 N, and the can tilted at ``μ h / reach`` = 0.95).
        tipping_model: what the check judges and where an object pivots (:class:`TippingModel`; ``links`` by
            default: ``support`` reached the goal less often in closed-loop trials, README "Closed-loop execution").
        tipping_safety_of: objects' own safety factors, ``(object name, factor)`` pairs, in place of
            ``tipping_safety`` for those objects (closed-loop replans use it for an object MuJoCo showed
            tilting: ``ClosedLoopSettings.tilt_safety``).
        corner_snap: at a footprint's corner, a pusher's normal within this angle (rad) of an edge's normal is that
            edge's (:meth:`~planner.scene.footprint.Footprint.normal`): a paddle pushed flat on a box whose patch
            ends at the box's corner pushes along the face's normal, not one its yaw's round-off away, and two such
            nearly parallel contacts no longer make a near-degenerate problem that Lemke's method calls a jam
            (default 0.1°; 0: plans made before this setting).
        patch_ends: the points that stand for a contact patch's ends where several share one (a face's vertical
            edge, :class:`~planner.collision.PatchEnds`): their mean (the default), or the first in coal's order
            (plans made before this setting).
        engine: which implementation computes the physics (:class:`Engine`): the compiled engine (the default)
            or this module's reference (plan files written before the compiled engine record none and replay
            with it).
        quasistatic_solve: with the reference engine, how a step's LCPs and the touching objects' gain iteration are
            computed (:class:`~planner.physics.quasistatic.QuasistaticSolve`): compiled kernels (the default), or numpy
            for plans made before them, which replay with it bit for bit. The compiled engine has its own solve.
        portable_math: the compiled engine computes sin, cos, atan and hypot from IEEE arithmetic alone, the same on
            every CPU (glibc's libm picks other code on CPUs without FMA, and its last bits differ); ``False``: libm's
            (plans made before this setting, which replay with it bit for bit).
        coal_touch: in the compiled engine, solids whose cores are within 1e-9 m touch (coal's GJK stops there
            and lets EPA give the depth): picometre gaps the quasistatic step leaves between objects it put in
            contact are contact, not closing gaps of round-off size. ``False``: within 1e-15 m (plans made before).
        epa_repair: in the compiled engine, an EPA expansion that round-off breaks (a new face turning its back on the
            origin) is undone and tried again on the connected faces, else EPA stops at the last polytope (a cylinder
            2.5 cm into a box once came out 0 to 27 cm deep); ``False``: kept (plans made before).
        resting_overlaps: objects that overlap each other (or an obstacle) within the penetration
            tolerance before a step are taken as touching (gap 0): the step must not deepen the overlap
            but need not undo it. ``False`` (plans made before): the step must push them apart, which
            jams when no link drives them, so every action from such a state fails. The planner's own
            steps rarely leave one (30 of 24,000 steps of a push_rrt search in seven_objects jammed so);
            states observed in MuJoCo, where resting objects sink into each other by a fraction of a
            millimetre, often do: closed-loop corrections plan with it.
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
    tipping_safety: float = 1.0
    tipping_safety_of: tuple[tuple[str, float], ...] = ()
    tipping_model: TippingModel = TippingModel.LINKS
    resting_overlaps: bool = False
    patch_ends: PatchEnds = PatchEnds.MEAN
    corner_snap: float = math.radians(0.1)
    engine: Engine = Engine.COMPILED
    quasistatic_solve: QuasistaticSolve = QuasistaticSolve.COMPILED
    portable_math: bool = True
    coal_touch: bool = True
    epa_repair: bool = True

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


@dataclass(frozen=True)
class StepResult:
    """The outcome of one physics step.

    Attributes:
        poses: (M, 3) object poses after the step (the input poses when invalid).
        valid: whether the new state is in the free state space.
        reason: why not, else ``""``.
        contacts: ``(link, object)`` pairs in contact during the step.
        moved: indices of the objects that moved.
        attempted: (M, 3) the poses the step computed before its final check found them invalid (a
            penetration left behind, an object over the edge), or None. The planner never uses them;
            a replay that follows a joint trajectory whatever happens (:mod:`planner.execution.robustness`)
            carries on from them.
        tipped: the step was refused because a push would tip an object over (``PhysicsSettings.tipping``).
    """

    poses: np.ndarray
    valid: bool
    reason: str = ""
    contacts: tuple[tuple[str, str], ...] = ()
    moved: tuple[int, ...] = field(default=())
    attempted: np.ndarray | None = None
    tipped: bool = False


_TOUCH = 1e-6  # a gap this small (m) counts as touching
_KINDS_COUPLED = (ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBJECT, ContactKind.OBJECT_OBSTACLE)
_KINDS_PAPER = (ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBSTACLE)  # a pushed object may not push another


def _rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def _se2_displacement(v: np.ndarray, omega: float) -> np.ndarray:
    """Displacement of a point moving for unit time with a constant body twist (v in world axes at t=0)."""
    if abs(omega) < 1e-9:
        return v * (1.0 - omega * omega / 6.0) + np.array([-v[1], v[0]]) * (omega / 2.0)
    s, c = math.sin(omega), math.cos(omega)
    return np.array([[s, -(1.0 - c)], [1.0 - c, s]]) @ v / omega


def _support_footprint(obj, footprint: Footprint) -> Footprint:
    """The part of ``obj``'s base that stands on the table as a footprint (its geometry's ``base()``); its whole
    footprint when that base is too thin to stand on."""
    if obj.shape != "mesh":
        return footprint
    try:
        return Footprint(obj.geometry().base())
    except FootprintError:
        return footprint


def _ray_to_rectangle_edge(px: float, py: float, dx: float, dy: float, centre, size) -> float:
    """How far (m) the ray from (px, py) along the unit (dx, dy) runs before it leaves the axis-aligned
    rectangle of ``centre`` and ``size`` (0 from a point outside it)."""
    best = math.inf
    for p, d, c, half in ((px, dx, centre[0], size[0] / 2), (py, dy, centre[1], size[1] / 2)):
        if abs(p - c) > half:
            return 0.0
        if d > 1e-12:
            best = min(best, (c + half - p) / d)
        elif d < -1e-12:
            best = min(best, (c - half - p) / d)
    return best


def _compiled_engine(model: "PushingModel"):
    """The compiled engine of a model (:mod:`planner.engine`).

    Raises:
        RearrangementError: ``physics.engine: ...``, one line, when the engine cannot run these settings or cannot
            be built here (no C++ compiler); ``physics.engine=reference`` runs without it.
    """
    from ..engine import CompiledEngine, EngineUnsupported, NativeUnavailable
    from ..errors import RearrangementError

    try:
        return CompiledEngine(model)
    except (EngineUnsupported, NativeUnavailable) as exc:
        raise RearrangementError(f"physics.engine: the compiled engine cannot run here ({exc}); "
                                 "physics.engine=reference runs the same model in Python") from None


class PushingModel:
    """Quasistatic whole-arm pushing in one scene.

    Holds the scene's :class:`~planner.collision.CollisionWorld` (shared, or built here), each
    object's :class:`~.limit_surface.LimitSurface` with its centre of pressure, and a
    Pinocchio data of its own for the link motions. With ``settings.engine`` compiled (the default),
    :meth:`step` is answered by the compiled engine (:attr:`engine`), which computes this model.
    """

    def __init__(self, scene: Scene, world: CollisionWorld | None = None, settings: PhysicsSettings = PhysicsSettings()) -> None:
        self.scene = scene
        self.settings = settings
        if world is None:
            world = CollisionWorld(scene, settings=settings.collision)
        self.world = world
        self.engine = None
        """The compiled engine that answers :meth:`step` (``settings.engine`` compiled), or None: this class does."""
        self.robot = world.robot
        self.surfaces = [LimitSurface.for_object(o, settings.gravity) for o in scene.objects]
        # Centre of pressure in each object's frame: the limit surface's own centre (meshes).
        self._cop = np.array([ls.centre for ls in self.surfaces], dtype=float).reshape(-1, 2)
        self._mu_robot = np.array([o.contact_friction for o in scene.objects], dtype=float)
        self._object_index = {name: i for i, name in enumerate(scene.object_names)}
        model = self.robot.model
        self._data_old = model.createData()
        self._data_new = model.createData()
        self._frame_of_link = {name: model.getFrameId(name) for name in set(world.link_geometry_names)}
        self._sin_max = math.sin(settings.max_push_angle)
        by_footprint = settings.contact_normals == ContactNormals.FOOTPRINT
        footprints = [Footprint.of(o.shape, o.geometry().footprint, o.size[0] if o.shape == "cylinder" else 0.0)
                      for o in scene.objects] if by_footprint or settings.tipping else None
        self._footprints = footprints if by_footprint else None
        # Tipping (settings.tipping): each object's footprint, support friction, centre of mass and height, the
        # table top's height, each link's collision boxes, and the link pushes of the step being taken
        # (link, object, inward normal).
        self._pushes: list[tuple[str, int, float, float]] = []
        self._link_boxes: dict[str, list[tuple[int, pin.SE3, np.ndarray]]] = {}
        self._object_pushes: list[tuple[int, int, float, float, float]] = []   # (a, b, nx, ny, z) of patch points
        support = settings.tipping_model == TippingModel.SUPPORT
        self._judge_object_pushes = settings.tipping and support
        if settings.tipping:
            self._tip_footprints = [_support_footprint(o, fp) for o, fp in zip(scene.objects, footprints)] \
                if support else footprints
            self._tip_table = scene.table if support else None
            self._mu_support = [float(o.friction) for o in scene.objects]
            own = dict(settings.tipping_safety_of)
            self._tip_safety = [float(own.get(o.name, settings.tipping_safety)) for o in scene.objects]
            self._com = [np.asarray(o.geometry().com_xy, dtype=float) for o in scene.objects]
            self._heights = [float(o.geometry().height) for o in scene.objects]
            self._table_z = float(scene.table.height)
            for g in self.robot.collision_model.geometryObjects:   # parent joint, placement, local box corners (8, 3)
                geo = g.geometry
                geo.computeLocalAABB()
                lo, hi = np.asarray(geo.aabb_local.min_), np.asarray(geo.aabb_local.max_)
                corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
                link = self.robot.model.frames[g.parentFrame].name
                self._link_boxes.setdefault(link, []).append((int(g.parentJoint), g.placement, corners))

        if settings.engine == Engine.COMPILED:
            self.engine = _compiled_engine(self)

    # ------------------------------------------------------------------ helpers
    def centres_of_pressure(self, poses: np.ndarray) -> np.ndarray:
        """Return the (M, 2) world positions of the objects' centres of pressure."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        return poses[:, :2] + np.column_stack([c * self._cop[:, 0] - s * self._cop[:, 1],
                                               s * self._cop[:, 0] + c * self._cop[:, 1]])

    def planar_contacts(self, q: np.ndarray, q_new: np.ndarray, poses: np.ndarray) -> list[PlanarContact]:
        """The planar contacts an arm step ``q → q_new`` acts on, with the objects at ``poses`` (for inspection).

        Empty when there are none, or when the step is invalid before anything moves.
        """
        return self._planar_contacts(np.asarray(q, float), np.asarray(q_new, float), np.asarray(poses, float))[0]

    def _planar_contacts(self, q: np.ndarray, q_new: np.ndarray, poses: np.ndarray):
        """Contacts of the step, projected into the plane; or the reason the step is invalid."""
        settings = self.settings
        kinds = _KINDS_COUPLED if settings.object_contact else _KINDS_PAPER
        pushes = self._pushes
        pushes.clear()
        object_pushes = self._object_pushes
        object_pushes.clear()
        judge_objects = self._judge_object_pushes
        raw, violations = self.world.query(q_new, poses, margin=settings.margin, kinds=kinds,
                                           touching_patches=settings.contact_normals == ContactNormals.FOOTPRINT)
        # The arm's own problems (table, obstacles, itself, joint limits) do not depend on how
        # the objects move: they end the step now. Links in objects are what pushing resolves.
        final = [v for v in violations if v.kind != ContactKind.LINK_OBJECT]
        if final:
            return [], [], final[0].describe(self.world.settings.penetration_tolerance), violations
        if not raw:
            return [], [], None, violations
        model = self.robot.model
        link_motion: dict[str, np.ndarray] = {}
        if any(c.kind is ContactKind.LINK_OBJECT for c in raw):
            pin.framesForwardKinematics(model, self._data_old, q)
            pin.framesForwardKinematics(model, self._data_new, q_new)
        contacts: list[PlanarContact] = []
        touching: set[tuple[str, str]] = set()
        seen: dict[tuple, int] = {}
        sin_max = self._sin_max
        resting = settings.resting_overlaps
        for c in raw:
            px, py, pz = c.point.tolist()
            nx, ny, nz = c.normal.tolist()
            gap = -c.depth
            if c.kind is ContactKind.LINK_OBJECT:
                motion = link_motion.get(c.a)
                if motion is None:
                    fid = self._frame_of_link[c.a]
                    M = self._data_old.oMf[fid] * self._data_new.oMf[fid].inverse()
                    motion = link_motion[c.a] = (M.rotation.tolist(), M.translation.tolist())
                (r0, r1, r2), (t0, t1, t2) = motion
                # The link point's motion over the step (it sits at p at q_new).
                mx = px - (r0[0] * px + r0[1] * py + r0[2] * pz + t0)
                my = py - (r1[0] * px + r1[1] * py + r1[2] * pz + t1)
                mz = pz - (r2[0] * px + r2[1] * py + r2[2] * pz + t2)
                a, b = -1, self._object_index[c.b]
                mu = float(self._mu_robot[b])
                pushing_in = gap <= _TOUCH
                if abs(nz) > sin_max:
                    if pushing_in and mx * nx + my * ny + mz * nz > 0.0:
                        return [], [], f"link {c.a!r} presses object {c.b!r} from above", violations
                    continue
                if pushing_in:
                    touching.add((c.a, c.b))
                tangential_only = True  # the link has moved: its normal motion is in the gap at q_new
            elif c.kind is ContactKind.OBJECT_OBJECT:
                a, b = self._object_index[c.a], self._object_index[c.b]
                mu = float((self._mu_robot[a] + self._mu_robot[b]) / 2)
                mx = my = 0.0
                tangential_only = False
            else:  # object-obstacle: the obstacle is a pusher that does not move
                a, b = -1, self._object_index[c.a]
                nx, ny = -nx, -ny
                mu = float(self._mu_robot[b])
                mx = my = 0.0
                tangential_only = False
            norm = math.hypot(nx, ny)
            if norm < 1e-9:
                continue
            nx, ny = nx / norm, ny / norm
            if self._footprints is not None:
                nx, ny = self._footprint_normal(a, b, px, py, nx, ny, -gap, poses)
            if judge_objects and a >= 0 and gap <= _TOUCH:   # an object pushes another: both sides, each point of the patch
                object_pushes.append((a, b, nx, ny, pz))
            if resting and not tangential_only and gap < 0.0:   # after the normal: it needs the true depth
                gap = 0.0
            if tangential_only:
                if settings.tipping and gap <= _TOUCH:
                    pushes.append((c.a, b, nx, ny))
                along = -ny * mx + nx * my  # keep only the tangential part of the motion
                mx, my = -ny * along, nx * along
            key = (a, b, int(px * 1000.0), int(py * 1000.0), int(nx * 100.0), int(ny * 100.0))
            k = seen.get(key)
            if k is not None:  # the same planar contact at another height: keep the deeper one
                if gap < contacts[k].gap:
                    contacts[k] = PlanarContact(a, b, np.array((px, py)), np.array((nx, ny)), mu, np.array((mx, my)), gap)
                continue
            seen[key] = len(contacts)
            contacts.append(PlanarContact(a, b, np.array((px, py)), np.array((nx, ny)), mu, np.array((mx, my)), gap))
        return contacts, sorted(touching), None, violations

    def _footprint_normal(self, a: int, b: int, px: float, py: float, nx: float, ny: float, depth: float,
                          poses: np.ndarray) -> tuple[float, float]:
        """The planar normal from ``a`` into object ``b`` at world point (px, py), from the footprints.

        ``a`` is a pusher (-1: a link or an obstacle: only ``b``'s footprint counts) or another
        object (then the feature with one normal wins: an edge over a circle over a corner).
        ``(nx, ny)`` is the collision normal, kept at corners; ``depth`` the overlap (m).
        """
        n_b, feature_b = self._local_normal(b, px, py, nx, ny, depth, poses)
        if a < 0:
            return n_b
        n_a, feature_a = self._local_normal(a, px, py, -nx, -ny, depth, poses)
        if feature_a.rank > feature_b.rank:
            return -n_a[0], -n_a[1]
        return n_b

    def _local_normal(self, i: int, px: float, py: float, nx: float, ny: float, depth: float, poses: np.ndarray):
        """Object i's inward footprint normal at a world point, in world axes, and the feature it is on."""
        x, y, th = poses[i]
        c, s = math.cos(th), math.sin(th)
        dx, dy = px - x, py - y
        p_local = (c * dx + s * dy, -s * dx + c * dy)
        hint_local = (c * nx + s * ny, -s * nx + c * ny)
        lx, ly, feature = self._footprints[i].normal(p_local, hint_local, depth, self.settings.corner_snap)  # type: ignore[index]
        return (c * lx - s * ly, s * lx + c * ly), feature

    def _push_height(self, link: str, b: int) -> float:
        """The height (m above the table) of link ``link``'s push on object ``b`` at the step's new configuration:
        the middle of the heights both span (the link's collision boxes, the object from the table to its top),
        where a push over a face puts its resultant."""
        lo, hi = math.inf, -math.inf
        for joint, placement, corners in self._link_boxes.get(link, ()):
            M = self._data_new.oMi[joint] * placement
            z = corners @ M.rotation[2] + M.translation[2]
            lo, hi = min(lo, float(z.min())), max(hi, float(z.max()))
        lo = max(lo - self._table_z, 0.0)
        hi = min(hi - self._table_z, self._heights[b])
        return 0.5 * (lo + hi) if hi > lo else max(lo, 0.0)

    def _tipping(self, poses: np.ndarray, new: np.ndarray, moved: tuple[int, ...]) -> str:
        """Why a push of this step would tip a moving object over ("" if none would; see ``tipping``).

        ``poses``/``new``: (M, 3) the objects before and after the step. Link pushes are judged at
        :meth:`_push_height`; with :attr:`TippingModel.SUPPORT` also each object pushed by another (the
        mean height of their contact patch, the side of the pair whose step goes along the push).
        """
        done: set[tuple[str, int]] = set()
        for link, b, nx, ny in self._pushes:
            if b not in moved or (link, b) in done:
                continue
            done.add((link, b))
            why = self._tips(b, self._push_height(link, b), nx, ny, poses)
            if why:
                return f"link {link!r} would tip {why}"
        if not self._object_pushes:
            return ""
        patches: dict[tuple[int, int], list[tuple[float, float, float]]] = {}
        for a, b, nx, ny, pz in self._object_pushes:
            patches.setdefault((a, b), []).append((nx, ny, pz))
        for (a, b), points in patches.items():
            h = max(0.0, sum(p[2] for p in points) / len(points) - self._table_z)
            nx, ny = points[0][0], points[0][1]
            for pushed, pusher, sx, sy in ((b, a, nx, ny), (a, b, -nx, -ny)):   # the force on each, away from the other
                if pushed not in moved:
                    continue
                step = new[pushed, :2] - poses[pushed, :2]
                if step[0] * sx + step[1] * sy <= 0.0:   # it is not being pushed along the force
                    continue
                why = self._tips(pushed, h, sx, sy, poses)
                if why:
                    return f"object {self.scene.objects[pusher].name!r} would tip {why}"
        return ""

    def _tips(self, b: int, h: float, nx: float, ny: float, poses: np.ndarray) -> str:
        """Why a push on object ``b`` at height ``h`` (m above the table) along the world direction (nx, ny)
        would tip it over ("" if it would not): ``safety · μ h`` beyond the reach of its support."""
        x, y, th = (float(v) for v in poses[b])
        c, s = math.cos(th), math.sin(th)
        d_local = (c * nx + s * ny, -s * nx + c * ny)      # the push direction in the object's frame
        com = self._com[b]
        reach = self._tip_footprints[b].reach(com, d_local)  # type: ignore[index]
        table = self._tip_table
        if table is not None:   # the support ends at the table's edge too
            cx, cy = x + c * com[0] - s * com[1], y + s * com[0] + c * com[1]
            reach = min(reach, _ray_to_rectangle_edge(cx, cy, nx, ny, table.position, table.size))
        mu, safety = self._mu_support[b], self._tip_safety[b]
        if safety * mu * h <= reach:
            return ""
        name = self.scene.objects[b].name
        kept = f", pushes kept below {100 * reach / (safety * mu):.1f} cm" if safety != 1.0 else ""
        return (f"object {name!r} over (pushed {100 * h:.1f} cm above the table; "
                f"it tips above {100 * reach / mu:.1f} cm{kept})")

    # ------------------------------------------------------------------ the step
    def step(self, q: np.ndarray, q_new: np.ndarray, poses: np.ndarray) -> StepResult:
        """Return the object poses after the arm moves from ``q`` to ``q_new`` (one physics step)."""
        if self.engine is not None:
            return self.engine.step(q, q_new, poses)
        q = np.asarray(q, dtype=float)
        q_new = np.asarray(q_new, dtype=float)
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        contacts, touching, problem, violations = self._planar_contacts(q, q_new, poses)
        if problem:
            return StepResult(poses, False, problem, tuple(touching))
        new = poses
        moved: tuple[int, ...] = ()
        if any(c.gap < 0.0 for c in contacts):  # something overlaps: something must move
            centres = self.centres_of_pressure(poses)
            try:
                twists = solve_quasistatic(centres, self.surfaces, contacts, solve=self.settings.quasistatic_solve)
            except Jammed:
                who = ", ".join(f"{a}-{b}" for a, b in touching) or "contacts"
                return StepResult(poses, False, f"jammed: no quasistatic motion for {who}", tuple(touching))
            moving = np.nonzero(np.any(twists != 0.0, axis=1))[0]
            if len(moving):
                new = poses.copy()
                for i in moving:
                    v, omega = twists[i, :2], float(twists[i, 2])
                    cop = centres[i] + _se2_displacement(v, omega)
                    theta = poses[i, 2] + omega
                    new[i, :2] = cop - _rot(theta) @ self._cop[i]
                    new[i, 2] = theta
                moved = tuple(int(i) for i in moving)
        if moved and self.settings.tipping:
            tipped = self._tipping(poses, new, moved)
            if tipped:
                return StepResult(poses, False, tipped, tuple(touching), moved, attempted=new, tipped=True)
        if not moved:  # nothing moved: the one query already judged the new state
            violation = violations[0] if violations else None
        else:
            # Links left inside objects that did not move are not resolved by this step.
            still = [v for v in violations if v.kind == ContactKind.LINK_OBJECT and self._object_index[v.b] not in moved]
            violation = still[0] if still else self.world.moved_objects_violation(q_new, new, moved)
        if violation is not None:
            return StepResult(poses, False, violation.describe(self.world.settings.penetration_tolerance), tuple(touching), moved,
                              attempted=new)
        return StepResult(new, True, "", tuple(touching), moved)
