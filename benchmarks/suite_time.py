"""The test suite's time at two commits, side by side: each checkout's suite on one core, both at once.

The machines here are shared and their speed drifts between sessions by a factor of three or more,
so a suite time measured on another day is no baseline. This script checks out ``--base`` and
``--head`` into temporary git worktrees (each with a cold ``__pycache__``, so every compile cache is
built as on a fresh clone), and runs both suites at the same time, one pytest process each (``-n 1``
where the checkout's configuration uses pytest-xdist, otherwise pytest's own single process). The
two share the machine equally, so the ratio of their wall times is the figure; both absolute times
are printed too. Each run uses this interpreter's environment with the checkout first on
``PYTHONPATH``, so the environment must hold both checkouts' test dependencies. Usage::

    .venv/bin/python benchmarks/suite_time.py --base 1f0340e --head HEAD [--out results/suite_time.json] [pytest arguments]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from _machine import describe  # noqa: E402

SUMMARY = re.compile(r"(?:(\d+) failed, )?(\d+) passed")
PYTEST_SECONDS = re.compile(r" in ([0-9.]+)s")


def _rev(rev: str) -> str:
    return subprocess.run(["git", "rev-parse", "--short", rev], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.strip()


def _start(checkout: Path, log: Path, extra: list[str]) -> subprocess.Popen:
    config = (checkout / "pyproject.toml").read_text()
    xdist = "xdist" in config and "-n auto" in config
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *(["-n", "1"] if xdist else []), *extra]
    env = dict(os.environ, PYTHONPATH=str(checkout), OPENBLAS_NUM_THREADS="1")
    return subprocess.Popen(command, cwd=checkout, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", required=True, help="the commit to compare against")
    parser.add_argument("--head", default="HEAD", help="the commit measured (default HEAD)")
    parser.add_argument("--out", type=Path, help="write the figures to this JSON file")
    args, extra = parser.parse_known_args(argv)
    revs = {"base": _rev(args.base), "head": _rev(args.head)}
    with tempfile.TemporaryDirectory(prefix="suite-time-") as tmp:
        runs = {}
        try:
            for name, rev in revs.items():
                checkout = Path(tmp) / name
                subprocess.run(["git", "worktree", "add", "--detach", "-q", str(checkout), rev], cwd=ROOT, check=True)
                runs[name] = (_start(checkout, Path(tmp) / f"{name}.log", extra), time.monotonic())
            ended: dict[str, float] = {}
            while len(ended) < len(runs):
                for name, (proc, _) in runs.items():
                    if name not in ended and proc.poll() is not None:
                        ended[name] = time.monotonic()
                time.sleep(1.0)
            results = {}
            for name, (proc, started) in runs.items():
                elapsed = ended[name] - started
                tail = (Path(tmp) / f"{name}.log").read_text().strip().splitlines()[-1:]
                found = SUMMARY.search(tail[0]) if tail else None
                pytest_s = PYTEST_SECONDS.search(tail[0]) if tail else None
                results[name] = {"commit": revs[name], "seconds": round(elapsed, 1), "exit": proc.returncode,
                                 "pytest_seconds": float(pytest_s.group(1)) if pytest_s else None,
                                 "passed": int(found.group(2)) if found else None,
                                 "failed": int(found.group(1) or 0) if found else None, "summary": tail[0] if tail else ""}
                print(f"{name} {revs[name]}: {elapsed / 60:.1f} min, {results[name]['summary']}", flush=True)
        finally:
            for proc, _ in runs.values():
                if proc.poll() is None:
                    proc.terminate()
            for name in runs:
                subprocess.run(["git", "worktree", "remove", "--force", str(Path(tmp) / name)], cwd=ROOT, check=False)
    ratio = results["head"]["seconds"] / results["base"]["seconds"]
    print(f"head / base: {ratio:.2f} of wall time, each from its start to its own end (machine: {describe()})")
    if args.out:
        args.out.write_text(json.dumps({"machine": describe(), "ratio": round(ratio, 3), **results}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
