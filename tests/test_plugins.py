"""Plug-in planners (issue #30): a package installed with an entry point of ``rearrange.planners``, a module named by
``rearrange --plugin`` or ``REARRANGE_PLUGINS``, and a plug-in that fails to import, each through the real command
line in a subprocess.

The plug-in package is built by pip from a ``pyproject.toml`` whose ``[project.entry-points."rearrange.planners"]``
names the module; its build backend is a few lines in the package itself (``backend-path``), so that the install
needs neither the network nor a build backend in the venv. pip installs it with ``--target``: a real dist-info,
found by ``importlib.metadata`` on PYTHONPATH.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import rearrange_command

import planner

tomllib = pytest.importorskip("tomllib", reason="the plug-in package's build backend reads pyproject.toml with tomllib")

TESTS = Path(__file__).resolve().parent
FIRST_PUSH = TESTS / "data" / "first_push.yaml"
PLUGIN_SOURCE = (TESTS / "plugin_planner.py").read_text(encoding="utf-8")

BACKEND = '''
"""A PEP 517 backend that writes one pure-Python wheel: the modules beside it, and the [project] table's entry points."""
import base64, hashlib, pathlib, tomllib, zipfile


def _wheel(directory):
    project = tomllib.loads(pathlib.Path("pyproject.toml").read_text())["project"]
    dist = f"{project['name'].replace('-', '_')}-{project['version']}"
    files = {p.name: p.read_bytes() for p in pathlib.Path(".").glob("*.py") if p.name != "backend.py"}
    points = "".join(f"[{group}]\\n" + "".join(f"{k} = {v}\\n" for k, v in eps.items())
                     for group, eps in project.get("entry-points", {}).items())
    meta = f"{dist}.dist-info/"
    files[meta + "METADATA"] = f"Metadata-Version: 2.1\\nName: {project['name']}\\nVersion: {project['version']}\\n".encode()
    files[meta + "WHEEL"] = b"Wheel-Version: 1.0\\nGenerator: test_plugins\\nRoot-Is-Purelib: true\\nTag: py3-none-any\\n"
    files[meta + "entry_points.txt"] = points.encode()
    record = "".join(f"{name},sha256={base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b'=').decode()},"
                     f"{len(data)}\\n" for name, data in files.items()) + meta + "RECORD,,\\n"
    files[meta + "RECORD"] = record.encode()
    name = f"{dist}-py3-none-any.whl"
    with zipfile.ZipFile(pathlib.Path(directory) / name, "w") as z:
        for path, data in files.items():
            z.writestr(path, data)
    return name


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    return _wheel(wheel_directory)


def get_requires_for_build_wheel(config_settings=None):
    return []
'''


def _install(root: Path, name: str, module: str, source: str) -> Path:
    """Build and install (pip --target) a package ``name`` holding ``module``.py; return the site folder."""
    package = root / name
    package.mkdir(parents=True)
    (package / f"{module}.py").write_text(source, encoding="utf-8")
    (package / "backend.py").write_text(BACKEND, encoding="utf-8")
    (package / "pyproject.toml").write_text(textwrap.dedent(f"""\
        [build-system]
        requires = []
        build-backend = "backend"
        backend-path = ["."]

        [project]
        name = "{name}"
        version = "0.1"

        [project.entry-points."rearrange.planners"]
        {module} = "{module}"
        """), encoding="utf-8")
    site = root / f"{name}-site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index",
                    "--disable-pip-version-check", "--target", str(site), str(package)], check=True, timeout=120,
                   capture_output=True, text=True)
    assert list(site.glob(f"{name.replace('-', '_')}-0.1.dist-info/entry_points.txt"))
    return site


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory) -> Path:
    return _install(tmp_path_factory.mktemp("plugin"), "greedy-push-plugin", "greedy_push_plugin", PLUGIN_SOURCE)


def _rearrange(*args: object, site: Path | None = None, cwd: Path = TESTS.parent, **env: str):
    environ = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "REARRANGE_PLUGINS")}
    if site is not None:
        environ["PYTHONPATH"] = str(site)
    environ.update(env)
    return subprocess.run(rearrange_command() + [str(a) for a in args], check=False, capture_output=True, text=True, cwd=cwd,
                          env=environ, timeout=300)


def _ok(result: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert result.returncode == 0, result.stdout + result.stderr
    return result


def test_an_installed_plugin_reaches_plan_replay_bench_and_report(plugin_site, tmp_path):
    plan = tmp_path / "greedy.json"
    _ok(_rearrange("plan", FIRST_PUSH, "--algorithm", "greedy_push", "--workers", "1", "--out", plan, site=plugin_site))
    assert planner.load_plan(plan).algorithm == "greedy_push"
    assert "plan confirmed" in _ok(_rearrange("replay", plan, site=plugin_site)).stdout
    # without the plug-in's package on the path, none of this works: the plug-in is what made it work
    assert "greedy_push" in _rearrange("replay", plan).stderr
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    (scenes / "first_push.yaml").write_text(FIRST_PUSH.read_text(encoding="utf-8"), encoding="utf-8")
    results = tmp_path / "bench"
    bench = _ok(_rearrange("bench", "--scenes", scenes, "--algorithms", "push_rrt,greedy_push", "--runs", "1",
                           "--budget", "5", "--shortcut", "0", "--workers", "1", "--out", results, site=plugin_site))
    assert "greedy_push" in bench.stdout
    records = [json.loads(line) for line in (results / "trials.jsonl").read_text().splitlines()]
    greedy = [r for r in records if r["algorithm"] == "greedy_push"]
    assert len(greedy) == 1 and greedy[0]["success"], records
    pytest.importorskip("matplotlib", reason="rearrange report needs the experiments extra")
    report = tmp_path / "report"
    _ok(_rearrange("report", results, "--out", report, site=plugin_site))
    assert "Greedy push" in (report / "README.md").read_text(encoding="utf-8")   # its own label: it was registered


def test_plugins_list_once_after_the_built_in_planners_from_many_threads(plugin_site):
    code = textwrap.dedent("""\
        import threading, planner
        names = []
        threads = [threading.Thread(target=lambda: names.append(planner.planner_names())) for _ in range(8)]
        for t in threads: t.start()
        for t in threads: t.join()
        planner.planning.registry.load_plugins(["greedy_push_plugin"])   # again, by name: nothing happens
        assert len(set(names)) == 1 and names[0] == planner.planner_names(), names
        print(",".join(names[0]))
        """)
    env = {k: v for k, v in os.environ.items() if k != "REARRANGE_PLUGINS"}
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120,
                         env={**env, "PYTHONPATH": str(plugin_site)}, cwd=TESTS.parent)
    assert out.returncode == 0, out.stderr
    names = out.stdout.strip().split(",")
    assert names[:5] == ["pc_rrt", "static_rrt", "push_rrt", "darrt", "ompl_rrt"] and names.count("greedy_push") == 1


def test_a_plain_module_by_plugin_option_or_environment_variable(tmp_path):
    here = tmp_path / "here"
    here.mkdir()
    (here / "greedy_mod.py").write_text(PLUGIN_SOURCE, encoding="utf-8")
    # --plugin: a module in the current directory; two raced searches, in spawned processes, find it too
    plan = tmp_path / "by_option.json"
    _ok(_rearrange("--plugin", "greedy_mod", "plan", FIRST_PUSH, "--algorithm", "greedy_push", "--workers", "2",
                   "--out", plan, cwd=here))
    assert planner.load_plan(plan).algorithm == "greedy_push"
    # --plugin after the command, where the command's other options go
    plan = tmp_path / "after.json"
    _ok(_rearrange("plan", FIRST_PUSH, "--plugin", "greedy_mod", "--algorithm", "greedy_push", "--workers", "1",
                   "--out", plan, cwd=here))
    assert planner.load_plan(plan).algorithm == "greedy_push"
    _ok(_rearrange("replay", plan, "--plugin=greedy_mod", cwd=here))
    # REARRANGE_PLUGINS: a module on PYTHONPATH
    plan = tmp_path / "by_env.json"
    _ok(_rearrange("plan", FIRST_PUSH, "--algorithm", "greedy_push", "--workers", "1", "--out", plan,
                   REARRANGE_PLUGINS="greedy_mod", PYTHONPATH=str(here)))
    assert planner.load_plan(plan).algorithm == "greedy_push"
    # a benchmark's workers (spawned) load what --plugin named: the CLI passes it on in REARRANGE_PLUGINS
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    (scenes / "first_push.yaml").write_text(FIRST_PUSH.read_text(encoding="utf-8"), encoding="utf-8")
    _ok(_rearrange("--plugin", "greedy_mod", "bench", "--scenes", scenes, "--algorithms", "greedy_push", "--runs", "1",
                   "--budget", "5", "--shortcut", "0", "--workers", "1", "--out", tmp_path / "bench", cwd=here))
    record = json.loads((tmp_path / "bench" / "trials.jsonl").read_text().splitlines()[0])
    assert record["algorithm"] == "greedy_push" and record["success"], record


def test_a_plugin_that_fails_to_import_is_one_line_and_the_rest_works(tmp_path):
    site = _install(tmp_path, "broken-plugin", "broken_planner", "raise RuntimeError('the plug-in is broken')\n")
    result = _ok(_rearrange("plan", FIRST_PUSH, "--algorithm", "push_rrt", "--workers", "1", "--budget", "30",
                            "--seed", "0", "--out", tmp_path / "p.json", site=site))
    told = [line for line in result.stderr.splitlines() if "plug-in" in line]
    assert len(told) == 1, result.stderr
    assert "broken_planner" in told[0] and "rearrange.planners" in told[0] and "the plug-in is broken" in told[0]
    # a --plugin module that is not there: the same, one line
    result = _rearrange("--plugin", "no_such_plugin", "check", FIRST_PUSH)
    told = [line for line in result.stderr.splitlines() if "plug-in" in line]
    assert result.returncode == 0 and len(told) == 1 and "no_such_plugin" in told[0], result.stderr
