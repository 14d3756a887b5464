"""The compiled engine's parts against their sources of truth: Pinocchio, coal, and the reference engine's kernels.

* forward kinematics and the hand Jacobian against ``pin.forwardKinematics`` / ``pin.computeFrameJacobian``;
* one step of Alg. 2 against :meth:`Propagator.next_configuration`;
* signed distances against coal (closed forms and polytopes to round-off; between curved solids to coal's
  own tolerance, and closer than coal to an independent minimisation);
* contact patches against ``coal.computeContactPatch``;
* Lemke's method and the quasistatic solve against the numba kernels the reference engine runs.
"""

from __future__ import annotations

import math
import zlib

import coal
import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

from planner import load_scene, scenes_dir
from planner.engine import CompiledEngine, End
from planner.engine.native import library
from planner.physics import Engine, PhysicsSettings, PushingModel
from planner.physics import compiled as numba_kernels
from planner.physics.limit_surface import LimitSurface
from planner.physics.quasistatic import PlanarContact, solve_quasistatic
from planner.planning.propagation import Propagator

SPHERE, CAPSULE, CYLINDER, BOX, CONVEX = 0, 1, 2, 3, 4
KINDS = ("sphere", "capsule", "cylinder", "box", "convex")


def _ptr(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


@pytest.fixture(scope="module")
def engine() -> CompiledEngine:
    scene = load_scene(scenes_dir() / "high_clutter.yaml")
    return PushingModel(scene).engine


# ---------------------------------------------------------------------- kinematics
def test_forward_kinematics_and_the_hand_jacobian_are_pinocchios(engine):
    robot = engine.world.robot
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(0)
    worst_fk = worst_jac = 0.0
    for _ in range(300):
        q = robot.random_configuration(rng)
        R, t = engine.joint_placements(q)
        pin.forwardKinematics(model, data, q)
        for j in range(model.njoints):
            worst_fk = max(worst_fk, np.abs(R[j] - data.oMi[j].rotation).max(), np.abs(t[j] - data.oMi[j].translation).max())
        J = pin.computeFrameJacobian(model, data, q, robot.end_effector, pin.LOCAL_WORLD_ALIGNED)
        worst_jac = max(worst_jac, np.abs(engine.hand_jacobian(q) - J).max())
    assert worst_fk < 1e-12 and worst_jac < 1e-12, (worst_fk, worst_jac)


def test_a_step_of_alg2_is_the_propagators(engine):
    scene = engine.physics.scene
    reference = Propagator(scene, PushingModel(scene, settings=PhysicsSettings(engine=Engine.REFERENCE)))
    compiled = Propagator(scene, engine.physics)
    rng = np.random.default_rng(1)
    q = np.asarray(scene.robot.start, dtype=float)
    worst, agreed = 0.0, 0
    for _ in range(200):
        action = reference.sample_action(rng, reference_bounds())
        q_ref, ok_ref = reference.next_configuration(q, action)
        q_eng, ok_eng = compiled.next_configuration(q, action)
        if ok_ref == ok_eng:
            agreed += 1
        if ok_ref and ok_eng:
            worst = max(worst, np.abs(q_ref - q_eng).max())
            q = q_ref
    # the eigen-decomposition and the 6 x 6 solves are LAPACK's in one, the engine's own in the other: round-off
    assert agreed == 200 and worst < 1e-9, (agreed, worst)


def test_following_a_path_in_one_call_is_stepping_it_one_call_a_step():
    from planner import PlannerSettings, PlanningProblem
    from planner.planning.pushes import ObjectPushes

    problem = PlanningProblem(load_scene(scenes_dir() / "low_clutter.yaml"), PlannerSettings())
    engine, propagator = problem.physics.engine, problem.propagator
    pushes = ObjectPushes(problem)
    rng = np.random.default_rng(4)
    compared = pushed = 0
    for _ in range(6):  # paths of different lengths: the path buffers grow and are reused
        q, poses = problem.start.q, problem.start.poses
        path = [q]
        for action in pushes.actions(rng, q, poses, reference_bounds()):
            for _ in range(propagator.steps_of(action)):
                q_new, ok = propagator.next_configuration(path[-1], action)
                if not ok:
                    break
                path.append(q_new)
        rollout = engine.follow(np.array(path), poses)
        for k, (q_k, q_next) in enumerate(zip(path[:-1], path[1:])):
            one = engine.step(q_k, q_next, poses)
            if not one.valid:
                assert k == len(rollout.q) and rollout.end == End.INVALID, (k, len(rollout.q), rollout.end)
                break
            assert np.array_equal(rollout.q[k], q_next) and np.array_equal(rollout.poses[k], one.poses)
            assert rollout.contacts[k] == one.contacts
            pushed += bool(one.moved)
            compared += 1
            poses = one.poses
    assert compared > 50 and pushed > 10, (compared, pushed)


def reference_bounds():
    from planner.planning.settings import ActionBounds

    return ActionBounds()


# ---------------------------------------------------------------------- signed distances
def _random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return pin.Quaternion(q[0], q[1], q[2], q[3]).toRotationMatrix()


def _solid(kind: str, rng):
    """(kind code, sizes (3,), hull vertices (V, 3), the coal geometry)."""
    if kind == "sphere":
        r = rng.uniform(0.02, 0.1)
        return SPHERE, np.array([r, 0, 0.]), np.zeros((0, 3)), coal.Sphere(r)
    if kind == "capsule":
        r, h = rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.2)
        return CAPSULE, np.array([r, h / 2, 0]), np.zeros((0, 3)), coal.Capsule(r, h)
    if kind == "cylinder":
        r, h = rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.2)
        return CYLINDER, np.array([r, h / 2, 0]), np.zeros((0, 3)), coal.Cylinder(r, h)
    if kind == "box":
        s = rng.uniform(0.02, 0.2, 3)
        return BOX, s / 2, np.zeros((0, 3)), coal.Box(*s)
    pts = rng.normal(size=(30, 3)) * [0.05, 0.07, 0.04]
    hull = coal.StdVec_Vec3s()
    for p in pts[ConvexHull(pts).vertices]:
        hull.append(p)
    geometry = coal.Convex.convexHull(hull, False, "")
    verts = np.array([np.asarray(geometry.point(i)) for i in range(geometry.num_points)])
    return CONVEX, np.zeros(3), np.ascontiguousarray(verts), geometry


def _args(solid, R, t):
    kind, size, verts, _ = solid
    arrays = [np.ascontiguousarray(size, float), np.ascontiguousarray(R.ravel()), np.ascontiguousarray(t, float),
              verts if len(verts) else np.zeros((1, 3))]
    return arrays, (kind, _ptr(arrays[0]), _ptr(arrays[1]), _ptr(arrays[2]), _ptr(arrays[3]), len(verts))


def engine_pair(a, Ra, ta, b, Rb, tb, upper=10.0):
    """The engine's (sd, normal, p1, p2) of two solids, and the arrays its patch call needs."""
    keep_a, args_a = _args(a, Ra, ta)
    keep_b, args_b = _args(b, Rb, tb)
    out = np.zeros(11)
    library().geometry_pair(*args_a, *args_b, upper, _ptr(out))
    return out[1], out[2:5].copy(), out[5:8].copy(), out[8:11].copy(), (keep_a, args_a, keep_b, args_b)


def coal_pair(a, Ra, ta, b, Rb, tb):
    req = coal.CollisionRequest()
    req.enable_contact, req.security_margin, req.num_max_contacts, req.gjk_tolerance = True, 10.0, 1, 1e-9
    res = coal.CollisionResult()
    coal.collide(a[3], coal.Transform3s(Ra, ta), b[3], coal.Transform3s(Rb, tb), req, res)
    return res, res.getContact(0)


CURVED = {"cylinder"}


@pytest.mark.parametrize("k1", KINDS)
@pytest.mark.parametrize("k2", KINDS)
def test_signed_distances_are_coals(k1, k2):
    # Closed forms (a sphere with anything coal solves in closed form) and polytopes (GJK/EPA end on exact faces)
    # agree with coal to its GJK tolerance (coal stops at 1e-9 of the squared distance: 5e-12 m short of two boxes
    # 10 cm apart, see the next test); with a cylinder, to coal's GJK and EPA tolerances (1e-9 relative, 1e-6 m).
    rng = np.random.default_rng(zlib.crc32(f"{k1}-{k2}".encode()))
    curved = bool({k1, k2} & CURVED)
    worst_sd = worst_n = worst_consistency = 0.0
    for _ in range(150):
        a, b = _solid(k1, rng), _solid(k2, rng)
        Ra, Rb = _random_rotation(rng), _random_rotation(rng)
        ta, tb = rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.1, 0.1, 3)
        sd, n, p1, p2, _ = engine_pair(a, Ra, ta, b, Rb, tb)
        _, c = coal_pair(a, Ra, ta, b, Rb, tb)
        worst_sd = max(worst_sd, abs(sd - c.penetration_depth))
        if not curved:
            worst_n = max(worst_n, np.linalg.norm(n - c.normal))
        worst_consistency = max(worst_consistency, np.linalg.norm(p2 - p1 - sd * n))
    assert worst_consistency < (1e-7 if curved else 1e-12), worst_consistency   # EPA's faces between curved solids
    if curved:
        assert worst_sd < 2e-6, worst_sd
    else:
        assert worst_sd < 1e-10 and worst_n < 1e-9, (worst_sd, worst_n)


def test_signed_distances_of_boxes_at_known_separations_are_exact():
    # Two 10 cm cubes, parallel, at separations and overlaps known exactly: the engine's answer to round-off
    # (coal's is 5e-12 m short at 10 cm).
    cube = lambda: (BOX, np.array([0.05, 0.05, 0.05]), np.zeros((0, 3)), coal.Box(0.1, 0.1, 0.1))  # noqa: E731
    R = np.eye(3)
    for gap, offset in [(0.1, 0.0), (0.002, 0.03), (-0.001, 0.02), (-0.004, -0.045)]:
        sd, n, p1, p2, _ = engine_pair(cube(), R, np.zeros(3), cube(), R, np.array([0.1 + gap, offset, 0.01]))
        assert abs(sd - gap) < 1e-15 and np.abs(n - [1, 0, 0]).max() < 1e-14, (gap, sd, n)
    sphere = (SPHERE, np.array([0.03, 0, 0]), np.zeros((0, 3)), coal.Sphere(0.03))
    sd, n, p1, p2, _ = engine_pair(sphere, R, np.array([0.0, 0.0, 0.2]), cube(), R, np.zeros(3))
    assert abs(sd - (0.2 - 0.05 - 0.03)) < 1e-15 and np.abs(n - [0, 0, -1]).max() < 1e-15


def _support(solid, R, t, d):
    kind, size, verts, _ = solid
    dl = R.T @ d
    if kind == SPHERE:
        p = np.zeros(3) + size[0] * dl
    elif kind == CAPSULE:
        p = np.array([0, 0, size[1] if dl[2] > 0 else -size[1]]) + size[0] * dl
    elif kind == CYLINDER:
        r = math.hypot(dl[0], dl[1])
        p = np.array([size[0] * dl[0] / r, size[0] * dl[1] / r, size[1] if dl[2] > 0 else -size[1]])
    elif kind == BOX:
        p = np.where(dl > 0, size, -size)
    else:
        p = verts[np.argmax(verts @ dl)]
    return d @ (R @ p + t)


@pytest.mark.parametrize("k1, k2", [("box", "cylinder"), ("cylinder", "cylinder"), ("cylinder", "convex")])
def test_penetration_of_curved_solids_is_closer_than_coals_to_the_minimisation(k1, k2):
    # The penetration depth is the minimum over directions d of h_A(d) + h_B(-d) (support functions); the engine's
    # EPA runs to 1e-9 m, coal's to 1e-6 m.
    rng = np.random.default_rng(7)
    mine, theirs = [], []
    while len(mine) < 40:
        a, b = _solid(k1, rng), _solid(k2, rng)
        Ra, Rb = _random_rotation(rng), _random_rotation(rng)
        ta, tb = rng.uniform(-0.02, 0.02, 3), rng.uniform(-0.02, 0.02, 3)
        sd, n, _, _, _ = engine_pair(a, Ra, ta, b, Rb, tb)
        if sd >= 0:
            continue
        _, c = coal_pair(a, Ra, ta, b, Rb, tb)

        def f(x):
            d = np.array([math.cos(x[0]) * math.cos(x[1]), math.sin(x[0]) * math.cos(x[1]), math.sin(x[1])])
            return _support(a, Ra, ta, d) + _support(b, Rb, tb, -d)

        best = math.inf
        for start in [n] + [rng.normal(size=3) for _ in range(10)]:
            start = start / np.linalg.norm(start)
            x0 = [math.atan2(start[1], start[0]), math.asin(max(-1.0, min(1.0, start[2])))]
            best = min(best, minimize(f, x0, method="Nelder-Mead", options=dict(xatol=1e-13, fatol=1e-15, maxiter=4000)).fun)
        mine.append(abs(-best - sd))
        theirs.append(abs(-best - c.penetration_depth))
    assert max(mine) < 1e-8 and np.median(mine) < 0.05 * np.median(theirs), (max(mine), np.median(mine), np.median(theirs))


# ---------------------------------------------------------------------- patches
@pytest.mark.parametrize("k1, k2", [("box", "box"), ("box", "convex"), ("convex", "box"), ("sphere", "box"),
                                    ("capsule", "box")])
def test_contact_patches_are_coals(k1, k2):
    # Polytope pairs: the same patch points to round-off, in coal's order; half the pairs have parallel faces.
    rng = np.random.default_rng(zlib.crc32(f"{k1}-{k2}-patch".encode()))
    request = coal.ContactPatchRequest()
    compared, sizes_differ, errors = 0, 0, []
    for trial in range(200):
        a, b = _solid(k1, rng), _solid(k2, rng)
        Ra, Rb = _random_rotation(rng), _random_rotation(rng)
        if trial % 2:
            Rb = Ra.copy()
        ta, tb = rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.1, 0.1, 3)
        sd, n, p1, _, (keep_a, args_a, keep_b, args_b) = engine_pair(a, Ra, ta, b, Rb, tb)
        res, _ = coal_pair(a, Ra, ta, b, Rb, tb)
        result = coal.ContactPatchResult(request)
        coal.computeContactPatch(a[3], coal.Transform3s(Ra, ta), b[3], coal.Transform3s(Rb, tb), res, request, result)
        patch = result.getContactPatch(0)
        theirs = np.array([patch.getPointShape1(i) for i in range(patch.size())])
        points = np.zeros((64, 3))
        m = library().geometry_patch(*args_a, *args_b, _ptr(n), _ptr(p1), sd, _ptr(points))
        if m != len(theirs):
            # coal's two-segment case (parallel edges or a capsule's side) answers one point or two on the sign of a
            # cross product of round-off size: either answer is coal's; any other difference is not
            assert max(m, len(theirs)) <= 2, (m, len(theirs))
            sizes_differ += 1
            continue
        compared += 1
        errors.append(np.abs(points[:m] - theirs).max())
    # a corner within round-off of the 1 mm band about the contact plane is in one support set and not the other
    # (coal's model is discontinuous there): a few cases in a hundred may differ, by up to the band
    close = sum(e < 1e-9 for e in errors)
    assert close >= 0.97 * compared and max(errors) < 1e-3 and sizes_differ <= 0.1 * 200, (close, compared, sizes_differ)


# ---------------------------------------------------------------------- the quasistatic solve
def test_lemkes_method_is_the_reference_kernels():
    rng = np.random.default_rng(3)
    worst, statuses = 0.0, 0
    for _ in range(300):
        n = int(rng.integers(2, 13))
        A = rng.normal(size=(n, n))
        M = A @ A.T + 0.1 * np.eye(n) if rng.uniform() < 0.7 else A
        q = rng.normal(size=n)
        status_ref, z_ref = numba_kernels.lcp(M, q, 1e-10, 0)
        z = np.zeros(n)
        status = library().lcp_solve(_ptr(np.ascontiguousarray(M)), _ptr(q), n, 1e-10, _ptr(z))
        statuses += status == status_ref
        if status == status_ref == 0:
            worst = max(worst, np.abs(z - z_ref).max() / max(1.0, np.abs(z_ref).max()))
    assert statuses == 300 and worst < 1e-12, (statuses, worst)


def _random_contacts(rng, n_bodies: int, K: int):
    centres = rng.uniform(-0.1, 0.1, (n_bodies, 2))
    surfaces = [LimitSurface(float(rng.uniform(0.01, 0.05)), float(rng.uniform(0.5, 2.0))) for _ in range(n_bodies)]
    contacts = []
    for _ in range(K):
        b = int(rng.integers(n_bodies))
        a = -1 if rng.uniform() < 0.6 or n_bodies == 1 else int(rng.choice([j for j in range(n_bodies) if j != b]))
        angle = rng.uniform(-math.pi, math.pi)
        normal = np.array([math.cos(angle), math.sin(angle)])
        point = centres[b] - 0.03 * normal + rng.normal(scale=0.01, size=2)
        motion = rng.normal(scale=0.002, size=2) if a < 0 else np.zeros(2)
        contacts.append(PlanarContact(a, b, point, normal, float(rng.uniform(0.1, 0.8)), motion,
                                      float(rng.uniform(-0.002, 0.001))))
    return centres, surfaces, contacts


def test_the_quasistatic_solve_is_the_reference_engines():
    # Active sets, islands, motion cones, single-body LCPs and the coupled gain iteration, on random contact sets.
    rng = np.random.default_rng(4)
    worst, same_status = 0.0, 0
    trials = 300
    for trial in range(trials):
        n_bodies = 1 + trial % 3
        centres, surfaces, contacts = _random_contacts(rng, n_bodies, int(rng.integers(1, 6)))
        try:
            ref, ref_status = solve_quasistatic(centres, surfaces, contacts), 0
        except Exception:   # noqa: BLE001 (a jam)
            ref, ref_status = None, 1
        K = len(contacts)
        arrays = dict(a=np.array([c.a for c in contacts], np.int64), b=np.array([c.b for c in contacts], np.int64),
                      point=np.array([c.point for c in contacts]), normal=np.array([c.normal for c in contacts]),
                      mu=np.array([c.mu for c in contacts]), motion=np.array([c.pusher_motion for c in contacts]),
                      gap=np.array([c.gap for c in contacts]))
        adiag = np.array([s.a_diagonal for s in surfaces])
        c = np.array([s.c for s in surfaces])
        twists = np.zeros((n_bodies, 3))
        cen = np.ascontiguousarray(centres)
        status = library().quasistatic_solve(n_bodies, _ptr(cen), _ptr(adiag), _ptr(c), K, *(
            _ptr(arrays[k]) for k in ("a", "b", "point", "normal", "mu", "motion", "gap")), _ptr(twists))
        same_status += (status != 0) == bool(ref_status)
        if status == 0 and ref is not None:
            worst = max(worst, np.abs(twists - ref).max())
    assert same_status >= trials - 2 and worst < 1e-9, (same_status, worst)


def test_the_portable_elementary_functions_are_accurate_and_python_computes_the_engines_bits():
    """sin, cos and atan of portable_math.hpp within a few units in the last place of libm's, and planner.util's
    twins the same bits; one ulp more in the engine's constants (a wrong coefficient) fails it."""
    from planner.util import _atan, atan2, sin_cos

    lib = library()
    out = np.zeros(3)
    rng = np.random.default_rng(5)
    xs = np.concatenate([rng.uniform(-40.0, 40.0, 20000), rng.uniform(-1.0, 1.0, 5000), rng.uniform(0.0, 6.0, 5000),
                         [0.0, math.pi, -math.pi / 2, 1e-300, 0.4142135623730951, 1.0]])
    worst = {"sin": 0.0, "cos": 0.0, "atan": 0.0}
    for x in xs:
        x = float(x)
        lib.portable_functions(x, _ptr(out))
        s, c = sin_cos(x)
        assert (s, c, _atan(x)) == (out[0], out[1], out[2]), x
        for name, mine, libm in (("sin", s, math.sin(x)), ("cos", c, math.cos(x)), ("atan", out[2], math.atan(x))):
            worst[name] = max(worst[name], abs(mine - libm) / math.ulp(max(abs(libm), 1e-300)))
    assert worst["sin"] <= 4 and worst["cos"] <= 4 and worst["atan"] <= 8, worst
    for y, x in ((1.0, 1.0), (-1.0, -2.0), (0.5, -3.0), (-2.0, 0.0), (0.0, 0.0), (3.0, 1e-9)):
        assert abs(atan2(y, x) - math.atan2(y, x)) <= 8 * math.ulp(math.pi), (y, x)


def test_epa_between_a_cylinder_and_a_box_holds_under_round_off_of_the_placement():
    """A state of the engine's cross-check (sixteen_objects: link 5's cylinder 2.5 cm into the target box) on which
    round-off in which faces a support point sees broke EPA's polytope: of 300 placements 1e-12 m apart, a few gave
    depths between 0 and 27 cm against coal's 2.5 cm. Every one is coal's now, within 1e-6 m."""
    R_cyl = np.array([float.fromhex("-0x1.cd05ee994c86ap-2"), float.fromhex("-0x1.7a88ece2ba1f5p-1"), float.fromhex("-0x1.005bd174bf323p-1"), float.fromhex("-0x1.9cc94c57a0a14p-1"), float.fromhex("0x1.27bc66f130f6ep-1"), float.fromhex("-0x1.060b5c43e20fap-3"), float.fromhex("0x1.8904b4916a59cp-2"), float.fromhex("0x1.626048af09d28p-2"), float.fromhex("-0x1.b65449bcb2dd1p-1")]).reshape(3, 3)
    t_cyl = np.array([float.fromhex("-0x1.af323e3a23f0ep-2"), float.fromhex("-0x1.f90736fd9fb86p-2"), float.fromhex("0x1.db73696d326e2p-1")])
    R_box = np.array([float.fromhex("-0x1.f311d3d22b991p-1"), float.fromhex("0x1.c95b88fbc3e63p-3"), float.fromhex("0x0.0p+0"), float.fromhex("-0x1.c95b88fbc3e63p-3"), float.fromhex("-0x1.f311d3d22b991p-1"), float.fromhex("0x0.0p+0"), float.fromhex("0x0.0p+0"), float.fromhex("0x0.0p+0"), float.fromhex("0x1.0000000000000p+0")]).reshape(3, 3)
    t_box = np.array([float.fromhex("-0x1.ead4aaea3e03ap-2"), float.fromhex("-0x1.1fb9fa2f12bccp-1"), float.fromhex("0x1.a8f5c28f5c28fp-1")])
    lib = library()
    rng = np.random.default_rng(0)
    cyl, box = coal.Cylinder(0.04, 0.11), coal.Box(0.08, 0.08, 0.18)
    size_cyl, size_box, out, none = np.array([0.04, 0.055, 0.0]), np.array([0.04, 0.04, 0.09]), np.zeros(11), np.zeros(0)
    worst = 0.0
    for _ in range(300):
        t = t_cyl + rng.normal(scale=1e-12, size=3)
        lib.geometry_pair(CYLINDER, _ptr(size_cyl), _ptr(R_cyl), _ptr(t), _ptr(none), 0,
                          BOX, _ptr(size_box), _ptr(R_box), _ptr(t_box), _ptr(none), 0, 1.0, _ptr(out))
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        coal.distance(cyl, coal.Transform3s(R_cyl, t), box, coal.Transform3s(R_box, t_box), req, res)
        worst = max(worst, abs(out[1] - res.min_distance))
    assert worst < 2e-6, worst
