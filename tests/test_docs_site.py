"""The docs site (mkdocs.yml, docs/) builds with no warning, its generated parts cover the code, and the commands
of the getting-started page run as written.

Python blocks of the docs pages run in tests/test_docs.py, with the README's. The shell commands' convention
(docs/development/docs-site.md): in a ```console or ```bash block of docs/getting-started.md, a line starting with
``$ `` is a command (a line ending in ``\\`` goes on on the next); the other lines are its output, shown, not
checked; a block with no ``$ `` line is shown, not run (an install, a server). The commands run in order, each in
``bash -c`` with ``set -eo pipefail``, in one scratch folder laid out like the repository's root (scenes/, static/,
examples/, tests/data as links), with the virtual environment's bin/ first on PATH; each must exit 0 within
COMMAND_TIMEOUT, so the page uses short budgets. A command meant to fail ends in a comment that says how:
``$ rearrange execute plan.json --trials 1   # exits 1``.
"""

from __future__ import annotations

import dataclasses
import html
import importlib
import importlib.util
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT

pytestmark = pytest.mark.docs

BUILD_TIMEOUT = 600          # s; the build takes about 10 s on the 2-core VM
COMMAND_TIMEOUT = 300        # s for one getting-started command
GETTING_STARTED = ROOT / "docs" / "getting-started.md"
SHELL_BLOCK = re.compile(r"^```(?:console|bash)[ \t]*\n(.*?)^```", re.S | re.M)
EXITS = re.compile(r"#\s*exits\s+(\d+)\s*$")
SETTINGS = ["planner.planning.settings.PlannerSettings", "planner.planning.settings.ActionBounds",
            "planner.planning.settings.DarrtSettings", "planner.physics.settings.PhysicsSettings",
            "planner.physics.settings.TippingCheck", "planner.collision.types.CollisionSettings",
            "planner.execution.settings.ExecutionSettings", "planner.execution.settings.ClosedLoopSettings",
            "planner.execution.settings.Perturbation"]
UNDOCUMENTED_SETTINGS: dict[str, set[str]] = {}   # settings a table may show as "(undocumented)": none


def build_site(out: Path, config: Path = ROOT / "mkdocs.yml") -> subprocess.CompletedProcess:
    """``mkdocs build --strict`` of ``config`` into ``out``, with the venv's mkdocs."""
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1", OMP_NUM_THREADS="1")   # NO_...: Material's end-of-life banner
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=BUILD_TIMEOUT, env=env)


def build_problems(result: subprocess.CompletedProcess) -> list[str]:
    """The lines of a build's output that say something is wrong (any warning fails ``--strict``)."""
    return [line for line in (result.stdout + result.stderr).splitlines()
            if re.match(r"\s*(WARNING|ERROR|CRITICAL)\b", line) or "Traceback" in line or "Aborted" in line]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    result = build_site(out)
    problems = build_problems(result)
    assert result.returncode == 0 and not problems, "\n".join(problems) or result.stderr[-3000:]
    return out


def test_the_site_builds_strict_with_no_warning(site):
    assert (site / "index.html").is_file()
    for page in ("getting-started", "api/planner", "api/planning", "reference/settings", "changelog",
                 "development/docs-site"):
        assert (site / page / "index.html").is_file(), page


def _hooks_module(name: str):
    spec = importlib.util.spec_from_file_location(f"docs_hooks_{name}", ROOT / "docs" / "hooks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_module_and_documented_object_has_an_api_entry(site):
    """Every module of ``planner`` is on an API page, with every public documented object in it: a module or an
    object added to a package's ``__init__`` and not to its page fails here."""
    import griffe

    rendered = _hooks_module("rst_docstrings")._rendered
    anchors = set()
    for page in (site / "api").rglob("index.html"):
        anchors |= set(re.findall(r'id="(planner[\w.]*)"', page.read_text(encoding="utf-8")))

    def walk(obj):
        yield obj
        for member in obj.members.values():
            if not member.is_alias:
                yield from walk(member)

    expected = {obj.path for obj in walk(griffe.load("planner", search_paths=[str(ROOT)]))
                if rendered(obj) and obj.name != "__main__"}
    missing = sorted(expected - anchors)
    assert not missing, f"{len(missing)} objects on no API page (docs/api/*.md), e.g. {missing[:10]}"


def test_the_settings_reference_has_every_field_with_its_default(site):
    page = html.unescape((site / "reference" / "settings" / "index.html").read_text(encoding="utf-8"))
    text = re.sub(r"<[^>]+>", "", page)
    for path in SETTINGS:
        module, _, name = path.rpartition(".")
        cls = getattr(importlib.import_module(module), name)
        for field in dataclasses.fields(cls):
            row = re.search(rf"<tr>\s*<td><code>{field.name}</code></td>(.*?)</tr>", page, re.S)
            assert row, f"{path}.{field.name}: no row in reference/settings"
            cells = [re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<td>(.*?)</td>", row.group(1), re.S)]
            if isinstance(field.default, (int, float)) and not isinstance(field.default, bool):
                assert cells[1].split()[0] == f"{field.default:.6g}", (path, field.name, cells)
            undocumented = cells[3] == "(undocumented)"
            assert undocumented == (field.name in UNDOCUMENTED_SETTINGS.get(path, ())), (path, field.name, cells)
    assert "<!-- settings-table" not in page and ":class:" not in text and ":data:" not in text
    units = {"goal_margin": "m", "max_speed": "m/s", "kp": "N m / rad", "threshold": "m", "max_push_angle": "rad",
             "nullspace": "rad/s per joint", "replan_budget": "s"}
    for field, unit in units.items():
        row = re.search(rf"<tr>\s*<td><code>{field}</code></td>(.*?)</tr>", page, re.S).group(1)
        assert re.findall(r"<td>(.*?)</td>", row, re.S)[2].strip() == unit, field


def test_the_api_pages_have_no_restructuredtext_left(site):
    """Sphinx's roles, math and doctests in the docstrings are rendered (docs/hooks/rst_docstrings.py)."""
    for page in (site / "api").rglob("index.html"):
        body = re.sub(r"<code[^>]*>.*?</code>|<pre.*?</pre>", "", page.read_text(encoding="utf-8"), flags=re.S)
        for leftover in (":class:", ":func:", ":meth:", ":mod:", ":attr:", ":data:", ".. math::", "&gt;&gt;&gt; "):
            assert leftover not in body, f"{page.relative_to(site)}: {leftover}"
    assert 'class="arithmatex"' in (site / "api" / "planning" / "index.html").read_text(encoding="utf-8")


def commands(markdown: str) -> list[str]:
    """The commands of a page's ```console and ```bash blocks, as the module docstring says."""
    found = []
    for block in SHELL_BLOCK.findall(markdown):
        command = None
        for line in block.splitlines():
            if command is not None:      # a continuation line
                command += "\n" + line
            elif line.startswith("$ "):
                command = line[2:]
            else:
                continue
            if not command.endswith("\\"):
                found.append(command)
                command = None
        if command is not None:
            found.append(command.rstrip("\\"))
    return found


def test_commands_are_read_by_the_convention():
    page = ("```console\n$ rearrange check scenes/a.yaml\nscene a: 2 objects\n$ rearrange plan a \\\n  --seed 0\n```\n"
            "```bash\npip install -e .\n```\n```bash\n$ false  # exits 1\n```\n```python\n$ not a command\n```\n")
    assert commands(page) == ["rearrange check scenes/a.yaml", "rearrange plan a \\\n  --seed 0", "false  # exits 1"]
    assert EXITS.search(commands(page)[2]).group(1) == "1"


def test_the_getting_started_page_has_commands():
    assert len(commands(GETTING_STARTED.read_text(encoding="utf-8"))) >= 3


def test_the_getting_started_commands_run(tmp_path):
    for name in ("scenes", "static", "examples"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "tests").mkdir()
    (tmp_path / "tests" / "data").symlink_to(ROOT / "tests" / "data")
    bin_dir = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}", OMP_NUM_THREADS="1",
               VIRTUAL_ENV=str(bin_dir.parent))
    ran = []
    for command in commands(GETTING_STARTED.read_text(encoding="utf-8")):
        start = time.monotonic()
        result = subprocess.run(["bash", "-c", f"set -eo pipefail\n{command}"], cwd=tmp_path, env=env,
                                capture_output=True, text=True, timeout=COMMAND_TIMEOUT)
        ran.append(f"{time.monotonic() - start:6.1f} s  $ {command}")
        expected = int(match.group(1)) if (match := EXITS.search(command)) else 0
        assert result.returncode == expected, (
            f"docs/getting-started.md: `$ {command}` exited {result.returncode}, not {expected}:\n"
            f"{result.stdout[-2000:]}\n{result.stderr[-3000:]}\nran:\n" + "\n".join(ran))
    print("\n".join(ran))
