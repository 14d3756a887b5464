"""Whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015).

The headless core: scenes and the robot (:mod:`planner.scene`), collision and contact
(:mod:`planner.collision`), the quasistatic pushing physics (:mod:`planner.physics`), planning
(:mod:`planner.planning`: the problem, propagation on the push plane, the kinodynamic RRT and its
baselines, shortcutting, plan files), the experiment (:mod:`planner.experiments`) and execution
in MuJoCo (:mod:`planner.execution`). Everything a user (or the workbench) needs is importable
from here:

>>> import planner
>>> scene = planner.load_scene("scenes/high_clutter.yaml")                    # doctest: +SKIP
>>> result = planner.plan(scene, "pc_rrt", time_budget=60, seed=0)            # doctest: +SKIP
>>> [p.name for p in planner.planners()]                                       # doctest: +SKIP
['pc_rrt', 'static_rrt', 'push_rrt', 'darrt', 'ompl_rrt']
"""

from .api import ReplayCheck, check_replay, check_start, load_plan, plan, replay, save_plan, shortcut
from .collision import CollisionBackend, CollisionSettings, CollisionWorld, Contact, ContactKind, Violation, ViolationKind
from .errors import (
    InvalidStateError,
    MissingRobotFile,
    MissingSceneFile,
    PhysicsUnavailable,
    RearrangementError,
    RobotModelError,
    SceneError,
)
from .execution import (
    ClosedLoopSettings,
    ExecutionSettings,
    Perturbation,
    TrialResult,
    execute_closed_loop,
    execute_plan,
    parse_perturbation,
    run_trials,
)
from .execution.robustness import choose_robust_plan, estimate_robustness
from .experiments.generator import random_scene
from .physics import ContactNormals, Engine, PhysicsSettings, Pseudoinverse, QuasistaticSolve
from .planning.analysis import (
    ContactInterval,
    PathMetrics,
    Segment,
    SegmentKind,
    contact_intervals,
    path_metrics,
    plan_summary,
    segments,
)
from .planning.metric import Metric
from .planning.plan_file import LEGACY_SETTINGS, MissingPlanFile, PlanFileError, plan_from_dict, plan_to_dict
from .planning.problem import PlanningProblem, static_scene
from .planning.propagation import Action, Propagation, PropagationEnd, Propagator
from .planning.settings import (
    DEFAULT_SHORTCUT_BUDGET,
    DEFAULT_TIME_BUDGET,
    PAPER_SETTINGS,
    ActionBounds,
    ArmSampling,
    PlannerSettings,
    SampleValidity,
)
from .planning.registry import DEFAULT_PLANNER, PlannerInfo, planner_info, planner_names, planner_runner, planners, register, unregister
from .planning.search import Budget, Search
from .planning.types import (
    PlanAction,
    PlanResult,
    PlanState,
    PlanStats,
    Progress,
    SearchTree,
    ShortcutProgress,
    RobustnessStats,
    ShortcutStats,
    State,
    StopReason,
)
from .resources import data_root, scenes_dir, shipped_scenes, static_dir
from .util import VERSION, exit_with_parent, wrap_angle
from .scene import (
    PALETTE,
    PRESSURES,
    MovableObject,
    ObjectGoal,
    Obstacle,
    Robot,
    RobotDescription,
    RobotGoal,
    RobotSpec,
    Scene,
    Table,
    build_robot,
    is_hex_color,
    load_mesh,
    load_robot_description,
    load_scene,
    save_scene,
    scene_from_dict,
    scene_to_dict,
)
from .scene.link_shapes import LinkShape, PrimitiveKind, link_shape

__all__ = [
    # planning
    "plan", "shortcut", "replay", "check_replay", "ReplayCheck", "check_start", "PlanningProblem", "PlannerSettings", "PhysicsSettings",
    "Budget", "Search", "Metric", "static_scene", "LEGACY_SETTINGS", "PAPER_SETTINGS", "DEFAULT_TIME_BUDGET", "DEFAULT_SHORTCUT_BUDGET", "ContactNormals", "Engine", "Pseudoinverse", "QuasistaticSolve", "ArmSampling", "SampleValidity",
    # the planners
    "planners", "planner_names", "planner_info", "DEFAULT_PLANNER", "planner_runner", "register", "unregister", "PlannerInfo",
    # what planning passes around
    "State", "PlanState", "PlanAction", "PlanResult", "PlanStats", "ShortcutStats", "SearchTree", "Progress",
    "ShortcutProgress", "StopReason", "Action", "ActionBounds", "Propagator", "Propagation", "PropagationEnd",
    # plan files
    "save_plan", "load_plan", "plan_to_dict", "plan_from_dict", "PlanFileError", "MissingPlanFile",
    # what happens along a plan
    "PathMetrics", "path_metrics", "ContactInterval", "Segment", "SegmentKind", "contact_intervals", "plan_summary",
    "segments",
    # scenes and the robot
    "Scene", "RobotSpec", "Table", "MovableObject", "Obstacle", "ObjectGoal", "RobotGoal", "PALETTE", "PRESSURES",
    "load_scene", "save_scene", "scene_from_dict", "scene_to_dict", "random_scene", "build_robot", "Robot",
    "RobotDescription", "load_robot_description", "load_mesh", "is_hex_color", "LinkShape", "PrimitiveKind", "link_shape",
    # collision
    "CollisionBackend", "CollisionSettings", "CollisionWorld", "Contact", "ContactKind", "Violation", "ViolationKind",
    # execution in MuJoCo (the mujoco extra; imported only when run)
    "execute_plan", "run_trials", "parse_perturbation", "Perturbation", "ExecutionSettings", "TrialResult",
    "execute_closed_loop", "ClosedLoopSettings", "estimate_robustness", "choose_robust_plan", "RobustnessStats",
    # small helpers the workbench shares
    "wrap_angle", "exit_with_parent",
    # files shipped with the package
    "data_root", "scenes_dir", "shipped_scenes", "static_dir",
    # errors
    "RearrangementError", "SceneError", "RobotModelError", "InvalidStateError", "PhysicsUnavailable", "MissingSceneFile",
    "MissingRobotFile",
]

__version__ = VERSION
