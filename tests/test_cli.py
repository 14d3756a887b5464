"""The `rearrange` command: `check` accepts the shipped scenes and rejects bad input with one line, exit 2."""

from __future__ import annotations

import pytest
import yaml

from conftest import ROOT, SCENES, base_scene_dict

SHIPPED = ["low_clutter", "table_edge", "high_clutter", "seven_objects"]


@pytest.mark.parametrize("name", SHIPPED)
def test_check_accepts_each_shipped_scene(run_cli, name):
    result = run_cli("check", SCENES / f"{name}.yaml")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "robot      wam7: 7 joints" in out
    assert "start      valid" in out
    assert f"({name})" in out
    assert result.stderr == ""


def _assert_one_line_error(result, *words):
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert lines[0].startswith("error: ")
    for w in words:
        assert w in lines[0], lines[0]


def test_check_rejects_a_bad_value(run_cli, tmp_path):
    d = base_scene_dict()
    d["objects"][1]["size"] = [0.1, -0.2, 0.1]
    path = tmp_path / "x.yaml"
    path.write_text(yaml.safe_dump(d))
    result = run_cli("check", path)
    _assert_one_line_error(result, str(path), "objects[1].size", "[0.1, -0.2, 0.1]")


@pytest.mark.parametrize(
    "text,words",
    [
        ("", ["the file is empty"]),
        ("format: rearrangement-scene/1\nobjects: [\n", ["line ", "YAML syntax error"]),
        ("format: rearrangement-scene/0\n", ["format", "another format version"]),
    ],
    ids=["empty", "syntax", "version"],
)
def test_check_rejects_broken_files(run_cli, tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    _assert_one_line_error(run_cli("check", path), str(path), *words)


def test_check_rejects_a_missing_path(run_cli, tmp_path):
    _assert_one_line_error(run_cli("check", tmp_path / "nope.yaml"), "nope.yaml", "no such file")


def test_check_rejects_a_urdf_that_does_not_parse_without_noise(run_cli, tmp_path):
    (tmp_path / "arm.urdf").write_text("<robot name='x'><link name='a'>")
    d = base_scene_dict()
    d["robot"] = {"urdf": "arm.urdf"}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(d))
    _assert_one_line_error(run_cli("check", path), "robot.urdf", "not a URDF Pinocchio can load")


def test_check_rejects_an_unknown_end_effector(run_cli, tmp_path):
    d = base_scene_dict()
    d["robot"]["end_effector"] = "palm"
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(d))
    _assert_one_line_error(run_cli("check", path), "robot.end_effector", "no frame named 'palm'")


def test_check_reports_an_invalid_start_and_the_pair(run_cli, tmp_path):
    d = base_scene_dict()
    d["objects"][1]["pose"] = [0.63, 0.12, 0.0]  # the can inside the target box
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(d))
    result = run_cli("check", path)
    _assert_one_line_error(result, "robot.start", "start state is invalid", "object 'target' penetrates object 'can'")
    assert "start      INVALID" in result.stdout


def test_check_refuses_every_start_that_plan_refuses(run_cli, tmp_path):
    # With the push plane 1 cm higher the start's hand is off the plane: plan refuses it, so must check.
    d = base_scene_dict()
    d["push_height"] = 0.09
    path = tmp_path / "high_plane.yaml"
    path.write_text(yaml.safe_dump(d))
    checked, planned = run_cli("check", path), run_cli("plan", path, "--budget", "5", "--out", tmp_path / "p.json")
    assert checked.returncode == planned.returncode == 2
    assert checked.stderr == planned.stderr
    _assert_one_line_error(checked, "robot.start", "the hand is not on the push plane")
    assert "start      INVALID" in checked.stdout and not (tmp_path / "p.json").exists()


def test_check_without_arguments_is_a_usage_error(run_cli):
    result = run_cli("check")
    assert result.returncode == 2
    assert "usage:" in result.stderr


def test_workbench_refuses_a_bad_scene_or_port_with_one_line(run_cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: rearrangement-scene/1\nrobot: {model: wam7}\n")
    out = run_cli("workbench", bad, "--port", "8765")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert out.stderr.strip().count("\n") == 0 and "bad.yaml" in out.stderr and "table" in out.stderr
    out = run_cli("workbench", "--port", "99999")
    assert out.returncode == 2 and "--port" in out.stderr and "Traceback" not in out.stderr
    out = run_cli("workbench", tmp_path / "missing.yaml")
    assert out.returncode == 2 and "no such file" in out.stderr


def test_workbench_warns_when_exposed_and_serves(tmp_path):
    import socket
    import subprocess
    import urllib.request

    from conftest import rearrange_command

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(rearrange_command() + ["workbench", "--host", "0.0.0.0", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        for line in proc.stdout:  # type: ignore[union-attr]
            if "workbench ready" in line:
                break
        assert f":{port}" in line, line
        assert urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10).status == 200
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=20)
    assert "warning" in err and "anyone who can reach" in err


def test_experiment_commands_refuse_bad_input_with_one_line(run_cli, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    cases = [
        (["bench", "--scenes", empty, "--out", tmp_path / "r"], "no scene files"),
        (["bench", "--scenes", ROOT / "scenes", "--algorithms", "pc_rrt,magic", "--out", tmp_path / "r"], "unknown planner"),
        (["bench", "--scenes", ROOT / "scenes", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:1", "--out",
          tmp_path / "r"], "cannot reach a Dask scheduler"),
        (["scenes", "generate", "--count", "0", "--out", tmp_path / "g"], "--count"),
        (["report", tmp_path / "nothing", "--out", tmp_path / "rep"], "nothing"),
    ]
    for args, words in cases:
        out = run_cli(*args)
        assert out.returncode == 2, (args, out.stderr)
        assert words in out.stderr and "Traceback" not in out.stderr, out.stderr
        assert out.stderr.strip().count("\n") == 0, out.stderr
    assert not (tmp_path / "r").exists() and not (tmp_path / "g").exists()


def test_time_budget_is_one_name_in_python_and_on_the_command_line_and_budget_stays_an_alias():
    from planner.cli import build_parser

    parser = build_parser()
    for command, default in (("plan", 60.0), ("shortcut", 15.0), ("bench", 300.0)):
        given = {"plan": ["scenes/low_clutter.yaml"], "shortcut": ["plan.json"],
                 "bench": ["--scenes", "scenes", "--out", "out"]}[command]
        assert parser.parse_args([command, *given]).budget == default
        assert parser.parse_args([command, *given, "--time-budget", "7"]).budget == 7.0
        assert parser.parse_args([command, *given, "--budget", "7"]).budget == 7.0
    import inspect

    import planner

    assert "time_budget" in inspect.signature(planner.plan).parameters
    assert "time_budget" in inspect.signature(planner.shortcut).parameters
