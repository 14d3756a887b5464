"""Where the workbench's camera starts: looking at the table from the front right, the arm in view."""

from __future__ import annotations

import viser

from planner import Scene

__all__ = ["frame_camera"]


def frame_camera(server: viser.ViserServer, scene: Scene) -> None:
    """Make +z up and aim every new client's camera at ``scene``'s table (world frame)."""
    server.scene.set_up_direction("+z")
    t = scene.table
    server.initial_camera.look_at = (t.position[0] - 0.1, t.position[1], t.height)
    server.initial_camera.position = (t.position[0] + 0.95, t.position[1] - 1.0, t.height + 0.75)
