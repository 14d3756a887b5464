"""How robust is a plan? Replays in the planner's own physics under sampled perturbations.

Koval et al. (IROS 2015) pick the most robust of several candidate plans by simulated rollouts.
Here a rollout follows the plan's joint trajectory (open-loop, as an execution does) from a perturbed
start in the planner's quasistatic physics: each object's friction (table and contact alike) and mass
scaled, its start position moved, by one draw of :func:`~.mujoco.draw_perturbation` — the very draw
MuJoCo trial ``i`` meets for the same perturbation and seed, so estimates and executions compare
trial by trial. Each rollout also draws every object's support pressure (uniform, rim or corners, the
scene format's models: :func:`draw_pressures`): the planner's physics assumes one, the world (MuJoCo's
contacts, a real table) follows none of them exactly, and a plan that only works under the assumed one
is fragile: drawing the pressure makes the estimate rank plans by their MuJoCo open-loop success far
better than replaying them under the assumed pressure alone (``benchmarks/closed_loop.py``). A rollout succeeds
when the goal object ends inside the goal region (its full radius, as executions are judged); steps
the planner would refuse do not stop it (see :func:`rollout_succeeds`).

:func:`estimate_robustness` gives the share of successes with its 95% Wilson interval;
:func:`most_robust` spends a rollout budget over candidates by *successive rejects* (Audibert &
Bubeck 2010, the rule Koval et al. use): phase by phase every remaining candidate is replayed a
little more and the worst is dropped, so the rollouts go where the choice is still open. Needs no
MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..errors import RearrangementError
from ..planning.problem import PlanningProblem
from ..planning.registry import planner_info
from ..physics import PushingModel, SupportLoad
from ..planning.types import PlanResult, RobustnessStats
from ..scene import PRESSURES, ObjectGoal, Scene
from .settings import STANDARD_PERTURBATION, Perturbation
from .simulation import PerturbationDraw
from .trials import draw_perturbation

__all__ = [
    "CandidateChoice",
    "choose_robust_plan",
    "draw_pressures",
    "estimate_robustness",
    "most_robust",
    "perturbation_text",
    "perturbed_scene",
    "rollout_succeeds",
    "with_robustness",
]


def perturbation_text(p: Perturbation, pressures: Sequence[str] = ()) -> str:
    """The ``--perturb`` text of ``p`` (``friction=0.2,mass=0.2,pose=0.005``), with ``,pressure=uniform|rim|corners``
    when rollouts draw the support pressure from ``pressures``."""
    text = f"friction={p.friction:g},mass={p.mass:g},pose={p.pose:g}"
    return text + (f",pressure={'|'.join(pressures)}" if pressures else "")


def draw_pressures(scene: Scene, pressures: Sequence[str], seed: int | None, rollout: int) -> tuple[str, ...]:
    """Each object's support pressure in rollout ``rollout``: drawn uniformly from ``pressures``
    (``numpy.random.default_rng([seed, rollout, 1])``: a stream of its own, so the perturbation draws stay
    MuJoCo's); each object's own when ``pressures`` is empty."""
    if not pressures:
        return tuple(o.pressure for o in scene.objects)
    _check_pressures(pressures)
    rng = np.random.default_rng(None if seed is None else [seed, rollout, 1])
    return tuple(pressures[int(k)] for k in rng.integers(len(pressures), size=len(scene.objects)))


def _check_pressures(pressures: Sequence[str]) -> None:
    """Raise a one-line :class:`RearrangementError` for a pressure model the scene format does not know."""
    unknown = [p for p in pressures if p not in PRESSURES]
    if unknown:
        raise RearrangementError(f"pressure models: {unknown[0]!r} is not one of {', '.join(PRESSURES)}")


def perturbed_scene(scene: Scene, draw: PerturbationDraw, pressures: Sequence[str] | None = None) -> Scene:
    """``scene`` with each object's frictions and mass scaled and its start pose moved as ``draw`` says, and its
    support pressure ``pressures[i]`` (default: its own)."""
    own = [o.pressure for o in scene.objects] if pressures is None else pressures
    objects = tuple(replace(o, friction=o.friction * float(draw.friction[i]),
                            contact_friction=o.contact_friction * float(draw.friction[i]),
                            mass=o.mass * float(draw.mass[i]),
                            pose=tuple(float(v) for v in np.asarray(o.pose, dtype=float) + draw.offset[i]),
                            pressure=own[i])
                    for i, o in enumerate(scene.objects))
    return replace(scene, objects=objects)


def _problem_for(plan: PlanResult, scene: Scene, support_load: SupportLoad | None = None) -> PlanningProblem:
    info = planner_info(plan.algorithm)
    if not info.replays:
        raise RearrangementError(f"a {plan.algorithm} plan holds no actions to re-propagate: its robustness "
                                 "cannot be estimated by replays")
    if plan.unavailable or support_load is None or plan.settings.physics.support_load == support_load:
        return PlanningProblem.for_plan(plan, scene)
    settings = replace(plan.settings, physics=replace(plan.settings.physics, support_load=support_load))
    return PlanningProblem.for_algorithm(scene, plan.algorithm, settings)


def rollout_succeeds(plan: PlanResult, draw: PerturbationDraw, pressures: Sequence[str] | None = None,
                     support_load: SupportLoad | None = None, base: PlanningProblem | None = None) -> bool:
    """Whether the goal object ends inside the goal region (full radius) when the plan's joint trajectory is
    followed step by step from the start perturbed by ``draw``, in the planner's physics, each object's
    support pressure ``pressures[i]`` (default: its own); ``support_load``: the physics' support load in place of
    the plan's own (None: the plan's). ``base``: the plan's problem under those physics, already built (its
    collision world is shared: a perturbation changes no geometry).

    As in an execution, the arm follows its recorded configurations whatever the objects do: a step the
    planner would refuse (a penetration left behind, an object over the edge) carries on from the poses
    it computed, and one that cannot move anything (a link pressing from above, a jam) leaves them.
    """
    scene = perturbed_scene(plan.scene, draw, pressures)
    if base is not None and base.search_scene is base.scene:
        physics = PushingModel(scene, base.world, base.settings.physics)
        to_search = to_scene = np.asarray
    else:
        problem = _problem_for(plan, scene, support_load)
        physics, to_search, to_scene = problem.physics, problem.to_search, problem.to_scene
    poses = to_search(scene.start_poses())
    qs = np.array([s.q for s in plan.states], dtype=float)
    engine = physics.engine
    if engine is not None:   # the whole path in one call, carrying on as below
        rollout = engine.follow(qs, poses, carry_on=True)
        if len(rollout.poses):
            poses = rollout.poses[-1]
    else:
        step = physics.step
        for q_prev, q in zip(qs[:-1], qs[1:]):
            result = step(q_prev, q, poses)
            if result.valid:
                poses = result.poses
            elif result.attempted is not None:
                poses = result.attempted
    goal = scene.goal
    assert isinstance(goal, ObjectGoal)
    final = to_scene(poses)
    gi = scene.object_index(goal.object)
    return bool(math.hypot(*(final[gi, :2] - np.asarray(goal.position))) <= goal.radius)


def _check(plan: PlanResult, samples: int) -> None:
    if not (isinstance(samples, int) and not isinstance(samples, bool) and samples >= 1):
        raise RearrangementError(f"--samples: needs a whole number >= 1, got {samples!r}")
    if not plan.success or not plan.states:
        raise RearrangementError("the plan does not reach its goal: there is no robustness to estimate")
    if not isinstance(plan.scene.goal, ObjectGoal):
        raise RearrangementError("robustness is judged for object goals only (the goal names an object and a region)")


def _stats(successes: int, samples: int, perturbation: Perturbation, seed: int | None,
           pressures: Sequence[str]) -> RobustnessStats:
    from ..experiments.report.stats import wilson_interval

    lo, hi = wilson_interval(successes, samples)
    return RobustnessStats(samples, successes, successes / samples, float(lo), float(hi),
                           perturbation_text(perturbation, pressures), seed)


def estimate_robustness(plan: PlanResult, samples: int = 20, *, perturbation: Perturbation = STANDARD_PERTURBATION,
                        seed: int | None = 0, pressures: Sequence[str] = PRESSURES,
                        progress: Callable[[int, bool], None] | None = None,
                        support_load: SupportLoad | None = None) -> RobustnessStats:
    """The plan's estimated chance of success: ``samples`` rollouts, draw ``i`` for rollout ``i``.

    ``pressures``: the support pressure models each rollout draws each object's from (:func:`draw_pressures`);
    ``()``: each object's own (the estimate before the draw). ``progress(i, success)`` after each rollout.
    ``support_load``: the rollouts' support load in place of the plan's own physics' (None: the plan's).
    Raises :class:`RearrangementError` (one line) for a sample count below 1, an unsolved plan, a plan
    without actions to replay, an arm goal, or an unknown pressure model.
    """
    _check(plan, samples)
    m = len(plan.scene.objects)
    _check_pressures(pressures)
    successes = 0
    base = _problem_for(plan, plan.scene, support_load)
    for i in range(samples):
        ok = rollout_succeeds(plan, draw_perturbation(perturbation, m, seed, i),
                              draw_pressures(plan.scene, pressures, seed, i), support_load, base)
        successes += ok
        if progress is not None:
            progress(i, ok)
    return _stats(successes, samples, perturbation, seed, pressures)


@dataclass(frozen=True)
class CandidateChoice:
    """What :func:`most_robust` chose: the index of the chosen plan and every candidate's estimate (rollouts spent on it)."""

    chosen: int
    estimates: tuple[RobustnessStats, ...]


def most_robust(plans: Sequence[PlanResult], budget: int, *, perturbation: Perturbation = STANDARD_PERTURBATION,
                seed: int | None = 0, pressures: Sequence[str] = PRESSURES,
                progress: Callable[[int, int, bool], None] | None = None) -> CandidateChoice:
    """Choose the most robust of ``plans`` with at most ``budget`` rollouts in all, by successive rejects.

    With K candidates, phase k (1 ≤ k < K) brings every remaining candidate to
    ``n_k = ceil((budget − K) / (loḡK · (K + 1 − k)))`` rollouts (``loḡK = 1/2 + Σ_{i=2..K} 1/i``) and drops
    the one with the fewest successes per rollout (ties: the later candidate); the last one standing
    is chosen. Candidate c's j-th rollout meets draw j (and pressure draw j), for every c (common random
    numbers: the candidates are compared on the same worlds). ``progress(candidate, rollout, success)``.
    """
    K = len(plans)
    if K == 0:
        raise RearrangementError("--candidates: needs at least one solved plan to choose from")
    for p in plans:
        _check(p, max(1, budget))
    _check_pressures(pressures)
    if not (isinstance(budget, int) and budget >= K):
        raise RearrangementError(f"robustness budget: needs at least one rollout per candidate ({K}), got {budget!r}")
    m = len(plans[0].scene.objects)
    done = [0] * K
    wins = [0] * K
    alive = list(range(K))

    bases: dict[int, PlanningProblem] = {}

    def replay_to(c: int, n: int) -> None:
        if c not in bases:
            bases[c] = _problem_for(plans[c], plans[c].scene)
        while done[c] < n:
            ok = rollout_succeeds(plans[c], draw_perturbation(perturbation, m, seed, done[c]),
                                  draw_pressures(plans[c].scene, pressures, seed, done[c]), base=bases[c])
            if progress is not None:
                progress(c, done[c], ok)
            wins[c] += ok
            done[c] += 1

    if K == 1:
        replay_to(0, budget)
    log_bar = 0.5 + sum(1.0 / i for i in range(2, K + 1))
    for k in range(1, K):
        n_k = max(1, math.ceil((budget - K) / (log_bar * (K + 1 - k))))
        for c in alive:
            replay_to(c, n_k)
        worst = min(reversed(alive), key=lambda c: wins[c] / done[c])
        alive.remove(worst)
    estimates = tuple(_stats(wins[c], max(1, done[c]), perturbation, seed, pressures) if done[c] else
                      RobustnessStats(0, 0, math.nan, 0.0, 1.0, perturbation_text(perturbation, pressures), seed)
                      for c in range(K))
    return CandidateChoice(alive[0], estimates)


def with_robustness(plan: PlanResult, robustness: RobustnessStats, **planner_entries) -> PlanResult:
    """``plan`` with its statistics carrying ``robustness`` (and any extra planner entries)."""
    stats = replace(plan.stats, robustness=robustness, planner={**plan.stats.planner, **planner_entries})
    return replace(plan, stats=stats)


def choose_robust_plan(candidates: Sequence[PlanResult], samples: int, *,
                       perturbation: Perturbation = STANDARD_PERTURBATION, seed: int | None = 0,
                       pressures: Sequence[str] = PRESSURES,
                       progress: Callable[[int, int, bool], None] | None = None) -> PlanResult:
    """The most robust of the solved ``candidates`` (``samples`` rollouts per candidate on average, by
    successive rejects), its statistics carrying its estimate and how many candidates there were; the
    first candidate unchanged when none solved."""
    solved = [c for c in candidates if c.success]
    if not solved:
        return candidates[0]
    if len(solved) == 1:
        estimate = estimate_robustness(solved[0], samples, perturbation=perturbation, seed=seed, pressures=pressures,
                                       progress=None if progress is None else (lambda i, ok: progress(0, i, ok)))
        return with_robustness(solved[0], estimate, candidates=len(candidates), candidates_solved=1)
    choice = most_robust(solved, samples * len(solved), perturbation=perturbation, seed=seed, pressures=pressures,
                         progress=progress)
    return with_robustness(solved[choice.chosen], choice.estimates[choice.chosen], candidates=len(candidates),
                           candidates_solved=len(solved),
                           candidate_estimates=[None if math.isnan(e.estimate) else e.estimate for e in choice.estimates])
