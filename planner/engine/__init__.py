"""The compiled propagation engine: the pushing physics and Alg. 2's propagation in C++, one call per action.

The reference engine (:class:`planner.physics.PushingModel` on coal, :class:`planner.planning.propagation.Propagator`)
runs every contact through Python. This package computes the same model in compiled code
(``src/``: ``geometry.hpp`` and ``patch.hpp`` coal's signed distances and contact patches, ``kinematics.hpp``
forward kinematics, the hand Jacobian and Alg. 2's step, ``lcp.hpp`` and ``solve.hpp`` the quasistatic solve,
``step.hpp`` the physics step, ``engine.cpp`` its C interface):

* :mod:`.model`: the problem's numbers, read once from Pinocchio, coal and the scene;
* :mod:`.native`: building, caching and loading the library;
* :class:`CompiledEngine`: the Python face. :meth:`~CompiledEngine.step` answers as
  :meth:`PushingModel.step` does; :meth:`~CompiledEngine.propagate` runs a whole action and
  :meth:`~CompiledEngine.follow` a joint path, each in one call.

Which engine a plan ran on is a physics setting (``PhysicsSettings.engine``), recorded in plan files.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from .model import EngineModel, EngineUnsupported, build_model
from .native import GoalIn, ModelIn, NativeUnavailable, PropagationIn, library
from ..util import hypot

__all__ = ["CompiledEngine", "EngineModel", "EngineUnsupported", "NativeUnavailable", "build_model", "supports",
           "Goal", "Rollout", "End", "PushPlane", "ptr"]

_KIND_NAMES = ("link-object", "object-object", "link-table", "link-obstacle", "object-obstacle", "link-link")
OK, JOINT_LIMIT, OFF_TABLE, PENETRATION, PRESSES, JAMMED, TIPPED = 0, 1, 2, 3, 4, 5, 6
"""Step statuses (``src/step.hpp``)."""


class End:
    """How a compiled action ended (``src/engine.cpp``)."""

    COMPLETED, GOAL, PROJECTION_FAILED, TOO_FAST, INVALID = 0, 1, 2, 3, 4


def supports(settings) -> str:
    """Why the compiled engine cannot run these :class:`~planner.physics.PhysicsSettings` ("" when it can)."""
    from ..collision import CollisionBackend
    from ..physics.settings import ContactNormals, Pseudoinverse

    if settings.collision_backend != CollisionBackend.COAL:
        return f"collision_backend={settings.collision_backend.value} (the engine computes coal's model)"
    if settings.contact_normals != ContactNormals.FOOTPRINT:
        return f"contact_normals={settings.contact_normals.value}"
    if settings.pseudoinverse != Pseudoinverse.EIGH:
        return f"pseudoinverse={settings.pseudoinverse.value}"
    return ""


@dataclass(frozen=True, eq=False)
class PushPlane:
    """The propagator's constants an action needs (:class:`planner.planning.propagation.Propagator`'s).

    Attributes:
        dt: seconds per physics step.
        plane_z: the push plane's height (m, world).
        up_axis: the paddle's local axis held along world z.
        rcond: singular values of the hand Jacobian below this share of the largest are dropped.
        tolerance: the projection's tolerance (m, and the up axis's error).
        max_joint_step: (nq,) each joint's largest motion per step (rad or m), or None: no limit.
    """

    dt: float
    plane_z: float
    up_axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    rcond: float = 1e-4
    tolerance: float = 1e-4
    max_joint_step: np.ndarray | None = None

    def native(self) -> PropagationIn:
        """The C structure (cached on the instance, with the array it points into)."""
        cached = self.__dict__.get("_native")
        if cached is None:
            steps = np.ascontiguousarray(self.max_joint_step if self.max_joint_step is not None else np.zeros(1), float)
            up = (ctypes.c_double * 3)(*(float(v) for v in self.up_axis))
            cached = PropagationIn(float(self.dt), float(self.plane_z), up, float(self.rcond), float(self.tolerance),
                                   ptr(steps), int(self.max_joint_step is not None))
            cached._keep = steps
            object.__setattr__(self, "_native", cached)
        return cached


@dataclass(frozen=True)
class Goal:
    """A goal test the engine evaluates after each step: an object within ``radius`` (m) of ``centre``, or the
    arm within ``radius`` of ``configuration`` (joint-space norm). Called on a step (``goal(step)``), it answers
    the same in Python, for the reference engine."""

    object_index: int | None = None
    centre: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    configuration: tuple[float, ...] | None = None
    portable_math: bool = True
    """The distance as the engine computes it: :func:`planner.util.hypot`, or libm's (``PhysicsSettings.portable_math``)."""

    def reached(self, q: np.ndarray, poses: np.ndarray) -> bool:
        """Whether the state ``(q (nq,), poses (M, 3))`` meets the goal."""
        if self.object_index is not None:   # as the engine (libm's hypot, not math.hypot's own algorithm)
            d = np.asarray(poses[self.object_index][:2], dtype=float) - self.centre
            dist = hypot(d[0], d[1]) if self.portable_math else float(np.hypot(d[0], d[1]))
            return dist - self.radius <= 0.0
        return float(np.linalg.norm(np.asarray(q, dtype=float) - self.configuration)) - self.radius <= 0.0

    def __call__(self, step) -> bool:
        return self.reached(step.q, step.poses)


@dataclass
class Rollout:
    """What one compiled call computed: the states after each step done, and how it ended.

    Attributes:
        q: (n, nq) joint configurations after each step.
        poses: (n, M, 3) object poses after each step.
        contacts: for each step, the sorted (link, object) name pairs touching during it.
        end: an :class:`End` code; ``status`` the failing step's status and ``reason`` its one-line reason.
    """

    q: np.ndarray
    poses: np.ndarray
    contacts: list[tuple[tuple[str, str], ...]]
    end: int
    status: int = OK
    reason: str = ""


def ptr(a: np.ndarray) -> int:
    """The address of an array's first element, as the library's functions take their buffers (``a`` must be
    C-contiguous, of the dtype the function reads, and outlive the call)."""
    return a.__array_interface__["data"][0]




class CompiledEngine:
    """The compiled engine of one :class:`~planner.physics.PushingModel` (its scene, world and settings).

    Raises:
        EngineUnsupported: the physics' settings or the robot's model are not the engine's (the message says what).
        NativeUnavailable: the library cannot be built here (no C++ compiler).
    """

    TOUCH_CAPACITY = 4096

    def __init__(self, physics) -> None:
        why = supports(physics.settings)
        if why:
            raise EngineUnsupported(why)
        self.physics = physics
        self.world = physics.world
        self.model: EngineModel = build_model(physics)
        self._lib = library()
        self._handle = self._lib.engine_new(ctypes.byref(self._model_in()))
        world = self.world
        self.link_names = tuple(sorted(set(world.link_geometry_names), key=world.link_geometry_names.index))
        self.nq = int(self.model.kin[6].shape[0])
        self.M = int(self.model.M)
        M = max(self.M, 1)
        self._out = np.zeros((M, 3))
        self._touch = np.zeros((self.TOUCH_CAPACITY, 3), np.int64)
        self._nt = np.zeros(1, np.int64)
        self._moved = np.zeros(M, np.uint8)
        self._info = np.zeros(5)
        self._done = np.zeros(1, np.int64)
        self._status = np.zeros(1, np.int64)
        self._pair_names: dict[tuple[int, int], tuple[str, str]] = {}
        # Inputs are copied into buffers of their own, whose addresses are taken once: numpy's __array_interface__
        # costs about 7 us a call here, as much as a physics step in free space.
        self._q_in, self._q2_in, self._z_in = np.zeros(self.nq), np.zeros(self.nq), np.zeros(self.nq)
        self._poses_in = np.zeros((M, 3))
        self._out_capacity = self._follow_capacity = 0
        self._p = {name: ptr(getattr(self, name)) for name in (
            "_out", "_touch", "_nt", "_moved", "_info", "_done", "_status", "_q_in", "_q2_in", "_z_in", "_poses_in")}

    def _model_in(self) -> ModelIn:
        m = self.model
        jR, jp, jkind, jaxis, parent, qidx, lower, upper, ee_joint, ee_R, ee_p = m.kin
        keep = []   # the arrays must outlive engine_new (it copies them)

        def p(a, dtype=float):
            a = np.ascontiguousarray(a, dtype=dtype)
            keep.append(a)
            return ptr(a) if a.size else ptr(np.zeros(1, dtype=dtype))

        i64 = np.int64
        fields = dict(
            nj=jR.shape[0], nq=lower.shape[0], G=m.G, M=m.M, S=m.S, P=m.self_pairs.shape[0], L=m.ljoint.shape[0],
            nverts=m.verts.shape[0], fpmax=m.fp_verts.shape[1],
            jR=p(jR), jp=p(jp), jkind=p(jkind, i64), parent=p(parent, i64), qidx=p(qidx, i64), jaxis=p(jaxis),
            lower=p(lower), upper=p(upper), ee_joint=ee_joint, ee_R=p(ee_R), ee_p=p(ee_p),
            skind=p(m.skind, i64), ssize=p(m.ssize), sv0=p(m.sv0, i64), sv1=p(m.sv1, i64), verts=p(m.verts),
            gjoint=p(m.gjoint, i64), glink=p(m.glink, i64), gR=p(m.gR), gp=p(m.gp), gradius=p(m.gradius),
            ljoint=p(m.ljoint, i64), lR=p(m.lR), lp=p(m.lp), self_pairs=p(m.self_pairs, i64),
            obj_offset=p(m.obj_offset), obj_box_centre=p(m.obj_box_centre), obj_half=p(m.obj_half), obj_com=p(m.obj_com),
            cop=p(m.cop), adiag=p(m.adiag), ls_c=p(m.ls_c), mu=p(m.mu), fp_radius=p(m.fp_radius),
            fp_count=p(m.fp_count, i64), fp_verts=p(m.fp_verts), fp_edges=p(m.fp_edges), fp_len=p(m.fp_len),
            fp_out=p(m.fp_out), stat_R=p(m.stat_R), stat_t=p(m.stat_t), stat_lo=p(m.stat_lo), stat_hi=p(m.stat_hi),
            table_z=m.table_z, com_lo=p(m.com_lo), com_hi=p(m.com_hi), table_lo=p(m.table_lo), table_hi=p(m.table_hi), tol=m.tol, margin=m.margin, sin_max=m.sin_max,
            object_contact=int(m.object_contact), resting=int(m.resting), patch_mean=int(m.patch_mean), corner_snap=m.corner_snap,
            tipping=int(m.tipping), judge_objects=int(m.judge_objects), tip_table=int(m.tip_table),
            table_pos=p(m.table_pos), table_size=p(m.table_size), mu_support=p(m.mu_support), tip_safety=p(m.tip_safety),
            heights=p(m.heights), gbox_lo=p(m.gbox_lo), gbox_hi=p(m.gbox_hi), tfp_radius=p(m.tfp[0]),
            tfp_count=p(m.tfp[1], i64), tfp_verts=p(m.tfp[2]), tfp_edges=p(m.tfp[3]), tfp_len=p(m.tfp[4]),
            tfp_out=p(m.tfp[5]), portable_math=int(m.portable_math),
            coal_touch=int(m.coal_touch), epa_repair=int(m.epa_repair),
            support_load=int(m.support_load), load_refinements=int(m.load_refinements), ls_kmax=m.ls_samples.shape[1],
            ls_count=p(m.ls_count, i64), ls_samples=p(m.ls_samples))
        model_in = ModelIn(**fields)
        model_in._keep = keep
        return model_in

    def __del__(self) -> None:
        handle = getattr(self, "_handle", None)
        if handle:
            self._lib.engine_free(handle)
            self._handle = None

    def __getstate__(self):
        raise TypeError("a CompiledEngine holds a native handle; build one in each process from its PushingModel")

    # ------------------------------------------------------------------ results
    def _pairs(self, rows) -> tuple[tuple[str, str], ...]:
        """The sorted (link, object) names of (link, object) index rows (cached per set of rows)."""
        key = tuple(map(tuple, rows)) if not isinstance(rows, tuple) else rows
        names = self._pair_names.get(key)
        if names is None:
            names = self._pair_names[key] = tuple(sorted((self.link_names[l], self.world.object_names[o]) for l, o in key))
        return names

    def describe(self, status: int, touching) -> str:
        """The reference engine's one-line reason for a failing step (its details in the last call's info)."""
        from ..collision import ContactKind, Violation, ViolationKind

        kind, a, b, depth, extra = (float(v) for v in self._info)
        a, b = int(a), int(b)
        world = self.world
        tol = world.settings.penetration_tolerance
        if status == TIPPED:   # kind 0: link a's push, 1: object a's; depth: its height, extra: the reach
            m = self.model
            mu, safety = float(m.mu_support[b]), float(m.tip_safety[b])
            kept = f", pushes kept below {100 * extra / (safety * mu):.1f} cm" if safety != 1.0 else ""
            why = (f"object {world.object_names[b]!r} over (pushed {100 * depth:.1f} cm above the table; "
                   f"it tips above {100 * extra / mu:.1f} cm{kept})")
            return f"link {self.link_names[a]!r} would tip {why}" if kind == 0 else f"object {world.object_names[a]!r} would tip {why}"
        if status == JOINT_LIMIT:   # depth holds the joint's value
            return Violation(ViolationKind.JOINT_LIMIT, world.robot.joint_names[a], "", detail=f"{depth:g}").describe(tol)
        if status == OFF_TABLE:
            margin = world.settings.edge_margin
            detail = f"or within {margin * 100:g} cm of its edge" if margin > 0 else ""
            return Violation(ViolationKind.OFF_TABLE, world.object_names[a], "table", detail=detail).describe(tol)
        if status == PRESSES:
            return f"link {world.link_geometry_names[a]!r} presses object {world.object_names[b]!r} from above"
        if status == JAMMED:
            who = ", ".join(f"{x}-{y}" for x, y in touching) or "contacts"
            return f"jammed: no quasistatic motion for {who}"
        k = int(kind)
        links, objects, statics = world.link_geometry_names, world.object_names, world.static_names
        names = ((links, objects), (objects, objects), (links, statics), (links, statics), (objects, statics),
                 (links, links))[k]
        return Violation(ContactKind(_KIND_NAMES[k]), names[0][a], names[1][b], depth).describe(tol)

    # ------------------------------------------------------------------ calls
    def step(self, q: np.ndarray, q_new: np.ndarray, poses: np.ndarray):
        """One physics step, as :meth:`planner.physics.PushingModel.step` (a :class:`~planner.physics.StepResult`)."""
        from ..physics.pushing import StepResult

        p = self._p
        self._q_in[:] = q
        self._q2_in[:] = q_new
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        self._poses_in[:self.M] = poses
        status = self._lib.engine_step(self._handle, p["_q_in"], p["_q2_in"], p["_poses_in"], p["_out"], p["_touch"],
                                       self.TOUCH_CAPACITY, p["_nt"], p["_moved"], p["_info"])
        out = self._out[:self.M].copy()
        touching = self._failing_pairs(0)
        moved = tuple(int(i) for i in np.nonzero(self._moved[:self.M])[0])
        if status == OK:
            return StepResult(out if moved else poses, True, "", touching, moved)
        reason = self.describe(status, touching)
        if moved:
            return StepResult(poses, False, reason, touching, moved, attempted=out, tipped=status == TIPPED)
        return StepResult(poses, False, reason, touching)

    def _contacts_by_step(self, n: int) -> list[tuple[tuple[str, str], ...]]:
        """Each of the first n steps' touching pairs, from the touching rows (step, link, object) of the last call."""
        out: list[tuple[tuple[str, str], ...]] = [()] * n
        rows = self._touch[:int(self._nt[0])].tolist()
        i = 0
        while i < len(rows):
            s = rows[i][0]
            j = i
            while j < len(rows) and rows[j][0] == s:
                j += 1
            if s < n:
                out[s] = self._pairs(tuple((r[1], r[2]) for r in rows[i:j]))
            i = j
        return out

    def _failing_pairs(self, step: int) -> tuple[tuple[str, str], ...]:
        rows = self._touch[:int(self._nt[0])].tolist()
        return self._pairs(tuple((r[1], r[2]) for r in rows if r[0] == step))

    def propagate(self, plane: PushPlane, q: np.ndarray, poses: np.ndarray, velocity, yaw_rate: float, nullspace,
                  steps: int, goal: Goal | None = None) -> Rollout:
        """One action (Alg. 2) of ``steps`` physics steps on ``plane``, in one call: the hand's ``velocity`` (2,) (m/s)
        on the push plane, its ``yaw_rate`` (rad/s) and the ``nullspace`` coefficient (nq,), from ``(q, poses)``; stops
        early at an invalid step, a failed projection, a joint too fast, or (with ``goal``) when the goal is reached."""
        p = self._p
        self._q_in[:] = q
        self._poses_in[:self.M] = np.asarray(poses, dtype=float).reshape(-1, 3)
        self._z_in[:] = nullspace
        if steps > self._out_capacity:
            self._out_capacity = max(steps, 2 * self._out_capacity, 64)
            self._qs_out = np.empty((self._out_capacity, self.nq))
            self._ps_out = np.empty((self._out_capacity, max(self.M, 1), 3))
            p["_qs_out"], p["_ps_out"] = ptr(self._qs_out), ptr(self._ps_out)
        g = self._goal_in(goal)
        end = self._lib.engine_propagate(self._handle, ctypes.byref(plane.native()), p["_q_in"], p["_poses_in"],
                                         float(velocity[0]), float(velocity[1]),
                                         float(yaw_rate), p["_z_in"], int(steps), ctypes.byref(g) if g is not None else None,
                                         p["_qs_out"], p["_ps_out"], p["_touch"], self.TOUCH_CAPACITY, p["_nt"],
                                         p["_done"], p["_status"], p["_info"])
        n = int(self._done[0])
        contacts = self._contacts_by_step(n)
        rollout = Rollout(self._qs_out[:n].copy(), self._ps_out[:n, :self.M].copy(), contacts, int(end))
        if end == End.INVALID:
            status = int(self._status[0])
            rollout.status = status
            rollout.reason = self.describe(status, self._failing_pairs(n))   # the failing step's touching pairs
        return rollout

    def _goal_in(self, goal: Goal | None) -> GoalIn | None:
        if goal is None:
            return None
        if goal.object_index is not None:
            return GoalIn(1, int(goal.object_index), float(goal.centre[0]), float(goal.centre[1]), float(goal.radius), None)
        q_goal = np.ascontiguousarray(goal.configuration, dtype=float)
        g = GoalIn(2, 0, 0.0, 0.0, float(goal.radius), ptr(q_goal))
        g._keep = q_goal
        return g

    def follow(self, qs: np.ndarray, poses: np.ndarray, *, carry_on: bool = False) -> Rollout:
        """The physics along a joint path ``qs`` (n + 1, nq) from ``poses`` (M, 3), in one call: the states after each
        step. Stops at the first invalid step unless ``carry_on``: then it continues from the poses that step computed."""
        qs = np.asarray(qs, dtype=float).reshape(-1, self.nq)
        n = len(qs) - 1
        p = self._p
        if n + 1 > self._follow_capacity:  # the path's buffers grow; their addresses are taken once per size
            self._follow_capacity = max(n + 1, 2 * self._follow_capacity, 64)
            self._qs_in = np.empty((self._follow_capacity, self.nq))
            self._ps_follow = np.empty((self._follow_capacity, max(self.M, 1), 3))
            p["_qs_in"], p["_ps_follow"] = ptr(self._qs_in), ptr(self._ps_follow)
        self._qs_in[:n + 1] = qs
        self._poses_in[:self.M] = np.asarray(poses, dtype=float).reshape(-1, 3)
        done = int(self._lib.engine_follow(self._handle, p["_qs_in"], n, p["_poses_in"], p["_ps_follow"], p["_touch"],
                                           self.TOUCH_CAPACITY, p["_nt"], int(carry_on), p["_status"], p["_info"]))
        status = int(self._status[0])
        rollout = Rollout(self._qs_in[1:done + 1].copy(), self._ps_follow[:done, :self.M].copy(),
                          self._contacts_by_step(done), End.COMPLETED if status == OK else End.INVALID, status)
        if status != OK:
            rollout.reason = self.describe(status, self._failing_pairs(int(done)))
        return rollout

    COUNTERS = ("steps", "validity_pairs", "contact_pairs", "patches", "solves", "gjk_runs", "gjk_iterations",
                "epa_runs", "epa_iterations")

    def counters(self) -> dict[str, int]:
        """What the engine has done since the last call (profiling): steps, pair queries, GJK and EPA work."""
        out = np.zeros(len(self.COUNTERS), np.int64)
        self._lib.engine_counters(self._handle, ptr(out))
        return dict(zip(self.COUNTERS, out.tolist()))

    # ------------------------------------------------------------------ queries on a state (for tests)
    def contacts(self, q: np.ndarray, poses: np.ndarray) -> list[tuple[int, int, int, np.ndarray, np.ndarray, float]]:
        """The raw contacts of a state within the contact margin, before the planar projection: ``(kind, i, j, point
        (3,), normal (3,) from i into j, depth)`` with the kinds and indices of ``src/step.hpp`` (``PairKind``)."""
        q = np.ascontiguousarray(q, dtype=float)
        poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
        cap = 256
        kind, ia, ib = (np.zeros(cap, np.int64) for _ in range(3))
        point, normal, depth = np.zeros((cap, 3)), np.zeros((cap, 3)), np.zeros(cap)
        n = self._lib.engine_query(self._handle, ptr(q), ptr(poses), cap, ptr(kind), ptr(ia), ptr(ib), ptr(point),
                                   ptr(normal), ptr(depth))
        return [(int(kind[k]), int(ia[k]), int(ib[k]), point[k].copy(), normal[k].copy(), float(depth[k])) for k in range(n)]

    def is_valid(self, q: np.ndarray, poses: np.ndarray, *, edge_margin: float | None = None) -> bool:
        """Whether a state is in the free state space (:meth:`planner.collision.CollisionWorld.is_valid`'s answer);
        ``edge_margin`` (m) replaces the world's for this check."""
        p = self._p
        self._q_in[:] = q
        self._poses_in[:self.M] = np.asarray(poses, dtype=float).reshape(-1, 3)
        margin = -1.0 if edge_margin is None else float(edge_margin)
        return self._lib.engine_valid(self._handle, p["_q_in"], p["_poses_in"], margin, p["_info"]) == OK

    def arm_is_valid(self, q: np.ndarray) -> bool:
        """Whether the arm alone is valid at ``q`` (nq,): within its joint limits, clear of the table, the obstacles
        and itself; the objects are not looked at."""
        self._q_in[:] = q
        return self._lib.engine_arm_valid(self._handle, self._p["_q_in"], self._p["_info"]) == OK

    def project(self, plane: PushPlane, q: np.ndarray, target_xy, iterations: int) -> tuple[np.ndarray, bool]:
        """:meth:`Propagator.project`: ``q`` onto the push plane with the hand at ``target_xy``; ``(q', ok)``."""
        self._q_in[:] = q
        ok = self._lib.engine_project(self._handle, ctypes.byref(plane.native()), self._p["_q_in"], float(target_xy[0]),
                                      float(target_xy[1]), int(iterations))
        return self._q_in.copy(), bool(ok)

    def planar_contacts(self, q: np.ndarray, q_new: np.ndarray, poses: np.ndarray):
        """The planar contacts of an arm step (:meth:`PushingModel.planar_contacts`'s), as
        :class:`~planner.physics.quasistatic.PlanarContact` s; empty when the step is invalid before them."""
        from ..physics.quasistatic import PlanarContact

        q, q_new = np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(q_new, dtype=float)
        poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
        cap = 128
        a, b = np.zeros(cap, np.int64), np.zeros(cap, np.int64)
        point, normal, motion = np.zeros((cap, 2)), np.zeros((cap, 2)), np.zeros((cap, 2))
        mu, gap = np.zeros(cap), np.zeros(cap)
        n = self._lib.engine_planar(self._handle, ptr(q), ptr(q_new), ptr(poses), cap, ptr(a), ptr(b), ptr(point),
                                    ptr(normal), ptr(mu), ptr(motion), ptr(gap))
        return [PlanarContact(int(a[k]), int(b[k]), point[k].copy(), normal[k].copy(), float(mu[k]), motion[k].copy(),
                              float(gap[k])) for k in range(max(n, 0))]

    # ------------------------------------------------------------------ parts (for tests)
    def joint_placements(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every joint's world placement at ``q``: rotations (J, 3, 3) and translations (J, 3)."""
        q = np.ascontiguousarray(q, dtype=float)
        J = self.model.kin[0].shape[0]
        R = np.empty((J, 3, 3))
        t = np.empty((J, 3))
        self._lib.engine_forward(self._handle, ptr(q), ptr(R), ptr(t))
        return R, t

    def hand_position(self, q: np.ndarray) -> np.ndarray:
        """The hand frame's world position (3,) at ``q`` (m), from the engine's kinematics."""
        R, t = self.joint_placements(q)
        j = int(self.model.kin[8])
        p = self.model.kin[10]
        # element by element, as the engine's R * p + t (numpy's @ may sum in another order)
        return np.array([R[j, r, 0] * p[0] + R[j, r, 1] * p[1] + R[j, r, 2] * p[2] + t[j, r] for r in range(3)])

    def hand_jacobian(self, q: np.ndarray) -> np.ndarray:
        """The hand frame's (6, nq) Jacobian at ``q``, linear rows first, world axes (LOCAL_WORLD_ALIGNED)."""
        q = np.ascontiguousarray(q, dtype=float)
        Jac = np.empty((6, self.nq))
        self._lib.engine_hand_jacobian(self._handle, ptr(q), ptr(Jac))
        return Jac

    def next_configuration(self, plane: PushPlane, q: np.ndarray, velocity, yaw_rate: float,
                           nullspace) -> tuple[np.ndarray, bool]:
        """Alg. 2, lines 5-6 (:meth:`Propagator.next_configuration` without the joint-speed test): ``(q_new, ok)``."""
        p = self._p
        self._q_in[:] = q
        self._z_in[:] = nullspace
        ok = self._lib.engine_next_configuration(self._handle, ctypes.byref(plane.native()), p["_q_in"], float(velocity[0]),
                                                 float(velocity[1]), float(yaw_rate), p["_z_in"], p["_q2_in"])
        return self._q2_in.copy(), bool(ok)
