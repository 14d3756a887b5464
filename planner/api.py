"""The Python API: plan, shortcut, replay, check a start, and plan files.

>>> import planner
>>> scene = planner.load_scene("scenes/high_clutter.yaml")                       # doctest: +SKIP
>>> result = planner.plan(scene, "pc_rrt", time_budget=60, seed=0)                # doctest: +SKIP
>>> result.success, result.plan_time, len(result.states)                          # doctest: +SKIP
>>> short = planner.shortcut(scene, result, time_budget=15, seed=0)               # doctest: +SKIP
>>> planner.save_plan(short, "plan.json")                                         # doctest: +SKIP
>>> states = planner.replay(scene, planner.load_plan("plan.json"))                # doctest: +SKIP

The functions live in the planning layer (:mod:`planner.planning.run`, :mod:`~planner.planning.plan_file`,
:mod:`~planner.planning.replay`); this module names them for users.
"""

from __future__ import annotations

from .planning.plan_file import load_plan, save_plan
from .planning.replay import ReplayCheck, check_replay
from .planning.run import check_start, plan, replay, shortcut

__all__ = ["plan", "check_start", "shortcut", "replay", "check_replay", "ReplayCheck", "save_plan", "load_plan"]
