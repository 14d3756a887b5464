"""What runs inside the workbench's background process: planning and shortcutting.

This module is imported by a freshly spawned interpreter, so it imports only :mod:`planner`
(no viser). Each entry point takes plain values, rebuilds the scene and the planner's
Pinocchio/FCL objects in the child, streams progress through ``emit`` and returns the result.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

import planner
from planner import PlannerSettings, RearrangementError, scene_from_dict
from planner.physics import PhysicsSettings

__all__ = ["TASKS", "child_main", "run_plan", "run_shortcut"]

Emit = Callable[[str, Any], None]


def _settings(options: dict) -> PlannerSettings:
    physics = PhysicsSettings(object_contact=bool(options.get("object_contact", True)))
    return PlannerSettings(k=int(options.get("k", 3)), physics=physics)


def run_plan(payload: dict, emit: Emit, cancel) -> planner.PlanResult:
    """Plan from ``payload`` = {scene, base_dir, algorithm, time_budget, seed, k, object_contact}."""
    scene = scene_from_dict(payload["scene"], base_dir=payload["base_dir"])
    robot = planner.build_robot(scene)

    def progress(info: dict) -> None:
        new_q = info.pop("new_q", None)
        goal_xy = info.pop("new_goal_xy", None)
        if new_q is not None and len(new_q):
            info["new_hand"] = np.array([robot.frame_pose(robot.end_effector, q)[:3, 3] for q in new_q], dtype=np.float32)
            info["new_goal_xy"] = None if goal_xy is None else np.asarray(goal_xy, dtype=np.float32)
        emit("progress", info)

    return planner.plan(scene, payload.get("algorithm", "pc_rrt"), time_budget=float(payload["time_budget"]),
                        seed=payload.get("seed"), settings=_settings(payload), progress=progress, cancel=cancel)


def run_shortcut(payload: dict, emit: Emit, cancel) -> planner.PlanResult:
    """Shortcut ``payload['plan']`` (a PlanResult) for ``time_budget`` seconds."""
    plan = payload["plan"]
    return planner.shortcut(plan.scene, plan, time_budget=float(payload["time_budget"]), seed=payload.get("seed", 0),
                            settings=_settings(payload), progress=lambda info: emit("progress", info), cancel=cancel)


def run_execute(payload: dict, emit: Emit, cancel) -> Any:
    """Execute ``payload['plan']`` once open-loop in MuJoCo (``planner.mujoco_execution``)."""
    from planner.mujoco_execution import execute_plan, parse_perturbation

    started = [0.0]

    def progress(fraction: float) -> None:
        if fraction - started[0] >= 0.05:
            started[0] = fraction
            emit("progress", {"fraction": fraction})
        if cancel.is_set():
            raise RearrangementError("cancelled")

    return execute_plan(payload["plan"], perturbation=parse_perturbation(payload.get("perturb")),
                        seed=payload.get("seed", 0), progress=progress)


TASKS: dict[str, Callable[[dict, Emit, Any], Any]] = {"plan": run_plan, "shortcut": run_shortcut, "execute": run_execute}


def child_main(task: str, payload: dict, queue, cancel) -> None:
    """The background process's entry point: run ``task``; put ("done"|"refused"|"crashed", value) last."""
    def emit(kind: str, value: Any) -> None:
        queue.put((kind, value))

    try:
        result = TASKS[task](payload, emit, cancel)
    except RearrangementError as exc:
        emit("refused", str(exc))
    except BaseException:  # reported to the app, which stays up: anything at all may go wrong in a child
        emit("crashed", traceback.format_exc(limit=8))
    else:
        if getattr(result, "tree", None) is not None and not payload.get("keep_tree", False):
            result = replace(result, tree=None)
        emit("done", result)
