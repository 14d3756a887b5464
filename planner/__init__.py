"""Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).

The headless core: scenes, the robot (Pinocchio), collision and contact (python-fcl), the
quasistatic pushing physics (:mod:`planner.physics`), constrained propagation on the push plane,
the kinodynamic RRT and its baselines, shortcutting, plan files, experiments and execution in
MuJoCo. Everything a user (or the workbench) needs is importable from here:

>>> import planner
>>> scene = planner.load_scene("scenes/high_clutter.yaml")                    # doctest: +SKIP
>>> result = planner.plan(scene, "pc_rrt", time_budget=60, seed=0)            # doctest: +SKIP
>>> [p.name for p in planner.planners()]                                       # doctest: +SKIP
['pc_rrt', 'static_rrt', 'darrt', 'ompl_rrt']
"""

from .planning.analysis import ContactInterval, Segment, contact_intervals, plan_summary, segments
from .api import check_start, load_plan, plan, replay, save_plan, shortcut
from .collision import CollisionSettings, CollisionWorld, Contact, Violation
from .errors import InvalidStateError, RearrangementError, RobotModelError, SceneError
from .execution.mujoco import ExecutionSettings, Perturbation, TrialResult, execute_plan, parse_perturbation, run_trials
from .physics import PhysicsSettings
from .planning.plan_file import PlanFileError, plan_from_dict, plan_to_dict
from .planning.propagation import Action, ActionBounds, Propagator
from .registry import PlannerInfo, planner_info, planners, register
from .resources import data_root, scenes_dir, shipped_scenes, static_dir
from .scene.robot import Robot, RobotDescription, load_robot_description
from .planning.rrt import PlannerSettings, PlanResult, PlanState
from .scene import (
    PALETTE,
    PRESSURES,
    MovableObject,
    ObjectGoal,
    Obstacle,
    RobotGoal,
    RobotSpec,
    Scene,
    Table,
    build_robot,
    load_scene,
    save_scene,
    scene_from_dict,
    scene_to_dict,
)
from .experiments.generator import random_scene
from .scene.shapes import load_mesh

__all__ = [
    # planning
    "plan", "shortcut", "replay", "check_start", "planners", "planner_info", "register", "PlannerInfo",
    "PlannerSettings", "PhysicsSettings", "PlanResult", "PlanState", "Action", "ActionBounds", "Propagator",
    # plan files
    "save_plan", "load_plan", "plan_to_dict", "plan_from_dict", "PlanFileError",
    # what happens along a plan
    "ContactInterval", "Segment", "contact_intervals", "plan_summary", "segments",
    # scenes and the robot
    "Scene", "RobotSpec", "Table", "MovableObject", "Obstacle", "ObjectGoal", "RobotGoal", "PALETTE", "PRESSURES",
    "load_scene", "save_scene", "scene_from_dict", "scene_to_dict", "random_scene", "build_robot", "Robot",
    "RobotDescription", "load_robot_description", "load_mesh",
    # collision
    "CollisionSettings", "CollisionWorld", "Contact", "Violation",
    # execution in MuJoCo (the mujoco extra; imported only when run)
    "execute_plan", "run_trials", "parse_perturbation", "Perturbation", "ExecutionSettings", "TrialResult",
    # files shipped with the package
    "data_root", "scenes_dir", "shipped_scenes", "static_dir",
    # errors
    "RearrangementError", "SceneError", "RobotModelError", "InvalidStateError",
]

__version__ = "0.1.0"
