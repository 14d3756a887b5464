"""A plan as one self-contained HTML page that plays it from disk, with no server.

The plan is drawn on a private, short-lived viser server on loopback (no browser sees it
happen) while viser's scene serializer records the frames; the page embeds the recording and
viser's client.
"""

from __future__ import annotations

import numpy as np
import viser

from planner import PlanResult, build_robot

from .camera import frame_camera
from .net import free_port
from .playback import Playback
from .view import SceneView

__all__ = ["export_recording"]


def export_recording(plan: PlanResult, rate: float = 20.0) -> str:
    """Return an HTML page that plays ``plan`` at about ``rate`` frames per second of plan time."""
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        frame_camera(server, plan.scene)
        view = SceneView(server.scene, build_robot(plan.scene))
        view.draw_scene(plan.scene)
        pb = Playback(plan, view.robot)
        view.draw_paths(pb.object_paths())
        serializer = server.get_scene_serializer()
        dt = float(np.median(np.diff(pb.times))) if len(pb) > 1 else 1.0
        step = max(1, int(round((1.0 / rate) / max(dt, 1e-9))))
        indices = list(range(0, len(pb), step))
        if indices[-1] != len(pb) - 1:
            indices.append(len(pb) - 1)
        previous_t = pb.times[indices[0]]
        for i in indices:
            f = pb.frame(i)
            serializer.insert_sleep(max(0.0, f.t - previous_t))
            previous_t = f.t
            view.set_robot(f.q, f.links)
            view.set_objects(f.poses, f.objects)
        serializer.insert_sleep(1.0)
        return serializer.as_html()
    finally:
        server.stop()
