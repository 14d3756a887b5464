"""Draw the shipped scenes from above (docs/images/scenes.png): ``python tools/make_figures.py``.

``python tools/make_figures.py --set results/scenes35 --out results/scenes35.png`` draws a whole
scene set (e.g. the experiment's 35 scenes) as a grid, seven to a row.

Needs matplotlib (``pip install -e .[docs]``). The arm is drawn in its start configuration as
the segments between its joint origins, the hand's paddle as its footprint on the table.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from planner import build_robot, load_scene, scenes_dir  # noqa: E402

ORDER = ["low_clutter", "table_edge", "high_clutter", "seven_objects", "twelve_objects", "sixteen_objects"]


def draw(ax, scene) -> None:
    t = scene.table
    ax.add_patch(Rectangle((t.position[0] - t.size[0] / 2, t.position[1] - t.size[1] / 2), *t.size,
                           facecolor="#efe6d8", edgecolor="#8f7f6f", lw=1.5))
    g = scene.goal
    ax.add_patch(Circle(g.position, g.radius, facecolor="#2ca02c22", edgecolor="#2ca02c", ls="--", lw=1.2))
    for o in scene.objects:
        geometry = o.geometry()
        x, y, th = o.pose
        c, s = np.cos(th), np.sin(th)
        outline = geometry.footprint @ np.array([[c, s], [-s, c]]) + [x, y]
        ax.add_patch(Polygon(outline, closed=True, facecolor=o.color, edgecolor="black", lw=0.8, alpha=0.9))
        ax.annotate(o.name, (x, y), fontsize=6, ha="center", va="center", color="white" if o.name != "bowl" else "black")
    robot = build_robot(scene)
    q = np.asarray(scene.robot.start)
    robot.forward(q)
    pts = np.array([robot.data.oMi[j].translation for j in range(robot.model.njoints)] +
                   [robot.data.oMf[robot.end_effector].translation])
    ax.plot(pts[:, 0], pts[:, 1], "-o", color="#555555", lw=3, ms=3, zorder=5)
    T = robot.frame_pose("hand")
    corners = np.array([[sx, sz] for sx in (-0.02, 0.02) for sz in (-0.07, 0.07)])[[0, 1, 3, 2]]
    paddle = T[:3, 3][:2] + corners[:, :1] * T[:2, 1] + corners[:, 1:] * T[:2, 2]
    ax.add_patch(Polygon(paddle, closed=True, facecolor="#333333", zorder=6))
    ax.set_title(scene.name, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-0.15, 0.9)
    ax.set_ylim(-0.5, 0.65)
    ax.tick_params(labelsize=6)


def draw_set(folder: Path, out: Path, columns: int = 7) -> None:
    files = sorted(folder.glob("*.yaml"))
    rows = (len(files) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(2.1 * columns, 2.3 * rows), squeeze=False)
    for ax, f in zip(axes.ravel(), files):
        draw(ax, load_scene(f))
        ax.set_xticks([])
        ax.set_yticks([])
        for text in ax.texts:
            text.set_visible(False)
    for ax in axes.ravel()[len(files):]:
        ax.axis("off")
    fig.suptitle(f"{folder.name}: {len(files)} scenes from above (goal object green, goal region dashed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(out)


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description="Draw scenes from above")
    parser.add_argument("--set", type=Path, default=None, metavar="DIR", help="draw every scene of a folder instead")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    if args.set is not None:
        draw_set(args.set, args.out or args.set.with_suffix(".png"))
        return
    fig, axes = plt.subplots(2, 3, figsize=(10.5, 6.6))
    axes = axes.ravel()
    for ax, name in zip(axes, ORDER):
        draw(ax, load_scene(scenes_dir() / f"{name}.yaml"))
    axes[0].set_ylabel("y (m)", fontsize=7)
    axes[3].set_ylabel("y (m)", fontsize=7)
    for ax in axes:
        ax.set_xlabel("x (m)", fontsize=7)
    fig.suptitle("Shipped scenes from above: table, objects, goal region (dashed), arm at its start", fontsize=9)
    fig.tight_layout()
    out = Path(__file__).resolve().parent.parent / "docs" / "images" / "scenes.png"
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main()
