"""One set of defaults: planner.plan and rearrange plan race the same number of searches unless told."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from planner.planning.settings import WORKERS_VARIABLE, default_workers

from conftest import ROOT, rearrange_command


def _cores() -> int:
    return len(os.sched_getaffinity(0))


def _env(**changes: str | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != WORKERS_VARIABLE}
    env.update({k: v for k, v in changes.items() if v is not None})
    return env


def test_the_default_is_one_search_per_core_in_a_guarded_process(monkeypatch):
    monkeypatch.delenv(WORKERS_VARIABLE, raising=False)
    assert default_workers() == _cores()          # pytest runs as a module: spawning is safe
    monkeypatch.setenv(WORKERS_VARIABLE, "3")
    assert default_workers() == 3


@pytest.mark.parametrize("value", ["0", "two", "-1"])
def test_a_bad_worker_variable_is_one_line_at_the_command_line(value, tmp_path):
    result = subprocess.run([*rearrange_command(), "plan", str(ROOT / "tests" / "data" / "first_push.yaml"),
                             "--budget", "5"], capture_output=True, text=True, env=_env(REARRANGE_WORKERS=value),
                            timeout=120, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == f"rearrange: {WORKERS_VARIABLE}: needs a whole number >= 1, got {value!r}" or \
        result.stderr.strip().endswith(f"{WORKERS_VARIABLE}: needs a whole number >= 1, got {value!r}"), result.stderr
    assert "Traceback" not in result.stderr


def _script_default(tmp_path, guarded: bool) -> int:
    body = "import planner.planning.settings as s\nprint(s.default_workers())\n"
    code = ("def main():\n" + textwrap.indent(body, "    ") + "\nif __name__ == '__main__':\n    main()\n") if guarded \
        else body
    script = tmp_path / ("guarded.py" if guarded else "unguarded.py")
    script.write_text(code)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=_env(), timeout=120,
                         check=True)
    return int(out.stdout.strip())


def test_a_script_without_a_main_guard_gets_one_search_and_a_guarded_one_every_core(tmp_path):
    # Workers are spawned and import the caller's script: an unguarded script would plan again in each of them.
    assert _script_default(tmp_path, guarded=False) == 1
    assert _script_default(tmp_path, guarded=True) == _cores()


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two cores to tell a race from one search")
def test_python_and_the_command_line_race_the_same_number_of_searches(tmp_path):
    scene = ROOT / "tests" / "data" / "first_push.yaml"
    out = tmp_path / "cli.plan.json"
    cli = subprocess.run([*rearrange_command(), "plan", str(scene), "--budget", "60", "--out", str(out)],
                         capture_output=True, text=True, env=_env(), timeout=300, cwd=tmp_path)
    assert cli.returncode == 0, cli.stderr
    cli_workers = json.loads(out.read_text())["stats"].get("workers", 1)
    code = textwrap.dedent(f"""
        import planner
        if __name__ == "__main__":
            result = planner.plan({str(scene)!r}, time_budget=60)
            print(result.stats.planner.get("workers", 1))
        """)
    script = tmp_path / "plan.py"
    script.write_text(code)
    py = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=_env(), timeout=300,
                        cwd=tmp_path)
    assert py.returncode == 0, py.stderr
    assert int(py.stdout.strip().splitlines()[-1]) == cli_workers == _cores()


@pytest.mark.parametrize(("budget", "error", "message"), [
    ("30", TypeError, "time_budget: needs a number of seconds, got str '30'"),
    (0, ValueError, "time_budget: the time budget must be positive, got 0"),
    (float("nan"), ValueError, "time_budget: the time budget must be positive, got nan"),
])
def test_a_bad_budget_is_named_in_python_terms(budget, error, message):
    import planner

    with pytest.raises(error) as info:
        planner.plan(ROOT / "tests" / "data" / "first_push.yaml", time_budget=budget, workers=1)
    assert str(info.value) == message


def test_a_budget_built_by_hand_says_which_field_is_wrong():
    from planner.planning.search import Budget

    with pytest.raises(TypeError, match="Budget.seconds: needs a number of seconds, got str '30'"):
        Budget("30")
    with pytest.raises(ValueError, match="Budget.iterations: the iteration budget must be positive, got 0"):
        Budget(5, 0)


def test_help_of_the_package_shows_each_enum_s_members_not_str_s_methods():
    import pickle
    import pydoc

    import planner

    text = pydoc.render_doc(planner.Engine, renderer=pydoc.plaintext)
    assert "COMPILED = <Engine.COMPILED: 'compiled'>" in text
    assert "casefold" not in text and "removeprefix" not in text
    whole = pydoc.render_doc(planner, renderer=pydoc.plaintext)
    assert "casefold(" not in whole
    # the members are still strings in every way
    member = planner.Engine.COMPILED
    assert member.upper() == "COMPILED" and f"{member}" == "compiled" and pickle.loads(pickle.dumps(member)) is member


def test_the_workbench_races_as_many_searches_as_python_and_the_command_line(monkeypatch, tmp_path):
    from conftest import served

    monkeypatch.setenv(WORKERS_VARIABLE, "3")
    with served(ROOT / "tests" / "data" / "first_push.yaml", tmp_path) as app:
        assert app.plan_tab.workers.value == 3 == default_workers() and app.compare.workers.value == 3
        assert app.jobs.workers() == 3
