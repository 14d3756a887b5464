r"""``ompl_rrt``: OMPL's control-based RRT (``ompl.control.RRT``) on our physics.

A peer of :func:`planner.planning.rrt.plan_rrt` for comparison: the search is OMPL's own (its sampler,
its nearest-neighbour structure (GNAT), its extension loop), every physics step is ours. The
same scene, seed and settings go in; a :class:`~planner.planning.types.PlanResult` of the same shape comes
out, with ``algorithm="ompl_rrt"``, and it replays bit for bit with :func:`planner.replay`.

How the problem maps to OMPL (``ompl`` 2.0.1, nanobind bindings):

* **State space**: a ``CompoundStateSpace`` of the arm's joints (``RealVectorStateSpace`` within
  the joint limits, weight ``settings.weight_arm``), one ``SE2StateSpace`` per object (its x, y
  within the table rectangle; weight ``settings.weight_object``, the goal object
  ``settings.weight_goal_object``; the SE2 space's own SO2 weight set to ``settings.angle_scale``)
  and one weight-0 ``RealVectorStateSpace`` holding each object's *unwrapped* heading. The
  physics does not wrap headings and OMPL's SO2 metric needs them in [-π, π]: the SE2 yaw is the
  wrapped copy for the metric, the hidden one is what the physics continues from, so every step
  starts from exactly the doubles the previous one produced.
* **Metric**: ``w_q‖Δq‖ + Σ_i w_i (‖Δxy_i‖ + s_θ|Δθ_i|)``. Ours is
  ``w_q‖Δq‖ + Σ_i w_i √(‖Δxy_i‖² + (s_θΔθ_i)²)``: OMPL sums a compound's parts, so per object the
  position and heading terms add instead of combining in a square root (equal when only one of
  them changes, at most √2 apart).
* **Controls**: a ``RealVectorControlSpace`` of ``(u, α, ω_z, z_1 … z_n)``, drawn uniformly in a
  box by OMPL: ``u ∈ [0, 1]``, ``α ∈ [-π, π]`` give the hand velocity
  ``max_speed·√u·(cos α, sin α)``, uniform on the speed disc exactly as
  :meth:`~planner.planning.propagation.Propagator.sample_action` draws it (no rejection, no scaling);
  ``ω_z`` within ``±max_yaw_rate``, ``z`` within ``±nullspace`` per joint.
* **Propagation**: OMPL's propagation step is our physics step (``Propagator.dt``); the state
  propagator is a plain Python function running one step of Alg. 2
  (:meth:`~planner.planning.propagation.Propagator.next_configuration` then
  :meth:`~planner.physics.PushingModel.step`) — exactly the loop body of
  :meth:`~planner.planning.propagation.Propagator.propagate`. Control durations are whole steps between
  ``round(duration_min / dt)`` and ``round(duration_max / dt)`` (5–30 steps by default), drawn
  uniformly by OMPL (ours draws a continuous duration and rounds it: the end counts have half
  the weight there).
* **Validity**: a step whose projection fails or whose physics is invalid (collision, jam,
  pressing from above, an object off the table) marks its result state invalid, so OMPL's
  ``propagateWhileValid`` stops there; any other state OMPL asks about (the start) goes to
  :meth:`~planner.collision.CollisionWorld.is_valid`. A state in the goal region cannot be
  propagated further either, so a motion that reaches the goal ends on it (our RRT checks the
  goal after every physics step; OMPL's RRT checks the end of each motion).
* **Goal**: a ``GoalSampleableRegion`` whose distance is :meth:`~planner.planning.problem.PlanningProblem.goal_distance`
  (satisfied exactly when it is 0). With ``settings.goal_bias > 0`` OMPL's goal bias draws a
  uniform state with the goal object in the goal disc, as our sampler's goal bias does; 0 (the
  paper) turns it off — OMPL's own default of 0.05 is overridden.
* **Extraction**: the solution ``PathControl``'s controls and durations are re-propagated from
  the start with :meth:`~planner.planning.propagation.Propagator.propagate`, so the states (with their
  contacts) are ours; ``stats["ompl_path_exact"]`` records that they equal OMPL's path states
  bit for bit.

Differences from :func:`planner.planning.rrt.plan_rrt` that remain (OMPL's RRT as shipped):

* **k = 1**: OMPL's ``SimpleDirectedControlSampler`` samples one control per extension (its
  k is not settable from Python, nor can the sampler be replaced); ``settings.k`` is ignored.
* Random states are drawn uniformly without rejecting invalid ones (OMPL's control RRT never
  validity-checks its samples); ``settings.max_sample_attempts`` is unused.
* A motion is kept only if it lasts at least the minimum control duration (5 steps); ours keeps
  any non-empty propagation. So a motion that reaches the goal or hits an invalid state within
  the first 5 steps is discarded.
* Randomness: OMPL's generators are seeded through ``ompl.util.RNG.setSeed`` (process-wide), so
  the same seed gives the same search in the same process and across processes with an
  iteration budget; a time budget stops wherever the clock says (as for ``plan_rrt``), and two
  OMPL planners running in threads of one process share the seed generator.

Progress and cancel run in OMPL's termination condition, evaluated once per iteration (one
extension of at most 30 physics steps): ``progress`` every ``settings.progress_interval`` s,
``cancel.is_set()`` and the budgets every iteration. ``tree_size`` in the reports is counted
from the motions OMPL keeps (by its rule above); the final ``stats["tree_size"]`` is OMPL's own
count of tree vertices.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...errors import RearrangementError
from ...util import sin_cos
from ..problem import PlanningProblem
from ..propagation import Action, PropagationEnd
from ..registry import PlannerInfo, register
from ..rrt import Tree
from ..search import Search
from ..types import PlanAction, PlanResult, PlanState, StopReason

__all__ = ["OMPL_MISSING", "plan_ompl_rrt"]

OMPL_MISSING = "ompl_rrt needs the optional ompl package: pip install 'whole-arm-rearrangement[peers]'"
"""The message of the :class:`~planner.errors.RearrangementError` raised when ``ompl`` is not installed."""


def _import_ompl():
    try:
        from ompl import base as ob
        from ompl import control as oc
        from ompl import util as ou
    except ImportError as e:
        raise RearrangementError(OMPL_MISSING) from e
    return ob, oc, ou


def _action(values, speed: float, duration: float) -> Action:
    """The action of a control ``(u, α, ω_z, z_1 … z_n)`` (the same doubles in, the same action out)."""
    radius = speed * math.sqrt(values[0])
    angle = values[1]
    s, c = sin_cos(angle)
    return Action((radius * c, radius * s), float(values[2]), float(duration),
                  tuple(float(v) for v in values[3:]))


def _wrap(theta: float) -> float:
    """The SE(2) yaw OMPL's SO(2) metric needs, in [-π, π] (the physics keeps the unwrapped heading)."""
    return math.remainder(theta, 2.0 * math.pi)


def _real_bounds(ob, lo, hi):
    b = ob.RealVectorBounds(len(lo))
    for i, (a, c) in enumerate(zip(lo, hi)):
        b.setLow(i, float(a))
        b.setHigh(i, float(c))
    return b


def plan_ompl_rrt(problem: PlanningProblem, search: Search) -> PlanResult:
    """Plan with OMPL's control-based RRT on our propagator and validity check (see the module docstring).

    The search's iteration budget counts OMPL's iterations, one extension each; one control is
    sampled per extension (k = 1).

    Raises:
        RearrangementError: ``ompl`` is not installed.
    """
    ob, oc, ou = _import_ompl()
    start = problem.start
    search.tree_size = 1
    if search.best_goal_distance == 0.0:
        tree = Tree(len(start.q), len(start.poses))
        tree.add(start.q, start.poses, -1, None)
        return search.finish(reason=StopReason.SOLVED, states=[PlanState(0.0, start.q, start.poses, ())],
                             tree=tree.frozen())
    level = ou.getLogLevel()
    try:
        return _OmplRrt(ob, oc, ou, problem, search).solve()
    finally:
        ou.setLogLevel(level)


class _OmplRrt:
    """The problem set up in OMPL (state and control spaces, propagator, validity, goal) and its solve."""

    def __init__(self, ob, oc, ou, problem: PlanningProblem, search: Search) -> None:
        self.ob, self.oc, self.ou, self.problem, self.search = ob, oc, ou, problem, search
        settings = problem.settings
        self.propagator, self.physics, self.world, self.robot = problem.propagator, problem.physics, problem.world, problem.robot
        start = problem.start
        self.q0, self.p0 = start.q, start.poses
        self.nq, self.m = len(self.q0), len(self.p0)
        self.dt = self.propagator.dt
        bounds_a = settings.actions
        self.speed = float(bounds_a.max_speed)
        scene = problem.search_scene
        (x0, y0), (sx, sy) = scene.table.position, scene.table.size
        self.table_lo, self.table_hi = (x0 - sx / 2, y0 - sy / 2), (x0 + sx / 2, y0 + sy / 2)
        self.goal_index = problem.goal_index

        # Seeding: OMPL seeds every generator it creates from one process-wide seed generator;
        # re-seeding it after generators exist works but logs an error, hence the silence here.
        ou.setLogLevel(ou.LOG_NONE)
        if search.seed is not None:
            ou.RNG.setSeed(int(search.seed) % 0xFFFFFFFE + 1)  # OMPL refuses 0
        self.rng = search.rng  # for goal samples only (goal bias)
        ou.setLogLevel(ou.LOG_WARN)

        self.space = self._state_space(settings)
        self.control_space = oc.RealVectorControlSpace(self.space, 3 + self.nq)
        yaw, ns = float(bounds_a.max_yaw_rate), float(bounds_a.nullspace)
        self.control_space.setBounds(_real_bounds(ob, [0.0, -math.pi, -yaw] + [-ns] * self.nq,
                                                  [1.0, math.pi, yaw] + [ns] * self.nq))
        self.n_controls = 3 + self.nq
        self.min_steps = max(1, round(bounds_a.duration[0] / self.dt))
        self.max_steps = max(self.min_steps, round(bounds_a.duration[1] / self.dt))

        # One iteration of OMPL's RRT = one termination-condition check + one motion of up to
        # max_steps physics steps; the counters below follow it from the callbacks.
        self.iter_steps = 0
        self.iter_final: tuple[np.ndarray, np.ndarray] | None = None
        self.last_valid: tuple[np.ndarray, np.ndarray] | None = None
        self.kept = 1  # motions OMPL keeps (by its rule), for the progress reports
        self.error: BaseException | None = None
        self.reason: StopReason | None = None
        self.new_nodes: list[tuple[np.ndarray, np.ndarray]] = []
        search.new_nodes = self._drain_nodes

    # ---------------------------------------------------------------- state space
    def _state_space(self, settings):
        ob = self.ob
        space = ob.CompoundStateSpace()
        arm_space = ob.RealVectorStateSpace(self.nq)
        arm_space.setBounds(_real_bounds(ob, self.robot.lower, self.robot.upper))
        space.addSubspace(arm_space, float(settings.weight_arm))
        for j in range(self.m):
            se2 = ob.SE2StateSpace()
            se2.setBounds(_real_bounds(ob, self.table_lo, self.table_hi))
            se2.setSubspaceWeight(1, float(settings.angle_scale))  # metres per radian of the heading
            w = settings.weight_goal_object if j == self.goal_index else settings.weight_object
            space.addSubspace(se2, float(w))
        if self.m:
            headings = ob.RealVectorStateSpace(self.m)  # unwrapped headings: not in the metric
            headings.setBounds(_real_bounds(ob, [-1e4] * self.m, [1e4] * self.m))
            space.addSubspace(headings, 0.0)
        # States are read and written through their real values, in the compound's order (the arm's
        # joints; x, y, yaw of each object; the unwrapped headings), never through ``state[i]``: the
        # nanobind bindings sometimes hand a component back as the base ``CompoundState`` instead of
        # its SE(2) type, which has no ``getX`` (a failure seen only now and then, in fresh processes).
        space.computeLocations()  # where copyFromReals / getValueAddressAtIndex find each value (calling setup() here changed the seeded search)
        self.dim = space.getDimension()
        self._value = space.getValueAddressAtIndex
        self._nan_state = [math.nan] * self.dim
        return space

    def read(self, state) -> tuple[np.ndarray, np.ndarray]:
        nq, m = self.nq, self.m
        reals = [self._value(state, i) for i in range(self.dim)]
        q = np.array(reals[:nq])
        poses = np.empty((m, 3))
        if m:
            se2 = np.array(reals[nq:nq + 3 * m]).reshape(m, 3)
            poses[:, :2] = se2[:, :2]
            poses[:, 2] = reals[nq + 3 * m:]
        return q, poses

    def write(self, state, q: np.ndarray, poses: np.ndarray) -> None:
        reals = q.tolist()
        for x, y, th in poses.tolist():
            reals += (x, y, _wrap(th))
        reals += poses[:, 2].tolist()
        self.space.copyFromReals(state, reals)

    def mark_invalid(self, state) -> None:
        self.space.copyFromReals(state, self._nan_state)
        self.last_valid = None

    # ---------------------------------------------------------------- OMPL's callbacks
    def propagate(self, state, control, duration, out) -> None:
        try:
            q, poses = self.read(state)
            if math.isnan(q[0]) or self.problem.reached(q, poses):  # a goal state ends the motion on it
                self.mark_invalid(out)
                return
            action = _action([control[i] for i in range(self.n_controls)], self.speed, self.dt)
            q_new, ok = self.propagator.next_configuration(q, action)
            if ok:
                step = self.physics.step(q, q_new, poses)
                ok = step.valid
            if not ok:
                self.mark_invalid(out)
                return
            self.write(out, q_new, step.poses)
            self.last_valid = (q_new, step.poses)
            self.search.physics_steps += 1
            self.iter_steps += 1
            self.iter_final = (q_new, step.poses)
        except BaseException as e:  # noqa: BLE001 - carried out of OMPL, raised after solve()
            self.error = self.error or e
            self.mark_invalid(out)

    def is_valid(self, state) -> bool:
        try:
            q, poses = self.read(state)
            if math.isnan(q[0]):
                return False
            last = self.last_valid
            if last is not None and np.array_equal(q, last[0]) and np.array_equal(poses, last[1]):
                return True  # the physics step that made it checked it
            return bool(self.problem.is_valid(q, poses))
        except BaseException as e:  # noqa: BLE001
            self.error = self.error or e
            return False

    def end_iteration(self) -> None:
        """Account for the motion of the iteration just finished (OMPL keeps it if long enough)."""
        if self.iter_steps >= self.min_steps and self.iter_final is not None:
            q, poses = self.iter_final
            self.kept += 1
            self.search.tree_size = self.kept
            self.new_nodes.append((q, poses))
            self.search.best_goal_distance = min(self.search.best_goal_distance, self.problem.goal_distance(q, poses))
        self.iter_steps, self.iter_final = 0, None

    def _drain_nodes(self) -> tuple[np.ndarray, np.ndarray, None]:
        nodes, self.new_nodes = self.new_nodes, []
        Q = np.array([n[0] for n in nodes]).reshape(len(nodes), self.nq)
        P = np.array([n[1] for n in nodes]).reshape(len(nodes), self.m, 3)
        return Q, P, None   # OMPL keeps the parents to itself

    def terminate(self) -> bool:
        search = self.search
        try:
            if search.iterations:
                self.end_iteration()
            if self.error is not None:
                return True
            self.reason = search.interrupted() or search.exhausted()
            if self.reason is not None:
                return True
            search.iterations += 1
            search.propagations = search.iterations
            return False
        except BaseException as e:  # noqa: BLE001
            self.error = self.error or e
            return True

    def _goal(self, si):
        ob, problem, rng = self.ob, self.problem, self.rng
        owner = self
        goal_index, m = self.goal_index, self.m
        goal_radius = problem.search_scene.goal.radius if goal_index is not None else 0.0  # type: ignore[union-attr]
        goal_centre = np.asarray(problem.search_scene.goal.position, dtype=float) if goal_index is not None else None  # type: ignore[union-attr]
        eps: dict[str, float] = {}

        class _Goal(ob.GoalSampleableRegion):
            """Satisfied exactly when the problem's goal distance is 0 (OMPL tests ``distance < threshold``)."""

            def distanceGoal(self, state) -> float:
                try:
                    d = problem.goal_distance(*owner.read(state))
                except BaseException as e:  # noqa: BLE001
                    owner.error = owner.error or e
                    return math.inf
                return d if d == 0.0 else max(d, eps["threshold"])

            def sampleGoal(self, state) -> None:
                """A uniform state with the goal object uniform in the goal disc (our sampler's goal bias)."""
                try:
                    robot, lo, hi = owner.robot, owner.table_lo, owner.table_hi
                    q = rng.uniform(robot.lower, robot.upper)
                    poses = np.column_stack([rng.uniform(lo[0], hi[0], m), rng.uniform(lo[1], hi[1], m),
                                             rng.uniform(-np.pi, np.pi, m)])
                    r = goal_radius * math.sqrt(rng.uniform())
                    a = rng.uniform(-math.pi, math.pi)
                    s, c = sin_cos(a)
                    poses[goal_index, :2] = goal_centre + r * np.array([c, s])
                    owner.write(state, q, poses)
                except BaseException as e:  # noqa: BLE001
                    owner.error = owner.error or e

            def maxSampleCount(self) -> int:
                return 1 if goal_index is not None else 0

        goal = _Goal(si)
        eps["threshold"] = max(goal.getThreshold(), 1e-300) * 2.0
        return goal

    # ---------------------------------------------------------------- set up and solve
    def solve(self) -> PlanResult:
        ob, oc = self.ob, self.oc
        problem, search, settings = self.problem, self.search, self.problem.settings
        ss = oc.SimpleSetup(self.control_space)
        ss.setStatePropagator(self.propagate)
        ss.setStateValidityChecker(self.is_valid)
        si = ss.getSpaceInformation()
        si.setPropagationStepSize(self.dt)
        si.setMinMaxControlDuration(self.min_steps, self.max_steps)
        ss.setGoal(self._goal(si))
        start = self.space.allocState()
        self.write(start, self.q0, self.p0)
        ss.setStartState(start)
        rrt = oc.RRT(si)
        rrt.setGoalBias(float(settings.goal_bias))
        rrt.setIntermediateStates(False)
        ss.setPlanner(rrt)
        status = ss.solve(ob.PlannerTerminationCondition(self.terminate))
        self.end_iteration()  # the last iteration (the one that solved) never returns to the termination check
        if self.error is not None:
            raise self.error
        exact = status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION
        tree = self._tree(si, ss)
        search.tree_size = tree.size
        extra: dict[str, object] = {"k": 1, "ompl_status": status.asString(), "ompl_version": _ompl_version()}
        if not exact:
            reason = self.reason
            return search.finish(reason=reason or StopReason.NO_SOLUTION, tree=tree.frozen(),
                                 detail="" if reason else f"OMPL: {status.asString()}", **extra)
        states, actions, same = self._repropagate(ss.getSolutionPath())
        extra["ompl_path_exact"] = bool(same)
        if problem.reached(states[-1].q, states[-1].poses):
            return search.finish(reason=StopReason.SOLVED, states=states, actions=actions, tree=tree.frozen(), **extra)
        return search.finish(reason=StopReason.NO_SOLUTION, states=states, actions=actions, tree=tree.frozen(), **extra,
                             detail="the OMPL solution did not reach the goal when re-propagated")

    def _tree(self, si, ss) -> Tree:
        """OMPL's tree, for drawing, with the start first."""
        data = self.ob.PlannerData(si)
        ss.getPlannerData(data)
        n = data.numVertices()
        start_index = data.getStartIndex(0) if data.numStartVertices() else 0
        order = [start_index] + [v for v in range(n) if v != start_index]
        position = {v: i for i, v in enumerate(order)}
        tree = Tree(self.nq, self.m, capacity=max(1, n))
        for v in order:
            q, poses = self.read(data.getVertex(v).getState())
            parents = data.getIncomingEdges(v)
            tree.add(q, poses, position[parents[0]] if parents else -1, None)
        return tree

    def _repropagate(self, path) -> tuple[list[PlanState], list[PlanAction], bool]:
        """The solution's controls re-propagated by us (so the states and contacts are ours); and whether
        the states equal OMPL's path states bit for bit."""
        dt, propagator, problem = self.dt, self.propagator, self.problem
        states = [PlanState(0.0, self.q0, self.p0, ())]
        actions: list[PlanAction] = []
        same = True
        for i in range(path.getControlCount()):
            c = path.getControl(i)
            steps = round(path.getControlDuration(i) / dt)
            action = _action([c[k] for k in range(self.n_controls)], self.speed, steps * dt)
            prop = propagator.propagate(states[-1].q, states[-1].poses, action, stop=problem.goal_test)
            begin = len(states) - 1
            for s in prop.steps:
                states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
            actions.append(PlanAction(replace(action, duration=len(prop.steps) * dt), begin, len(states) - 1))
            q_o, p_o = self.read(path.getState(i + 1))
            same = same and len(prop.steps) == steps and np.array_equal(states[-1].q, q_o) and np.array_equal(states[-1].poses, p_o)
            if not prop.steps or prop.end == PropagationEnd.GOAL:
                break
        return states, actions, same


def _ompl_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ompl")
    except PackageNotFoundError:  # pragma: no cover - a build without metadata
        return "unknown"


register(PlannerInfo("ompl_rrt", "OMPL RRT", "OMPL's control-based RRT driven by this package's physics (a peer)",
                     extra="peers", module="ompl", color="#ff7f0e"), plan_ompl_rrt)
