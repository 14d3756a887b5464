"""Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).

The headless core: scenes, the robot (Pinocchio), collision and contact (python-fcl), the
quasistatic pushing physics (:mod:`planner.physics`), constrained propagation on the push plane,
the kinodynamic RRT and its Static RRT baseline, shortcutting and plan files.

>>> import planner
>>> scene = planner.load_scene("scenes/high_clutter.yaml")          # doctest: +SKIP
>>> world = planner.CollisionWorld(scene)                            # doctest: +SKIP
>>> world.is_valid(scene.robot.start, scene.start_poses())           # doctest: +SKIP
True
"""

from .api import ALGORITHMS, load_plan, plan, replay, save_plan, shortcut
from .collision import CollisionSettings, CollisionWorld, Contact, Violation
from .plan_file import PlanFileError
from .propagation import Action, ActionBounds, Propagator
from .rrt import PlannerSettings, PlanResult, PlanState
from .errors import InvalidStateError, RearrangementError, RobotModelError, SceneError
from .resources import scenes_dir, shipped_scenes, static_dir
from .robot import Robot, RobotDescription, load_robot_description
from .scene import (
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

__all__ = [
    "ALGORITHMS",
    "plan",
    "shortcut",
    "replay",
    "save_plan",
    "load_plan",
    "PlanFileError",
    "Action",
    "ActionBounds",
    "Propagator",
    "PlannerSettings",
    "PlanResult",
    "PlanState",
    "CollisionSettings",
    "CollisionWorld",
    "Contact",
    "Violation",
    "InvalidStateError",
    "RearrangementError",
    "RobotModelError",
    "SceneError",
    "scenes_dir",
    "shipped_scenes",
    "static_dir",
    "Robot",
    "RobotDescription",
    "load_robot_description",
    "MovableObject",
    "ObjectGoal",
    "Obstacle",
    "RobotGoal",
    "RobotSpec",
    "Scene",
    "Table",
    "build_robot",
    "load_scene",
    "save_scene",
    "scene_from_dict",
    "scene_to_dict",
]

__version__ = "0.1.0"
