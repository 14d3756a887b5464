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

from ..collision import CollisionWorld, ContactKind
from ..scene import Scene, ShapeKind
from ..scene.footprint import Footprint, FootprintError
from .limit_surface import LimitSurface
from .quasistatic import Jammed, PlanarContact, solve_quasistatic
from .settings import ContactNormals, Engine, PhysicsSettings, TippingModel
from .support_load import SupportLoad, loaded_solve, support_samples

__all__ = ["KINDS_COUPLED", "KINDS_PAPER", "PushingModel", "StepResult"]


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
KINDS_COUPLED = (ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBJECT, ContactKind.OBJECT_OBSTACLE)
"""The contact kinds a step acts on with ``object_contact``: links on objects, objects on objects, obstacles on objects."""
KINDS_PAPER = (ContactKind.LINK_OBJECT, ContactKind.OBJECT_OBSTACLE)
"""The contact kinds a step acts on in the paper's model (no ``object_contact``): a pushed object may not push another."""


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
    if obj.shape is not ShapeKind.MESH:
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

    def __init__(self, scene: Scene, world: CollisionWorld | None = None,
                 settings: PhysicsSettings = PhysicsSettings()) -> None:  # noqa: B008 (frozen: one shared default)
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
        footprints = [Footprint.of(o.shape, o.geometry().footprint, o.size[0] if o.shape is ShapeKind.CYLINDER else 0.0)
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
        # The push's moment on the supports (settings.support_load): each object's support samples, else None.
        self._load = [support_samples(o) for o in scene.objects] \
            if settings.support_load == SupportLoad.PUSH_MOMENT else None
        if settings.tipping:
            self._tip_footprints = [_support_footprint(o, fp) for o, fp in zip(scene.objects, footprints)] \
                if support else footprints
            self._tip_table = scene.table if support else None
            own = dict(settings.tipping_safety_of)
            self._tip_safety = [float(own.get(o.name, settings.tipping_safety)) for o in scene.objects]
        if settings.tipping or self._load is not None:
            self._mu_support = [float(o.friction) for o in scene.objects]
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
        else:  # the reference physics runs numba kernels: compile them now, not in the first push of a search
            from .compiled import warm_up

            warm_up()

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
        kinds = KINDS_COUPLED if settings.object_contact else KINDS_PAPER
        pushes = self._pushes
        pushes.clear()
        object_pushes = self._object_pushes
        object_pushes.clear()
        judge_objects = self._judge_object_pushes or self._load is not None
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
        if not (self._judge_object_pushes and self._object_pushes):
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
            cops = self._cop
            if self._load is not None:
                try:
                    twists, centres, cops = loaded_solve(self, poses, contacts, touching, twists)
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
                    new[i, :2] = cop - _rot(theta) @ cops[i]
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
