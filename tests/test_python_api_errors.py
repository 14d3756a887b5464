"""Errors in Python's vocabulary (issue #30): the package's errors are ValueErrors, a missing file is a
FileNotFoundError too, a wrong type is a TypeError naming the parameter, a scene file's path serves where a
Scene is expected; and a plan of states without actions is refused by replay in one line."""

from __future__ import annotations

import errno
import pickle
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

import planner
from planner import PlanAction, PlannerInfo, PlanState, RearrangementError, SceneError, StopReason
from planner.cli import main
from planner.errors import InvalidStateError, MissingSceneFile, PhysicsUnavailable, RobotModelError
from planner.planning.plan_file import MissingPlanFile, PlanFileError
from planner.scene import MeshLoadError, load_mesh

DATA = Path(__file__).resolve().parent / "data"
FIRST_PUSH = DATA / "first_push.yaml"


@pytest.fixture(scope="module")
def scene() -> planner.Scene:
    return planner.load_scene(FIRST_PUSH)


def test_every_error_of_the_package_is_a_value_error_and_existing_clauses_still_catch_it(tmp_path):
    for cls in (RearrangementError, SceneError, RobotModelError, InvalidStateError, PlanFileError, PhysicsUnavailable):
        assert issubclass(cls, ValueError) and issubclass(cls, RearrangementError), cls
    data = yaml.safe_load(FIRST_PUSH.read_text())
    data["objects"][0]["mass"] = -1
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError) as caught:
        planner.load_scene(bad)
    assert isinstance(caught.value, SceneError) and "\n" not in str(caught.value)
    with pytest.raises(ValueError, match="unknown setting"):
        planner.planning.settings.settings_with(planner.PlannerSettings(), "nope=1")
    (tmp_path / "p.json").write_text("[]")
    with pytest.raises(ValueError):
        planner.load_plan(tmp_path / "p.json")
    with pytest.raises(ValueError, match="unknown algorithm"):
        planner.planner_info("no_such_planner")


def _file_errors(tmp_path: Path) -> dict[str, tuple[object, type, str]]:
    """Each way a file can be missing: (the call, the package's class, the file named)."""
    data = yaml.safe_load(FIRST_PUSH.read_text())
    mesh = dict(data, objects=[dict(data["objects"][0], shape="mesh", mesh="absent.stl")] + data["objects"][1:])
    mesh["objects"][0].pop("size", None)
    (tmp_path / "mesh.yaml").write_text(yaml.safe_dump(mesh))
    urdf = dict(data, robot={"urdf": "absent.urdf"})
    (tmp_path / "urdf.yaml").write_text(yaml.safe_dump(urdf))
    return {
        "scene": (lambda: planner.load_scene(tmp_path / "nope.yaml"), MissingSceneFile, str(tmp_path / "nope.yaml")),
        "plan": (lambda: planner.load_plan(tmp_path / "nope.json"), MissingPlanFile, str(tmp_path / "nope.json")),
        "mesh in a scene": (lambda: planner.load_scene(tmp_path / "mesh.yaml"), MissingSceneFile,
                            str(tmp_path / "absent.stl")),
        "urdf in a scene": (lambda: planner.load_scene(tmp_path / "urdf.yaml"), MissingSceneFile,
                            str(tmp_path / "absent.urdf")),
        "mesh": (lambda: load_mesh(tmp_path / "nope.stl"), MeshLoadError, str(tmp_path / "nope.stl")),
    }


@pytest.mark.parametrize("what", ["scene", "plan", "mesh in a scene", "urdf in a scene", "mesh"])
def test_a_missing_file_is_a_file_not_found_error_whose_message_stays_one_line(what, tmp_path):
    call, cls, filename = _file_errors(tmp_path)[what]
    with pytest.raises(FileNotFoundError) as caught:
        call()
    error = caught.value
    assert isinstance(error, cls) and isinstance(error, ValueError)
    assert error.errno == errno.ENOENT and error.filename == filename
    text = str(error)
    assert "\n" not in text and "Errno" not in text, text
    assert Path(filename).name in text or what == "mesh", text   # load_mesh's own says "mesh file not found"
    back = pickle.loads(pickle.dumps(error))   # crosses a process boundary as itself
    assert type(back) is type(error) and str(back) == text and back.filename == filename
    if isinstance(error, SceneError):
        assert (back.source, back.field, back.reason) == (error.source, error.field, error.reason)


def test_the_command_line_still_says_a_missing_file_in_one_line_and_exits_2(tmp_path, capsys):
    for args, words in ((["check", str(tmp_path / "nope.yaml")], "nope.yaml: no such file"),
                        (["replay", str(tmp_path / "nope.json")], "nope.json: no such file")):
        assert main(args) == 2
        err = capsys.readouterr().err
        assert err.strip().splitlines() == [f"error: {tmp_path / words.split(':')[0]}: no such file"], err


def test_a_scene_file_path_serves_where_a_scene_is_expected(scene):
    for path in (str(FIRST_PUSH), FIRST_PUSH):
        planner.check_start(path)
        result = planner.plan(path, max_iterations=30, seed=0)
        assert result.scene == scene and result.algorithm == planner.DEFAULT_PLANNER
    assert len(planner.replay(str(FIRST_PUSH), result)) == len(result.states)
    assert planner.PlanningProblem(str(FIRST_PUSH)).scene == scene
    assert planner.static_scene(FIRST_PUSH) == planner.static_scene(scene)
    assert planner.build_robot(FIRST_PUSH).model.nq == planner.build_robot(scene).model.nq
    with pytest.raises(FileNotFoundError, match="no such file"):
        planner.plan("scenes/no_such_scene.yaml")


@pytest.mark.parametrize("call,message", [
    (lambda s: planner.plan({"name": "x"}), "plan(scene=...): needs a planner.Scene or a scene file path, got dict"),
    (lambda s: planner.plan(None), "plan(scene=...): needs a planner.Scene or a scene file path, got NoneType"),
    (lambda s: planner.check_start(3), "check_start(scene=...): needs a planner.Scene or a scene file path, got int"),
    (lambda s: planner.shortcut([], None), "shortcut(scene=...): needs a planner.Scene or a scene file path, got list"),
    (lambda s: planner.replay(s, "plan.json"), ("replay(plan_result=...): needs a planner.PlanResult (a plan file: "
                                                "load it with planner.load_plan), got str")),
    (lambda s: planner.plan(s, time_budget="30"), "time_budget: needs a number of seconds, got str '30'"),
    (lambda s: planner.plan(s, time_budget=None), "time_budget: needs a number of seconds, got NoneType None"),
    (lambda s: planner.plan(s, seed="0"), "seed: needs a whole number or None, got str '0'"),
    (lambda s: planner.plan(s, seed=1.5), "seed: needs a whole number or None, got float 1.5"),
    (lambda s: planner.plan(s, workers="2"), "workers: needs a whole number, got str '2'"),
    (lambda s: planner.plan(s, max_iterations="300"), "max_iterations: needs a whole number or None, got str '300'"),
    (lambda s: planner.PlanningProblem({"name": "x"}),
     "PlanningProblem(scene=...): needs a planner.Scene or a scene file path, got dict"),
    (lambda s: planner.build_robot(1.0), "build_robot(scene=...): needs a planner.Scene or a scene file path, got float"),
    (lambda s: planner.static_scene(None), "static_scene(scene=...): needs a planner.Scene or a scene file path, got NoneType"),
    (lambda s: planner.save_scene(str(FIRST_PUSH), "copy.yaml"),
     "save_scene(scene=...): needs a planner.Scene (a scene file: load it with planner.load_scene), got str"),
    (lambda s: planner.scene_to_dict({}), "scene_to_dict(scene=...): needs a planner.Scene, got dict"),
])
def test_a_wrong_type_is_a_type_error_naming_the_parameter_and_the_type_it_needs(scene, call, message):
    with pytest.raises(TypeError) as caught:
        call(scene)
    assert str(caught.value) == message
    assert not isinstance(caught.value, RearrangementError)


def test_right_types_out_of_range_are_still_the_packages_one_line_errors(scene):
    with pytest.raises(RearrangementError, match="must be positive, got -1"):
        planner.plan(scene, time_budget=-1)
    with pytest.raises(RearrangementError, match=r"workers: needs a whole number >= 1, got 0"):
        planner.plan(scene, workers=0)


def _no_actions(problem, search):
    """The docs' example planner as it was: one push's states, and no actions."""
    start = problem.start
    action = planner.Action((0.05, 0.0), 0.0, 1.0, (0.0,) * len(start.q))
    prop = problem.propagator.propagate(start.q, start.poses, action)
    states = [PlanState(0.0, start.q, start.poses)]
    for s in prop.steps:
        states.append(PlanState(states[-1].t + problem.propagator.dt, s.q, s.poses, s.contacts))
    return search.finish(reason=StopReason.NO_SOLUTION, states=states)


@pytest.fixture
def actionless():
    info = planner.register(PlannerInfo("no_actions", "No actions", "states and no actions"), _no_actions)
    try:
        yield info
    finally:
        planner.unregister(info.name)


def test_replay_refuses_a_plan_with_states_but_no_actions_in_one_line(actionless, scene, tmp_path, capsys):
    result = planner.plan(scene, "no_actions")
    assert len(result.states) > 1 and not result.actions
    words = f"this no_actions plan has {len(result.states)} states but no actions, so it cannot be replayed"
    for call in (lambda: planner.replay(scene, result), lambda: planner.check_replay(result),
                 lambda: planner.shortcut(scene, replace(result, success=True))):
        with pytest.raises(RearrangementError, match=words) as caught:
            call()
        assert "\n" not in str(caught.value)
    path = planner.save_plan(result, tmp_path / "plan.json")
    assert main(["replay", str(path)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err, err
    one = replace(result, states=result.states[:1])   # a single state (a start already at the goal) replays to itself
    assert len(planner.replay(scene, one)) == 1
    honest = replace(result, actions=[PlanAction(planner.Action((0.05, 0.0), 0.0, 1.0, (0.0,) * len(result.states[0].q)),
                                                 0, len(result.states) - 1)])
    assert len(planner.replay(scene, honest)) == len(result.states)
