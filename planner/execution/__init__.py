"""Executing plans under fuller physics: MuJoCo (the paper used a real robot).

:mod:`.settings` (how plans are followed and corrected), :mod:`.mjcf` (the model's text), :mod:`.simulation`
(the model stepped, the servos' reference), :mod:`.open_loop` and :mod:`.closed_loop` (the two ways to follow a
plan), :mod:`.trials` (perturbed trials and their verdicts), :mod:`.robustness` (the planner's own estimate of
how often a plan survives a perturbation).
"""

from .closed_loop import ClosedLoop, Correction, CorrectionKind, Corrections
from .settings import (STANDARD_PERTURBATION, ClosedLoopSettings, ExecutionSettings, Perturbation, Simulator,
                       parse_perturbation)
from .simulation import Failure, PerturbationDraw, Simulation, require_mujoco
from .trials import (
           TrialResult,
           divergence,
           draw_perturbation,
           execute_closed_loop,
           execute_plan,
           executed_plan,
           run_trials,
)

__all__ = ["STANDARD_PERTURBATION", "ClosedLoop", "ClosedLoopSettings", "Correction", "CorrectionKind", "Corrections",
           "ExecutionSettings", "Failure", "Perturbation", "PerturbationDraw", "Simulation", "TrialResult", "divergence",
           "draw_perturbation", "execute_closed_loop", "execute_plan", "executed_plan", "parse_perturbation",
           "require_mujoco", "run_trials", "Simulator"]
