"""The workbench's headless parts: its state, the ordered event worker, the planner list, rounding."""

from __future__ import annotations

import threading
import time

import pytest

import planner
from workbench.editor import rounded
from workbench.plan_tab import UNAVAILABLE, planner_choices
from workbench.sequencer import Sequencer
from workbench.state import Mode, WorkbenchState


def _plan(duration_steps: int = 3) -> planner.PlanResult:
    scene = planner.load_scene(planner.scenes_dir() / "low_clutter.yaml")
    states = [planner.PlanState(0.05 * i, scene.robot.start, scene.start_poses()) for i in range(duration_steps)]
    return planner.PlanResult(True, planner.StopReason.SOLVED, 0.0, "pc_rrt", 0, scene, states)


# ---------------------------------------------------------------------- the state
def test_the_player_time_survives_editing_and_a_switch_of_plan() -> None:
    st = WorkbenchState()
    a, b = _plan(), _plan()
    st.set_plans([a])
    assert st.mode is Mode.PAUSED and st.plan is a and st.time == 0.0
    st.show(0, 0.07)
    st.edit()
    assert st.mode is Mode.EDITING and st.plan is a and st.time == 0.07   # editing keeps plan and time
    st.show(0)                                                          # back, where it was
    assert st.mode is Mode.PAUSED and st.time == 0.07
    st.add_shortcut(b)
    assert st.plan is b and st.showing == 1 and st.time == 0.0
    st.show(0, 0.1)
    st.show(1)                                                          # Show: the other plan, same time
    assert st.plan is b and st.time == 0.1
    assert st.undo_shortcut() and st.history == [a] and st.plan is a and not st.undo_shortcut()


def test_playing_needs_a_plan_and_forgetting_goes_back_to_editing() -> None:
    st = WorkbenchState()
    st.play(True)
    assert st.mode is Mode.EDITING
    st.set_plans([_plan()])
    st.play(True)
    assert st.mode is Mode.PLAYING
    st.play(False)
    assert st.mode is Mode.PAUSED
    st.forget_plans()
    assert (st.mode, st.history, st.showing, st.plan) == (Mode.EDITING, [], -1, None)
    with pytest.raises(IndexError):
        st.show(0)


# ---------------------------------------------------------------------- the event worker
def test_the_sequencer_runs_in_submission_order_and_skips_only_superseded_updates() -> None:
    seq = Sequencer()
    ran: list[tuple[str, int]] = []
    gate = threading.Event()
    try:
        seq.submit(gate.wait)                                  # hold the worker while the queue fills
        for i in range(50):
            seq.submit(lambda i=i: ran.append(("a", i)), key="a", skippable=True)
            seq.submit(lambda i=i: ran.append(("b", i)), key="b", skippable=i % 10 != 9)
        seq.submit(lambda: ran.append(("end", 0)), key="a")    # an "end": never skipped
        assert seq.pending("a") and not seq.pending("c")
        gate.set()
        assert seq.join(10)
    finally:
        seq.close()
    assert [x for x in ran if x[0] == "a"] == []               # every update of "a" was superseded by its end
    assert [i for k, i in ran if k == "b"] == [9, 19, 29, 39, 49]
    assert ran[-1] == ("end", 0)
    assert [k for k, _ in ran] == ["b"] * 5 + ["end"]


def test_a_failing_item_does_not_stop_the_sequencer(capsys) -> None:
    seq = Sequencer()
    ran = []
    try:
        seq.submit(lambda: 1 / 0)
        seq.submit(lambda: ran.append(1))
        assert seq.join(10)
    finally:
        seq.close()
    assert ran == [1] and "ZeroDivisionError" in capsys.readouterr().err


def test_join_waits_for_the_running_item() -> None:
    seq = Sequencer()
    done = []
    try:
        seq.submit(lambda: (time.sleep(0.2), done.append(1)))
        time.sleep(0.05)
        assert seq.join(5) and done == [1]
    finally:
        seq.close()


# ---------------------------------------------------------------------- the planner list
def test_the_algorithm_list_is_the_registry_with_missing_extras_marked() -> None:
    here = planner.PlannerInfo("here", "Here", "a planner that is installed")
    gone = planner.PlannerInfo("gone", "Gone", "a planner whose extra is missing", extra="gone",
                               module="no_such_module_for_the_workbench_test")
    choices = planner_choices((here, gone))
    assert list(choices) == ["Here", "Gone" + UNAVAILABLE]
    assert choices["Gone" + UNAVAILABLE] is gone and "pip install" in gone.missing()
    assert [p.label for p in planner.planners()] == [info.label for info in planner_choices(planner.planners()).values()]


# ---------------------------------------------------------------------- rounding
@pytest.mark.parametrize("quantity, value, want", [("length", 0.7200000000000001, 0.72), ("length", -0.00004, 0.0),
                                                   ("angle", 0.30000000000000004, 0.3), ("joint", 1.6752941234, 1.67529),
                                                   ("property", 0.30000000000000004, 0.3)])
def test_gui_values_are_rounded_to_their_stored_precision(quantity: str, value: float, want: float) -> None:
    got = rounded(value, quantity)
    assert got == want and repr(got) == repr(want)
