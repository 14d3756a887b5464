"""Planning for the physics one is unsure of: ``robust_push_rrt``.

A plan is followed open-loop in a world whose friction, support pressure and object poses are never quite the
planner's. ``robust_push_rrt`` is ``push_rrt`` on the corrected contact model (the push's moment on the supports,
:mod:`planner.physics.support_load`) that keeps searching until its path holds across sampled models:

* at the start it draws ``robust_models`` physics models of the scene (:class:`SampledModels`): every object's
  friction coefficients (table and contact) scaled within ± ``robust_friction``, its support pressure drawn from
  uniform, rim and corners, its start position moved within ± ``robust_pose``. They share the problem's
  collision world; each has its own compiled engine;
* an extension that moves the goal object is rolled out from its parent's state in every model, and refused when
  one model leaves the goal object more than ``robust_spread`` (1 cm) from where the nominal model does: pushes
  whose outcome the uncertain physics scatters (a box spun on the paddle's corner) are not grown;
* when the search reaches the goal, the path's joint trajectory is rolled out in every model (one engine call
  each, carrying on through steps the planner would refuse, as an execution does); the share whose goal object
  ends inside the goal region (its full radius, as executions are judged) is the path's robustness;
* a path with at least ``robust_accept`` of the models is the plan; a weaker one is kept as the best so far and
  the search goes on, for at most ``robust_patience`` times the iterations the first path took (then the best
  found is the plan, its robustness in its statistics).

The rollouts stand in for the perturbed worlds a plan meets in MuJoCo (:mod:`planner.execution.robustness` draws
the same kinds of perturbation). Measured on the shipped scenes: see the benchmark pages.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..physics import PushingModel
from ..scene import PRESSURES, ObjectGoal, Scene
from .problem import PlanningProblem
from .propagation import Propagation, PropagationEnd
from .types import StopReason

__all__ = ["AnyPath", "RobustGoal", "SampledModels", "ROBUST_SEED", "goal_test"]

ROBUST_SEED = 0x5EED
"""The second word of the models' random stream, ``default_rng([seed, ROBUST_SEED])``: their draws do not take from
the search's own stream, so the search with robustness off draws what ``push_rrt`` draws."""


class SampledModels:
    """``count`` physics models of ``problem``'s scene drawn from ``seed``, and the share of them in which a joint path
    reaches the goal."""

    def __init__(self, problem: PlanningProblem, count: int, friction: float, pose: float, seed: int | None) -> None:
        self.problem = problem
        rng = np.random.default_rng(None if seed is None else [seed, ROBUST_SEED])
        scene: Scene = problem.search_scene
        m = len(scene.objects)
        self.models: list[PushingModel] = []
        self.offsets: list[np.ndarray] = []
        for _ in range(count):
            scales = rng.uniform(1.0 - friction, 1.0 + friction, size=m)
            pressures = rng.integers(len(PRESSURES), size=m)
            offsets = np.zeros((m, 3))
            offsets[:, :2] = rng.uniform(-pose, pose, size=(m, 2))
            objects = tuple(replace(o, friction=o.friction * float(s), contact_friction=o.contact_friction * float(s),
                                    pressure=PRESSURES[int(k)])
                            for o, s, k in zip(scene.objects, scales, pressures))
            self.models.append(PushingModel(replace(scene, objects=objects), problem.world, problem.settings.physics))
            self.offsets.append(offsets)

    def success_rate(self, qs: np.ndarray) -> float:
        """The share of the models in which following the joint path ``qs`` (n + 1, nq) from the (perturbed) start
        leaves the goal object inside the goal region (its full radius)."""
        problem = self.problem
        goal = problem.scene.goal
        if not isinstance(goal, ObjectGoal) or problem.goal_index is None:
            return 1.0
        gi = problem.goal_index
        start = problem.start.poses
        hits = 0
        for model, offsets in zip(self.models, self.offsets):
            poses = start + offsets
            engine = model.engine
            if engine is not None:
                rollout = engine.follow(qs, poses, carry_on=True)
                final = rollout.poses[-1] if len(rollout.poses) else poses
            else:
                final = poses
                for q0, q1 in zip(qs[:-1], qs[1:]):
                    result = model.step(q0, q1, final)
                    final = result.poses if result.valid else (result.attempted if result.attempted is not None
                                                                else final)
            hits += math.hypot(final[gi, 0] - goal.position[0], final[gi, 1] - goal.position[1]) <= goal.radius
        return hits / len(self.models)


class AnyPath:
    """The goal test of a search without robustness: the first path to the goal is the plan."""

    def checked(self, parent: int, prop: Propagation) -> Propagation:
        """``prop`` (an extension from tree node ``parent``) as the search keeps it."""
        return prop

    def accepted(self, node: int) -> int:
        """``node`` when the path to it (in the goal region) is the plan, else -1."""
        return node

    def out_of_patience(self) -> StopReason | None:
        """SOLVED when the search should stop and return the best path it has, else None."""
        return None

    def settled(self, goal_node: int, reason: StopReason) -> tuple[int, StopReason]:
        """The plan's node and the stop reason once the search has stopped."""
        return goal_node, reason

    def stats(self) -> dict[str, object]:
        return {}


class RobustGoal(AnyPath):
    """The robust search's goal test (``robust_push_rrt``): a path to the goal is the plan when it reaches the goal
    in ``robust_accept`` of the sampled models; else the most robust so far is kept, and the search gives up looking
    for better ``robust_patience`` times the first path's iterations after it (iterations, not seconds: the same
    seed gives the same plan on any machine). With ``robust_spread``, extensions that move the goal object must
    land it alike in every model."""

    def __init__(self, problem: PlanningProblem, search, tree) -> None:
        s = problem.settings
        self.models = SampledModels(problem, s.robust_models, s.robust_friction, s.robust_pose, search.seed)
        self.search, self.tree, self.dt = search, tree, problem.propagator.dt
        self.accept, self.patience, self.spread = s.robust_accept, s.robust_patience, s.robust_spread
        self.spread_models = self.models.models[:s.robust_spread_models or None]
        self.goal_index = gi = problem.goal_index
        # The objects whose landing the spread rule compares: every one, or the goal object's alone.
        self.watched = slice(None) if s.robust_spread_all else slice(gi, gi + 1)
        self.best, self.best_rate, self.checks = -1, -1.0, 0
        self.extension_checks = self.scattered = 0
        self.first: int | None = None   # the search's iterations when the first path reached the goal

    def checked(self, parent: int, prop: Propagation) -> Propagation:
        if prop.steps and not self.consistent(parent, prop):
            return Propagation([], prop.time, PropagationEnd.INVALID, "the sampled models scatter its outcome")
        return prop

    def consistent(self, parent: int, prop: Propagation) -> bool:
        """Whether an extension from ``parent`` lands the goal object alike in every sampled model: True when it does
        not move it, or when ``robust_spread`` is 0; else its steps are rolled out from ``parent``'s state in each
        model (the first ``robust_spread_models`` of them, when set), and the goal object's final positions must lie
        within ``robust_spread`` of the nominal one. With ``robust_spread_all``, an extension that moves any object
        is checked, and every object's final position must lie within ``robust_spread`` of its nominal one."""
        final = prop.steps[-1].poses          # (m, 3): x, y in m, θ in rad
        start = self.tree.poses[parent]
        watched = self.watched
        if self.spread <= 0.0 or np.array_equal(final[watched], start[watched]):
            return True
        qs = np.array([self.tree.q[parent]] + [s.q for s in prop.steps])
        self.extension_checks += 1
        for model in self.spread_models:
            rollout = model.engine.follow(qs, start, carry_on=True) if model.engine is not None else None
            got = rollout.poses[-1] if rollout is not None and len(rollout.poses) else start
            miss = np.hypot(got[watched, 0] - final[watched, 0], got[watched, 1] - final[watched, 1])
            if float(miss.max()) > self.spread:
                self.scattered += 1
                return False
        return True

    def accepted(self, node: int) -> int:
        states, _ = self.tree.path_to(node, self.dt)
        rate = self.models.success_rate(np.array([s.q for s in states]))
        self.checks += 1
        if self.first is None:
            self.first = self.search.iterations
        if rate > self.best_rate:
            self.best, self.best_rate = node, rate
        return node if rate >= self.accept else -1

    def out_of_patience(self) -> StopReason | None:
        if self.first is not None and self.search.iterations > self.first * (1.0 + self.patience):
            return StopReason.SOLVED
        return None

    def settled(self, goal_node: int, reason: StopReason) -> tuple[int, StopReason]:
        if goal_node < 0 and self.best >= 0:   # the most robust path found reaches the goal
            return self.best, StopReason.SOLVED
        return goal_node, reason

    def stats(self) -> dict[str, object]:
        return {"robust_models": len(self.models.models), "robust_checks": self.checks,
                "robust_rate": None if self.best < 0 else self.best_rate,
                "robust_extension_checks": self.extension_checks, "robust_scattered": self.scattered}


def goal_test(problem: PlanningProblem, search, tree) -> AnyPath:
    """The search's goal test: :class:`RobustGoal` when its settings sample models (and the goal names an object),
    else :class:`AnyPath`."""
    if problem.settings.robust_models > 0 and problem.goal_index is not None:
        return RobustGoal(problem, search, tree)
    return AnyPath()


from .registry import PlannerInfo, register  # noqa: E402  (after the classes plan_rrt uses)
from .rrt import plan_rrt  # noqa: E402
from .settings import ROBUST_PUSH_RRT_SETTINGS  # noqa: E402

register(PlannerInfo("robust_push_rrt", "Robust Push-RRT", "Push-RRT on the push-moment contact model whose pushes and "
                     "path must hold across sampled frictions, pressures and poses (robust.py)", color="#8c564b",
                     settings=ROBUST_PUSH_RRT_SETTINGS), plan_rrt)
