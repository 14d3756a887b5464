"""The behaviour contract: every planner on every shipped scene computes what ``tests/data/behaviour_contract.json`` says.

The digests (``tools/behaviour_contract.py``) are of plans and search trees to the bit, under fixed
seeds and iteration budgets, computed in a freshly spawned process. A change that alters what a planner
computes fails here until the contract is re-baselined in a commit that says why.
"""

from __future__ import annotations

import importlib.util
import json
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

import planner

ROOT = Path(__file__).resolve().parent.parent


def _tool():
    spec = importlib.util.spec_from_file_location("behaviour_contract", ROOT / "tools" / "behaviour_contract.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _contract_in_a_fresh_process() -> dict:
    return _tool().contract()


def test_every_planner_on_every_shipped_scene_computes_what_the_contract_says():
    tool = _tool()
    expected = json.loads(tool.CONTRACT.read_text())
    assert {c.split()[1] for c in expected["cases"] if not c.startswith("shortcut")} == set(planner.planner_names())
    assert {c.split()[0] for c in expected["cases"] if not c.startswith("shortcut")} == {
        p.stem for p in planner.shipped_scenes()}
    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        actual = pool.submit(_contract_in_a_fresh_process).result(timeout=1500)
    lines = tool.differences(expected, actual)
    assert not lines, ("behaviour changed; if that is meant, re-baseline with `python tools/behaviour_contract.py "
                       "baseline` in a commit that says why:\n" + "\n".join(lines))
    solved = sum(c["success"] for c in actual["cases"].values())
    assert solved >= 5 and all(c["tree"] is None or c["tree"]["nodes"] > 1 for c in actual["cases"].values()), solved


def _solved() -> planner.PlanResult:
    scene = planner.load_scene(planner.scenes_dir() / "low_clutter.yaml")
    result = planner.plan(scene, "push_rrt", seed=1, max_iterations=100, time_budget=300)
    assert result.success
    return result


def test_the_contract_sees_a_change_of_one_bit():
    tool = _tool()
    result = _solved()
    digest = tool.case_digest(result)
    s = result.states[len(result.states) // 2]
    s.poses[0, 0] = float(np.nextafter(s.poses[0, 0], 1.0))
    changed = tool.case_digest(result)
    assert changed["plan"] != digest["plan"] and changed["tree"] == digest["tree"]
    lines = tool.differences({"cases": {"x push_rrt": digest}}, {"cases": {"x push_rrt": changed}})
    assert lines == [f"x push_rrt: objects, plan differ (states {digest['states']} -> {digest['states']})"]


def test_a_round_off_planners_arm_path_is_compared_to_its_tolerance_and_the_rest_to_the_bit():
    tool = _tool()
    assert "darrt" in tool.ROUND_OFF
    result = _solved()
    digest = tool.case_digest(result)

    def verdict(states) -> list[str]:
        other = tool.case_digest(replace(result, states=states))
        return tool.differences({"cases": {"x darrt": digest}}, {"cases": {"x darrt": other}})

    assert verdict([replace(s, q=s.q * (1 + 1e-15)) for s in result.states]) == []       # round-off: tolerated
    moved = verdict([replace(s, q=s.q + 1e-9) for s in result.states])
    assert len(moved) == 1 and "arm_samples" in moved[0], moved
    pushed = verdict([replace(s, poses=s.poses * (1 + 1e-15)) for s in result.states])   # the objects: to the bit
    assert len(pushed) == 1 and "objects" in pushed[0], pushed
