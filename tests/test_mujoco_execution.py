"""Open-loop execution in MuJoCo (issue #7): the model, resting, a straight push, a plan, perturbations, the CLI."""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the optional mujoco extra is not installed")

import planner  # noqa: E402
from planner import PlanResult, PlanState, RearrangementError  # noqa: E402
from planner.execution import ExecutionSettings, Perturbation, execute_plan, parse_perturbation  # noqa: E402
from planner.execution.mjcf import build_mjcf  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data"
sys.path.insert(0, str(ROOT / "benchmarks"))


@pytest.mark.parametrize("name", ["low_clutter", "high_clutter", "seven_objects", "table_edge"])
def test_every_shipped_scene_compiles_with_one_free_body_per_object(name: str) -> None:
    scene = planner.load_scene(ROOT / "scenes" / f"{name}.yaml")
    xml, joints = build_mjcf(scene, planner.build_robot(scene))
    model = mujoco.MjModel.from_xml_string(xml)
    assert len(joints) == 7 and model.nu == 14  # a position servo and a velocity damper per joint
    assert sum(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE) == len(scene.objects)
    for o in scene.objects:
        supports = [model.geom(i).name for i in range(model.ngeom) if model.geom(i).name.startswith(f"{o.name}_support")]
        assert len(supports) >= 3, (o.name, o.pressure)
        assert model.body(f"obj_{o.name}").mass[0] == pytest.approx(o.mass)


def test_objects_rest_still_when_nothing_touches_them() -> None:
    scene = planner.load_scene(ROOT / "scenes" / "seven_objects.yaml")
    q = np.asarray(scene.robot.start)
    plan = PlanResult(True, planner.StopReason.SOLVED, 0.0, "pc_rrt", 0, scene,
                      [PlanState(0.0, q, scene.start_poses(), ()), PlanState(1.0, q, scene.start_poses(), ())])
    r = execute_plan(plan, settings=ExecutionSettings(settle=1.0))
    assert max(e[0] for e in r.object_errors.values()) < 1e-3
    assert max(e[1] for e in r.object_errors.values()) < 1e-2
    assert r.max_tracking_error < 0.02


def test_a_central_push_moves_the_box_as_the_planner_predicts() -> None:
    import mujoco_model_check as mc

    plan = mc.push_plan(mc.CASES[0], 0.08, planner.PhysicsSettings())
    assert mc.CASES[0].label == "box, central"
    xy0, predicted = plan.states[0].poses[0], plan.states[-1].poses[0]
    assert predicted[0] - xy0[0] == pytest.approx(0.08, abs=0.005)       # the planner pushes it 8 cm
    r = execute_plan(plan)
    got = r.final_poses[0]
    assert np.linalg.norm(got[:2] - predicted[:2]) < 0.05 * 0.08          # within 5% of the push length


def test_a_plan_executes_and_the_result_names_every_object() -> None:
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    r = execute_plan(plan)
    assert set(r.object_errors) == {"target", "can"}
    assert r.object_errors["can"][0] < 1e-3                              # nothing touches the can
    assert r.object_errors["target"][0] < 0.03                           # the pushed box ends near the plan's pose
    assert r.max_tracking_error < 0.03
    assert r.paths.shape[0] == 2 and r.paths.shape[2] == 2
    d = r.to_dict()
    assert json.loads(json.dumps(d))["object_errors"]["target"]["position"] == pytest.approx(r.object_errors["target"][0])


def test_perturbations_are_drawn_from_the_seed() -> None:
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    p = Perturbation(friction=0.2, mass=0.2, pose=0.005)
    a, b = execute_plan(plan, perturbation=p, seed=3), execute_plan(plan, perturbation=p, seed=3)
    c = execute_plan(plan, perturbation=p, seed=4)
    assert a.perturbation == b.perturbation and np.array_equal(a.final_poses, b.final_poses)
    assert a.perturbation != c.perturbation
    scales = np.array(a.perturbation["friction_scale"])
    assert np.all((scales >= 0.8) & (scales <= 1.2))
    assert np.all(np.abs(np.array(a.perturbation["pose_offset"])) <= 0.005)


@pytest.mark.parametrize("text, words", [("wind=1", "unknown parameter"), ("mass=x", "needs a number"),
                                         ("friction=1.5", "< 1"), ("pose=-1", ">= 0")])
def test_bad_perturbations_are_refused(text: str, words: str) -> None:
    with pytest.raises(RearrangementError, match=words):
        parse_perturbation(text)


def test_execute_command_exit_codes_and_report(run_cli, tmp_path: Path) -> None:
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=30, seed=0)
    path = planner.save_plan(plan, tmp_path / "p.json")
    out = run_cli("execute", path, "--trials", "2", "--out", tmp_path / "report.json")
    assert out.returncode in (0, 1), out.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert len(report["trials"]) == 2
    assert out.returncode == (0 if report["successes"] == 2 else 1)
    for t in report["trials"]:  # the arm's tracking error: median and maximum over the run
        assert 0 <= t["median_tracking_error"] <= t["max_tracking_error"] < 0.05
    assert "arm tracking error median" in out.stdout and "max" in out.stdout
    bad = tmp_path / "old.json"
    bad.write_text(json.dumps({"format": "rearrangement-plan/0"}))
    out = run_cli("execute", bad)
    assert out.returncode == 2 and "format" in out.stderr and "Traceback" not in out.stderr
    failed = replace(plan, success=False)
    planner.save_plan(failed, tmp_path / "failed.json")
    out = run_cli("execute", tmp_path / "failed.json")
    assert out.returncode == 2 and "does not reach its goal" in out.stderr
    out = run_cli("execute", path, "--velocity-blend", "-0.1")
    assert out.returncode == 2 and "--velocity-blend" in out.stderr and "-0.1" in out.stderr and "Traceback" not in out.stderr


def test_a_missing_mujoco_package_says_how_to_install_it(monkeypatch) -> None:
    from planner.execution import require_mujoco

    monkeypatch.setitem(sys.modules, "mujoco", None)   # what an absent package looks like to import
    with pytest.raises(RearrangementError, match=r"pip install 'whole-arm-rearrangement\[mujoco\]'"):
        require_mujoco()


def test_objects_stand_at_the_planner_s_edge_margin_and_fall_from_the_paper_s_edge():
    # Why the edge margin is what it is: MuJoCo's answer for the shipped box and can.
    from mujoco_edge_check import falls

    scene = planner.load_scene(ROOT / "scenes" / "seven_objects.yaml")
    margin = planner.PhysicsSettings().edge_margin
    for name in ("target", "red_can"):
        obj = scene.objects[scene.object_index(name)]
        assert not falls(scene, obj, margin, 0.0), name
        assert falls(scene, obj, 0.0002, 0.0), name


def test_the_blended_velocity_reference_is_continuous_and_keeps_the_plan_s_path() -> None:
    # Three plan steps of 0.1 s: forwards, backwards (a reversal), still; two joints.
    from planner.execution.simulation import reference_at

    T = np.array([0.0, 0.1, 0.2, 0.3])
    Q = np.array([[0.0, 0.0], [0.02, 0.01], [0.0, 0.02], [0.0, 0.02]])
    ts = np.arange(-0.05, 0.4, 0.002)
    plain = [reference_at(T, Q, t) for t in ts]
    blended = [reference_at(T, Q, t, 0.1) for t in ts]
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(plain, blended))          # the same path
    v0 = np.array([v for _, v in plain])
    v1 = np.array([v for _, v in blended])
    assert np.abs(np.diff(v0, axis=0)).max() > 0.3                                 # the plan's slope jumps by 0.4 rad/s
    assert np.abs(np.diff(v1, axis=0)).max() < 0.4 * 0.002 / 0.1 + 1e-9          # blended: at most 2% of it per 2 ms
    for k, mid in enumerate((0.05, 0.15, 0.25)):                                    # mid-step: the step's own slope
        np.testing.assert_allclose(reference_at(T, Q, mid, 0.1)[1], (Q[k + 1] - Q[k]) / 0.1, atol=1e-12)
    assert np.array_equal(reference_at(T, Q, 0.5, 0.1)[1], np.zeros(2))              # held at the end
    assert np.array_equal(reference_at(T, Q, -0.1, 0.1)[1], np.zeros(2))
    assert ExecutionSettings().velocity_blend == 0.0                               # as issues #9 and #12 ran it


def _tilt_under_push(ratio: float, settings: ExecutionSettings) -> float:
    """The largest tilt (rad) of the shipped red can (3.3 cm, 12 cm tall), alone mid-table, pushed along +x for 0.6 s by a
    horizontal force of 1.05 mu m g on its axis at the height h where mu h / r is ``ratio`` (1: the tipping condition)."""
    from planner.execution.simulation import hold

    scene = planner.load_scene(ROOT / "scenes" / "seven_objects.yaml")
    can = scene.objects[scene.object_index("red_can")]
    alone = replace(scene, objects=(replace(can, pose=(*scene.table.position[:2], 0.0)),), obstacles=())
    xml, joints = build_mjcf(alone, planner.build_robot(alone), settings=settings)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[[model.jnt_qposadr[model.joint(j).id] for j in joints]] = alone.robot.start
    hold(data, np.asarray(alone.robot.start))
    body = model.body("obj_red_can").id
    mu, r = can.friction, can.size[0]
    force = np.array([1.05 * mu * can.mass * 9.81, 0.0, 0.0])
    tilt = 0.0
    for _ in range(round(0.6 / settings.timestep)):
        mujoco.mj_forward(model, data)
        point = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.array([0.0, 0.0, ratio * r / mu])
        data.xfrc_applied[body, :3] = force
        data.xfrc_applied[body, 3:] = np.cross(point - data.xipos[body], force)
        mujoco.mj_step(model, data)
        tilt = max(tilt, float(np.arccos(np.clip(data.xmat[body, 8], -1.0, 1.0))))
    return tilt


def test_an_object_tips_in_mujoco_about_its_footprint_s_edge_as_the_tipping_check_assumes() -> None:
    # The planner's tipping check (mu h > r, r to the footprint's edge) and MuJoCo's support must agree: pushed at 0.85 of
    # the condition the can slides upright, at 1.2 it tips. The layout issues #7-#14 ran stood it on 2.6 of its 3.3 cm,
    # so it tipped at 0.85 too (MuJoCo then tilted cans under pushes the check rightly let through).
    assert _tilt_under_push(0.85, ExecutionSettings()) < 0.02
    assert _tilt_under_push(1.2, ExecutionSettings()) > 0.05
    assert _tilt_under_push(0.85, ExecutionSettings(support_outline=False)) > 0.05


@pytest.mark.parametrize("outline", [True, False])
def test_the_support_matches_the_planner_s_c_and_with_the_outline_reaches_the_footprint_s_edge(outline: bool) -> None:
    from scipy.spatial import ConvexHull

    from planner.execution.mjcf import support_layout
    from planner.physics import LimitSurface

    def reach(points: np.ndarray, com: np.ndarray) -> float:   # from the centre of mass to the nearest edge of their hull
        return float(min(-(e[:2] @ com + e[2]) for e in ConvexHull(points).equations))

    settings = ExecutionSettings(support_outline=outline)
    least = 1.0
    for name in ("low_clutter", "table_edge", "high_clutter", "seven_objects"):
        for obj in planner.load_scene(ROOT / "scenes" / f"{name}.yaml").objects:
            g, ls = obj.geometry(), LimitSurface.for_object(obj)
            points, fp, com = support_layout(obj, settings), np.asarray(g.footprint), np.asarray(g.com_xy)
            assert np.linalg.norm(points - np.asarray(ls.centre), axis=1).mean() == pytest.approx(ls.c, rel=1e-9)
            hull = ConvexHull(fp)
            assert (points @ hull.equations[:, :2].T + hull.equations[:, 2] <= 1e-9).all(), obj.name   # on the footprint
            least = min(least, reach(points, com) / reach(fp, com))
    if outline:
        assert least > 0.97          # 16 points on a round outline: cos(pi / 16) of its radius between two of them
    else:
        assert least < 0.85          # the old layout: the can's support reached 2.6 of its 3.3 cm
