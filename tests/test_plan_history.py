"""Plan files written by earlier releases replay under today's code as their own release replayed them.

``tests/data/plans_history/<date>_<commit>/`` holds the plan files one release of the physics wrote
(``tools/history_corpus.py``: every planner it had, three shipped scenes, iteration budgets, one search,
a shortcut plan and a plan in which several objects move at once), each one its own release confirmed in
a fresh process (the manifest records that answer; a file the same as an earlier release's is named there
instead). Each folder is replayed in a freshly spawned process, as ``rearrange replay`` would (through
:func:`planner.check_replay`): every file is confirmed under the settings it records or implies.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import math
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.cli import main
from planner.planning.registry import planner_info, planner_names
from planner.util import code_version

HISTORY = Path(__file__).resolve().parent / "data" / "plans_history"


def math_fingerprint() -> str:
    """sha256 of this machine's elementary functions on fixed arguments: libm's (``math``) and numpy's on arrays
    (numpy runs its own SIMD code for them on some CPUs). Files made with them, before ``physics.portable_math``,
    replay to the bit only where this is the corpus's (``FINGERPRINT``: the machine it was written on)."""
    x = np.linspace(-7.0, 7.0, 4099)
    h = hashlib.sha256()
    h.update(np.array([(math.sin(v), math.cos(v), math.atan2(v, 1.7), math.hypot(v, 0.3)) for v in x]).tobytes())
    h.update(np.sin(x).tobytes() + np.cos(x).tobytes() + np.arctan2(x, 1.7).tobytes() + np.hypot(x, 0.3).tobytes())
    return h.hexdigest()


FINGERPRINT = (HISTORY / "math_fingerprint.txt").read_text().split()[0]


RELEASES = sorted(p for p in HISTORY.iterdir() if p.is_dir())
TOLERANCE = 1e-9   # rearrange replay's


def _manifest(folder: Path) -> dict:
    return json.loads((folder / "manifest.json").read_text())


def _files(folder: Path) -> dict[str, dict]:
    """The manifest's entries of the files the folder holds (not those the same as an earlier release's)."""
    return {n: e for n, e in _manifest(folder)["files"].items() if "same_as" not in e}


def _replay_folder(folder: str) -> dict[str, tuple[int, int, float, bool, bool, str]]:
    """Each file of a release: (states replayed, recorded, largest difference, goal reached, confirmed, error)."""
    import planner as fresh

    out = {}
    for name in _files(Path(folder)):
        stored = fresh.load_plan(Path(folder) / name)
        try:
            c = fresh.check_replay(stored)
        except fresh.RearrangementError as exc:
            out[name] = (0, len(stored.states), 0.0, False, False, str(exc))
            continue
        out[name] = (c.replayed, c.recorded, c.difference, c.reached, c.confirmed, "")
    return out


@pytest.fixture(scope="module")
def replays() -> dict[str, dict[str, tuple[int, int, float, bool, bool, str]]]:
    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"), max_tasks_per_child=1) as pool:
        futures = {folder.name: pool.submit(_replay_folder, str(folder)) for folder in RELEASES}
        return {name: f.result(timeout=900) for name, f in futures.items()}


@pytest.mark.parametrize("release", [p.name for p in RELEASES])
def test_every_plan_file_of_an_earlier_release_is_confirmed(replays, release):
    physics = [planner.load_plan(HISTORY / release / n).settings.physics for n in _files(HISTORY / release)]
    if math_fingerprint() != FINGERPRINT and not all(p.portable_math for p in physics):
        pytest.skip("made with libm's and numpy's sin, cos, atan2 and hypot, which this machine computes otherwise "
                    "than the one that wrote them (tests/data/plans_history/math_fingerprint.txt)")
    for name, entry in _files(HISTORY / release).items():
        replayed, recorded, worst, reached, confirmed, error = replays[release][name]
        if not planner_info(entry["algorithm"]).replays:   # DARRT's rigid pushes: no actions to re-propagate
            assert "holds no actions" in error, (name, error)
            assert recorded == entry["states"]
            continue
        assert entry["own_replay"]["exit"] == 0 and "plan confirmed" in entry["own_replay"]["output"], (name, entry)
        assert not error, (name, error)
        assert (replayed, recorded) == (entry["states"], entry["states"]), (name, replayed, recorded)
        assert worst <= TOLERANCE, (name, worst)
        assert reached and confirmed, name


def test_the_corpus_covers_each_state_of_the_physics():
    """Before the refactoring, before the footprint normals, before the pseudoinverse setting, before the
    compiled Lemke, before the compiled quasistatic solve, before the compiled engine, and the current physics;
    in each, a shortcut plan and a plan in which several objects move at once."""
    assert len(RELEASES) >= 7, [p.name for p in RELEASES]
    for folder in RELEASES:
        files = _manifest(folder)["files"]   # with those the same as an earlier release's
        assert any("shortcut_of" in e for e in files.values()), folder.name
        assert any(e["moving_together"] > 0 and planner_info(e["algorithm"]).replays for e in files.values()), folder.name
    current = _manifest(RELEASES[-1])["files"]
    assert {e["algorithm"] for e in current.values()} == set(planner_names())
    for folder in RELEASES:
        for name, entry in _manifest(folder)["files"].items():
            assert ("same_as" in entry) != (folder / name).is_file(), (folder.name, name)
            if "same_as" in entry:
                assert (HISTORY / entry["same_as"]).is_file() and entry["same_as"] < f"{folder.name}/", entry


def test_a_plan_whose_physics_this_release_lacks_loads_and_replay_says_so_in_one_line(tmp_path, capsys):
    folder = RELEASES[-1]
    name = next(n for n, e in _manifest(folder)["files"].items() if e["algorithm"] == "push_rrt")
    data = json.loads(gzip.decompress((folder / name).read_bytes()))
    data["settings"]["physics"]["hydroelastic_modulus"] = 1e6
    data["written_by"] = "9.0.0+0123456789ab"
    path = tmp_path / "newer.json"
    path.write_text(json.dumps(data))
    before = path.read_bytes()

    stored = planner.load_plan(path)            # it loads: the scene, the states, the actions
    assert len(stored.states) == len(data["states"]) and stored.settings is None
    with pytest.raises(planner.PhysicsUnavailable, match="9.0.0"):
        planner.replay(stored.scene, stored)
    with pytest.raises(planner.PhysicsUnavailable):
        planner.shortcut(stored.scene, stored, max_attempts=2)
    with pytest.raises(planner.PhysicsUnavailable):
        planner.save_plan(stored, tmp_path / "resaved.json")     # its settings would be lost

    assert main(["replay", str(path)]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1, lines
    assert "9.0.0+0123456789ab" in lines[0] and "physics.hydroelastic_modulus" in lines[0] and "not available" in lines[0]
    assert path.read_bytes() == before
    assert not (tmp_path / "resaved.json").exists()


def test_new_plan_files_name_the_code_that_wrote_them(tmp_path):
    scene = planner.load_scene(Path(__file__).resolve().parent / "data" / "first_push.yaml")
    result = planner.plan(scene, "push_rrt", max_iterations=60, time_budget=300, seed=0)
    assert result.written_by == code_version()
    path = planner.save_plan(result, tmp_path / "p.json")
    assert json.loads(path.read_text())["written_by"] == result.written_by
    assert planner.load_plan(path).written_by == result.written_by
