"""The package installs with its data: a wheel carries the robots, meshes and scenes."""

from __future__ import annotations

import subprocess
import sys
import zipfile

import planner
from planner import resources

from conftest import ROOT


def test_planner_never_imports_viser():
    out = subprocess.run([sys.executable, "-c", "import sys, planner, planner.cli, planner.collision; print('viser' in sys.modules)"],
                         capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert out.stdout.strip() == "False", out.stderr


def test_resources_point_at_the_checkout():
    assert resources.data_root() == ROOT
    assert resources.shipped_robot_names() == ["panda", "ur5", "wam7"]
    assert [p.name for p in planner.shipped_scenes()] == ["high_clutter.yaml", "low_clutter.yaml", "seven_objects.yaml", "sixteen_objects.yaml",
                                                          "table_edge.yaml", "twelve_objects.yaml"]


def test_wheel_carries_static_and_scenes_and_runs_from_them(tmp_path):
    result = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(tmp_path), str(ROOT)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    (wheel,) = tmp_path.glob("*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for needed in ["planner/_data/static/robots/wam7/wam7.urdf", "planner/_data/static/robots/wam7/robot.yaml",
                   "planner/_data/static/meshes/bowl.stl", "planner/_data/scenes/high_clutter.yaml", "planner/py.typed"]:
        assert needed in names
    # one version: the wheel's metadata reads planner/util.py's
    (metadata,) = [n for n in names if n.endswith(".dist-info/METADATA")]
    version = next(line.split(":", 1)[1].strip() for line in zipfile.ZipFile(wheel).read(metadata).decode().splitlines()
                   if line.startswith("Version:"))
    assert version == planner.__version__
    # the installed layout keeps a scene's relative mesh path valid
    scene_text = zipfile.ZipFile(wheel).read("planner/_data/scenes/high_clutter.yaml").decode()
    assert "mesh: ../static/meshes/bowl.stl" in scene_text
    # unpacked and imported away from the checkout, it finds its own data and loads a mesh scene
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    code = ("import planner, planner.resources as r; s = planner.load_scene(r.scenes_dir() / 'high_clutter.yaml'); "
            "print(r.data_root()); print(planner.CollisionWorld(s).is_valid(s.robot.start, s.start_poses())); "
            "print(planner.util.code_version())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"}, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    root, valid, written_by = out.stdout.split()
    assert root == str(site / "planner" / "_data") and valid == "True"
    assert written_by == f"{planner.__version__}+unknown"   # outside a checkout: no commit to name
