"""The planning and execution settings the command line has, in the workbench: the tipping check, robustness
replays and any other planner setting (``--set``) in the Plan tab; the closed loop's drift and tilt thresholds in
the Player's *Execute in MuJoCo*.

Protocol-level tests (tests/viser_protocol.py): what is checked is what the app plans and executes with.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from conftest import WORKBENCH_PLAN_TIMEOUT as PLAN_TIMEOUT
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_plan_status, workbench_solve

import planner
from planner import RearrangementError
from workbench.worker import plan_settings, run_execute


def test_plan_settings_take_the_tabs_fields_then_the_typed_changes():
    base = planner.planner_info("push_rrt").default_settings()
    plain = plan_settings({"algorithm": "push_rrt"})
    assert plain == base
    s = plan_settings({"algorithm": "push_rrt", "k": 3, "object_contact": False, "tipping": True,
                       "changes": "goal_margin=0.01, physics.edge_margin=0.03"})
    assert (s.k, s.physics.object_contact, s.physics.tipping) == (3, False, True)
    assert (s.goal_margin, s.physics.edge_margin) == (0.01, 0.03)
    assert plan_settings({"algorithm": "push_rrt", "k": 3, "changes": "k=5"}).k == 5   # typed changes come last
    with pytest.raises(RearrangementError, match=r"^Settings bogus: unknown setting"):
        plan_settings({"algorithm": "push_rrt", "changes": "bogus=1"})


def test_a_setting_plan_refuses_is_one_line_and_starts_no_job(app, client):
    status = workbench_plan_status(client)
    client.set_value("More settings", "goal_bias=2")
    client.click("Plan")
    text = client.wait_for(lambda: (m := client.markdown(status)).startswith("**Not solved**") and m, UI_TIMEOUT,
                           "the refusal")
    assert "Settings goal_bias: needs a probability" in text and "\n" not in text.strip()
    assert app.state.job is None and not app.state.busy


def test_tipping_check_and_robustness_replays_reach_the_plan(app, client):
    client.set_value("Refuse pushes that tip objects", True)
    client.set_value("Robustness replays", 6)
    client.set_value("More settings", "goal_margin=0.02")
    status = workbench_solve(app, client)
    plan = app.state.plan
    assert plan.settings.physics.tipping and plan.settings.goal_margin == 0.02
    rb = plan.stats.robustness
    assert rb is not None and rb.samples == 6
    assert f"Robustness: {rb.successes} of 6 perturbed replays" in client.markdown(status)
    # the plan table of the Player shows it too
    assert "robustness" in app.player.stats.content


def test_the_closed_loop_thresholds_go_to_the_execution(app, client, monkeypatch):
    pytest.importorskip("mujoco")
    workbench_solve(app, client)
    client.set_value("Closed loop (repair or replan on drift)", True)
    client.set_value("Drift threshold (cm)", 3.5)
    client.set_value("Tilt threshold (rad)", 0.2)
    client.set_value("Tilt safety", 2.0)
    client.wait_for(lambda: app.player.execute_tilt_safety.value == 2.0, UI_TIMEOUT, "the typed values")
    client.click("Execute in MuJoCo")
    client.wait_for(lambda: app.job is not None and app.job.kind.value == "execute", UI_TIMEOUT, "the execution")
    loop = app.job._payload["loop"]
    assert loop == {"threshold": pytest.approx(0.035), "tilt_threshold": 0.2, "tilt_safety": 2.0}
    app.cancel()
    assert app.wait_idle(PLAN_TIMEOUT)


def test_a_closed_loop_threshold_it_refuses_is_refused_before_mujoco_runs(app, client):
    workbench_solve(app, client)
    plan = replace(app.state.plan, tree=None)
    with pytest.raises(RearrangementError, match="tilt-threshold"):
        run_execute({"plan": plan, "closed_loop": True, "loop": {"tilt_threshold": 1.5}}, lambda *a: None, None)
