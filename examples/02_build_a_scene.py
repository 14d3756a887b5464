"""Build a scene in code, check it the way the planner will, and save it as a scene file.

Shows:

* the scene's dataclasses (``Scene``, ``Table``, ``MovableObject``, ``ObjectGoal``), frozen, in SI
  units, with the shipped WAM arm at its ready configuration;
* ``planner.check_start``: every check ``plan`` runs before it searches (collisions, the hand on
  the push plane, the goal within reach), and the one-line error a bad placement gets;
* the collision world's view of the start (what touches what), and ``save_scene`` writing a
  ``rearrangement-scene/1`` file atomically that loads back to an equal scene.

Run it: ``python examples/02_build_a_scene.py [--out my_scene.yaml]``
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
from pathlib import Path

import planner
from planner import MovableObject, ObjectGoal, RobotSpec, Scene, Table


def make_scene() -> Scene:
    """A target box behind a can, the goal region at the table's near left corner."""
    wam = planner.load_robot_description("wam7")
    robot = RobotSpec(model="wam7", urdf=None, end_effector=wam.end_effector, base=wam.base, start=wam.ready)
    table = Table(position=(0.5, 0.0), size=(0.6, 0.8), height=0.74)
    objects = (
        MovableObject("target", "box", (0.08, 0.08, 0.18), pose=(0.62, 0.05, 0.0), mass=0.3, color="#2ca02c"),
        MovableObject("can", "cylinder", (0.033, 0.12), pose=(0.5, -0.05, 0.0), mass=0.35, color="#d62728"),
    )
    return Scene(name="built_in_code", robot=robot, table=table, objects=objects,
                 goal=ObjectGoal(object="target", position=(0.32, -0.22), radius=0.1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="where to save it (default: a temporary folder)")
    args = parser.parse_args()

    scene = make_scene()
    planner.check_start(scene)  # raises InvalidStateError with one line if the planner would refuse it
    world = planner.CollisionWorld(scene)
    touching = {(c.a, c.b) for c in world.contacts(scene.robot.start, scene.start_poses(), margin=0.005)}
    print(f"{scene.name}: start valid; within 5 mm of each other: {sorted(touching) or 'nothing'}")

    # A mistake: the can moved into the target. The planner's own check says what is wrong.
    bad = scene.with_object_poses([scene.objects[0].pose, (0.62, 0.07, 0.0)])
    try:
        planner.check_start(bad)
    except planner.InvalidStateError as exc:
        print(f"moved the can into the target: {exc}")

    with tempfile.TemporaryDirectory() as folder:
        out = args.out or Path(folder) / "built_in_code.yaml"
        planner.save_scene(scene, out)
        again = planner.load_scene(out)
        print(f"saved {out.name}: loads back {'equal' if again == scene else 'DIFFERENT'}")
        print(out.read_text().splitlines()[0], "...")
    assert dataclasses.is_dataclass(scene)


if __name__ == "__main__":
    main()
