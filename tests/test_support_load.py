"""The push's moment on the supports (PhysicsSettings.support_load): the loaded support, and what it fixes."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.physics import LimitSurface, PhysicsSettings, SupportLoad
from planner.planning.settings import settings_with
from planner.physics.support_load import load_shift, loaded_support, support_samples

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))


def _box(pressure="uniform"):
    return planner.MovableObject(name="b", shape="box", size=(0.08, 0.08, 0.15), pose=(0.5, 0.0, 0.0), pressure=pressure)


def test_an_unloaded_support_is_the_pressure_model_s_own():
    for pressure in ("uniform", "rim", "corners"):
        pts = support_samples(_box(pressure))
        centre, ratio = loaded_support(pts, np.zeros(2))
        assert np.allclose(centre, pts.mean(axis=0)) and ratio == 1.0
    # The samples stand for the pressure model: their mean distance is close to the limit surface's c.
    for obj in (_box(), _box("rim"), _box("corners"),
                planner.MovableObject(name="c", shape="cylinder", size=(0.04, 0.15), pose=(0.5, 0, 0))):
        pts = support_samples(obj)
        c = float(np.linalg.norm(pts - pts.mean(axis=0), axis=1).mean())
        assert c == pytest.approx(LimitSurface.for_object(obj).c, rel=0.06), obj.pressure


def test_the_loaded_centre_of_pressure_moves_by_the_shift_and_its_c_shrinks():
    pts = support_samples(_box())
    ratios = []
    for shift in ((0.005, 0.0), (0.0, -0.01), (0.01, 0.01), (0.02, 0.0)):
        centre, ratio = loaded_support(pts, np.array(shift))
        assert np.allclose(centre - pts.mean(axis=0), shift, atol=1e-9), shift
        assert 0.0 < ratio < 1.0    # the pressure gathers towards the push: it resists turning less
        ratios.append(ratio)
    assert ratios[0] > ratios[3]    # the more so the farther it moves
    # Past what a linear pressure can give (the rear lifted entirely), the centre stops short: about to tip.
    centre, ratio = loaded_support(pts, np.array([0.05, 0.0]))
    assert 0.02 < centre[0] < 0.04 and ratio < ratios[3]


def test_the_shift_is_mu_h_along_a_translation_and_none_in_pure_rotation():
    assert np.allclose(load_shift(np.array([0.01, 0.0, 0.0]), 0.03, 0.08, 0.4), [0.032, 0.0])
    assert np.allclose(load_shift(np.array([0.0, 0.0, 0.1]), 0.03, 0.08, 0.4), [0.0, 0.0])
    # Translating while turning: the friction force is smaller than mu m g, and so is the shift.
    d = load_shift(np.array([0.01, 0.0, 0.5]), 0.03, 0.08, 0.4)
    assert 0.0 < d[0] < 0.032 and d[1] == 0.0
    assert np.allclose(load_shift(np.array([0.01, 0.0, 0.0]), 0.03, 0.0, 0.4), 0.0)   # pushed at the table: none


def test_the_paper_s_planner_keeps_the_fixed_pressure():
    assert PhysicsSettings().support_load is SupportLoad.FIXED
    assert planner.PAPER_SETTINGS.physics.support_load is SupportLoad.FIXED
    for name in ("pc_rrt", "static_rrt", "push_rrt"):
        assert planner.planner_info(name).default_settings().physics.support_load is SupportLoad.FIXED, name
    assert planner.planner_info("robust_push_rrt").default_settings().physics.support_load is SupportLoad.PUSH_MOMENT


def _case(label):
    import mujoco_model_check as mc

    return mc, next(c for c in mc.CASES if c.label == label)


@pytest.mark.parametrize("engine", ["reference", "compiled"])
def test_a_box_pushed_by_the_paddle_s_edge_moves_as_mujoco_moves_it_under_the_push_moment(engine):
    """The model check's worst case with the fixed pressure: the planner turned the box 54° where MuJoCo (and Drake)
    turn it 40°. Under the push's moment both engines of the planner agree with MuJoCo within the targets."""
    pytest.importorskip("mujoco", reason="the optional mujoco extra is not installed")
    from planner.execution import execute_plan

    mc, case = _case("box, paddle edge 2 cm off")
    errors = {}
    for load in SupportLoad:
        plan = mc.push_plan(case, 0.08, PhysicsSettings(engine=planner.physics.Engine(engine), support_load=load))
        got = execute_plan(plan).final_poses[0]
        predicted = plan.states[-1].poses[0]
        errors[load] = (float(np.linalg.norm(got[:2] - predicted[:2])) / 0.08,
                        math.degrees(abs(planner.wrap_angle(float(got[2] - predicted[2])))))
    assert errors[SupportLoad.FIXED][0] > 0.15 and errors[SupportLoad.FIXED][1] > 10.0, errors
    assert errors[SupportLoad.PUSH_MOMENT][0] < 0.10 and errors[SupportLoad.PUSH_MOMENT][1] < 5.0, errors


def test_bad_support_load_settings_are_one_line():
    with pytest.raises(planner.RearrangementError, match=r"physics.support_load.*push_moment.*'sideways'"):
        settings_with(planner.PlannerSettings(), "physics.support_load=sideways")
