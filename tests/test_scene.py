"""Scene files: the shipped scenes load, saving round-trips, every bad value gets one clear line."""

from __future__ import annotations

import copy
import os
import pickle
from pathlib import Path

import numpy as np
import pytest

from planner import SceneError, load_scene, save_scene, scene_from_dict, scene_to_dict, shipped_scenes
from planner.scene import (
    DEFAULT_CONTACT_FRICTION,
    DEFAULT_FRICTION,
    DEFAULT_MASS,
    PALETTE,
    Pressure,
    ShapeKind,
    dump_scene,
)

from conftest import BOWL, SCENES

SHIPPED = ["low_clutter", "table_edge", "high_clutter", "seven_objects", "twelve_objects", "sixteen_objects"]


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scene_loads_with_goal_radius_of_the_paper(name):
    scene = load_scene(SCENES / f"{name}.yaml")
    assert scene.name == name
    assert scene.goal.radius == pytest.approx(0.1)
    assert scene.goal.object in scene.object_names
    assert scene.robot.model == "wam7" and len(scene.robot.start) == 7


def test_shipped_scenes_are_the_four_of_the_issue_and_two_larger():
    assert sorted(p.stem for p in shipped_scenes()) == sorted(SHIPPED)
    assert len(load_scene(SCENES / "seven_objects.yaml").objects) == 7
    assert [len(load_scene(SCENES / f"{n}.yaml").objects) for n in ("twelve_objects", "sixteen_objects")] == [12, 16]
    high = load_scene(SCENES / "high_clutter.yaml")
    assert {o.shape for o in high.objects} == set(ShapeKind)


def test_defaults_are_filled_in(write_scene, scene_dict):
    scene = load_scene(write_scene(scene_dict))
    target, can = scene.objects
    assert (target.mass, target.friction, target.contact_friction) == (DEFAULT_MASS, DEFAULT_FRICTION, DEFAULT_CONTACT_FRICTION)
    assert target.pressure is Pressure.UNIFORM
    assert (target.color, can.color) == (PALETTE[0], PALETTE[1])
    assert scene.robot.end_effector == "hand"
    assert scene.robot.base == (0.0, 0.0, 0.794, 0.0)
    assert scene.obstacles == ()


@pytest.mark.parametrize("name", SHIPPED)
def test_save_then_load_gives_an_equal_scene(tmp_path, name):
    scene = load_scene(SCENES / f"{name}.yaml")
    out = save_scene(scene, tmp_path / "copy.yaml")
    again = load_scene(out)
    assert again == scene
    # and the written file is a scene a person can read: flow lists, the format line first
    text = out.read_text()
    assert text.startswith("format: rearrangement-scene/1\n")


def test_shapes_and_pressures_are_enum_members_written_as_plain_strings():
    scene = load_scene(SCENES / "high_clutter.yaml")
    assert all(isinstance(o.shape, ShapeKind) and isinstance(o.pressure, Pressure) for o in scene.objects)
    assert pickle.loads(pickle.dumps(scene)) == scene
    written = scene_to_dict(scene, portable=True)["objects"]
    assert {(type(o["shape"]), type(o["pressure"])) for o in written} == {(str, str)}
    assert "!!python" not in dump_scene(scene)


def test_saving_elsewhere_rewrites_relative_mesh_paths(tmp_path):
    scene = load_scene(SCENES / "high_clutter.yaml")
    deep = tmp_path / "a" / "b"
    deep.mkdir(parents=True)
    again = load_scene(save_scene(scene, deep / "s.yaml"))
    bowl = next(o for o in again.objects if o.shape is ShapeKind.MESH)
    assert bowl.mesh == BOWL.resolve()


def test_round_trip_keeps_floats_exactly(tmp_path, write_scene, scene_dict):
    scene_dict["objects"][0]["pose"] = [0.6123456789012345, 0.1, 1 / 3]
    scene = load_scene(write_scene(scene_dict))
    again = load_scene(save_scene(scene, tmp_path / "b.yaml"))
    assert again.objects[0].pose == scene.objects[0].pose


def test_save_is_atomic_and_never_writes_an_invalid_scene(tmp_path, write_scene, scene_dict):
    path = write_scene(scene_dict)
    before = path.read_bytes()
    scene = load_scene(path)
    from dataclasses import replace

    broken = replace(scene, objects=(replace(scene.objects[0], size=(0.1, -0.2, 0.1)),) + scene.objects[1:])
    with pytest.raises(SceneError, match=r"objects\[0\]\.size"):
        save_scene(broken, path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["scene.yaml"]  # no temporary file left behind


def test_save_into_missing_folder_is_a_clear_error(tmp_path):
    scene = load_scene(SCENES / "low_clutter.yaml")
    with pytest.raises(SceneError, match="folder does not exist"):
        save_scene(scene, tmp_path / "nope" / "x.yaml")


def test_save_replaces_by_rename(tmp_path, monkeypatch):
    """The final step of a save is one os.replace of a complete temporary file."""
    scene = load_scene(SCENES / "low_clutter.yaml")
    target = tmp_path / "s.yaml"
    target.write_text("old")
    seen = {}
    real_replace = os.replace

    def spy(src, dst):
        seen["src_text"] = Path(src).read_text()
        seen["dst_before"] = Path(dst).read_text()
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", spy)
    save_scene(scene, target)
    assert seen["dst_before"] == "old"
    assert seen["src_text"] == target.read_text() == dump_scene(scene, tmp_path)


# --------------------------------------------------------------------------------- bad input
def _set(d: dict, path: str, value):
    """Set d[path] where path is 'a.b[2].c'; value DELETE removes the key."""
    import re

    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]
    for k in keys[:-1]:
        d = d[k]
    if value is DELETE:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value


DELETE = object()

# (field to change, new value, field named in the message, words of the message)
BAD_VALUES = [
    ("objects[1].size", [0.1, -0.2, 0.1], "objects[1].size", "a cylinder needs 2 positive numbers"),
    ("objects[0].size", [0.1, -0.2, 0.1], "objects[0].size", "a box needs 3 positive numbers, got [0.1, -0.2, 0.1]"),
    ("objects[0].size", [0.1, 0.1], "objects[0].size", "a box needs 3 positive numbers"),
    ("objects[0].size", "big", "objects[0].size", "got 'big'"),
    ("objects[0].colour", "#ff0000", "objects[0].colour", "unknown key"),
    ("robot.joints", 7, "robot.joints", "unknown key"),
    ("speed", 3, "speed", "unknown key"),
    ("objects[0].mass", -1, "objects[0].mass", "positive number"),
    ("objects[0].mass", "heavy", "objects[0].mass", "needs a number, got 'heavy'"),
    ("objects[0].friction", True, "objects[0].friction", "needs a number, got True"),
    ("objects[0].pose", [0.62, 0.1], "objects[0].pose", "needs 3 numbers"),
    ("objects[0].pose", [0.79, 0.1, 0.0], "objects[0].pose", "footprint leaves the table"),
    ("objects[1].pose", [0.5, 0.39, 0.0], "objects[1].pose", "footprint leaves the table"),
    ("objects[1].name", "target", "objects[1].name", "duplicate name 'target'"),
    ("objects[0].shape", "sphere", "objects[0].shape", "needs one of box, cylinder, mesh"),
    ("objects[0].pressure", "edges", "objects[0].pressure", "needs one of uniform, rim, corners"),
    ("objects[0].color", "green", "objects[0].color", "needs a colour"),
    ("objects[0].scale", 2.0, "objects[0].scale", "only a mesh takes 'scale'"),
    ("objects", {"a": 1}, "objects", "needs a list"),
    ("goal.object", "banana", "goal.object", "no movable object called 'banana'"),
    ("goal.position", [2.0, 0.0], "goal.position", "off the table"),
    ("goal.radius", 0, "goal.radius", "positive"),
    ("goal", {"robot": [0, 0, 0]}, "goal.robot", "needs 7 joint values"),
    ("goal", {"robot": [0, 0, 0, 0, 0, 0, 9]}, "goal.robot", "joint j7 = 9 is outside its limits"),
    ("robot.start", [0, 0, 0], "robot.start", "needs 7 joint values, got 3"),
    ("robot.start", [0, 0, 0, 0, 0, 0, 3.5], "robot.start", "joint j7 = 3.5 is outside its limits [-3, 3]"),
    ("robot.start", [0, 0, 0, 0, 0, "x", 0], "robot.start", "needs 7 joint values"),
    ("robot.base", [0, 0, 0], "robot.base", "needs 4 numbers"),
    ("robot.model", "kuka_iiwa", "robot.model", "no shipped robot called 'kuka_iiwa'"),
    ("robot.end_effector", "palm", "robot.end_effector", "no frame named 'palm'"),
    ("robot", {}, "robot", "exactly one of 'model'"),
    ("table.size", [0.6, 0], "table.size", "positive numbers"),
    ("table.height", -0.74, "table.height", "positive"),
    ("table", DELETE, "table", "missing"),
    ("push_height", 0, "push_height", "positive"),
    ("format", "rearrangement-scene/2", "format", "another format version"),
    ("format", DELETE, "format", "missing"),
    ("name", 5, "name", "non-empty string"),
]


@pytest.mark.parametrize("field,value,where,words", BAD_VALUES, ids=[(f"{b[0]} deleted" if b[1] is DELETE else f"{b[0]}={b[1]!r}")[:50] for b in BAD_VALUES])
def test_bad_value_gives_one_line_naming_file_field_and_value(write_scene, scene_dict, field, value, where, words):
    _set(scene_dict, field, value)
    path = write_scene(scene_dict)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {where}: "), message
    assert words in message, message
    assert info.value.field == where


def test_missing_mesh_file(write_scene, scene_dict):
    scene_dict["objects"].append({"name": "bowl", "shape": "mesh", "mesh": "nowhere/bowl.stl", "pose": [0.4, 0.0, 0.0]})
    path = write_scene(scene_dict)
    with pytest.raises(SceneError, match=r"objects\[2\]\.mesh: mesh file not found"):
        load_scene(path)


def test_a_file_that_is_not_a_mesh(write_scene, scene_dict, tmp_path):
    (tmp_path / "notes.stl").write_text("these are not triangles\n")
    scene_dict["objects"].append({"name": "bowl", "shape": "mesh", "mesh": "notes.stl", "pose": [0.4, 0.0, 0.0]})
    with pytest.raises(SceneError, match=r"objects\[2\]\.mesh: (not a mesh file|the file holds no triangles)"):
        load_scene(write_scene(scene_dict))


def test_a_mesh_object_with_a_relative_path_loads(write_scene, scene_dict, tmp_path):
    import shutil

    shutil.copy(BOWL, tmp_path / "bowl.stl")
    scene_dict["objects"].append({"name": "bowl", "shape": "mesh", "mesh": "bowl.stl", "scale": 0.5, "pose": [0.4, 0.0, 0.0]})
    scene = load_scene(write_scene(scene_dict))
    bowl = scene.objects[2]
    geometry = bowl.geometry()
    assert geometry.height == pytest.approx(0.5 * 0.066, rel=0.05)
    assert bowl.mesh == (tmp_path / "bowl.stl").resolve()


def test_empty_file(write_scene):
    with pytest.raises(SceneError, match="the file is empty"):
        load_scene(write_scene(""))


def test_yaml_syntax_error_names_the_line(write_scene):
    text = "format: rearrangement-scene/1\nname: x\nobjects: [\n  {name: a, shape: box\n"
    path = write_scene(text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value).startswith(f"{path}: line ")
    assert "YAML syntax error" in str(info.value)
    assert "\n" not in str(info.value)


def test_a_duplicate_key_is_refused_with_the_key_and_its_line(write_scene):
    text = ("format: rearrangement-scene/1\nname: dup\nrobot: {model: wam7}\n"
            "table: {position: [0.5, 0.0], size: [0.6, 0.8], height: 0.74}\n"
            "objects:\n  - {name: target, shape: box, size: [0.08, 0.08, 0.18], pose: [0.62, 0.1, 0.0],\n"
            "     pose: [0.5, 0.1, 0.0]}\n"
            "goal: {object: target, position: [0.32, -0.22]}\n"
            "push_height: 0.08\npush_height: 0.09\n")
    path = write_scene(text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == f"{path}: line 7: duplicate key 'pose' (first on line 6)"
    fixed = text.replace("\n     pose: [0.5, 0.1, 0.0]}", "}")
    with pytest.raises(SceneError, match=r": line 9: duplicate key 'push_height' \(first on line 8\)$"):
        load_scene(write_scene(fixed))
    assert load_scene(write_scene(fixed.replace("push_height: 0.09\n", ""))).push_height == 0.08


def test_a_list_instead_of_a_mapping(write_scene):
    with pytest.raises(SceneError, match="needs a mapping"):
        load_scene(write_scene("- 1\n- 2\n"))


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(SceneError, match="no such file"):
        load_scene(tmp_path / "absent.yaml")
    with pytest.raises(SceneError, match="is a folder"):
        load_scene(tmp_path)


def test_obstacles_parse_and_are_checked(write_scene, scene_dict):
    scene_dict["obstacles"] = [{"name": "shelf", "shape": "box", "size": [0.2, 0.2, 0.3], "pose": [0.5, 0.3, 0.89, 0.0]}]
    scene = load_scene(write_scene(scene_dict))
    assert scene.obstacles[0].pose == (0.5, 0.3, 0.89, 0.0)
    scene_dict["obstacles"][0]["pose"] = [0.5, 0.3, 0.89]
    with pytest.raises(SceneError, match=r"obstacles\[0\]\.pose: needs 4 numbers"):
        load_scene(write_scene(scene_dict))
    scene_dict["obstacles"][0].update(pose=[0.5, 0.3, 0.89, 0.0], name="target")
    with pytest.raises(SceneError, match=r"obstacles\[0\]\.name: duplicate name 'target'"):
        load_scene(write_scene(scene_dict))


def test_robot_goal(write_scene, scene_dict):
    scene_dict["goal"] = {"robot": [0.1] * 7, "tolerance": 0.02}
    scene = load_scene(write_scene(scene_dict))
    assert scene.goal.configuration == (0.1,) * 7 and scene.goal.tolerance == 0.02


def test_start_poses_array(scene_dict):
    scene = scene_from_dict(copy.deepcopy(scene_dict), source="mem.yaml")
    poses = scene.start_poses()
    assert poses.shape == (2, 3)
    np.testing.assert_array_equal(poses[1], [0.7, -0.2, 0.0])
    moved = scene.with_object_poses(poses + [0.01, 0.0, 0.0])
    assert moved.objects[1].pose == pytest.approx((0.71, -0.2, 0.0))
    assert scene.objects[1].pose == (0.7, -0.2, 0.0)


def test_located_errors_cross_a_process_boundary_whole():
    # A worker's SceneError once left a multiprocessing pool's result thread dead (it could not be unpickled) and the
    # benchmark waiting forever; it must arrive as itself, with its file, field and reason.
    import multiprocessing
    import pickle

    from planner.errors import InvalidStateError, RobotModelError

    for error in (SceneError("a.yaml", "objects[0].size", "needs 3 numbers"), RobotModelError("r.urdf", "no such frame"),
                  InvalidStateError(None, "robot.start", "the hand is off the push plane")):
        back = pickle.loads(pickle.dumps(error))
        assert type(back) is type(error) and str(back) == str(error)
        assert (back.source, back.field, back.reason) == (error.source, error.field, error.reason)
    with multiprocessing.get_context("fork").Pool(1) as pool, pytest.raises(SceneError, match="no-such-scene.yaml"):
        pool.apply_async(load_scene, ("/no-such-scene.yaml",)).get(timeout=60)


def test_objects_built_in_code_get_the_palette_of_scene_files_and_keep_a_colour_given(scene_dict, tmp_path):
    """Issue #30: objects built in code all had PALETTE[0], while a scene file's get the palette by their index."""
    from dataclasses import replace

    from planner import MovableObject, Scene

    d = copy.deepcopy(scene_dict)
    for o in d["objects"]:
        o.pop("color", None)
    from_file = scene_from_dict(d, source="mem.yaml")
    extra = [MovableObject(f"box{i}", "box", (0.02, 0.02, 0.1), pose=(0.5 + 0.03 * (i % 4), 0.03 * (i // 4), 0.0))
             for i in range(11)]
    extra[3] = replace(extra[3], color="#123456")          # a colour the user gave
    built = Scene(name="in_code", robot=from_file.robot, table=from_file.table,
                  objects=tuple(_without_colour(o) for o in from_file.objects) + tuple(extra), goal=from_file.goal)
    n = len(from_file.objects)
    assert [o.color for o in built.objects[:n]] == [o.color for o in from_file.objects] == list(PALETTE[:n])
    expected = [PALETTE[(n + i) % len(PALETTE)] for i in range(len(extra))]
    expected[3] = "#123456"
    assert [o.color for o in built.objects[n:]] == expected
    assert len({o.color for o in built.objects[:len(PALETTE)]}) > 1
    saved = load_scene(save_scene(built, tmp_path / "built.yaml"))
    assert [o.color for o in saved.objects] == [o.color for o in built.objects]   # what a file keeps
    moved = built.with_object_poses(built.start_poses())
    assert [o.color for o in moved.objects] == [o.color for o in built.objects]


def _without_colour(o):
    """The object as code builds it: every field but its colour."""
    from planner import MovableObject

    return MovableObject(o.name, o.shape, o.size, o.pose, mass=o.mass, friction=o.friction,
                         contact_friction=o.contact_friction, pressure=o.pressure, mesh=o.mesh, scale=o.scale)
