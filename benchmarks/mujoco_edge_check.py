"""How close to the table's edge may an object stand? MuJoCo's answer for every shipped object (issue #12).

Each object of the shipped scenes is stood alone with its centre of mass ``d`` inside the table's
+x edge, at three headings, in the same MuJoCo model that executes plans (support spheres laid out
as the planner's pressure model assumes), and left for one second. Reports, per object and
heading, the distances at which it stayed and at which it fell (its centre dropped by more than
1 cm). The planner's ``edge_margin`` (``PhysicsSettings``, default 2.5 cm) keeps every centre of
mass at least that far inside the edge.

Usage: ``.venv/bin/python benchmarks/mujoco_edge_check.py``
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

import planner  # noqa: E402
from planner.execution import ExecutionSettings, require_mujoco  # noqa: E402
from planner.execution.mjcf import build_mjcf  # noqa: E402
from planner.execution.simulation import hold  # noqa: E402

DISTANCES = (0.0, 0.002, 0.005, 0.01, 0.015, 0.02, 0.03)
HEADINGS = (0.0, 0.4, 0.785)


def falls(scene: planner.Scene, obj: planner.MovableObject, distance: float, heading: float,
          settings: ExecutionSettings = ExecutionSettings()) -> bool:
    """Whether ``obj``, alone on the table with its centre of mass ``distance`` m inside the +x edge, falls within 1 s."""
    mujoco = require_mujoco()
    edge = scene.table.position[0] + scene.table.size[0] / 2
    g = obj.geometry()
    c, s = np.cos(heading), np.sin(heading)
    com = np.array([c * g.com_xy[0] - s * g.com_xy[1], s * g.com_xy[0] + c * g.com_xy[1]])
    alone = replace(scene, objects=(replace(obj, pose=(edge - distance - com[0], scene.table.position[1] - com[1], heading)),),
                    obstacles=())
    robot = planner.build_robot(alone)
    xml, joints = build_mjcf(alone, robot, settings=settings)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
    data.qpos[qadr] = alone.robot.start
    hold(data, np.asarray(alone.robot.start))
    body = model.body(f"obj_{obj.name}").id
    mujoco.mj_forward(model, data)
    z0 = float(data.xpos[body, 2])
    for _ in range(int(round(1.0 / settings.timestep))):
        mujoco.mj_step(model, data)
    return float(data.xpos[body, 2]) < z0 - 0.01


def main() -> None:
    print(describe())
    seen = set()
    worst_fall, least_stand = 0.0, 1.0
    print(f"{'object':14s} {'shape':9s} {'heading':>7s}  " + " ".join(f"{100 * d:5.1f}" for d in DISTANCES) + "  (cm inside the edge)")
    for name in ["low_clutter", "table_edge", "high_clutter", "seven_objects"]:
        scene = planner.load_scene(ROOT / "scenes" / f"{name}.yaml")
        for obj in scene.objects:
            key = (obj.shape, obj.size, obj.mesh, obj.pressure)
            if key in seen:
                continue
            seen.add(key)
            for heading in HEADINGS:
                row = [falls(scene, obj, d, heading) for d in DISTANCES]
                worst_fall = max([worst_fall] + [d for d, f in zip(DISTANCES, row) if f])
                least_stand = min([least_stand] + [d for d, f in zip(DISTANCES, row) if not f])
                print(f"{obj.name:14s} {obj.shape:9s} {heading:7.2f}  " + " ".join(f"{'falls' if f else 'stays':>5s}" for f in row))
    print(f"farthest inside the edge that an object fell: {100 * worst_fall:.1f} cm; "
          f"closest that one stood: {100 * least_stand:.1f} cm")


if __name__ == "__main__":
    main()
