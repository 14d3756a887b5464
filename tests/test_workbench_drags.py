"""Gizmo drags are applied in the order they were sent: the last pose the user dragged to is the one kept.

viser runs plain ``def`` callbacks on a thread pool, possibly out of order; on a loaded machine a
drag's end could overwrite the pose of a later drag. Here hundreds of drag updates across three gizmos
go out back to back while a planner process loads the machine, and every gizmo must end where it was
last dragged: in the editor, and in a second browser tab (which sees the drags and the server's
put-backs; the dragging tab is sent only the put-backs).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np
import pytest
from conftest import WORKBENCH_PLAN_TIMEOUT, WORKBENCH_UI_TIMEOUT, workbench_endless
from viser_protocol import ViserClient, yaw_wxyz

DRAGS = 250


@pytest.fixture
def other(app):
    """A second browser tab on the same workbench."""
    with ViserClient(app.server.get_port()) as c:
        yield c


def test_hundreds_of_fast_drags_while_planning_keep_the_last_pose_of_every_gizmo(app, client, other):
    table = app.editor.data["table"]
    (cx, cy), (sx, sy), z = table["position"], table["size"], table["height"]
    # A plan that runs throughout: the target far from its goal, a long budget.
    client.drag("/gizmos/objects/target", (0.7, 0.3, z + 0.02), yaw_wxyz(0.0))
    client.wait_for(lambda: app.editor.object("target")["pose"][:2] == pytest.approx([0.7, 0.3]), WORKBENCH_UI_TIMEOUT,
                    "the target moved away from the goal")
    client.set_value("Time budget (s)", 300.0)
    client.set_value("Workers (cores)", os.cpu_count() or 1)   # every core busy, as a user's plan keeps them
    workbench_endless(app, client)
    client.click("Plan")
    client.wait_for(lambda: app.job is not None and app.job.running, WORKBENCH_PLAN_TIMEOUT, "the planner running")

    rng = np.random.default_rng(7)
    names = ["/gizmos/objects/target", "/gizmos/objects/can", "/gizmos/goal"]
    spot = lambda: tuple(round(float(v), 4) for v in rng.uniform([cx - sx / 3, cy - sy / 3], [cx + sx / 3, cy + sy / 3]))  # noqa: E731
    last: dict[str, tuple[float, float, float]] = {n: (*spot(), 0.0) for n in names}
    name, updates = names[0], 0
    for _ in range(DRAGS):
        if rng.random() < 0.25:   # mostly the same gizmo again, as a user adjusting it
            name = names[int(rng.integers(len(names)))]
        x, y, _ = last[name]
        path = []
        for _ in range(int(rng.integers(1, 5))):
            if rng.random() < 0.5 or name == "/gizmos/goal":   # a new place; else only a turn in place
                x, y = spot()
            theta = 0.0 if name == "/gizmos/goal" else round(float(rng.uniform(-3.0, 3.0)), 3)
            path.append(((x, y, z + 0.02), yaw_wxyz(theta)))
            last[name] = (x, y, theta)
        updates += len(path)
        client.drag_path(name, path)
        time.sleep(float(rng.uniform(0.0, 0.01)))   # a few milliseconds apart, as a hand on a mouse sends them
    assert updates >= 300 and app.job.running, "the drags must be many, and sent while the planner runs"

    def editor_pose(name: str) -> tuple[float, float, float]:
        if name == "/gizmos/goal":
            gx, gy = app.editor.data["goal"]["position"]
            return (gx, gy, 0.0)
        return tuple(app.editor.object(name.rsplit("/", 1)[-1])["pose"])  # type: ignore[return-value]

    def all_last() -> bool:
        return all(editor_pose(n) == pytest.approx(last[n], abs=1e-9) for n in last)

    client.wait_for(all_last, 4 * WORKBENCH_UI_TIMEOUT, "every gizmo's last pose in the editor")

    def shown(name: str) -> bool:
        node = other.node(name)
        x, y, theta = last[name]
        return (node is not None and node["position"] is not None and node["wxyz"] is not None
                and math.dist(node["position"][:2], (x, y)) < 1e-9
                and (name == "/gizmos/goal" or math.dist(node["wxyz"], yaw_wxyz(theta)) < 1e-6))

    other.wait_for(lambda: all(shown(n) for n in last), 4 * WORKBENCH_UI_TIMEOUT, "the other tab's gizmos at their last poses")
    # Nothing late overwrites them: once the planner has stopped and every event has been handled, they are still there.
    client.click("Cancel")
    assert app.wait_idle(WORKBENCH_PLAN_TIMEOUT)
    assert all_last(), {n: (editor_pose(n), last[n]) for n in last}
    assert all(shown(n) for n in last), {n: other.node(n) for n in last}
