"""Drake, the model check's second engine: the same scenes and supports as MuJoCo, Drake's own contact physics."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.errors import RearrangementError
from planner.execution import ExecutionSettings, Simulator, execute_plan

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

DRAKE = "needs the extra 'drake': pip install -e '.[drake]'"


def test_a_missing_drake_package_says_how_to_install_it(monkeypatch):
    from planner.execution.drake_sim import require_drake

    monkeypatch.setitem(sys.modules, "pydrake.all", None)   # what an absent package looks like to import
    with pytest.raises(RearrangementError, match=r"pip install 'whole-arm-rearrangement\[drake\]'"):
        require_drake()


def _push(label: str):
    import mujoco_model_check as mc

    case = next(c for c in mc.CASES if c.label == label)
    return mc.push_plan(case, 0.08, planner.PhysicsSettings())


def _motion(plan, simulator: Simulator) -> tuple[np.ndarray, tuple]:
    run = execute_plan(plan, settings=ExecutionSettings(simulator=simulator))
    return run.final_poses[0] - plan.states[0].poses[0], run


def test_drake_pushes_a_box_where_mujoco_and_the_planner_do():
    pytest.importorskip("pydrake", reason=DRAKE)
    pytest.importorskip("mujoco", reason="the optional mujoco extra is not installed")
    plan = _push("box, central")
    planned = plan.states[-1].poses[0] - plan.states[0].poses[0]
    for simulator in (Simulator.DRAKE_POINT, Simulator.DRAKE_HYDROELASTIC):
        moved, run = _motion(plan, simulator)
        assert np.linalg.norm(moved[:2] - planned[:2]) < 0.02 * 0.08, (simulator, moved)
        assert abs(math.degrees(moved[2])) < 1.0, simulator
        assert run.max_tracking_error < 0.005       # the arm's servos follow the plan in Drake too
        assert any(("hand", "pushed0") in s.contacts for s in run.trajectory), simulator


def test_drake_and_mujoco_agree_where_the_paddle_s_edge_turns_a_box():
    """The triangulation behind the push-moment model: two engines with different contact physics turn the box the
    same, 40°, where the planner's fixed pressure turns it 54°."""
    pytest.importorskip("pydrake", reason=DRAKE)
    pytest.importorskip("mujoco", reason="the optional mujoco extra is not installed")
    plan = _push("box, paddle edge 2 cm off")
    planned = plan.states[-1].poses[0] - plan.states[0].poses[0]
    drake, _ = _motion(plan, Simulator.DRAKE_POINT)
    mujoco, _ = _motion(plan, Simulator.MUJOCO)
    assert np.linalg.norm(drake[:2] - mujoco[:2]) < 0.03 * 0.08 and abs(math.degrees(drake[2] - mujoco[2])) < 2.0
    assert abs(math.degrees(drake[2] - planned[2])) > 10.0


def test_the_drake_model_has_the_mujoco_model_s_supports_and_masses():
    pytest.importorskip("pydrake", reason=DRAKE)
    from planner.execution.drake_sim import DrakeSimulation
    from planner.execution.mjcf import support_layout
    from planner.execution.trials import draw_perturbation

    scene = planner.load_scene(ROOT / "scenes" / "low_clutter.yaml")
    problem = planner.PlanningProblem(scene)
    settings = ExecutionSettings(simulator=Simulator.DRAKE_POINT)
    draw = draw_perturbation(planner.execution.Perturbation(mass=0.2), len(scene.objects), 3, 0)
    sim = DrakeSimulation(scene, problem.robot, draw, settings, np.asarray(scene.robot.start))
    plant = sim.plant
    for i, o in enumerate(scene.objects):
        body = plant.GetBodyByName(f"obj_{o.name}")
        assert body.default_mass() == pytest.approx(o.mass * draw.mass[i])
        geometries = plant.GetCollisionGeometriesForBody(body)
        assert len(geometries) == len(support_layout(o, settings)) + 1     # the spheres and the solid
    assert np.allclose(sim.poses(), scene.start_poses(), atol=1e-9)
    assert np.allclose(sim.q(), scene.robot.start)


def test_rearrange_execute_runs_a_plan_in_drake_open_loop_only(run_cli, tmp_path):
    pytest.importorskip("pydrake", reason=DRAKE)
    scene = planner.load_scene(ROOT / "tests" / "data" / "first_push.yaml")
    path = tmp_path / "plan.json"
    planner.save_plan(planner.plan(scene, max_iterations=3000, seed=0, workers=1), path)
    out = run_cli("execute", path, "--engine", "drake_hydroelastic")
    assert out.returncode == 0, out.stderr
    assert "1 of 1 trials reached the goal open-loop in Drake (hydroelastic contact)" in out.stdout
    out = run_cli("execute", path, "--engine", "drake_point", "--closed-loop")
    assert out.returncode == 2 and out.stderr.strip().count("\n") == 0 and "MuJoCo only" in out.stderr
