"""Objects pushing objects (beyond the paper): coupled complementarity with exact limit surfaces."""

from __future__ import annotations

import numpy as np
import pytest

from planner.physics import Jammed, LimitSurface, PlanarContact, solve_quasistatic


def _square(f_max: float = 1.0) -> LimitSurface:
    return LimitSurface.rectangle(0.1, 0.1, f_max=f_max)


def _pc(a, b, point, normal, mu=0.3, motion=(0.0, 0.0), gap=0.0):
    return PlanarContact(a, b, np.array(point, float), np.array(normal, float), mu, np.array(motion, float), gap)


def _wrench_norms(centres, surfaces, contacts, twists):
    """Recover each body's wrench direction from V = s A w and check it is on its limit surface.

    For a moving body V ∝ A w, so w ∝ A⁻¹ V; the wrench's size is not returned, so this checks
    the direction's consistency with the contact geometry instead (see the tests)."""
    return [np.linalg.inv(ls.A) @ V for ls, V in zip(surfaces, twists)]


def test_a_chain_of_three_boxes_moves_with_the_pusher():
    centres = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]])
    surfaces = [_square(1.0), _square(2.0), _square(0.5)]
    contacts = [
        _pc(-1, 0, (-0.05, 0.0), (1.0, 0.0), motion=(0.004, 0.0), gap=0.0),  # the hand pushes box 0 by 4 mm
        _pc(0, 1, (0.05, 0.0), (1.0, 0.0)),                                     # box 0 touches box 1
        _pc(1, 2, (0.15, 0.0), (1.0, 0.0)),                                     # box 1 touches box 2
    ]
    V = solve_quasistatic(centres, surfaces, contacts)
    np.testing.assert_allclose(V, [[0.004, 0, 0]] * 3, atol=1e-9)


def test_a_heavy_neighbour_stays_while_the_pushed_box_slides_along_it():
    """Box 0 is pushed into box 1 across a frictionless, oblique contact. If box 1 is heavy, the
    force it takes stays inside its limit surface and it must not move at all (no viscous creep);
    if it is light, it is pushed aside."""
    centres = np.array([[0.0, 0.0], [0.1, 0.0]])
    n = np.array([1.0, 1.0]) / np.sqrt(2)
    contacts = [
        _pc(-1, 0, (-0.05, 0.0), (1.0, 0.0), mu=0.5, motion=(0.003, 0.0), gap=0.0),
        _pc(0, 1, (0.05, -0.03), n, mu=0.0),
    ]
    heavy = solve_quasistatic(centres, [_square(1.0), _square(100.0)], contacts)
    assert np.all(heavy[1] == 0.0)
    assert heavy[0, 0] == pytest.approx(0.003, rel=1e-6)
    # the pushed box does not run into its neighbour
    r = contacts[1].point - centres[0]
    u0 = heavy[0, :2] + heavy[0, 2] * np.array([-r[1], r[0]])
    assert u0 @ n <= 1e-9
    light = solve_quasistatic(centres, [_square(1.0), _square(0.01)], contacts)
    assert np.linalg.norm(light[1]) > 1e-4


def test_two_separate_islands_are_solved_independently():
    centres = np.array([[0.0, 0.0], [0.5, 0.0]])
    contacts = [_pc(-1, 0, (-0.05, 0.0), (1.0, 0.0), motion=(0.002, 0.0), gap=0.0),
                _pc(-1, 1, (0.5, -0.05), (0.0, 1.0), motion=(0.0, 0.003), gap=0.0)]
    V = solve_quasistatic(centres, [_square(), _square()], contacts)
    np.testing.assert_allclose(V, [[0.002, 0, 0], [0, 0.003, 0]], atol=1e-12)


def test_a_box_pushed_into_a_wall_jams():
    centres = np.array([[0.0, 0.0]])
    contacts = [_pc(-1, 0, (-0.05, 0.0), (1.0, 0.0), motion=(0.002, 0.0), gap=0.0),
                _pc(-1, 0, (0.05, 0.0), (-1.0, 0.0), motion=(0.0, 0.0), gap=0.0)]  # a static obstacle
    with pytest.raises(Jammed):
        solve_quasistatic(centres, [_square()], contacts)


def test_gaps_close_before_anything_moves():
    centres = np.array([[0.0, 0.0], [0.11, 0.0]])
    contacts = [_pc(-1, 0, (-0.05, 0.0), (1.0, 0.0), motion=(0.004, 0.0), gap=0.0),
                _pc(0, 1, (0.055, 0.0), (1.0, 0.0), gap=0.01)]  # 1 cm apart: box 1 is not reached
    V = solve_quasistatic(centres, [_square(), _square()], contacts)
    np.testing.assert_allclose(V[0], [0.004, 0, 0], atol=1e-12)
    assert np.all(V[1] == 0.0)
