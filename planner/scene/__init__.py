"""Scenes: the file format, the solid shapes of objects and obstacles, and the robot arm.

* :mod:`.types`: the scene as dataclasses (the arm, the table, objects, obstacles, the goal) and their defaults;
* :mod:`.format`: ``rearrangement-scene/1`` files: the format's description, loading and validation;
* :mod:`.validation`: reading parsed YAML value by value, with one-line errors naming the field;
* :mod:`.writing`: scenes as plain values and YAML text, saved atomically;
* :mod:`.shapes`: boxes, cylinders and meshes as display meshes, FCL geometry and footprints;
* :mod:`.footprint`: an object's footprint as the planar contact geometry a push acts on;
* :mod:`.robot`: the arm, loaded from URDF by Pinocchio and placed in the world.
"""

from .format import FORMAT, build_robot, joint_names, load_scene, scene_from_dict
from .robot import Robot, RobotDescription, load_robot_description
from .shapes import MeshLoadError, ShapeGeometry, ShapeKind, load_mesh, shape_geometry
from .types import (
    DEFAULT_CONTACT_FRICTION,
    DEFAULT_FRICTION,
    DEFAULT_MASS,
    DEFAULT_PUSH_HEIGHT,
    PALETTE,
    PRESSURES,
    Goal,
    MovableObject,
    ObjectGoal,
    Obstacle,
    Pressure,
    RobotGoal,
    RobotSpec,
    Scene,
    Table,
)
from .validation import is_hex_color, parse_yaml
from .writing import dump_scene, save_scene, scene_to_dict

__all__ = [
    "FORMAT", "DEFAULT_MASS", "DEFAULT_FRICTION", "DEFAULT_CONTACT_FRICTION", "DEFAULT_PUSH_HEIGHT", "PALETTE", "PRESSURES",
    "ShapeKind", "Pressure",
    "RobotSpec", "Table", "MovableObject", "Obstacle", "ObjectGoal", "RobotGoal", "Goal", "Scene",
    "load_scene", "save_scene", "dump_scene", "scene_from_dict", "scene_to_dict", "build_robot", "joint_names", "is_hex_color", "parse_yaml",
    "Robot", "RobotDescription", "load_robot_description", "MeshLoadError", "ShapeGeometry", "load_mesh", "shape_geometry",
]
