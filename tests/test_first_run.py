"""The first run on a machine: building the compiled engine and compiling the reference kernels is said in one line
and spent before the search's clock starts, never inside its budget.

Each test runs the command line on a copy of the package with empty caches, so it builds what a fresh clone builds.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from planner.engine.native import BUILD_NOTICE
from planner.physics.compiled import COMPILE_NOTICE

from conftest import ROOT

BUDGET = 2.0


def _fresh_copy(tmp_path: Path) -> dict[str, str]:
    """A copy of the package, its shipped data and a scene, with no compiled caches; the environment to run it."""
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.nbi", "*.nbc")
    for name in ("planner", "static", "scenes"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=ignore)
    shutil.copy(ROOT / "tests" / "data" / "first_push.yaml", tmp_path / "first_push.yaml")
    env = dict(os.environ, PYTHONPATH=str(tmp_path), XDG_CACHE_HOME=str(tmp_path / "cache"),
               NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    return env


def _plan(tmp_path: Path, env: dict[str, str], *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "planner.cli", "plan", "first_push.yaml", "--budget", str(BUDGET),
                           "--workers", "1", "--out", "p.json", *extra], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=600)


def _search_seconds(stdout: str) -> float:
    found = re.search(r"(?:solved in|after) ([0-9.]+) s", stdout)
    assert found, stdout
    return float(found.group(1))


def test_the_engine_build_is_said_once_and_outside_the_budget(tmp_path):
    env = _fresh_copy(tmp_path)
    first = _plan(tmp_path, env)
    assert first.returncode in (0, 1), first.stderr
    notice = BUILD_NOTICE.split(" (")[0]
    assert first.stderr.count(notice) == 1, first.stderr
    assert (tmp_path / "planner" / "engine" / "__pycache__").is_dir()    # built into the copy, not the checkout
    assert _search_seconds(first.stdout) <= BUDGET + 0.5
    again = _plan(tmp_path, env)
    assert notice not in again.stderr                                     # cached: said only when it is built


def test_the_reference_kernels_compile_is_said_and_outside_the_budget(tmp_path):
    env = _fresh_copy(tmp_path)
    first = _plan(tmp_path, env, "--set", "physics.engine=reference")
    assert first.returncode in (0, 1), first.stderr
    assert first.stderr.count(COMPILE_NOTICE) == 1, first.stderr
    assert _search_seconds(first.stdout) <= BUDGET + 0.5
    again = _plan(tmp_path, env, "--set", "physics.engine=reference")
    assert COMPILE_NOTICE not in again.stderr
