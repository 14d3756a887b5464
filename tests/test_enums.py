"""Every enumeration of the package, and the files that carry its values.

An enumeration's values are a file format wherever a plan file, an execution report or a benchmark
record writes them: each such enumeration is listed here with where it is written, and the values
found there must be its members. The rest are internal, listed too, so that a new enumeration is
placed in one list or the other on purpose.
"""

from __future__ import annotations

import enum
import gzip
import importlib
import inspect
import json
import pkgutil
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.collision import CollisionBackend, ContactKind, PatchEnds, ViolationKind
from planner.execution import Correction, CorrectionKind, Corrections, Failure, TrialResult
from planner.execution import Simulator
from planner.execution.drake_sim import DrakeContact
from planner.physics import ContactNormals, Engine, Pseudoinverse, SupportLoad, TippingModel
from planner.physics.quasistatic import QuasistaticSolve
from planner.planning.analysis import SegmentKind
from planner.planning.darrt import Extension
from planner.planning.propagation import PropagationEnd
from planner.planning.settings import ArmSampling, SampleValidity
from planner.planning.types import StopReason
from planner.scene import Pressure, ShapeKind
from planner.scene.footprint import Feature
from planner.scene.link_shapes import PrimitiveKind

DATA = Path(__file__).parent / "data"

PLAN_FILE = {
    ShapeKind: ("scene", "objects", "*", "shape"),
    Pressure: ("scene", "objects", "*", "pressure"),
    StopReason: ("reason",),
    ContactNormals: ("settings", "physics", "contact_normals"),
    CollisionBackend: ("settings", "physics", "collision_backend"),
    Pseudoinverse: ("settings", "physics", "pseudoinverse"),
    TippingModel: ("settings", "physics", "tipping_model"),
    PatchEnds: ("settings", "physics", "patch_ends"),
    Engine: ("settings", "physics", "engine"),
    QuasistaticSolve: ("settings", "physics", "quasistatic_solve"),
    SupportLoad: ("settings", "physics", "support_load"),
    ArmSampling: ("settings", "arm_sampling"),
    SampleValidity: ("settings", "sample_validity"),
}
"""Enumerations a plan file records, and where (``*``: every item of a list)."""

REPORT = {Failure: ("trials", "*", "failure"), CorrectionKind: ("trials", "*", "events", "*", "kind")}
"""Enumerations ``rearrange execute --out`` records, and where."""

INTERNAL = {ContactKind, ViolationKind, SegmentKind, Extension, PropagationEnd, Feature, PrimitiveKind, Simulator,
            DrakeContact}
"""Enumerations no file records (they type results in memory and messages)."""


def _package_enums() -> set[type[enum.Enum]]:
    found = set()
    for info in pkgutil.walk_packages(planner.__path__, "planner."):
        if info.name.endswith("__main__") or ".peers." in info.name:
            continue
        module = importlib.import_module(info.name)
        for value in vars(module).values():
            if (inspect.isclass(value) and issubclass(value, enum.Enum) and value.__module__ == module.__name__
                    and list(value)):
                found.add(value)
    return found


def _values_at(data, path: tuple[str, ...]) -> list:
    if not path:
        return [data]
    head, *rest = path
    if head == "*":
        return [v for item in data for v in _values_at(item, tuple(rest))]
    if not isinstance(data, dict) or head not in data:
        return []
    return _values_at(data[head], tuple(rest))


def test_every_enumeration_is_placed_as_a_file_format_or_internal():
    placed = set(PLAN_FILE) | set(REPORT) | INTERNAL
    found = _package_enums()
    assert found - placed == set(), f"enumerations not listed here: {sorted(e.__qualname__ for e in found - placed)}"
    assert placed - found == set(), f"listed but not in the package: {sorted(e.__qualname__ for e in placed - found)}"


def test_a_new_plan_file_writes_each_enumeration_as_its_values_and_reads_back_members(tmp_path):
    scene = planner.load_scene(DATA / "first_push.yaml")
    plan = planner.plan(scene, "pc_rrt", time_budget=300, max_iterations=20, seed=0)
    path = planner.save_plan(plan, tmp_path / "p.json")
    written = json.loads(path.read_text())
    for kind, where in PLAN_FILE.items():
        values = _values_at(written, where)
        assert values, f"{kind.__name__}: nothing at {'.'.join(where)}"
        assert all(isinstance(v, str) and v in {m.value for m in kind} for v in values), (kind.__name__, values)
    loaded = planner.load_plan(path)
    assert all(isinstance(o.shape, ShapeKind) and isinstance(o.pressure, Pressure) for o in loaded.scene.objects)
    physics = loaded.settings.physics
    assert isinstance(physics.engine, Engine) and isinstance(physics.patch_ends, PatchEnds)
    assert isinstance(loaded.settings.sample_validity, SampleValidity) and isinstance(loaded.reason, StopReason)


def test_every_plan_file_of_every_release_records_only_members():
    files = sorted((DATA / "plans_history").glob("*/*.json.gz"))
    assert len(files) > 50
    seen: dict[type, set] = {kind: set() for kind in PLAN_FILE}
    for f in files:
        written = json.loads(gzip.decompress(f.read_bytes()))
        for kind, where in PLAN_FILE.items():
            seen[kind] |= set(_values_at(written, where))
    for kind, values in seen.items():
        assert values <= {m.value for m in kind}, (kind.__name__, values - {m.value for m in kind})
    assert all(seen.values()), [k.__name__ for k, v in seen.items() if not v]   # every path is one files use


def test_an_execution_report_writes_failures_and_corrections_as_their_values():
    events = [Correction(0.5 * i, kind, 0.03, 0.0, 0.0, "box", f"{kind} detail") for i, kind in enumerate(CorrectionKind)]
    corrections = Corrections(events, repairs=1, replans=2, retreats=1, planning_time=0.5, executed=[])
    trials = [TrialResult(False, 0.1, failure=f, failure_detail=str(f), corrections=corrections,
                          final_poses=np.zeros((1, 3))) for f in Failure]
    report = json.loads(json.dumps({"trials": [t.to_dict() for t in trials]}))
    assert _values_at(report, REPORT[Failure]) == [f.value for f in Failure]
    assert _values_at(report, REPORT[CorrectionKind]) == [k.value for k in CorrectionKind] * len(Failure)
    assert [Failure(v) for v in _values_at(report, REPORT[Failure])] == list(Failure)


@pytest.mark.parametrize("kind", sorted(set(PLAN_FILE) | set(REPORT), key=lambda k: k.__name__))
def test_file_format_enumerations_are_string_enums_that_write_as_their_values(kind):
    assert issubclass(kind, str), f"{kind.__name__} would not write as its value"
    for member in kind:
        assert json.dumps(member) == json.dumps(member.value) and f"{member}" == member.value
