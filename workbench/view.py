"""The 3D view: draws a scene, the arm link by link, plan frames, the tree and object paths.

:class:`SceneView` draws into a viser ``SceneApi`` (a live server's, or a recording server's
for HTML export) and keeps the handles it needs to move and recolour things later. It knows
nothing about planning: it is given scenes, configurations, poses and sets of names.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import trimesh
import viser

from planner import ObjectGoal, Robot, Scene

from .geometry import VisualPlacements, display_geometry, hex_to_rgb, mix, rgb_to_hex, yaw_wxyz

__all__ = ["CONTACT_RGB", "INVALID_RGB", "SceneView"]

CONTACT_RGB = (40, 200, 60)
"""Links in contact (the paper's Fig. 2 green)."""
INVALID_RGB = (230, 30, 30)
"""Anything in an invalid placement."""
WHITE = (255, 255, 255)
TABLE_RGB = (200, 180, 150)
"""The table top."""
GOAL_TINT = 0.45
"""How much of its object's colour the goal disc shows over the table's (the rest is the table's)."""
GOAL_Z = (0.001, 0.002)
"""The goal disc's bottom and top above the table top (m): under the object paths (3 mm) and tree nodes (4 mm).

The disc is opaque, its colour mixed with the table's to look translucent. A translucent (``opacity``) mesh goes
into three.js's transparent pass, sorted back to front by the meshes' centres: wherever the disc's centre were
nearer the camera than the translucent push plane's (the table's centre, a push height up), the plane would come
first, write its depth over the whole table, and hide the disc below it. Opaque meshes are drawn before any
translucent one, from every angle."""
TREE_HAND_RGB = (60, 110, 230)
"""Search-tree nodes: hand positions (and the edges between them)."""
TREE_GOAL_RGB = (255, 140, 0)
"""Search-tree nodes: the goal object's positions (and the pushes that moved it)."""
TREE_LEGEND = (f"**Search tree**: <span style='color:{rgb_to_hex(TREE_HAND_RGB)}'>●</span> hand positions, "
               f"<span style='color:{rgb_to_hex(TREE_GOAL_RGB)}'>●</span> goal-object positions; lines join each node "
               "to its parent (dimmed once a plan solves).")


class SceneView:
    """Handles of everything drawn for one scene and one arm."""

    def __init__(self, scene_api: viser.SceneApi, robot: Robot) -> None:
        self.api = scene_api
        self.robot = robot
        self._model, self._meshes = display_geometry(robot)
        self.placements = VisualPlacements(robot, self._model)
        self.links: dict[str, list[tuple[viser.MeshHandle, tuple[int, int, int]]]] = {}
        self.objects: dict[str, viser.MeshHandle] = {}
        self.object_rgb: dict[str, tuple[int, int, int]] = {}
        self._tree_chunks = 0
        self._tree_handles: list[tuple[object, tuple[int, int, int]]] = []   # (point cloud or segments, colour)
        self.tree_dimmed = False
        self._highlighted_links: frozenset[str] = frozenset()
        self._invalid_links: frozenset[str] = frozenset()
        self._object_state: dict[str, tuple[int, int, int]] = {}
        self.goal_handle: viser.MeshHandle | None = None
        self.scene: Scene | None = None
        self._draw_robot()
        self._geom_handles = {h.name.rsplit("/", 1)[-1]: h for handles in self.links.values() for h, _ in handles}

    # ------------------------------------------------------------------ building
    def _draw_robot(self) -> None:
        base = self.robot.T_world_base[:3, 3]
        if base[2] > 0.05:  # a stand from the floor to the arm's base, for the eye only (not in collision)
            self.api.add_cylinder("/robot_stand", radius=0.09, height=float(base[2]) - 0.01, color=(110, 112, 118),
                                  position=(float(base[0]), float(base[1]), (float(base[2]) - 0.01) / 2))
        for mesh in self._meshes:
            h = self.api.add_mesh_simple(f"/robot/{mesh.name}", mesh.vertices, mesh.faces, color=mesh.color,
                                         flat_shading=False)
            self.links.setdefault(mesh.link, []).append((h, mesh.color))

    def draw_scene(self, scene: Scene) -> None:
        """(Re)draw the table, obstacles, objects, goal region and push plane of ``scene``."""
        self.api.remove_by_name("/scene")
        self.objects.clear()
        self.object_rgb.clear()
        self._object_state.clear()
        self.scene = scene
        t = scene.table
        self.api.add_box("/scene/table", dimensions=(t.size[0], t.size[1], 0.04), color=TABLE_RGB,
                         position=(t.position[0], t.position[1], t.height - 0.02))
        for leg, (sx, sy) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)]):
            self.api.add_box(f"/scene/table_leg{leg}", dimensions=(0.04, 0.04, t.height - 0.04), color=(150, 130, 105),
                             position=(t.position[0] + sx * (t.size[0] / 2 - 0.04), t.position[1] + sy * (t.size[1] / 2 - 0.04),
                                       (t.height - 0.04) / 2))
        self.api.add_box("/scene/push_plane", dimensions=(t.size[0], t.size[1], 0.001), color=(90, 140, 255), opacity=0.10,
                         position=(t.position[0], t.position[1], scene.push_plane_z), cast_shadow=False, receive_shadow=False)
        for o in scene.obstacles:
            g = o.geometry()
            self.api.add_mesh_simple(f"/scene/obstacles/{o.name}", np.asarray(g.mesh.vertices, np.float32),
                                     np.asarray(g.mesh.faces, np.uint32), color=hex_to_rgb(o.color),
                                     position=o.pose[:3], wxyz=yaw_wxyz(o.pose[3]))
        for o in scene.objects:
            g = o.geometry()
            rgb = hex_to_rgb(o.color)
            self.object_rgb[o.name] = rgb
            self.objects[o.name] = self.api.add_mesh_simple(
                f"/scene/objects/{o.name}", np.asarray(g.mesh.vertices, np.float32), np.asarray(g.mesh.faces, np.uint32),
                color=rgb, position=(o.pose[0], o.pose[1], t.height), wxyz=yaw_wxyz(o.pose[2]))
            self._object_state[o.name] = rgb
        if isinstance(scene.goal, ObjectGoal):
            goal = scene.goal
            disc = trimesh.creation.cylinder(radius=goal.radius, height=GOAL_Z[1] - GOAL_Z[0], sections=64)
            self.goal_handle = self.api.add_mesh_simple(
                "/scene/goal", np.asarray(disc.vertices, np.float32), np.asarray(disc.faces, np.uint32),
                color=self.goal_rgb(), position=(goal.position[0], goal.position[1], self._goal_z()), cast_shadow=False)
            height = scene.objects[scene.object_index(goal.object)].geometry().height
            self.api.add_label(f"/scene/objects/{goal.object}/label", "goal object", position=(0.0, 0.0, height + 0.03))
        else:
            self.goal_handle = None

    # ------------------------------------------------------------------ updating
    def set_robot(self, q: np.ndarray, contact: Iterable[str] = (), invalid: Iterable[str] = ()) -> None:
        """Place the arm at ``q``; colour links in ``contact`` green and in ``invalid`` red."""
        contact, invalid = frozenset(contact), frozenset(invalid)
        for name, (wxyz, pos) in self.placements(q).items():
            h = self._geom_handles.get(name)
            if h is not None:
                h.wxyz, h.position = wxyz, pos
        if contact != self._highlighted_links or invalid != self._invalid_links:
            for link, handles in self.links.items():
                for h, base in handles:
                    h.color = INVALID_RGB if link in invalid else CONTACT_RGB if link in contact else base
            self._highlighted_links, self._invalid_links = contact, invalid

    def link_color(self, link: str) -> tuple[int, int, int]:
        """The colour a link is drawn with now."""
        return tuple(int(c) for c in self.links[link][0][0].color)  # type: ignore[return-value]

    def set_objects(self, poses: np.ndarray, touched: Iterable[str] = (), invalid: Iterable[str] = ()) -> None:
        """Move the objects to ``poses`` (M, 3); lighten the ``touched`` ones, redden the ``invalid``."""
        if self.scene is None:
            return
        touched, invalid = frozenset(touched), frozenset(invalid)
        z = self.scene.table.height
        for name, pose in zip(self.scene.object_names, np.asarray(poses)):
            h = self.objects[name]
            h.position = (float(pose[0]), float(pose[1]), z)
            h.wxyz = yaw_wxyz(float(pose[2]))
            base = self.object_rgb[name]
            want = INVALID_RGB if name in invalid else mix(base, WHITE, 0.55) if name in touched else base
            if self._object_state.get(name) != want:
                h.color = want
                self._object_state[name] = want

    def set_goal(self, position: tuple[float, float], radius: float, invalid: bool = False) -> None:
        """Move the goal disc (its radius changes by scaling the unit disc drawn for the scene)."""
        if self.goal_handle is None or self.scene is None or not isinstance(self.scene.goal, ObjectGoal):
            return
        drawn = self.scene.goal.radius
        self.goal_handle.position = (position[0], position[1], self._goal_z())
        self.goal_handle.scale = (radius / drawn, radius / drawn, 1.0)
        self.goal_handle.color = self.goal_rgb(invalid)

    def goal_rgb(self, invalid: bool = False) -> tuple[int, int, int]:
        """The goal disc's colour: its object's (red if invalid), mixed with the table's (:data:`GOAL_TINT`)."""
        goal = self.scene.goal if self.scene is not None else None
        rgb = INVALID_RGB if invalid or not isinstance(goal, ObjectGoal) else self.object_rgb.get(goal.object, CONTACT_RGB)
        return mix(TABLE_RGB, rgb, GOAL_TINT)

    def _goal_z(self) -> float:
        assert self.scene is not None
        return self.scene.table.height + (GOAL_Z[0] + GOAL_Z[1]) / 2

    def clear_tree(self) -> None:
        """Remove the drawn search tree."""
        self.api.remove_by_name("/tree")
        self._tree_chunks = 0
        self._tree_handles.clear()
        self.tree_dimmed = False

    def add_tree_points(self, hand: np.ndarray, goal_xy: np.ndarray | None, hand_edges: np.ndarray | None = None,
                        goal_edges: np.ndarray | None = None) -> None:
        """Add a batch of tree nodes: end-effector positions (N, 3), goal-object positions (N, 2), and the
        edges to their parents (E, 2, 3) hand and (F, 2, 3) goal object, world frame, metres."""
        if len(hand) == 0:
            return
        k = self._tree_chunks
        self._tree_chunks += 1
        goal = None
        if goal_xy is not None and self.scene is not None:   # on the table top
            goal = np.hstack([np.asarray(goal_xy, np.float32),
                              np.full((len(goal_xy), 1), self.scene.table.height + 0.004, np.float32)])
        for kind, points, edges, rgb, thickness in (("hand", hand, hand_edges, TREE_HAND_RGB, 1.0),
                                                    ("goal", goal, goal_edges, TREE_GOAL_RGB, 1.5)):
            colour = mix(rgb, WHITE, 0.7) if self.tree_dimmed else rgb
            if points is not None:
                h = self.api.add_point_cloud(f"/tree/{kind}/{k}", np.asarray(points, np.float32), colors=colour,
                                             point_size=0.004, point_shape="circle")
                self._tree_handles.append((h, rgb))
            if edges is not None and len(edges):
                h = self.api.add_line_segments(f"/tree/{kind}_edges/{k}", np.asarray(edges, np.float32), colors=colour,
                                               thickness=thickness, thickness_units="screen")
                self._tree_handles.append((h, rgb))

    def dim_tree(self, dim: bool = True) -> None:
        """Fade the drawn tree towards white (a plan solved: the plan is what matters now), or restore it."""
        if dim == self.tree_dimmed:
            return
        self.tree_dimmed = dim
        for handle, rgb in self._tree_handles:
            shape = np.shape(handle.colors)   # type: ignore[attr-defined]
            colour = np.array(mix(rgb, WHITE, 0.7) if dim else rgb, dtype=np.uint8)
            handle.colors = np.ascontiguousarray(np.broadcast_to(colour, shape))   # type: ignore[attr-defined]

    def tree_size(self) -> int:
        """How many tree nodes are drawn."""
        return sum(len(h.points) for h, rgb in self._tree_handles
                   if rgb == TREE_HAND_RGB and isinstance(h, viser.PointCloudHandle))

    def draw_paths(self, paths: np.ndarray, name: str = "/paths", rgb: tuple[int, int, int] | None = None, *,
                   dashed: bool = False, labels: dict[str, str] | None = None, label_at: tuple[float, float] | None = None,
                   label_anchor: str = "top-left") -> None:
        """Draw object paths (M, N, 2) on the table, each in its object's colour (or ``rgb``); ``dashed``: 1 cm dashes
        (another plan's paths beside the shown one); ``labels``: object name → text put at that path's end, or at
        ``label_at`` (x, y), 2 cm over the table, its corner ``label_anchor`` there (viser's label anchors).

        Two plans' labels stack on screen from every camera angle when they share ``label_at``, one anchored
        ``"bottom-right"`` (above the point, to its left) and the other ``"top-right"`` (below it); a few
        centimetres apart in height instead, they would overlap in views from above. Left of the point,
        they also miss the goal object's label (anchored ``"top-left"`` above the object) when it ends there."""
        self.api.remove_by_name(name)
        if self.scene is None:
            return
        z = self.scene.table.height + (0.005 if dashed else 0.003)
        for obj, path in zip(self.scene.object_names, paths):
            moved = np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9
            if not moved.any():
                continue
            p3 = np.hstack([path, np.full((len(path), 1), z)]).astype(np.float32)
            segs = np.stack([p3[:-1], p3[1:]], axis=1)[moved]
            if dashed:
                segs = _dashes(segs, 0.01)
            colour = rgb or mix(self.object_rgb[obj], (0, 0, 0), 0.3)
            self.api.add_line_segments(f"{name}/{obj}", segs, colors=colour, thickness=3.0, thickness_units="screen")
            if labels and obj in labels:
                x, y = label_at if label_at is not None else (float(p3[-1][0]), float(p3[-1][1]))
                self.api.add_label(f"{name}/{obj}/label", labels[obj], anchor=label_anchor,  # type: ignore[arg-type]
                                   position=(float(x), float(y), self.scene.table.height + 0.02))

    def clear_paths(self, name: str = "/paths") -> None:
        """Remove the object paths drawn as ``name``."""
        self.api.remove_by_name(name)


def _dashes(segments: np.ndarray, dash: float) -> np.ndarray:
    """Every other ``dash``-long piece (m) of a polyline given as consecutive segments (S, 2, 3): a dashed line."""
    a, b = segments[:, 0].astype(float), segments[:, 1].astype(float)
    lengths = np.linalg.norm(b - a, axis=1)
    ends = np.cumsum(lengths)
    total = float(ends[-1]) if len(ends) else 0.0
    if total <= dash:
        return segments
    s = np.append(np.arange(0.0, total, dash), total)              # arc lengths of the pieces' ends
    k = np.minimum(np.searchsorted(ends, s), len(ends) - 1)        # the segment each lies on
    w = np.divide(s - (ends[k] - lengths[k]), lengths[k], out=np.zeros_like(s), where=lengths[k] > 0)
    pts = (a[k] + w[:, None] * (b[k] - a[k])).astype(np.float32)
    return np.stack([pts[:-1], pts[1:]], axis=1)[::2]
