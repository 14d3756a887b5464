"""``rearrange robot check``: an arm's start, its reach over its workspace and the engine's kinematics."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from planner.planning.robot_check import check_robot
from planner.scene.description import load_robot_description, load_robot_file

from conftest import ARMS_INSTALLED, ARMS_MISSING, ROOT

WAM = ROOT / "static" / "robots" / "wam7"


def _wam_file(tmp_path: Path, **changes) -> Path:
    """A robot file of the shipped WAM in tmp_path, with ``changes`` to its keys."""
    raw = yaml.safe_load((WAM / "robot.yaml").read_text())
    raw["urdf"] = str(WAM / "wam7.urdf")
    raw.update(changes)
    path = tmp_path / "my_wam" / "robot.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(raw))
    return path


def test_the_shipped_wam_passes_every_check(run_cli):
    result = run_cli("robot", "check", "wam7", "--samples", "50")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "start      valid" in result.stdout and "reach      165 of 165" in result.stdout
    assert "engine     agrees with Pinocchio on 50 random configurations" in result.stdout


@pytest.mark.skipif(not ARMS_INSTALLED, reason=ARMS_MISSING)
def test_the_shipped_panda_passes_every_check():
    report = check_robot(load_robot_description("panda"), samples=50)
    assert report.ok, report.lines()
    assert report.reach_points > 100 and report.engine_error < 1e-12


def test_a_ready_pose_off_the_push_plane_is_reported(tmp_path, run_cli):
    ready = list(load_robot_description("wam7").ready)
    ready[1] -= 0.3
    result = run_cli("robot", "check", _wam_file(tmp_path, ready=ready), "--samples", "10")
    assert result.returncode == 1
    assert "start      INVALID: the hand is off the push plane" in result.stdout, result.stdout


def test_a_workspace_beyond_the_reach_lists_the_points_not_reached(tmp_path):
    workspace = dict(yaml.safe_load((WAM / "robot.yaml").read_text())["workspace"])
    workspace.update(table_position=[0.9, 0.0], table_size=[1.2, 0.8])
    report = check_robot(load_robot_file(_wam_file(tmp_path, workspace=workspace)), samples=10)
    assert not report.ok and report.unreached
    assert max(x for x, _ in report.unreached) > 1.0 > min(x for x, _ in report.unreached)   # the far part only
    assert any("not reached: [" in line for line in report.lines())


def test_a_missing_robot_file_is_one_line_and_exit_2(tmp_path, run_cli):
    result = run_cli("robot", "check", tmp_path / "nope" / "robot.yaml")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot file not found" in lines[0], result.stderr
