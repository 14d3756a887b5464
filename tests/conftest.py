"""Shared helpers: scene dictionaries to edit, files to write, and the real `rearrange` command."""

from __future__ import annotations

import contextlib
import copy
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
BOWL = ROOT / "static" / "meshes" / "bowl.stl"

# One search per plan unless a test asks for more (planner.plan's and rearrange plan's default is one per core): the
# suite's own workers already fill the cores. tests/test_defaults.py checks the default itself, without this.
os.environ.setdefault("REARRANGE_WORKERS", "1")


def pytest_sessionstart(session) -> None:
    """Build the compiled engine's library and compile the reference physics' numba kernels before any test's clock
    runs: on a fresh clone that takes about 10 s and 10-35 s once (both are cached), which a test with a short
    planning budget would otherwise spend in its first step. The C++ build runs in its own process meanwhile."""
    import threading

    from planner.engine.native import library
    from planner.physics.compiled import warm_up

    build = threading.Thread(target=library)
    build.start()
    warm_up()
    build.join()
    library()   # raises here, once, if the build failed


def pytest_collection_modifyitems(config, items) -> None:
    """Under pytest-xdist's ``--dist loadgroup``: each test file is one group (its module fixtures built once, on one
    worker), except tests marked with an ``xdist_group`` of their own (the browser tests share one). Those groups run
    first, so that their one worker's serial share does not end the suite alone."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
    from chromium import one_browser_at_a_time

    browser = one_browser_at_a_time.args[0]
    first = [item for item in items if item.get_closest_marker("xdist_group").args[0] == browser]
    items[:] = first + [item for item in items if item.get_closest_marker("xdist_group").args[0] != browser]


def _arms_installed() -> bool:
    from importlib import metadata

    try:
        metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        return False
    return True


ARMS_INSTALLED = _arms_installed()
"""Whether the extra ``arms`` (example-robot-data: the Franka Panda, UR arms) is installed."""
ARMS_MISSING = "needs the extra 'arms' (example-robot-data): pip install -e '.[arms]'"
"""The reason a test that needs the extra skips without it."""


def base_scene_dict() -> dict:
    """A small valid scene (two objects, wam7), as parsed YAML, for tests to break."""
    return {
        "format": "rearrangement-scene/1",
        "name": "test_scene",
        "robot": {"model": "wam7"},
        "table": {"position": [0.5, 0.0], "size": [0.6, 0.8], "height": 0.74},
        "push_height": 0.08,
        "objects": [
            {"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.62, 0.1, 0.0]},
            {"name": "can", "shape": "cylinder", "size": [0.033, 0.12], "pose": [0.7, -0.2, 0.0]},
        ],
        "goal": {"object": "target", "position": [0.32, -0.22], "radius": 0.1},
    }


def easy_scene(**goal):
    """The target 6 cm from the goal region's edge, a can far away: solved in a few hundred iterations."""
    from planner import scene_from_dict

    d = base_scene_dict()
    d["objects"] = [{"name": "target", "shape": "box", "size": [0.08, 0.08, 0.18], "pose": [0.42, -0.1, 0.0]},
                    {"name": "can", "shape": "cylinder", "size": [0.033, 0.12], "pose": [0.7, 0.25, 0.0]}]
    d["goal"].update(goal)
    return scene_from_dict(d, source="easy.yaml")


@pytest.fixture
def scene_dict() -> dict:
    return copy.deepcopy(base_scene_dict())


@pytest.fixture
def write_scene(tmp_path: Path):
    """Write a scene dict (or raw text) to a YAML file in tmp_path; return its path."""

    def write(data: dict | str, name: str = "scene.yaml") -> Path:
        path = tmp_path / name
        path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
        return path

    return write


def rearrange_command() -> list[str]:
    """The installed console script next to this Python, else the module."""
    script = Path(sys.executable).with_name("rearrange")
    return [str(script)] if script.exists() else [sys.executable, "-m", "planner.cli"]


@pytest.fixture
def run_cli():
    def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
        env = dict(os.environ)
        return subprocess.run(rearrange_command() + [str(a) for a in args], capture_output=True, text=True,
                              cwd=cwd or ROOT, env=env, timeout=120)

    return run


# Property tests run the same examples every time: CI is deterministic.
from hypothesis import settings as _hypothesis_settings

_hypothesis_settings.register_profile("deterministic", derandomize=True, database=None)
_hypothesis_settings.load_profile("deterministic")


# ---------------------------------------------------------------------- the workbench
WORKBENCH_PLAN_TIMEOUT = 60.0
"""Seconds a workbench test waits for a plan of tests/data/first_push.yaml (typically 1-3 s)."""
WORKBENCH_UI_TIMEOUT = 30.0
"""Seconds a workbench test waits for the server to answer a click, a drag or a typed value (typically well under
one; opening a saved plan took over 10 s on a fresh clone with both cores busy)."""


@contextlib.contextmanager
def served(scene: Path, tmp_path: Path):
    """The workbench serving a copy of ``scene`` on a free loopback port, scenes and plans in tmp_path; closed after."""
    import shutil

    from workbench.app import free_port, serve

    scenes, plans = tmp_path / "scenes", tmp_path / "plans"
    scenes.mkdir()
    plans.mkdir()
    shutil.copy(scene, scenes / scene.name)
    app = serve(scenes / scene.name, host="127.0.0.1", port=free_port(), scenes=scenes, plans=plans, block=False)
    try:
        yield app
    finally:
        app.close()
        app.server.stop()


@pytest.fixture
def app(tmp_path: Path):
    """The workbench serving tests/data/first_push.yaml on a free loopback port, scenes and plans in tmp_path."""
    with served(Path(__file__).resolve().parent / "data" / "first_push.yaml", tmp_path) as app:
        yield app


@pytest.fixture
def client(app):
    """A protocol-level client (tests/viser_protocol.py) connected to the workbench ``app``, as one browser tab."""
    from viser_protocol import ViserClient

    with ViserClient(app.server.get_port()) as tab:
        yield tab


def workbench_plan_status(client) -> str:
    """The uuid of the Plan tab's status line (it reads "Ready." until the first plan)."""
    return client.markdown_uuid(lambda s: s == "Ready.")


def workbench_scene_status(client) -> str:
    """The uuid of the scene status line above the tabs."""
    return client.markdown_uuid(lambda s: s.startswith("Scene **valid**") or "Invalid scene" in s)


def workbench_has_label(client, label: str) -> bool:
    """Whether the client holds exactly one GUI element labelled ``label``."""
    try:
        client.uuid(label)
        return True
    except LookupError:
        return False


def workbench_solve(app, client) -> str:
    """Click Plan, wait until the plan is solved and shown in the player; return the plan-status uuid."""
    status = workbench_plan_status(client)
    client.click("Plan")
    client.wait_for(lambda: "Solved" in client.markdown(status), WORKBENCH_PLAN_TIMEOUT, "'Solved' in the plan status")
    client.wait_for(lambda: any(kind == "plan:done" for kind, _ in app.events) and app.playback is not None,
                    WORKBENCH_UI_TIMEOUT, "the plan in the player")
    return status


WORKBENCH_FAR = (0.7, 0.3)
"""A target pose (x, y, m) far from first_push.yaml's goal: PC-RRT on two workers (seed 0) does not solve it in 4 s
(one worker: in 7 s)."""
WORKBENCH_NEAR = (0.42, -0.13)
"""A target pose the default planner solves from in a few seconds."""


WORKBENCH_ENDLESS = "goal_margin=0.09999"
"""*More settings* for first_push.yaml that keep a search running until it is stopped: the goal region (0.1 m radius)
shrunk to 10 µm across, which no search reaches, however fast the machine."""


def workbench_endless(app, client, endless: bool = True) -> None:
    """Type :data:`WORKBENCH_ENDLESS` into the Plan tab's *More settings* (or clear them, ``endless=False``)."""
    text = WORKBENCH_ENDLESS if endless else ""
    client.set_value("More settings", text)
    client.wait_for(lambda: app.plan_tab.changes.value == text, WORKBENCH_UI_TIMEOUT, f"More settings {text!r}")


def workbench_pc_rrt_on_two_workers(app, client, target: tuple[float, float], budget: float,
                                    endless: bool = False) -> None:
    """Set up a PC-RRT plan on two workers, of ``budget`` seconds, for the target at ``target`` (x, y in m); with
    ``endless``, one that does not reach the goal (:data:`WORKBENCH_ENDLESS`)."""
    app.editor.move_object("target", *target, 0.0)
    client.set_value("Algorithm", "PC-RRT")
    client.set_value("Workers (cores)", 2)
    client.set_value("Time budget (s)", budget)
    client.wait_for(lambda: app.plan_tab.budget.value == budget and app.plan_tab.algorithm.value == "PC-RRT"
                    and app.plan_tab.settings["workers"] == 2, WORKBENCH_UI_TIMEOUT, f"PC-RRT, two workers, {budget} s")
    if endless:
        workbench_endless(app, client)


def assert_actions_tile_states(result) -> None:
    """A plan's actions are consecutive and each spans its duration in physics steps (one state per step)."""
    import planner

    assert result.actions[0].start == 0 and result.actions[-1].end == len(result.states) - 1
    for a, b in zip(result.actions, result.actions[1:]):
        assert a.end == b.start
    dt = planner.PlannerSettings().physics.step_duration
    for a in result.actions:
        assert round(a.action.duration / dt) == a.end - a.start


class CountingCancel:
    """A cancel flag (``is_set()``, as a planner reads it) that counts how often it was read after being set."""

    def __init__(self) -> None:
        import threading

        self.event = threading.Event()
        self.seen_set = 0

    def set(self) -> None:
        self.event.set()

    def is_set(self) -> bool:
        if self.event.is_set():
            self.seen_set += 1
            return True
        return False
