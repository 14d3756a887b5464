"""The README's code runs as written, and so does every docs page's Python and every numbered example (with small
budgets)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ARMS_INSTALLED, ARMS_MISSING, ROOT

PY_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
BLOCKS = PY_BLOCK.findall((ROOT / "README.md").read_text(encoding="utf-8"))
NOT_RUN = "# not run"   # a docs block whose first line is this comment is shown, not run


def _docs_blocks() -> list[tuple[str, str]]:
    """``(page:number, code)`` of every Python block in docs/**/*.md, less those the README's tests run already
    and those marked ``# not run``."""
    blocks = []
    for page in sorted((ROOT / "docs").rglob("*.md")):
        for number, code in enumerate(PY_BLOCK.findall(page.read_text(encoding="utf-8")), 1):
            if code not in BLOCKS and not code.lstrip().startswith(NOT_RUN):
                blocks.append((f"{page.relative_to(ROOT / 'docs').as_posix()}:{number}", code))
    return blocks


DOCS_BLOCKS = _docs_blocks()


def _run(args: list[str], cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def _workspace(tmp_path: Path) -> Path:
    """A folder like a checkout's root (scenes/ and static/ as links): README code writes its files here."""
    for name in ("scenes", "static"):
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 1   # the quickstart; the docs pages' blocks run in their own tests


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_a_readme_python_block_runs_as_written(index, tmp_path):
    script = tmp_path / f"block{index}.py"
    script.write_text(BLOCKS[index], encoding="utf-8")
    result = _run([str(script)], _workspace(tmp_path))
    assert result.returncode == 0, f"README block {index}:\n{BLOCKS[index]}\n{result.stderr[-3000:]}"


@pytest.mark.parametrize("name,code", DOCS_BLOCKS, ids=[name for name, _ in DOCS_BLOCKS])
def test_a_docs_python_block_runs_as_written(name, code, tmp_path):
    script = tmp_path / "block.py"
    script.write_text(code, encoding="utf-8")
    result = _run([str(script)], _workspace(tmp_path))
    page, number = name.rsplit(":", 1)
    assert result.returncode == 0, f"docs/{page}, Python block {number}:\n{code}\n{result.stderr[-3000:]}"


EXAMPLES = {
    "01_plan_shortcut_replay.py": ["--scene", str(ROOT / "tests" / "data" / "first_push.yaml"), "--budget", "60",
                                   "--shortcut-budget", "1"],
    "02_build_a_scene.py": [],
    "03_bring_your_own_urdf.py": ["--budget", "30"],
    "04_small_benchmark.py": ["--scenes", "2", "--objects", "2", "--runs", "1", "--budget", "2", "--shortcut", "0.5",
                              "--workers", "2"],
    "05_workbench_from_python.py": ["--timeout", "120"],
    "06_an_arm_from_a_package.py": ["--budget", "60"],
}


def test_every_example_is_run_here():
    assert sorted(EXAMPLES) == sorted(p.name for p in (ROOT / "examples").glob("*.py"))


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_an_example_runs(name, tmp_path):
    path = ROOT / "examples" / name
    if name.startswith("06_") and not ARMS_INSTALLED:
        pytest.skip(ARMS_MISSING)
    doc = path.read_text(encoding="utf-8").split('"""')[1]
    assert "Shows:" in doc and "Run it:" in doc, "each example says what it shows and how to run it"
    result = _run([str(path), *EXAMPLES[name]], tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Traceback" not in result.stderr
