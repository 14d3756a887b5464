"""Where the workbench's camera starts: the table and the goal region framed in the part of the view beside the panel.

viser's control panel covers about the right third of a laptop-sized window, so the camera looks at a
point right of the table's centre (along the screen's right): the table sits in the left two thirds,
large enough to fill them, the arm in view from the front right.
"""

from __future__ import annotations

import numpy as np
import viser

from planner import ObjectGoal, Scene

__all__ = ["frame_camera", "camera_pose"]

_VIEW = np.array([0.72, -0.76, 0.58])   # from the table towards the camera (unit-ish: front right, above)
_PANEL_SHIFT = 0.15                      # of the framed extent: how far right of the table the camera looks


def camera_pose(scene: Scene) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``(position, look_at)`` of the camera that frames ``scene``'s table and goal region (world frame, m)."""
    t = scene.table
    lo = np.array([t.position[0] - t.size[0] / 2, t.position[1] - t.size[1] / 2])
    hi = np.array([t.position[0] + t.size[0] / 2, t.position[1] + t.size[1] / 2])
    if isinstance(scene.goal, ObjectGoal):   # a goal region over the table's edge still gets framed
        g, r = np.asarray(scene.goal.position, dtype=float), scene.goal.radius
        lo, hi = np.minimum(lo, g - r), np.maximum(hi, g + r)
    centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, t.height])
    extent = float(np.linalg.norm(hi - lo))
    view = _VIEW / np.linalg.norm(_VIEW)
    right = np.cross(-view, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    look = centre + right * _PANEL_SHIFT * extent
    position = look + view * (1.1 * extent)
    return tuple(map(float, position)), tuple(map(float, look))   # type: ignore[return-value]


def frame_camera(server: viser.ViserServer, scene: Scene) -> None:
    """Make +z up and aim every new client's camera at ``scene``'s table and goal (:func:`camera_pose`)."""
    server.scene.set_up_direction("+z")
    position, look = camera_pose(scene)
    server.initial_camera.look_at = look
    server.initial_camera.position = position
