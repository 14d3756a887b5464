"""The goal region (issue #29, defect 4): its disc is seen from every camera angle, and its centre can be typed.

The disc used to be drawn translucent, in three.js's transparent pass, where meshes are sorted back to front by
their centres: wherever the disc's centre was nearer the camera than the translucent push plane's (the table's
centre, 8 cm up), the plane was drawn first, wrote its depth over the whole table, and hid the disc below it.
The Chromium test orbits the camera and compares screenshots with the disc shown and hidden; the protocol tests
type the goal's x and y.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from chromium import needs_chromium, one_browser_at_a_time, still_screenshot, workbench_page
from conftest import WORKBENCH_UI_TIMEOUT as UI_TIMEOUT
from conftest import workbench_has_label as _has_label

GOAL = (0.32, -0.22)
"""The goal region's centre in tests/data/first_push.yaml (radius 0.1 m, table top at 0.74 m)."""

# Camera directions (azimuth, elevation, degrees) seen from the goal's centre, 1.4 m away, where the arm and the
# target box leave most of the disc in view. The old drawing lost the disc at the first two (measured share seen:
# 0.01-0.09 and 0.0): the push plane lies between the camera and the disc there, and the disc's centre is nearer
# the camera than the plane's. It kept it at the others: grazing ones (the plane is not between them), from the
# far side, and the top view. The new drawing is checked at all of them (grazing: no z-fighting with the table).
ANGLES = [(225, 60), (300, 40), (270, 10), (330, 20), (0, 60), (90, 88)]
MIN_SEEN = 0.25
"""Of the pixels inside the disc's outline on screen, at least this share must change when the disc is hidden
(the target box and the arm cover part of it at some angles; the lost disc changed none)."""


def _settle(page, client_handle, position, look) -> None:
    """Put the browser's camera at ``position`` looking at ``look`` and wait until it stands there (it glides)."""
    client_handle.camera.position = position
    client_handle.camera.look_at = look
    previous = None
    for _ in range(200):
        page.wait_for_timeout(100)
        now = np.array(client_handle.camera.position)
        if np.linalg.norm(now - position) < 2e-3 and previous is not None and np.linalg.norm(now - previous) < 1e-5:
            break
        previous = now
    else:
        raise AssertionError(f"the camera did not reach {position}")


def _disc_mask(client_handle, centre, radius: float, shape: tuple[int, int]) -> np.ndarray:
    """Pixels inside the disc's outline, projected with the browser's camera (viser's: OpenCV axes, vertical fov)."""
    from PIL import Image, ImageDraw

    cam = client_handle.camera
    w, x, y, z = cam.wxyz
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    height, width = shape
    f = (height / 2) / math.tan(cam.fov / 2)
    a = np.linspace(0, 2 * math.pi, 96, endpoint=False)
    rim = np.stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), np.full_like(a, centre[2])], 1)
    p = (rim - np.asarray(cam.position)) @ R          # camera frame: x right, y down, z forward
    assert np.all(p[:, 2] > 0)
    u, v = width / 2 + f * p[:, 0] / p[:, 2], height / 2 + f * p[:, 1] / p[:, 2]
    image = Image.new("L", (width, height), 0)
    ImageDraw.Draw(image).polygon(list(zip(u.tolist(), v.tolist())), fill=1)
    return np.asarray(image).astype(bool)


def _share_seen(page, app, browser, azimuth: float, elevation: float, name: str, tmp_path: Path) -> float:
    """Of the disc's pixels on screen from (azimuth, elevation), the share that change when it is hidden."""
    from PIL import Image

    goal = app.server.scene.get_handle_by_name("/scene/goal")
    centre = np.array([*GOAL, app.editor.data["table"]["height"]])
    a, e = math.radians(azimuth), math.radians(elevation)
    _settle(page, browser, centre + 1.4 * np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)]),
            centre)
    shown = still_screenshot(page)
    goal.visible = False
    page.wait_for_function("() => window.__viserSceneTree.getState()['/scene/goal'].visibility === false", timeout=10_000)
    hidden = still_screenshot(page)
    goal.visible = True
    page.wait_for_function("() => window.__viserSceneTree.getState()['/scene/goal'].visibility !== false", timeout=10_000)
    Image.fromarray(shown.astype(np.uint8)).save(tmp_path / f"goal_{name}_{azimuth}_{elevation}.png")
    changed = np.abs(shown - hidden).sum(axis=2) > 12
    return float(changed[_disc_mask(browser, centre, 0.1, shown.shape[:2])].mean())


@needs_chromium
@one_browser_at_a_time
def test_the_goal_disc_is_seen_from_every_camera_angle(app, tmp_path: Path):
    from playwright.sync_api import expect

    with workbench_page(app, tmp_path, width=1280, height=800) as page:
        page.wait_for_function("() => window.__viserSceneTree.getState()['/scene/goal'] !== undefined", timeout=10_000)
        (browser,) = app.server.get_clients().values()
        seen = {("editing", *angle): _share_seen(page, app, browser, *angle, "editing", tmp_path) for angle in ANGLES}
        # In the player, with the search tree and the object paths drawn over it (the user lost it there too).
        page.get_by_role("tab", name="Plan", exact=True).click()
        page.get_by_role("button", name="Plan", exact=True).click()
        expect(page.get_by_text("Solved", exact=True)).to_be_visible(timeout=60_000)
        page.wait_for_function("() => window.__viserSceneTree.getState()['/paths/target'] !== undefined",
                               timeout=10_000)
        for angle in ANGLES[:2]:
            seen[("player", *angle)] = _share_seen(page, app, browser, *angle, "player", tmp_path)
    lost = {angle: share for angle, share in seen.items() if share < MIN_SEEN}
    assert not lost, f"the goal disc is (mostly) not drawn from these camera angles (share of its pixels seen): {seen}"


def _at(client, name: str, xy: tuple[float, float]) -> bool:
    node = client.node(name)
    return node is not None and node["position"] is not None and math.dist(node["position"][:2], xy) < 1e-6


def test_the_goal_centre_can_be_typed_and_is_clamped_onto_the_table_like_a_pose(app, client):
    assert client.value("Goal x (m)") == pytest.approx(GOAL[0]) and client.value("Goal y (m)") == pytest.approx(GOAL[1])
    client.set_value("Goal x (m)", 0.45)
    client.wait_for(lambda: _at(client, "/scene/goal", (0.45, GOAL[1])), UI_TIMEOUT, "the disc at the typed x")
    client.wait_for(lambda: _at(client, "/gizmos/goal", (0.45, GOAL[1])), UI_TIMEOUT, "the goal's gizmo with it")
    assert app.editor.data["goal"]["position"] == [0.45, GOAL[1]]
    client.set_value("Goal y (m)", 0.1234567)                      # stored rounded to 0.1 mm, as the pose fields
    client.wait_for(lambda: app.editor.data["goal"]["position"] == [0.45, 0.1235], UI_TIMEOUT, "the typed y")

    # Off the table: clamped onto it (as an object's pose is), and the field says where the goal went.
    table = app.editor.data["table"]
    edge = table["position"][1] - table["size"][1] / 2
    client.set_value("Goal y (m)", -5.0)
    client.wait_for(lambda: client.value("Goal y (m)") == pytest.approx(edge), UI_TIMEOUT, "the clamped y in the field")
    assert app.editor.data["goal"]["position"] == [0.45, edge]
    client.wait_for(lambda: _at(client, "/scene/goal", (0.45, edge)), UI_TIMEOUT, "the disc on the table's edge")


def test_dragging_the_goal_updates_its_fields(app, client):
    z = app.editor.data["table"]["height"] + 0.01
    client.drag("/gizmos/goal", (0.4, -0.3, z), (1.0, 0.0, 0.0, 0.0))
    client.wait_for(lambda: client.value("Goal x (m)") == pytest.approx(0.4) and client.value("Goal y (m)")
                    == pytest.approx(-0.3), UI_TIMEOUT, "the fields at the dragged centre")
    assert _has_label(client, "Goal radius (m)")
