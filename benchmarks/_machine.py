"""Shared by the benchmarks: a one-line description of the machine, and median timing."""

from __future__ import annotations

import os
import platform
import statistics
import time
from typing import Callable


def describe() -> str:
    from planner.experiments.bench import cpu_name

    return f"{cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()} {platform.release()}"


def median_seconds(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls (the machines are shared and noisy)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
