"""Regenerate the shipped meshes (run from anywhere): ``python static/meshes/make_meshes.py``.

bowl.stl: a grey kitchen bowl as in the paper's Fig. 1, 16 cm across and 6 cm tall, made by
revolving its wall profile about z. Units are metres; the bowl's foot is at z = 0.
"""

from pathlib import Path

import numpy as np
import trimesh


def bowl(radius: float = 0.08, height: float = 0.06, wall: float = 0.006, foot: float = 0.035) -> trimesh.Trimesh:
    t = np.linspace(0.0, 1.0, 12)
    outer = np.column_stack([foot + (radius - foot) * np.sin(t * np.pi / 2), height * (1 - np.cos(t * np.pi / 2))])
    inner = outer[::-1] + np.array([-wall, wall])
    profile = np.vstack([[0.0, 0.0], outer, inner, [0.0, wall]])
    return trimesh.creation.revolve(profile, sections=48)


if __name__ == "__main__":
    here = Path(__file__).resolve().parent
    mesh = bowl()
    mesh.export(here / "bowl.stl")
    print(f"bowl.stl: {len(mesh.faces)} faces, extents {np.round(mesh.extents, 4)}, watertight {mesh.is_watertight}")
