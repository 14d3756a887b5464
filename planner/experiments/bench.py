"""The benchmark runner: every (scene, planner, run) trial, resumable, on local cores or a Dask cluster.

Results live in one folder:

* ``config.json`` — the settings (``format: rearrangement-bench/1``): planners, runs per scene,
  time budget, shortcut budget, base seed, and each scene's name, file, object count and content
  hash. A folder holds the results of one setting only: running again with another budget,
  shortcut budget, seed or scene set is refused (use another folder); more runs or more
  planners extend it.
  A *variant* (``--variant NAME=PLANNER:field=value,...``) is a registered planner with some of its
  settings changed, run and reported beside the planners under its own NAME (an ablation); its
  definition is kept in ``config.json`` under ``variants``, and a folder refuses the same NAME
  with other changes.
* ``trials.jsonl`` — one JSON line per finished trial, appended (and flushed to disk) the moment
  it finishes, so an interrupted run loses nothing and a new one skips what is done. A record's
  ``plan_file`` and ``short_plan_file`` are its plans' paths relative to the folder (``plans/...``),
  or None when not saved.
* ``plans/`` — with ``save_plans`` (``rearrange bench --save-plans``), each trial's plan, solved or
  not, as a gzip-compressed plan file (``rearrangement-plan/1``, no search tree; :func:`planner.load_plan`
  reads it) named after the trial (``SCENE.PLANNER.RUN.plan.json.gz``), and its shortcut plan beside
  it (``.short.plan.json.gz``) when one was made. A plan file is complete before its record is
  written: a file that no record names is a trial that did not finish (a later run writes it again).
  Saving plans or not is no setting of the folder: a run may turn it on or off.

Seeds are paired: every planner gets the same seed for the same (scene, run), derived from the
base seed, so planners can be compared trial by trial.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
import re
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import RearrangementError
from ..util import atomic_write_text, code_version
from .pools import make_pool

if TYPE_CHECKING:
    from ..planning.types import Cancel, PlanResult

__all__ = ["BENCH_FORMAT", "PLANS_DIR", "Trial", "Variant", "load_trials", "parse_variant", "plan_trials", "run_bench",
           "run_trial", "summary_lines"]

BENCH_FORMAT = "rearrangement-bench/1"
PLANS_DIR = "plans"
"""The results folder's subfolder for the trials' plan files (with ``save_plans``)."""
_POLL = 0.2
"""How long, s, the runner waits for a trial to finish before it looks at ``cancel`` (and the progress bar) again."""


@dataclass(frozen=True)
class Trial:
    """One planner run on one scene: everything a worker needs, as plain values."""

    trial: str
    scene: str
    scene_file: str
    scene_text: str
    objects: int
    algorithm: str
    run: int
    seed: int
    budget: float
    shortcut_budget: float
    planner: str = ""
    """The registered planner that runs (``algorithm`` itself, unless ``algorithm`` names a variant)."""
    changes: str = ""
    """``field=value,...`` applied to the planner's default settings (a variant's; empty otherwise)."""
    plan_dir: str = ""
    """The folder (absolute) :func:`run_trial` writes the trial's plan files to; empty: none written."""


@dataclass(frozen=True)
class Variant:
    """A registered planner run with some of its default settings changed, reported under ``name``."""

    name: str
    planner: str
    changes: str
    """``field=value,...``, as :func:`planner.planning.settings.settings_with` reads it."""


def parse_variant(text: str) -> Variant:
    """``NAME=PLANNER:field=value,...`` as a :class:`Variant`, its changes checked against the planner's settings.

    Raises:
        RearrangementError: ``--variant <text>: ...`` for a malformed text, a name that is a registered
            planner's, an unknown planner or a setting it refuses.
    """
    import re

    from ..planning.registry import planner_info, planner_names
    from ..planning.settings import settings_with

    name, eq, rest = text.partition("=")
    planner, colon, changes = rest.partition(":")
    name, planner = name.strip(), planner.strip()
    if not eq or not colon or not re.fullmatch(r"[A-Za-z0-9_.+-]+", name) or not planner or not changes.strip():
        raise RearrangementError(f"--variant {text!r}: needs NAME=PLANNER:field=value,... "
                                 "(e.g. no_pushes=push_rrt:object_pushes=0)")
    if name in planner_names():
        raise RearrangementError(f"--variant {text!r}: {name!r} is a registered planner's name; choose another")
    check_algorithms([planner])
    settings_with(planner_info(planner).default_settings(), changes, where=f"--variant {name}:")
    return Variant(name, planner, changes.strip())


def _scene_hash(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _trial_seed(base: int, scene_index: int, run: int) -> int:
    return (base * 1_000_003 + scene_index * 1_009 + run) % (2**31 - 1)


def cpu_name() -> str:
    """The CPU's model name (from /proc/cpuinfo where there is one)."""
    import platform

    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _machine() -> str:
    import platform

    return f"{platform.node()}: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def _scenes(scenes_dir: Path) -> list[tuple[str, Path, str, int]]:
    from ..scene import load_scene

    if not scenes_dir.is_dir():
        raise RearrangementError(f"--scenes {scenes_dir}: no such folder")
    files = sorted(scenes_dir.glob("*.yaml"))
    if not files:
        raise RearrangementError(f"--scenes {scenes_dir}: no scene files (*.yaml) in the folder")
    out = []
    for f in files:
        scene = load_scene(f)  # a bad scene: one line naming the file and field
        out.append((scene.name, f, f.read_text(encoding="utf-8"), len(scene.objects)))
    return out


def check_algorithms(algorithms: Iterable[str]) -> tuple[str, ...]:
    algs = tuple(a.strip() for a in algorithms if a.strip())
    if not algs:
        raise RearrangementError("--algorithms: name at least one planner")
    from ..planning.registry import planner_names, planners

    known = {p.name: p for p in planners()}
    for a in algs:
        if a not in known:
            raise RearrangementError(f"--algorithms: unknown planner {a!r} (known: {', '.join(planner_names())})")
        if not known[a].available():
            raise RearrangementError(f"--algorithms {a}: {known[a].missing()}")
    return algs


def plan_trials(scenes_dir: str | Path, algorithms: Iterable[str], runs: int, budget: float, shortcut_budget: float,
                seed: int = 0, variants: Iterable[Variant] = ()) -> tuple[dict, list[Trial]]:
    """The configuration and every trial of a benchmark (scene-major, then run, then planner; variants last)."""
    if runs < 1:
        raise RearrangementError(f"--runs: needs at least 1, got {runs}")
    if not budget > 0:
        raise RearrangementError(f"--budget: needs a positive number of seconds, got {budget}")
    if shortcut_budget < 0:
        raise RearrangementError(f"--shortcut: needs a number of seconds >= 0, got {shortcut_budget}")
    variants, algorithms = tuple(variants), list(algorithms)
    algs = check_algorithms(algorithms) if algorithms or not variants else ()
    names = [v.name for v in variants]
    if len(set(names)) != len(names):
        raise RearrangementError(f"--variant: the name {next(n for n in names if names.count(n) > 1)!r} is given twice")
    scenes = _scenes(Path(scenes_dir))
    config = {
        "format": BENCH_FORMAT, "algorithms": list(algs) + names, "runs": int(runs), "budget": float(budget),
        "shortcut_budget": float(shortcut_budget), "seed": int(seed),
        "scenes": [{"name": n, "file": str(f), "objects": k, "hash": _scene_hash(t)} for n, f, t, k in scenes],
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    if variants:
        config["variants"] = {v.name: {"planner": v.planner, "changes": v.changes} for v in variants}
    runners = [(a, a, "") for a in algs] + [(v.name, v.planner, v.changes) for v in variants]
    trials = [Trial(f"{name}|{alg}|{run}", name, str(f), text, k, alg, run, _trial_seed(seed, i, run), float(budget),
                    float(shortcut_budget), planner, changes)
              for i, (name, f, text, k) in enumerate(scenes) for run in range(runs) for alg, planner, changes in runners]
    return config, trials


def run_trial(trial: Trial) -> dict:
    """Plan (and shortcut a solution); return the trial's result record. Never raises for planner errors.

    The scene is built into one :class:`~planner.planning.problem.PlanningProblem`, which the
    planner and the shortcutter share, with the paper's settings (no goal margin): this is the
    paper's experiment. With ``trial.plan_dir``, the plan (solved or not) and the shortcut plan are
    written there (gzip-compressed plan files, as the module's ``plans/`` tells); the record's
    ``plan_file`` and ``short_plan_file`` name them relative to the results folder (None when not
    written; a failed write is told in ``plan_error``).
    """
    from ..planning.problem import PlanningProblem
    from ..planning.registry import planner_info
    from ..planning.run import plan, shortcut
    from ..planning.settings import experiment_settings, settings_with
    from ..scene import parse_yaml, scene_from_dict

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    record: dict[str, Any] = {"trial": trial.trial, "scene": trial.scene, "objects": trial.objects,
                              "algorithm": trial.algorithm, "run": trial.run, "seed": trial.seed, "budget": trial.budget}
    if trial.changes:
        record.update(planner=trial.planner, changes=trial.changes)
    keys = ("path_length_joint", "path_length_hand", "object_displacement")
    try:
        scene = scene_from_dict(parse_yaml(trial.scene_text, trial.scene_file), source=trial.scene_file,
                                base_dir=Path(trial.scene_file).parent)
        planner = trial.planner or trial.algorithm
        info = planner_info(planner)
        # the paper's experiment's conditions, each planner with its own search settings (pc_rrt: PAPER_SETTINGS)
        own = settings_with(info.default_settings(), trial.changes, where=f"--variant {trial.algorithm}:")
        problem = PlanningProblem.for_algorithm(scene, planner, experiment_settings(own))
        result = plan(problem, planner, time_budget=trial.budget, seed=trial.seed, workers=1)   # one core a run
        stats = result.stats
        record.update(success=bool(result.success), reason=result.detail or result.reason.value,
                      plan_time=float(result.plan_time), iterations=stats.iterations, tree_size=stats.tree_size,
                      propagations=stats.propagations)
        for k in keys:
            record[k] = float(getattr(stats, k)) if result.success else None
        record.update({f"short_{k}": None for k in keys}, shortcut_time=None)
        record.update(plan_file=_save_plan(result, trial, ".plan.json.gz", record), short_plan_file=None)
        if result.success and trial.shortcut_budget > 0 and info.shortcuts and result.actions:
            started = time.perf_counter()
            short = shortcut(problem, result, time_budget=trial.shortcut_budget, seed=trial.seed)
            record["shortcut_time"] = time.perf_counter() - started
            for k in keys:
                record[f"short_{k}"] = float(getattr(short.stats, k))
            record["short_plan_file"] = _save_plan(short, trial, ".short.plan.json.gz", record)
    except RearrangementError as exc:
        record.update(success=False, reason=f"error: {exc}", plan_time=0.0, iterations=0, tree_size=0, propagations=0,
                      **{k: None for k in keys}, **{f"short_{k}": None for k in keys}, shortcut_time=None)
        record.setdefault("plan_file", None)  # a plan written before the error stays named
        record.setdefault("short_plan_file", None)
    record["machine"] = _machine()
    record["code"] = code_version()
    record["finished"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    return record


_PLAIN_NAME = re.compile(r"[a-z0-9_+-]{1,100}")


def _plan_stem(trial: Trial) -> str:
    """The trial's plan files' name without suffix: ``SCENE.PLANNER.RUN``, safe on any file system.

    A scene or planner name with other characters than ``a-z0-9_+-`` (or over 100) has them replaced by
    ``_`` and the name gets ``-`` and a hash of the trial id after the run, so that two trials never share a name
    (not even on a file system that ignores case).
    """
    parts = (trial.scene, trial.algorithm)
    if all(_PLAIN_NAME.fullmatch(p) for p in parts):
        return f"{trial.scene}.{trial.algorithm}.{trial.run}"
    safe = [re.sub(r"[^A-Za-z0-9_+-]", "_", p)[:100] for p in parts]
    return f"{safe[0]}.{safe[1]}.{trial.run}-{hashlib.sha256(trial.trial.encode()).hexdigest()[:12]}"


def _save_plan(result: PlanResult, trial: Trial, suffix: str, record: dict) -> str | None:
    """Write ``result`` into ``trial.plan_dir`` as a gzip-compressed plan file, synced to disk; return its path
    relative to the results folder.

    It is :func:`~planner.planning.plan_file.save_plan`'s file (never the search tree), so
    :func:`~planner.planning.plan_file.load_plan` reads it. None when ``trial.plan_dir`` is empty, or when the
    file cannot be written (a Dask worker without the folder, a full disk): the trial's result stands and
    ``record["plan_error"]`` says why. The folder is run_bench's, never made here (on a Dask worker it would
    be the worker's own disk).
    """
    if not trial.plan_dir:
        return None
    from ..planning.plan_file import save_plan

    path = Path(trial.plan_dir) / (_plan_stem(trial) + suffix)
    try:   # complete and on disk before the runner writes the record that names it
        save_plan(result, path, fsync=True)
    except (OSError, RearrangementError) as exc:
        record["plan_error"] = f"{path}: not written ({exc})"
        return None
    return f"{PLANS_DIR}/{path.name}"


def load_trials(out_dir: str | Path) -> tuple[list[dict], int]:
    """The finished trials in ``out_dir/trials.jsonl`` and how many unreadable lines were skipped."""
    path = Path(out_dir) / "trials.jsonl"
    if not path.exists():
        return [], 0
    records, bad = [], 0
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.strip():
            continue
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            bad += 1
    return records, bad


def _merge_config(out: Path, config: dict) -> dict:
    """Refuse results of another setting in ``out``; extend planners and runs; return the stored config."""
    path = out / "config.json"
    if not path.exists():
        return config
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError:
        raise RearrangementError(f"{path}: not valid JSON; move the folder away or choose another --out") from None
    if old.get("format") != BENCH_FORMAT:
        raise RearrangementError(f"{path}: format {old.get('format')!r}, not {BENCH_FORMAT!r}: choose another --out")
    for key, flag in (("budget", "--budget"), ("shortcut_budget", "--shortcut"), ("seed", "--seed")):
        if old.get(key) != config[key]:
            raise RearrangementError(f"{out}: holds results with {flag} {old.get(key)}, not {config[key]}: "
                                     "choose another --out (results of different settings are never mixed)")
    old_scenes = {s["name"]: s["hash"] for s in old.get("scenes", [])}
    new_scenes = {s["name"]: s["hash"] for s in config["scenes"]}
    if old_scenes != new_scenes:
        changed = sorted(set(old_scenes.items()) ^ set(new_scenes.items()))
        raise RearrangementError(f"{out}: holds results for another scene set (first difference: {changed[0][0]}): "
                                 "choose another --out")
    old_variants, new_variants = old.get("variants", {}), config.get("variants", {})
    for name, v in new_variants.items():
        if name in old_variants and old_variants[name] != v:
            raise RearrangementError(f"{out}: holds results of variant {name!r} as {old_variants[name]['planner']}:"
                                     f"{old_variants[name]['changes']}, not {v['planner']}:{v['changes']}: "
                                     "choose another name or --out")
        if name in old.get("algorithms", []) and name not in old_variants:
            raise RearrangementError(f"{out}: holds results of the planner {name!r}: choose another variant name")
    merged = dict(old)
    if old_variants or new_variants:
        merged["variants"] = {**old_variants, **new_variants}
    merged["algorithms"] = list(dict.fromkeys(old.get("algorithms", []) + config["algorithms"]))
    merged["runs"] = max(int(old.get("runs", 0)), config["runs"])
    return merged


def _write_config(out: Path, config: dict) -> None:
    atomic_write_text(out / "config.json", json.dumps(config, indent=1))


class _ProgressBar:
    """``done 12/280 · running 2 · left 266 · 5:10 elapsed · about 1:55:00 to go`` on one line."""

    def __init__(self, total: int, done: int, parallel: int, stream=sys.stderr) -> None:
        self.total, self.done, self.parallel, self.stream = total, done, max(1, parallel), stream
        self.started = time.perf_counter()
        self.finished_here = 0
        self.tty = stream.isatty()
        self.last = 0.0

    @staticmethod
    def _clock(seconds: float) -> str:
        s = round(seconds)
        return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"

    def show(self, running: int, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last < (0.5 if self.tty else 30.0):
            return
        self.last = now
        elapsed = now - self.started
        left = self.total - self.done
        eta = ""
        if self.finished_here:
            per = elapsed / self.finished_here
            eta = f" · about {self._clock(per * max(left - running, 0) + per * 0.5 * min(running, left))} to go"
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        line = (f"[{'#' * filled}{'.' * (width - filled)}] done {self.done}/{self.total} · running {running} · "
                f"left {left - running} · {self._clock(elapsed)} elapsed{eta}")
        self.stream.write(("\r" + line + "   ") if self.tty else line + "\n")
        self.stream.flush()


def run_bench(scenes_dir: str | Path, algorithms: Iterable[str], runs: int, budget: float, out_dir: str | Path, *,
              shortcut_budget: float = 5.0, seed: int = 0, executor: str = "local", scheduler: str | None = None,
              workers: int | None = None, progress: bool = True, variants: Iterable[Variant] = (),
              on_record: Callable[[dict], None] | None = None, cancel: Cancel | None = None,
              save_plans: bool = False) -> list[dict]:
    """Run every unfinished trial; append each result to ``out_dir/trials.jsonl`` as it finishes.

    Returns the records finished by this call. Everything that can be wrong with the input (no
    scenes, an unknown planner, an unreachable scheduler, results of other settings in
    ``out_dir``) raises :class:`RearrangementError` before anything is written.

    ``cancel`` (anything with ``is_set()``: a ``threading.Event``, a ``multiprocessing`` Event) stops the
    run within about a second of being set (it is looked at every 0.2 s): the running trials are ended
    (the local workers killed, the Dask futures cancelled), nothing is written for them, and the records
    finished so far are returned; the folder stays valid and a later run does the rest. ``save_plans``
    writes each trial's plans into ``out_dir/plans/`` (:func:`run_trial`); it is not one of the folder's
    settings, so it can differ from run to run.
    """
    config, trials = plan_trials(scenes_dir, algorithms, runs, budget, shortcut_budget, seed, variants)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise RearrangementError(f"--out {out}: exists and is not a folder")
    stored = _merge_config(out, config) if out.exists() else config
    done_ids = {r.get("trial") for r in load_trials(out)[0]}
    todo = [t for t in trials if t.trial not in done_ids]
    pool = make_pool(executor, scheduler, workers)  # may refuse: nothing written yet
    out.mkdir(parents=True, exist_ok=True)
    _write_config(out, stored)
    if save_plans:
        (out / PLANS_DIR).mkdir(exist_ok=True)
        todo = [replace(t, plan_dir=str((out / PLANS_DIR).resolve())) for t in todo]
    bar = _ProgressBar(len(trials), len(trials) - len(todo), pool.parallel) if progress else None
    stopped = cancel.is_set if cancel is not None else (lambda: False)
    finished: list[dict] = []
    pending: dict[Any, Trial] = {}
    queue = list(todo)
    results = out / "trials.jsonl"
    _end_torn_line(results)
    try:
        if not stopped():
            pool.start()
        with open(results, "a", encoding="utf-8") as fh:
            while (queue or pending) and not stopped():
                submitted = False
                while queue and len(pending) < pool.parallel:
                    t = queue.pop(0)
                    pending[pool.submit(run_trial, t)] = t
                    submitted = True
                if bar:
                    bar.show(len(pending), force=submitted)  # "running N" counts the refilled pool
                for handle in pool.wait_one(pending, timeout=_POLL):
                    pending.pop(handle)
                    record = pool.result(handle)
                    fh.write(json.dumps(record) + "\n")
                    fh.flush()
                    os.fsync(fh.fileno())
                    finished.append(record)
                    if on_record is not None:
                        on_record(record)
                    if bar:
                        bar.done += 1
                        bar.finished_here += 1
                        bar.show(len(pending), force=True)
    finally:
        # trials left: cancelled, or Ctrl-C, SIGTERM (the CLI makes it Ctrl-C) or an error: end the running ones
        pool.close(interrupted=bool(queue or pending))
        if bar and bar.tty:
            sys.stderr.write("\n")
    return finished


def _end_torn_line(results: Path) -> None:
    """End a last line of ``results`` that an interrupted write left half written, so that it stays one unreadable line."""
    if results.exists() and results.stat().st_size:
        with open(results, "rb") as fh:
            fh.seek(-1, os.SEEK_END)
            torn = fh.read(1) != b"\n"
        if torn:
            with open(results, "a", encoding="utf-8") as fh:
                fh.write("\n")


def summary_lines(records: list[dict]) -> list[str]:
    """A few lines: per planner (:func:`~planner.experiments.report.planner_summaries`), trials, solved %, and the
    median plan time of the solved (s)."""
    from .report import planner_summaries

    lines = []
    for s in planner_summaries(records):
        med = s.median_plan_time if s.median_plan_time is not None else math.nan
        lines.append(f"{s.algorithm:11s} {s.trials:4d} trials  {100 * s.success:5.1f}% solved  median plan time "
                     f"{med:6.2f} s")
    return lines
