"""The camera's start (workbench/camera.py): the table and the goal region in the part of the view beside the panel."""

from __future__ import annotations

import math

import numpy as np
import pytest

import planner
from workbench.camera import camera_pose

FOV = 1.3089969389957472      # viser's default vertical field of view (rad)
WIDTH, HEIGHT, PANEL = 1280, 760, 400   # a laptop window and viser's control panel on its right (px)


def _project(points: np.ndarray, position, look) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points in a pinhole camera at ``position`` looking at ``look``, +z up."""
    position, look = np.asarray(position), np.asarray(look)
    forward = (look - position) / np.linalg.norm(look - position)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = points - position
    depth = rel @ forward
    assert np.all(depth > 0), "a point behind the camera"
    f = (HEIGHT / 2) / math.tan(FOV / 2)
    return np.column_stack([WIDTH / 2 + f * (rel @ right) / depth, HEIGHT / 2 - f * (rel @ up) / depth])


@pytest.mark.parametrize("name", ["low_clutter", "table_edge", "high_clutter", "seven_objects"])
def test_the_table_and_goal_fill_the_view_beside_the_panel(name):
    scene = planner.load_scene(planner.scenes_dir() / f"{name}.yaml")
    t, g = scene.table, scene.goal
    corners = np.array([[t.position[0] + sx * t.size[0] / 2, t.position[1] + sy * t.size[1] / 2, t.height]
                        for sx in (-1, 1) for sy in (-1, 1)])
    ring = np.array([[g.position[0] + g.radius * math.cos(a), g.position[1] + g.radius * math.sin(a), t.height]
                     for a in np.linspace(0, 2 * math.pi, 16)])
    px = _project(np.vstack([corners, ring]), *camera_pose(scene))
    visible = WIDTH - PANEL
    assert px[:, 0].min() > 0 and px[:, 0].max() < visible, px[:, 0]          # none under the panel
    assert px[:, 1].min() > 0 and px[:, 1].max() < HEIGHT, px[:, 1]
    table = px[:4]
    assert table[:, 0].max() - table[:, 0].min() > 0.5 * visible                # large: half the free width at least
    centre = table[:, 0].mean()
    assert abs(centre - visible / 2) < 0.15 * visible                          # centred in the free part
