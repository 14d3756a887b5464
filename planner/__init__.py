"""Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).

The headless core: scenes, the robot (Pinocchio), collision and contact (python-fcl).
Later modules add the pushing physics, the planners, shortcutting and plan files.

>>> import planner
>>> scene = planner.load_scene("scenes/high_clutter.yaml")          # doctest: +SKIP
>>> world = planner.CollisionWorld(scene)                            # doctest: +SKIP
>>> world.is_valid(scene.robot.start, scene.start_poses())           # doctest: +SKIP
True
"""

from .collision import CollisionSettings, CollisionWorld, Contact, Violation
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
