"""Scenes: the file format, the solid shapes of objects and obstacles, and the robot arm.

* :mod:`.format`: ``rearrangement-scene/1`` files: the dataclasses, loading, saving, validation;
* :mod:`.shapes`: boxes, cylinders and meshes as display meshes, FCL geometry and footprints;
* :mod:`.robot`: the arm, loaded from URDF by Pinocchio and placed in the world.
"""

from .format import (
    DEFAULT_CONTACT_FRICTION,
    DEFAULT_FRICTION,
    DEFAULT_MASS,
    DEFAULT_PUSH_HEIGHT,
    FORMAT,
    PALETTE,
    PRESSURES,
    Goal,
    MovableObject,
    ObjectGoal,
    Obstacle,
    RobotGoal,
    RobotSpec,
    Scene,
    Table,
    build_robot,
    dump_scene,
    is_hex_color,
    joint_names,
    load_scene,
    parse_yaml,
    save_scene,
    scene_from_dict,
    scene_to_dict,
)
from .robot import Robot, RobotDescription, load_robot_description
from .shapes import MeshLoadError, ShapeGeometry, load_mesh, shape_geometry

__all__ = [
    "FORMAT", "DEFAULT_MASS", "DEFAULT_FRICTION", "DEFAULT_CONTACT_FRICTION", "DEFAULT_PUSH_HEIGHT", "PALETTE", "PRESSURES",
    "RobotSpec", "Table", "MovableObject", "Obstacle", "ObjectGoal", "RobotGoal", "Goal", "Scene",
    "load_scene", "save_scene", "dump_scene", "scene_from_dict", "scene_to_dict", "build_robot", "joint_names", "is_hex_color", "parse_yaml",
    "Robot", "RobotDescription", "load_robot_description", "MeshLoadError", "ShapeGeometry", "load_mesh", "shape_geometry",
]
