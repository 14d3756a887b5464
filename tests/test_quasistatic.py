"""The quasistatic pushing model, one object: limit surfaces, the motion cone, multi-contact complementarity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planner.physics import Contact, Jammed, LimitSurface, motion_cone_twist, object_twist, object_twist_and_forces
from planner.physics.lcp import LCPFailure, solve_lcp

SQUARE = LimitSurface.rectangle(0.1, 0.1)


def _mean_distance_numeric(inside, bounds, n=1600) -> float:
    """(1/A)∫‖r - centroid‖dA on a fine grid."""
    (x0, x1), (y0, y1) = bounds
    xs = np.linspace(x0, x1, n)
    ys = np.linspace(y0, y1, n)
    X, Y = np.meshgrid(xs, ys)
    mask = inside(X, Y)
    cx, cy = X[mask].mean(), Y[mask].mean()
    return float(np.hypot(X[mask] - cx, Y[mask] - cy).mean())


# ------------------------------------------------------------------ limit surfaces
def test_disc_c_is_two_thirds_of_the_radius_and_matches_integration():
    R = 0.05
    numeric = _mean_distance_numeric(lambda x, y: x * x + y * y <= R * R, ((-R, R), (-R, R)))
    assert LimitSurface.disc(R).c == pytest.approx(2 * R / 3)
    assert LimitSurface.disc(R).c == pytest.approx(numeric, rel=2e-3)


def test_rectangle_closed_form_matches_integration_and_the_polygon_formula():
    a, b = 0.12, 0.05
    numeric = _mean_distance_numeric(lambda x, y: (abs(x) <= a / 2) & (abs(y) <= b / 2), ((-a / 2, a / 2), (-b / 2, b / 2)))
    closed = LimitSurface.rectangle(a, b).c
    polygon = LimitSurface.from_polygon(np.array([[-a / 2, -b / 2], [a / 2, -b / 2], [a / 2, b / 2], [-a / 2, b / 2]])).c
    assert closed == pytest.approx(numeric, rel=2e-3)
    assert polygon == pytest.approx(closed, rel=1e-12)
    assert LimitSurface.rectangle(0.1, 0.1).c == pytest.approx(0.3826 * 0.1, rel=1e-3)


def test_l_shaped_polygon_matches_integration():
    L = np.array([[0, 0], [0.1, 0], [0.1, 0.03], [0.03, 0.03], [0.03, 0.08], [0, 0.08]], dtype=float)

    def inside(x, y):
        return ((x >= 0) & (x <= 0.1) & (y >= 0) & (y <= 0.03)) | ((x >= 0) & (x <= 0.03) & (y >= 0) & (y <= 0.08))

    ls = LimitSurface.from_polygon(L)
    assert ls.c == pytest.approx(_mean_distance_numeric(inside, ((0, 0.1), (0, 0.08))), rel=2e-3)
    # the centre of pressure is the L's centroid
    area = 0.1 * 0.03 + 0.03 * 0.05
    cx = (0.1 * 0.03 * 0.05 + 0.03 * 0.05 * 0.015) / area
    cy = (0.1 * 0.03 * 0.015 + 0.03 * 0.05 * 0.055) / area
    assert ls.centre == pytest.approx((cx, cy))


def test_rim_and_corner_supports():
    square = np.array([[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]])
    assert LimitSurface.from_points(square).c == pytest.approx(0.5 * math.hypot(0.1, 0.1))
    # rim of a square: mean distance of its outline, (1/(4a)) * 4 * ∫_{-a/2}^{a/2} sqrt((a/2)^2 + t^2) dt
    h = 0.05
    expected = (h * math.sqrt(2 * h * h) + h * h * math.asinh(1.0)) / (2 * h)
    assert LimitSurface.from_outline(square).c == pytest.approx(expected, rel=1e-12)
    circle = np.column_stack([np.cos(np.linspace(0, 2 * np.pi, 400, endpoint=False)), np.sin(np.linspace(0, 2 * np.pi, 400, endpoint=False))]) * 0.04
    assert LimitSurface.from_outline(circle).c == pytest.approx(0.04, rel=1e-4)


def test_limit_surface_of_scene_objects_follows_the_pressure_setting():
    from planner import load_scene
    from conftest import SCENES

    scene = load_scene(SCENES / "high_clutter.yaml")
    target, blue, can, bowl = scene.objects
    assert LimitSurface.for_object(target).c == pytest.approx(LimitSurface.rectangle(0.08, 0.08).c)
    assert LimitSurface.for_object(can).c == pytest.approx(2 * 0.033 / 3)
    ls_bowl = LimitSurface.for_object(bowl)  # pressure: rim, on the bowl's footprint outline
    assert ls_bowl.c == pytest.approx(0.08, rel=0.01)
    assert LimitSurface.for_object(target).f_max == pytest.approx(target.friction * target.mass * 9.81)


# ------------------------------------------------------------------ one contact: the motion cone
def test_push_through_the_centre_translates_without_turning():
    V = object_twist(SQUARE, [Contact(point=(-0.05, 0.0), normal=(1.0, 0.0), velocity=(0.02, 0.0), mu=0.3)])
    np.testing.assert_allclose(V, [0.02, 0.0, 0.0], atol=1e-15)


def test_off_centre_sticking_push_matches_the_closed_form_and_turns_away():
    c = Contact(point=(-0.05, 0.02), normal=(1.0, 0.0), velocity=(0.01, 0.0), mu=0.5)
    V = object_twist(SQUARE, [c])
    x, y, c2 = -0.05, 0.02, SQUARE.c ** 2
    d = c2 + x * x + y * y
    vx, vy = (c2 + x * x) * 0.01 / d, x * y * 0.01 / d
    np.testing.assert_allclose(V, [vx, vy, (x * vy - y * vx) / c2], rtol=1e-9)
    assert np.sign(V[2]) == np.sign(x * 0.0 - y * 0.01)  # sign of r × v: turns away from the pusher
    # sticking: the object's point moves with the pusher
    u = np.array([V[0] - V[2] * y, V[1] + V[2] * x])
    np.testing.assert_allclose(u, [0.01, 0.0], atol=1e-12)


def test_push_outside_the_motion_cone_slides_on_the_cone_edge():
    mu = 0.2
    c = Contact(point=(-0.05, 0.0), normal=(1.0, 0.0), velocity=(0.01, 0.008), mu=mu)
    V, f_n, f_t = object_twist_and_forces(SQUARE, [c])
    assert abs(f_t[0]) == pytest.approx(mu * f_n[0], rel=1e-9)  # the force is on the cone's edge
    u = np.array([V[0] - V[2] * 0.0, V[1] + V[2] * -0.05])
    assert u[0] == pytest.approx(0.01, rel=1e-9)                 # normal velocities equal
    slip = 0.008 - u[1]
    assert slip > 0 and np.sign(f_t[0]) == np.sign(slip)         # friction on the object drags it along the slip
    np.testing.assert_allclose(V, motion_cone_twist(SQUARE, c), rtol=1e-9)


def test_frictionless_contact_moves_the_object_only_along_the_normal_wrench():
    c = Contact(point=(-0.05, 0.03), normal=(1.0, 0.0), velocity=(0.01, 0.01), mu=0.0)
    V = object_twist(SQUARE, [c])
    # V ∝ A W n with W n = (1, 0, -y): the pusher's tangential motion does nothing
    expected = np.array([1.0, 0.0, -0.03 / SQUARE.c ** 2])
    expected *= 0.01 / (expected[0] - expected[2] * 0.03)  # the object's normal velocity at the contact is the pusher's
    np.testing.assert_allclose(V, expected, rtol=1e-9)
    np.testing.assert_allclose(motion_cone_twist(SQUARE, c), expected, rtol=1e-9)


def test_a_separating_contact_does_nothing():
    for velocity in [(-0.01, 0.0), (0.0, 0.01), (-0.01, 0.02)]:
        c = Contact(point=(-0.05, 0.01), normal=(1.0, 0.0), velocity=velocity, mu=0.4)
        assert np.all(object_twist(SQUARE, [c]) == 0.0)
        assert np.all(motion_cone_twist(SQUARE, c) == 0.0)


def test_two_symmetric_contacts_translate_without_turning():
    cs = [Contact((-0.05, 0.03), (1.0, 0.0), (0.01, 0.0), 0.3), Contact((-0.05, -0.03), (1.0, 0.0), (0.01, 0.0), 0.3)]
    V = object_twist(SQUARE, cs)
    np.testing.assert_allclose(V, [0.01, 0.0, 0.0], atol=1e-12)


def test_an_opposed_squeeze_jams():
    cs = [Contact((-0.05, 0.0), (1.0, 0.0), (0.01, 0.0), 0.3), Contact((0.05, 0.0), (-1.0, 0.0), (-0.01, 0.0), 0.3)]
    with pytest.raises(Jammed):
        object_twist(SQUARE, cs)


def test_two_pushers_moving_together_carry_the_object():
    cs = [Contact((-0.05, 0.0), (1.0, 0.0), (0.01, 0.0), 0.3), Contact((0.0, -0.05), (0.0, 1.0), (0.01, 0.0), 0.3)]
    V = object_twist(SQUARE, cs)
    np.testing.assert_allclose(V, [0.01, 0.0, 0.0], atol=1e-12)


# ------------------------------------------------------------------ properties
def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


@st.composite
def contact_on_square(draw):
    """A contact on a face of the 0.1 m square: point on the face, normal into it."""
    face = draw(st.integers(0, 3))
    along = draw(st.floats(-0.05, 0.05))
    normal = [np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.array([-1.0, 0.0]), np.array([0.0, -1.0])][face]
    point = -normal * 0.05 + np.array([-normal[1], normal[0]]) * along
    speed = draw(st.floats(0.001, 0.05))
    angle = draw(st.floats(-math.pi, math.pi))
    return Contact(point, normal, speed * _unit(angle), draw(st.floats(0.0, 1.0)))


@settings(max_examples=300, deadline=None)
@given(contact_on_square(), st.floats(0.3, 3.0))
def test_single_contact_agrees_with_the_motion_cone(c, aspect):
    ls = LimitSurface.rectangle(0.1, 0.1 * aspect)
    V = object_twist(ls, [c])
    expected = motion_cone_twist(ls, c)
    assert np.all(np.isfinite(V))
    # 1e-9 relative; entries that vanish compare to round-off of the problem's own scale (|v|, |v|/c)
    speed = float(np.linalg.norm(c.velocity))
    np.testing.assert_allclose(V[:2], expected[:2], rtol=1e-9, atol=1e-12 * speed)
    np.testing.assert_allclose(V[2], expected[2], rtol=1e-9, atol=1e-12 * speed / ls.c)


@settings(max_examples=300, deadline=None)
@given(st.lists(contact_on_square(), min_size=1, max_size=4))
def test_multi_contact_solutions_satisfy_coulomb_complementarity(contacts):
    try:
        V, f_n, f_t = object_twist_and_forces(SQUARE, contacts)
    except Jammed:
        assume(False)
        return
    assert np.all(np.isfinite(V))
    scale = max(1.0, float(np.abs(f_n).max(initial=0.0)))
    for c, fn, ft in zip(contacts, f_n, f_t):
        r, n, v = np.asarray(c.point), np.asarray(c.normal), np.asarray(c.velocity)
        t = np.array([-n[1], n[0]])
        u = np.array([V[0] - V[2] * r[1], V[1] + V[2] * r[0]])     # the object's velocity at the contact
        gap_rate = n @ (u - v)
        assert fn >= -1e-9 * scale
        assert gap_rate >= -1e-9                                     # never penetrates
        assert abs(ft) <= c.mu * fn + 1e-9 * scale                   # inside the friction cone
        if fn > 1e-9 * scale:
            assert gap_rate == pytest.approx(0.0, abs=1e-9)          # pushing: normal velocities equal
            slip = t @ (v - u)
            if abs(ft) < c.mu * fn - 1e-7 * scale:
                assert slip == pytest.approx(0.0, abs=1e-9)          # sticking
            elif abs(slip) > 1e-9:                                   # sliding: on the cone's edge, opposing the slip
                assert abs(ft) == pytest.approx(c.mu * fn, abs=1e-9 * scale)
                assert abs(ft) <= 1e-12 * scale or np.sign(ft) == np.sign(slip)


# ------------------------------------------------------------------ the LCP solver itself
def test_lemke_solves_a_known_lcp_and_reports_infeasible_ones():
    M = np.array([[2.0, 1.0], [1.0, 2.0]])
    q = np.array([-5.0, -6.0])
    z = solve_lcp(M, q)
    w = M @ z + q
    assert np.all(z >= 0) and np.all(w >= -1e-12) and abs(z @ w) < 1e-12
    np.testing.assert_allclose(z, [4 / 3, 7 / 3])
    with pytest.raises(LCPFailure):
        solve_lcp(np.array([[-1.0]]), np.array([-1.0]))
    assert np.all(solve_lcp(M, np.array([1.0, 2.0])) == 0)


def _planning_lcps(monkeypatch) -> list[tuple[np.ndarray, np.ndarray]]:
    """The LCPs of a short search on seven_objects (box faces pushed at two points, objects pushing
    objects, resting bodies as obstacles): the degenerate, tied pivots the lexicographic rule exists for.
    The island solves run in numpy (planner/physics/quasistatic_numpy.py), which assembles each
    LCP and hands it to ``solve_lcp``, where it is recorded."""
    import planner
    from planner.physics import quasistatic_numpy

    seen: list[tuple[np.ndarray, np.ndarray]] = []

    def recording(M, q, **kwargs):
        seen.append((np.array(M), np.array(q)))
        return solve_lcp(M, q, **kwargs)

    monkeypatch.setattr(quasistatic_numpy, "solve_lcp", recording)
    scene = planner.load_scene(planner.scenes_dir() / "seven_objects.yaml")
    planner.plan(scene, "push_rrt", max_iterations=150, time_budget=300, seed=3,
                 settings=_reference_push_rrt(planner.QuasistaticSolve.NUMPY))
    return seen


def _reference_push_rrt(solve=None):
    """push_rrt's settings on the reference engine, whose quasistatic solve these kernels are."""
    from dataclasses import replace

    import planner

    settings = planner.planner_info("push_rrt").default_settings()
    solve = solve or settings.physics.quasistatic_solve
    return replace(settings, physics=replace(settings.physics, engine=planner.Engine.REFERENCE, quasistatic_solve=solve))


def test_the_compiled_lemke_kernel_pivots_as_the_numpy_method_to_the_bit(monkeypatch):
    """The compiled pivoting reproduces the whole-array numpy Lemke method (tests/lemke_reference.py):
    the same final basis on every LCP of a search, failures alike, and the same solution to round-off
    (the refinement's LAPACK solve is numba's in the kernel, numpy's in the reference)."""
    from lemke_reference import reference_lcp
    from planner.physics import compiled

    problems = _planning_lcps(monkeypatch)
    solved = failed = differ = 0
    for M, q in problems:
        bases: list = []
        try:
            expected = reference_lcp(M, q, basis_out=bases)
        except LCPFailure:
            with pytest.raises(LCPFailure):
                solve_lcp(M, q)
            failed += 1
            continue
        z = solve_lcp(M, q)
        if not bases:   # q >= 0: nothing pivots
            assert np.array_equal(z, expected)
            continue
        n = len(q)
        T = np.zeros((n, 2 * n + 2))
        T[:, :n], T[:, n:2 * n], T[:, 2 * n], T[:, -1] = np.eye(n), -M, -1.0, q / np.abs(q).max()
        basis = np.arange(n)
        assert compiled.lemke(T, basis, n, 1e-10 * max(1.0, float(np.abs(M).max())), 50 * (n + 1)) == compiled.SOLVED
        assert np.array_equal(basis, bases[0]), (M, q, basis, bases[0])          # the same pivots
        scale = float(np.abs(expected).max())
        assert np.allclose(z, expected, rtol=1e-12, atol=1e-13 * scale), (M, q, z, expected)
        differ += not np.array_equal(z, expected)
        solved += 1
    assert solved > 500, (solved, failed)
    assert differ < solved / 10, (differ, solved)   # most refinements agree to the bit too


def test_the_compiled_coupled_solve_gives_the_python_versions_twists_and_jams(monkeypatch):
    """The touching objects' gain iteration, compiled (planner/physics/compiled.py), against the Python it
    replaced (planner/physics/quasistatic_numpy.py) on every coupled solve of a seven_objects search: the same
    twists to round-off, and a jam exactly where the Python jams."""
    import planner
    from planner.physics import quasistatic
    from planner.physics.quasistatic_numpy import numpy_coupled

    compiled = quasistatic._coupled
    seen = {"solved": 0, "jammed": 0, "worst": 0.0}

    def both(centres, surfaces, contacts, max_iterations, tolerance, solve):
        assert solve is planner.QuasistaticSolve.COMPILED
        try:
            expected = numpy_coupled(centres, surfaces, contacts, max_iterations, tolerance)
        except Jammed:
            with pytest.raises(Jammed):
                compiled(centres, surfaces, contacts, max_iterations, tolerance)
            seen["jammed"] += 1
            raise
        V = compiled(centres, surfaces, contacts, max_iterations, tolerance)
        scale = max(float(np.abs(expected).max()), 1e-12)
        seen["worst"] = max(seen["worst"], float(np.abs(V - expected).max()) / scale)
        assert np.allclose(V, expected, rtol=1e-7, atol=1e-9 * scale), (V, expected)
        seen["solved"] += 1
        return expected   # the search goes on as the Python would have it

    monkeypatch.setattr(quasistatic, "_coupled", both)
    scene = planner.load_scene(planner.scenes_dir() / "seven_objects.yaml")
    planner.plan(scene, "push_rrt", max_iterations=150, time_budget=300, seed=3, settings=_reference_push_rrt())
    assert seen["solved"] > 100, seen
    assert seen["worst"] < 1e-7, seen
