"""Random scene sets like the paper's 35-scene data set (Sec. V).

Every generated scene has the same table (the only static obstacle), the same arm in the same
start configuration (the paper's WAM, or any shipped robot whose ``robot.yaml`` gives a
``workspace``: the table and goal it reaches), the same goal object (the green target box) with a random start pose,
the goal region at the same place (radius 0.1 m), and between 1 and 7 movable objects in all
(the goal object included; up to MAX_OBJECTS for larger scenes) standing in the arm's reach. Every scene is valid: each object's
footprint lies on the table, nothing penetrates anything at the start, and the goal object
does not start in the goal region. The same seed gives the same scenes.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..collision import CollisionWorld
from ..errors import RearrangementError
from ..scene import PALETTE, MovableObject, ObjectGoal, RobotSpec, Scene, ShapeKind, Table, build_robot, save_scene

__all__ = ["MAX_OBJECTS", "GeneratorSettings", "random_scene", "generate_scenes", "write_scenes", "parse_range",
           "scene_robots"]

TABLE = Table(position=(0.5, 0.0), size=(0.6, 0.8), height=0.74)
GOAL = ObjectGoal(object="target", position=(0.32, -0.22), radius=0.1)
TARGET = MovableObject(name="target", shape=ShapeKind.BOX, size=(0.08, 0.08, 0.18), pose=(0.0, 0.0, 0.0), mass=0.3,
                       color=PALETTE[0])


# Objects are placed one by one at random poses. On the paper's 0.6 x 0.8 m table 20 of them
# (a third of its area) take a few seconds; 24 take up to a minute, as the last ones search for a gap.
MAX_OBJECTS = 20


class GeneratorSettings:
    """Where things may go. Distances in metres."""

    edge_margin = 0.03          # footprints stay this far inside the table edges
    target_clearance = 0.05     # the target's centre starts at least goal radius + this from the goal centre
    gap = 0.005                 # objects start at least this far apart (no touching at the start)
    max_attempts = 2000         # placements tried per object before the scene is drawn again


def parse_range(text: str) -> tuple[int, int]:
    """``"1-7"`` → (1, 7); ``"3"`` → (3, 3). Raises RearrangementError for anything else."""
    try:
        parts = [int(p) for p in str(text).split("-")]
    except ValueError:
        parts = []
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2 or not 1 <= parts[0] <= parts[1] <= MAX_OBJECTS:
        raise RearrangementError(f"--objects: needs a count or a range like 1-7 (1 to {MAX_OBJECTS}), got {text!r}")
    return parts[0], parts[1]


def scene_robots() -> list[str]:
    """The shipped robots scenes can be generated for here: their robot file gives a workspace and a ready
    configuration, and their URDF is installed (the Panda's and the UR5's come with the extra 'arms')."""
    from ..errors import RobotModelError
    from ..resources import shipped_robot_names
    from ..scene.robot import load_robot_description

    names = []
    for name in shipped_robot_names():
        try:
            d = load_robot_description(name)
        except RobotModelError:   # MissingRobotFile too: its package is not installed
            continue
        if d.workspace is not None and d.ready is not None:
            names.append(name)
    return names


def _layout(robot: str) -> tuple[RobotSpec, Table, ObjectGoal, float]:
    """The shipped robot ``robot`` at its ready configuration, and the table, goal and push height of its workspace."""
    from ..resources import shipped_robot_names
    from ..scene.robot import load_robot_description

    if robot not in shipped_robot_names():
        raise RearrangementError(f"--robot: no shipped robot called {robot!r} (shipped: {', '.join(shipped_robot_names())})")
    d = load_robot_description(robot)
    w = d.workspace
    if w is None or d.ready is None:
        raise RearrangementError(f"--robot {robot}: its robot.yaml gives no workspace and ready configuration to "
                                 "generate scenes for")
    spec = RobotSpec(model=robot, urdf=None, end_effector=d.end_effector or "", base=tuple(d.base),  # type: ignore[arg-type]
                     start=tuple(float(v) for v in d.ready))
    table = Table(position=w.table_position, size=w.table_size, height=w.table_height)
    return spec, table, replace(GOAL, position=w.goal, radius=w.goal_radius), w.push_height


def _random_object(rng: np.random.Generator, index: int) -> MovableObject:
    colour = PALETTE[index % len(PALETTE)]
    if rng.uniform() < 0.5:
        size = (float(rng.uniform(0.05, 0.12)), float(rng.uniform(0.05, 0.14)), float(rng.uniform(0.10, 0.20)))
        return MovableObject(name=f"box{index}", shape=ShapeKind.BOX, size=size, pose=(0.0, 0.0, 0.0),
                             mass=float(rng.uniform(0.2, 0.8)), color=colour)
    size = (float(rng.uniform(0.03, 0.055)), float(rng.uniform(0.10, 0.20)))
    return MovableObject(name=f"can{index}", shape=ShapeKind.CYLINDER, size=size, pose=(0.0, 0.0, 0.0),
                         mass=float(rng.uniform(0.2, 0.8)), color=colour)


def _outline(footprint: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    """A footprint's vertices (K, 2), in the object's frame, placed at ``pose`` in the world frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return footprint @ np.array([[c, s], [-s, c]]) + np.array(pose[:2])


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex polygons (K, 2) overlap: no edge normal of either separates them."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.column_stack([-edges[:, 1], edges[:, 0]])
        pa, pb = a @ normals.T, b @ normals.T
        if np.any((pa.max(axis=0) < pb.min(axis=0)) | (pb.max(axis=0) < pa.min(axis=0))):
            return False
    return True


def random_scene(n_objects: int, rng: np.random.Generator, name: str = "random",
                 settings: GeneratorSettings = GeneratorSettings(), robot: str = "wam7") -> Scene:
    """One valid scene with ``n_objects`` movable objects (the goal object among them), for the shipped ``robot``."""
    if n_objects < 1:
        raise RearrangementError(f"a scene needs at least one movable object (the goal object), got {n_objects}")
    spec, table, goal, push_height = _layout(robot)
    arm = None  # the arm's Pinocchio model, built once for every placement's collision check
    (cx, cy), (sx, sy) = table.position, table.size
    for _ in range(50):
        objects: list[MovableObject] = []
        outlines: list[np.ndarray] = []  # the placed objects' footprints in the world frame
        wanted = [TARGET] + [_random_object(rng, i) for i in range(1, n_objects)]
        for obj in wanted:
            footprint = obj.geometry().footprint
            for _attempt in range(settings.max_attempts):
                pose = (float(rng.uniform(cx - sx / 2, cx + sx / 2)), float(rng.uniform(cy - sy / 2, cy + sy / 2)),
                        float(rng.uniform(-math.pi, math.pi)))
                if obj.name == TARGET.name and math.dist(pose[:2], goal.position) < goal.radius + settings.target_clearance:
                    continue
                outline = _outline(footprint, pose)
                if not np.all(table.contains(outline, margin=settings.edge_margin)):
                    continue
                # Objects all stand on the table: overlapping footprints collide, and the collision
                # world need not be built to say so. It decides every other placement.
                if any(_overlap(outline, other) for other in outlines):
                    continue
                placed = replace(obj, pose=pose)
                trial = Scene(name=name, robot=spec, table=table, objects=tuple(objects + [placed]), goal=goal,
                              push_height=push_height)
                arm = arm or build_robot(trial)
                world = CollisionWorld(trial, robot=arm)
                q, poses = np.asarray(spec.start), trial.start_poses()
                if world.is_valid(q, poses) and not world.contacts(q, poses, margin=settings.gap):
                    objects.append(placed)
                    outlines.append(outline)
                    break
            else:
                break  # this object found no place: draw the whole scene again
        if len(objects) == n_objects:
            return Scene(name=name, robot=spec, table=table, objects=tuple(objects), goal=goal, push_height=push_height)
    raise RearrangementError(f"could not place {n_objects} objects on the table without overlaps")


def generate_scenes(count: int, objects: tuple[int, int] = (1, 7), seed: int = 0, robot: str = "wam7") -> list[Scene]:
    """``count`` scenes for the shipped ``robot``; the object counts cycle through ``objects`` (35 scenes of 1–7: five
    of each)."""
    if count < 1:
        raise RearrangementError(f"--count: needs at least 1, got {count}")
    lo, hi = objects
    rng = np.random.default_rng(seed)
    counts = [lo + i % (hi - lo + 1) for i in range(count)]
    width = len(str(count))
    return [random_scene(n, rng, name=f"scene_{i:0{width}d}_{n}obj", robot=robot) for i, n in enumerate(counts)]


def write_scenes(scenes: list[Scene], out_dir: str | Path) -> list[Path]:
    """Save scenes as ``<name>.yaml`` into ``out_dir`` (created); refuse to overwrite existing files."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise RearrangementError(f"--out {out}: exists and is not a folder")
    clashes = [s.name for s in scenes if (out / f"{s.name}.yaml").exists()]
    if clashes:
        raise RearrangementError(f"--out {out}: would overwrite {clashes[0]}.yaml (and {len(clashes) - 1} more); "
                                 "choose an empty folder")
    out.mkdir(parents=True, exist_ok=True)
    return [save_scene(s, out / f"{s.name}.yaml") for s in scenes]
