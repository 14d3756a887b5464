"""Reading a benchmark results folder (``config.json`` and ``trials.jsonl``) and checking it."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...errors import RearrangementError
from .labels import label

__all__ = ["FORMAT", "BenchResults", "is_number", "listed_algorithms", "load_results"]

FORMAT = "rearrangement-bench/1"

# The fields every trial record must have, and their JSON types.
REQUIRED: dict[str, type | tuple[type, ...]] = {"scene": str, "objects": int, "algorithm": str, "run": int,
                                                "success": bool, "plan_time": (int, float)}


@dataclass
class BenchResults:
    """A results folder, read and checked: the config, the finished trials and what was odd."""

    folder: Path
    config: dict
    trials: list[dict]
    algorithms: list[str]          # planners with trials, in config order, then any others
    budget: float                  # the time horizon of Figs. 7 and of the censored comparison
    warnings: list[str] = field(default_factory=list)

    def trials_of(self, algorithm: str) -> list[dict]:
        """The trials of one planner, in file order."""
        return [t for t in self.trials if t["algorithm"] == algorithm]


def is_number(v: Any) -> bool:
    """Whether ``v`` is a finite JSON number (not a boolean)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def load_results(results_dir: str | Path) -> BenchResults:
    """Read ``config.json`` and ``trials.jsonl``; raise :class:`RearrangementError` (one line) if unusable.

    A last line of ``trials.jsonl`` that is not valid JSON (an interrupted run) is skipped with a
    warning; an invalid line elsewhere is an error. A trial repeated for the same (algorithm,
    scene, run) keeps its last record, with a warning.
    """
    folder = Path(results_dir)
    if not folder.is_dir():
        raise RearrangementError(f"{folder}: no such folder of benchmark results")
    config = _read_config(folder)
    notes: list[str] = []
    trials = _last_record_of_each_trial(_read_trials(folder, notes), notes)
    algorithms = _algorithms(config, trials, notes)
    budget = _budget(config, trials, notes)
    _note_incomplete(config, trials, notes)
    return BenchResults(folder, config, trials, algorithms, budget, notes)


def _read_config(folder: Path) -> dict:
    """``folder/config.json``, checked to be a JSON object of the benchmark's format."""
    cfg_path = folder / "config.json"
    if not cfg_path.is_file():
        raise RearrangementError(f"{folder}: no config.json, so not a benchmark results folder")
    try:
        config = json.loads(cfg_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise RearrangementError(f"{cfg_path}: cannot be read ({e})") from None
    except json.JSONDecodeError as e:
        raise RearrangementError(f"{cfg_path}: not valid JSON ({e.msg} at line {e.lineno})") from None
    if not isinstance(config, dict):
        raise RearrangementError(f"{cfg_path}: expected a JSON object, got {type(config).__name__}")
    if config.get("format") != FORMAT:
        raise RearrangementError(f"{cfg_path}: format: expected {FORMAT!r}, got {config.get('format')!r}")
    return config


def _read_trials(folder: Path, notes: list[str]) -> list[dict]:
    """The checked records of ``folder/trials.jsonl``, in file order; appends a note if its last line was skipped."""
    trials_path = folder / "trials.jsonl"
    if not trials_path.is_file():
        raise RearrangementError(f"{folder}: no trials.jsonl, so no trials have finished")
    try:
        lines = trials_path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as e:
        raise RearrangementError(f"{trials_path}: cannot be read ({e})") from None
    numbered = [(i + 1, line) for i, line in enumerate(lines) if line.strip()]
    records: list[dict] = []
    for pos, (lineno, line) in enumerate(numbered):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as e:
            if pos == len(numbered) - 1:
                notes.append(f"trials.jsonl line {lineno} is not valid JSON (an interrupted run?) and was skipped")
                continue
            raise RearrangementError(f"{trials_path}: line {lineno}: not valid JSON ({e.msg})") from None
        _check_record(rec, trials_path, lineno)
        records.append(rec)
    if not records:
        raise RearrangementError(f"{folder}: no finished trials in trials.jsonl")
    return records


def _check_record(rec: Any, trials_path: Path, lineno: int) -> None:
    """Raise :class:`RearrangementError` naming the line and field unless ``rec`` has every :data:`REQUIRED` field."""
    if not isinstance(rec, dict):
        raise RearrangementError(f"{trials_path}: line {lineno}: expected a JSON object, got {type(rec).__name__}")
    for key, kind in REQUIRED.items():
        if key not in rec:
            raise RearrangementError(f"{trials_path}: line {lineno}: {key}: missing")
        value = rec[key]
        ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
        if ok and kind == (int, float):
            ok = math.isfinite(value)
        if not ok:
            raise RearrangementError(f"{trials_path}: line {lineno}: {key}: expected {_kind_name(kind)}, "
                                     f"got {value!r}")


def _kind_name(kind: type | tuple[type, ...]) -> str:
    """A :data:`REQUIRED` type in words, for error messages."""
    if kind == (int, float):
        return "a number"
    return {str: "a string", int: "an integer", bool: "true or false"}[kind]


def _last_record_of_each_trial(records: list[dict], notes: list[str]) -> list[dict]:
    """One record per (algorithm, scene, run), the last one; appends a note if any were repeated."""
    by_key: dict[tuple, dict] = {}
    for rec in records:
        by_key[(rec["algorithm"], rec["scene"], rec["run"])] = rec
    if len(by_key) < len(records):
        notes.append(f"{len(records) - len(by_key)} trial(s) repeated for the same (planner, scene, run); "
                     "the last record of each was kept")
    return list(by_key.values())


def _algorithms(config: dict, trials: list[dict], notes: list[str]) -> list[str]:
    """The planners with trials, in config order, then any the config does not list; notes either mismatch."""
    listed = listed_algorithms(config)
    present = {t["algorithm"] for t in trials}
    algorithms = [a for a in listed if a in present]
    extra = [a for a in dict.fromkeys(t["algorithm"] for t in trials) if a not in listed]
    algorithms += extra
    for a in listed:
        if a not in present:
            notes.append(f"{label(a)} is listed in config.json but has no finished trials")
    if extra:
        notes.append("not listed in config.json but found in trials.jsonl: " + ", ".join(label(a) for a in extra))
    return algorithms


def listed_algorithms(config: dict) -> list[str]:
    """The planner names config.json lists."""
    return [a for a in config.get("algorithms", []) if isinstance(a, str)]


def _budget(config: dict, trials: list[dict], notes: list[str]) -> float:
    """The time budget, s: config.json's, else the trials' largest, else the longest plan time (with a note)."""
    trial_budgets = sorted({float(t["budget"]) for t in trials if is_number(t.get("budget"))})
    if is_number(config.get("budget")) and config["budget"] > 0:
        budget = float(config["budget"])
    elif trial_budgets:
        budget = trial_budgets[-1]
        notes.append(f"config.json has no usable budget; using the trials' largest, {budget:g} s")
    else:
        budget = max(float(t["plan_time"]) for t in trials)
        notes.append(f"no budget in config.json or the trials; using the longest plan time, {budget:g} s")
    if any(abs(b - budget) > 1e-9 for b in trial_budgets):
        notes.append("some trials ran with a budget other than config.json's "
                     f"({', '.join(f'{b:g}' for b in trial_budgets)} s); all are read against {budget:g} s")
    return budget


def _note_incomplete(config: dict, trials: list[dict], notes: list[str]) -> None:
    """Append a note if fewer trials finished than config.json's planners x scenes x runs."""
    runs, scenes, listed = config.get("runs"), config.get("scenes"), listed_algorithms(config)
    if isinstance(runs, int) and isinstance(scenes, list) and listed:
        expected = runs * len(scenes) * len(listed)
        if len(trials) < expected:
            notes.append(f"incomplete: {len(trials)} of {expected} trials ({len(listed)} planners x "
                         f"{len(scenes)} scenes x {runs} runs) have finished")
