"""Open-loop execution: follow a plan's joint trajectory in MuJoCo with no feedback, as the paper ran its plans.

The servos track the plan's piecewise-linear joint path (stretched by the execution's slowdown, slowly
enough to be quasistatic), then hold its last configuration for ``settle`` seconds. Whether the goal
object ends in the goal region is judged by :mod:`.trials`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..planning.types import PlanResult
from .settings import SAMPLE_PERIOD, ExecutionSettings
from .simulation import Reference, Run, Simulation

__all__ = ["follow_open_loop"]


def follow_open_loop(plan: PlanResult, sim: Simulation, settings: ExecutionSettings,
                     progress: Callable[[float], None] | None = None) -> Run:
    """Step ``sim`` along ``plan``'s joint trajectory to its end and ``settings.settle`` s beyond; return the run.

    ``progress(fraction)`` is called about every 50 ms of simulated time.
    """
    ref = Reference(plan, 0.0, settings.slowdown)
    duration = ref.end + settings.settle
    n_steps = math.ceil(duration / settings.timestep)
    tracking = np.empty(n_steps)
    trajectory = [sim.sample(settings.slowdown)]
    every = max(1, round(SAMPLE_PERIOD / settings.timestep))
    for k in range(n_steps):
        t = k * settings.timestep
        q_ref, qd_ref = ref.at(t, settings.velocity_blend)
        tracking[k] = sim.step(q_ref, qd_ref)
        if k % every == 0:
            trajectory.append(sim.sample(settings.slowdown))
            if progress is not None:
                progress(t / duration)
    return Run(trajectory, tracking, sim.poses(), np.asarray(plan.states[-1].poses, dtype=float))
