"""Closed-loop execution and the robustness estimate (issue #14): corrections, bounds, failures, the CLI."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

mujoco = pytest.importorskip("mujoco", reason="the optional mujoco extra is not installed")

import planner  # noqa: E402
from planner import ClosedLoopSettings, RearrangementError, execute_closed_loop  # noqa: E402
from planner.execution import CorrectionKind, Failure, Perturbation, execute_plan  # noqa: E402
from planner.execution.robustness import estimate_robustness, most_robust  # noqa: E402
from planner.physics import TippingCheck  # noqa: E402
from planner.scene import PRESSURES  # noqa: E402

DATA = Path(__file__).parent / "data"
DRIFT = Perturbation(friction=0.2, mass=0.2, pose=0.02)   # 2 cm start offsets: the plan's prediction is off at once
# 1 cm: every trial below corrects itself; replans end on their iteration budget, not the clock
GENEROUS = ClosedLoopSettings(threshold=0.01, max_replans=3, replan_budget=300.0, planning_budget=600.0)


@pytest.fixture(scope="module")
def one_push() -> planner.PlanResult:
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, time_budget=300, max_iterations=300, seed=0)
    assert plan.success
    return plan


def test_a_perturbed_trial_is_repaired_and_replanned_and_reaches_the_goal(one_push):
    closed = execute_closed_loop(one_push, perturbation=DRIFT, seed=0, trial=5, loop=GENEROUS)   # two replans, a repair
    opened = execute_plan(one_push, perturbation=DRIFT, seed=0, trial=5)
    assert closed.perturbation == opened.perturbation                 # the same world as the open-loop trial
    kinds = [e.kind for e in closed.corrections.events]
    assert "repair" in kinds and "replan" in kinds, kinds
    assert closed.corrections.repairs == kinds.count("repair") and closed.corrections.replans == kinds.count("replan") + kinds.count("no-plan")
    assert all(e.drift > GENEROUS.threshold or e.turn > GENEROUS.heading_threshold for e in closed.corrections.events)
    assert closed.success and closed.goal_distance == 0.0 and closed.failure is None and not closed.failure_detail
    assert closed.corrections.planning_time > 0.0
    assert len(closed.corrections.executed) == 1 + closed.corrections.repairs + kinds.count("replan")   # every reference followed is kept
    times = [t for t, _ in closed.corrections.executed]
    assert times == sorted(times) and times[0] == 0.0
    again = execute_closed_loop(one_push, perturbation=DRIFT, seed=0, trial=5, loop=GENEROUS)
    assert np.array_equal(again.final_poses, closed.final_poses)       # iteration-bounded replans: reproducible
    report = json.loads(json.dumps(closed.to_dict()))
    assert report["closed_loop"] and report["replans"] == closed.corrections.replans and report["events"][0]["kind"] == kinds[0]


def test_a_replan_that_finds_nothing_is_tried_again_then_ends_the_trial_as_a_failure_with_its_reason(one_push):
    hopeless = replace(GENEROUS, replan_iterations=1)
    r = execute_closed_loop(one_push, perturbation=DRIFT, seed=0, trial=0, loop=hopeless)
    assert not r.success and r.failure is Failure.NO_PLAN, r.failure
    assert r.failure_detail.startswith(f"replan {hopeless.max_replans} found no plan"), r.failure_detail
    kinds = [e.kind for e in r.corrections.events]
    assert r.corrections.replans == hopeless.max_replans and kinds[-1] == "failed"
    retries = [e for e in r.corrections.events if e.kind == "no-plan"]
    assert len(retries) == hopeless.max_replans - 1                      # each one tried again, from the same state
    assert all(e.t == r.corrections.events[-1].t for e in retries)             # the simulation waited meanwhile
    assert [e.detail.split(" found")[0] for e in retries] == [f"replan {i}" for i in range(1, hopeless.max_replans)]
    once = execute_closed_loop(one_push, perturbation=DRIFT, seed=0, trial=0, loop=replace(hopeless, max_replans=1))
    assert once.failure_detail.startswith("replan 1 found no plan") and once.corrections.replans == 1   # no retry past the bound


def test_a_cancel_stops_a_replan_and_ends_the_trial(one_push):
    import threading
    import time

    cancel = threading.Event()
    cancel.set()
    started = time.perf_counter()
    r = execute_closed_loop(one_push, perturbation=DRIFT, seed=0, trial=0, loop=GENEROUS, cancel=cancel)
    assert not r.success and r.failure_detail.startswith("replan 1 found no plan (cancelled"), r.failure_detail
    assert r.corrections.planning_time < 10.0 and time.perf_counter() - started < 120.0   # the 300 s replan budget not spent


def test_past_the_replan_bound_the_trial_goes_on_open_loop(one_push):
    r = execute_closed_loop(one_push, perturbation=DRIFT, seed=0, trial=5, loop=replace(GENEROUS, max_replans=1))
    kinds = [e.kind for e in r.corrections.events]
    assert r.corrections.replans == 1 and kinds[-1] == "limit", kinds
    assert "replan limit (1)" in r.corrections.events[-1].detail and r.failure in (None, Failure.MISSED)


def test_corrections_of_a_reference_plan_run_on_the_compiled_engine_unless_asked_not_to():
    from planner.collision import PatchEnds
    from planner.engine import supports
    from planner.execution.closed_loop import correction_physics
    from planner.physics import Engine, PhysicsSettings, Pseudoinverse
    from planner.planning.plan_file import LEGACY_SETTINGS

    # As a plan made on coal before the compiled engine records it: the engine cannot run it as recorded.
    old = PhysicsSettings(pseudoinverse=Pseudoinverse.SVD, engine=Engine.REFERENCE, patch_ends=PatchEnds.FIRST,
                          corner_snap=0.0, edge_margin=0.025, step_length=0.004)
    assert supports(old) == "pseudoinverse=svd"
    new = correction_physics(old, ClosedLoopSettings())
    assert new.engine == Engine.COMPILED and supports(new) == ""
    assert (new.edge_margin, new.step_length, new.tipping, new.resting_overlaps) == (0.025, 0.004, True, True)
    kept = correction_physics(old, replace(ClosedLoopSettings(), correction_engine=Engine.REFERENCE))
    assert kept == replace(old, tipping=True, resting_overlaps=True)
    fcl = LEGACY_SETTINGS.physics    # python-fcl and its normals: a model the engine does not compute
    assert correction_physics(fcl, ClosedLoopSettings()) == replace(fcl, tipping=True, resting_overlaps=True)


def test_an_unknown_replan_sampling_is_refused_in_one_line():
    with pytest.raises(RearrangementError, match="^--replan-sampling: needs one of state, arm, got 'objects'$"):
        replace(ClosedLoopSettings(), replan_sampling="objects").check()


@pytest.mark.parametrize("field, value, flag", [("threshold", 0.0, "--threshold"), ("period", -1.0, "--period"),
                                                ("planning_budget", float("nan"), "--planning-budget"),
                                                ("max_replans", 0, "--max-replans"),
                                                ("tilt_threshold", 0.0, "--tilt-threshold"),
                                                ("max_retreats", 0, "--max-retreats"),
                                                ("replan_iterations", 0, "--replan-iterations"),
                                                ("tipping_safety", 0.9, "--tipping-safety"),
                                                ("tilt_safety", 0.5, "--tilt-safety")])
def test_bounds_that_are_not_positive_are_refused_in_one_line(field, value, flag, one_push, run_cli, tmp_path):
    loop = (replace(ClosedLoopSettings(), tipping=TippingCheck(safety=value)) if field == "tipping_safety"
            else replace(ClosedLoopSettings(), **{field: value}))
    with pytest.raises(RearrangementError, match=f"^{flag}: needs a"):
        execute_closed_loop(one_push, loop=loop)
    path = planner.save_plan(one_push, tmp_path / "p.json")
    r = run_cli("execute", path, "--closed-loop", flag, str(value), "--out", tmp_path / "r.json")
    assert r.returncode == 2 and r.stderr.strip().startswith(f"error: {flag}: needs a") and len(r.stderr.splitlines()) == 1
    assert not (tmp_path / "r.json").exists()


def test_the_execute_command_runs_closed_loop_and_reports_the_corrections(one_push, run_cli, tmp_path):
    path = planner.save_plan(one_push, tmp_path / "p.json")
    r = run_cli("execute", path, "--closed-loop", "--perturb", "friction=0.2,mass=0.2,pose=0.02", "--threshold", "0.01",
                "--max-replans", "3", "--replan-budget",
                "300", "--planning-budget", "600", "--trials", "1", "--seed", "0", "--out", tmp_path / "r.json")
    assert r.returncode == 0, r.stderr
    assert "replans" in r.stdout and "1 of 1 trials reached the goal closed-loop" in r.stdout
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["closed_loop"]["threshold"] == 0.01 and report["trials"][0]["closed_loop"]
    kinds = [e["kind"] for e in report["trials"][0]["events"]]
    assert kinds and set(kinds) <= {k.value for k in CorrectionKind}, kinds   # the report's kinds are the enum's
    assert report["trials"][0]["failure"] is None and report["trials"][0]["failure_detail"] == ""
    # the report holds every setting the run used, by name
    from dataclasses import fields

    assert set(report["closed_loop"]) == {f.name for f in fields(planner.ClosedLoopSettings)}
    assert report["closed_loop"]["max_replans"] == 3 and report["closed_loop"]["replan_budget"] == 300
    assert report["closed_loop"]["tipping"] == {"safety": 1.0, "model": "links"} and report["closed_loop"]["correction_engine"] == "compiled"


# ---------------------------------------------------------------------- robustness
def test_an_unperturbed_replay_succeeds_and_estimates_follow_their_seed(one_push):
    nominal = estimate_robustness(one_push, 3, perturbation=Perturbation(), pressures=())
    assert (nominal.successes, nominal.samples, nominal.estimate) == (3, 3, 1.0)
    assert nominal.perturbation == "friction=0,mass=0,pose=0"
    a = estimate_robustness(one_push, 6, perturbation=Perturbation(0.2, 0.2, 0.03), seed=1)
    b = estimate_robustness(one_push, 6, perturbation=Perturbation(0.2, 0.2, 0.03), seed=1)
    assert a == b and 0.0 <= a.low <= a.estimate <= a.high <= 1.0
    assert a.perturbation == "friction=0.2,mass=0.2,pose=0.03,pressure=uniform|rim|corners"


def test_replays_draw_each_objects_support_pressure_by_seed_and_rollout(one_push):
    from planner.execution.robustness import draw_pressures

    scene = one_push.scene
    draws = [draw_pressures(scene, PRESSURES, 0, i) for i in range(30)]
    assert draws == [draw_pressures(scene, PRESSURES, 0, i) for i in range(30)]   # the same seed: the same draws
    assert {d[0] for d in draws} == set(PRESSURES)                                 # every model drawn
    assert draws != [draw_pressures(scene, PRESSURES, 1, i) for i in range(30)]
    assert draw_pressures(scene, (), 0, 0) == tuple(o.pressure for o in scene.objects)
    with pytest.raises(RearrangementError, match="'soft' is not one of uniform, rim, corners"):
        estimate_robustness(one_push, 2, pressures=("uniform", "soft"))


def test_successive_rejects_choose_the_plan_that_reaches_the_goal(one_push):
    # A "plan" cut off halfway (it stops before its push is done) never reaches the goal region.
    cut = replace(one_push, states=one_push.states[: len(one_push.states) // 3], actions=[])
    for order in ([cut, one_push], [one_push, cut]):
        choice = most_robust(order, 8, perturbation=Perturbation(0.2, 0.2, 0.005), seed=0)
        assert order[choice.chosen] is one_push
        assert choice.estimates[choice.chosen].estimate > choice.estimates[1 - choice.chosen].estimate


def test_plan_with_robustness_records_it_in_the_plan_file(run_cli, tmp_path):
    out = tmp_path / "p.json"
    r = run_cli("plan", DATA / "first_push.yaml", "--workers", "1", "--budget", "60", "--robustness", "3",
                "--candidates", "2", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "robustness:" in r.stdout and "candidate 2 (seed 1)" in r.stdout
    loaded = planner.load_plan(out)
    rb = loaded.stats.robustness
    assert rb is not None and rb.samples >= 1
    assert rb.perturbation == "friction=0.2,mass=0.2,pose=0.005,pressure=uniform|rim|corners"
    assert loaded.stats.planner["candidates"] == 2
    r = run_cli("robustness", out, "--samples", "2")
    assert r.returncode == 0 and "perturbed replays reached the goal" in r.stdout
    r = run_cli("plan", DATA / "first_push.yaml", "--candidates", "2", "--out", tmp_path / "q.json")
    assert r.returncode == 2 and "needs --robustness" in r.stderr and not (tmp_path / "q.json").exists()


@pytest.fixture(scope="module")
def narrow_push() -> planner.PlanResult:
    """The paper's planner pushing a 5 cm wide, 25 cm tall box with the paddle 8 cm up: it tips in MuJoCo
    (0.4 * 8 cm > 2.5 cm); the planar model does not know it."""
    data = yaml.safe_load((DATA / "first_push.yaml").read_text())
    data["objects"][0]["size"] = [0.05, 0.05, 0.25]
    scene = planner.scene_from_dict(data, source="narrow.yaml")
    plan = planner.plan(scene, "pc_rrt", time_budget=300, max_iterations=300, seed=0)
    assert plan.success
    return plan


def test_an_object_that_starts_to_tip_makes_the_arm_back_off_and_it_stands_again(narrow_push):
    # Closed loop sees the box tilt, backs the arm off along its motion, and the box stands again; the
    # replan, which refuses pushes that would tip it, finds none within its iterations.
    plan = narrow_push
    opened = execute_plan(plan)
    assert not opened.success
    r = execute_closed_loop(plan, loop=replace(ClosedLoopSettings(), replan_iterations=300, replan_budget=300.0,
                                                            max_replans=1))
    kinds = [e.kind for e in r.corrections.events]
    assert kinds[0] == "retreat" and r.corrections.retreats == 1, kinds
    first = r.corrections.events[0]
    assert ClosedLoopSettings().tilt_threshold < first.tilt < 0.15 and "tilts by" in first.detail
    assert r.corrections.events[1].tilt < 0.03                                  # backed off: it stands again
    assert r.failure is Failure.NO_PLAN and r.failure_detail.startswith("replan 1 found no plan"), r.failure_detail
    assert len(r.corrections.executed) == 2 and not r.corrections.executed[1][1].actions       # the retreat is a reference of its own
    assert r.to_dict()["retreats"] == 1
    # The retreat stops first (an instant reversal jerks the links into what they leave), then backs off
    # along the plan's own configurations at half their speed, and holds at the end.
    from planner.execution.settings import RETREAT_PAUSE, RETREAT_SLOWDOWN

    Q = np.array([s.q for s in r.corrections.executed[1][1].states])
    steps = np.abs(np.diff(Q, axis=0)).max(axis=1)
    assert steps[0] == 0.0 and np.all(steps[:RETREAT_PAUSE] == 0.0) and steps[RETREAT_PAUSE] > 0.0, steps[:4]
    forward = np.abs(np.diff(np.array([s.q for s in plan.states]), axis=0)).max(axis=1)
    assert RETREAT_SLOWDOWN > 1 and steps.max() <= forward.max() / RETREAT_SLOWDOWN + 1e-9
    assert steps[-1] == 0.0
    back = Q[-1]
    assert min(np.abs(np.array([s.q for s in plan.states]) - back).max(axis=1)) < 1e-12   # it ends on the plan's path
    # It starts where the arm's reference was when the tilt was seen (between two plan states), not at the
    # plan state before it: jumping back there at once snapped the stiff arm into the objects it touched.
    from planner.execution import ExecutionSettings
    from planner.execution.simulation import interpolate

    settings = ExecutionSettings()
    T = np.array([s.t for s in plan.states]) * settings.slowdown
    seen = interpolate(T, np.array([s.q for s in plan.states]), first.t - settings.timestep)
    assert np.abs(Q[0] - seen).max() < 1e-9, np.abs(Q[0] - seen).max()


def test_a_missed_goal_reports_each_objects_error_from_where_the_plan_put_it(narrow_push):
    """Issue #30: a closed-loop run that missed the goal printed "largest object error 0.0 cm": the errors were
    measured against the last reference followed (here the retreat, whose objects stay where they were seen),
    not against the plan."""
    plan = narrow_push
    r = execute_closed_loop(plan, loop=replace(ClosedLoopSettings(), replan_iterations=300, replan_budget=300.0,
                                               max_replans=1))
    assert not r.success and r.goal_distance > 0.0 and r.corrections.retreats == 1, (r.failure, r.goal_distance)
    planned = np.asarray(plan.states[-1].poses)
    for i, name in enumerate(plan.scene.object_names):
        assert r.object_errors[name][0] == pytest.approx(float(np.linalg.norm(r.final_poses[i, :2] - planned[i, :2])))
    # the plan ends the goal object inside the goal region: it is at least as far from there as from the region
    assert r.object_errors[plan.scene.goal.object][0] >= r.goal_distance - 1e-9


def test_after_a_tilt_replans_push_that_object_with_its_own_safety_factor_then_without(narrow_push, monkeypatch):
    # tilt_safety: the box MuJoCo showed tilting is pushed by the next replan only at 1/1.5 of its tipping
    # condition (physics.tipping_safety_of); that replan finds nothing, so the retry plans without the lesson.
    import planner.planning.run as run

    asked = []
    real = run.plan

    def spy(*args, settings, **kwargs):
        asked.append(settings.physics.tipping_safety_of)
        return real(*args, settings=settings, **kwargs)

    monkeypatch.setattr(run, "plan", spy)
    r = execute_closed_loop(narrow_push, loop=replace(ClosedLoopSettings(), replan_iterations=300, replan_budget=300.0,
                                                      max_replans=2, tilt_safety=1.5))
    kinds = [e.kind for e in r.corrections.events]
    assert kinds[:2] == ["retreat", "no-plan"] and r.corrections.replans == 2, kinds
    assert asked == [(("target", 1.5),), ()]
    assert "and 'target' pushed as the tipping condition allows" in r.corrections.events[1].detail
    assert r.failure_detail.startswith("replan 2 found no plan")


def test_an_object_that_topples_over_ends_the_trial_with_the_reason(narrow_push):
    # With tilt watching as late as it may be (0.9 rad), the narrow box is not saved: it topples, and the trial
    # says so rather than planning around a box lying on its side.
    r = execute_closed_loop(narrow_push, loop=replace(ClosedLoopSettings(), tilt_threshold=0.9))
    assert not r.success and r.failure is Failure.TOPPLED, r.failure
    assert "toppled over" in r.failure_detail and "'target'" in r.failure_detail, r.failure_detail
    assert r.corrections.events[-1].kind == "failed" and r.corrections.events[-1].tilt > 1.0
    with pytest.raises(RearrangementError, match=r"^--tilt-threshold: needs a number below 1 rad"):
        execute_closed_loop(narrow_push, loop=replace(ClosedLoopSettings(), tilt_threshold=1.2))
