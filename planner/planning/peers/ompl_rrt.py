r"""``ompl_rrt``: OMPL's control-based RRT (``ompl.control.RRT``) on our physics.

A peer of :func:`planner.rrt.plan_rrt` for comparison: the search is OMPL's own (its sampler,
its nearest-neighbour structure (GNAT), its extension loop), every physics step is ours. The
same scene, seed and settings go in; a :class:`~planner.rrt.PlanResult` of the same shape comes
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
  :meth:`~planner.propagation.Propagator.sample_action` draws it (no rejection, no scaling);
  ``ω_z`` within ``±max_yaw_rate``, ``z`` within ``±nullspace`` per joint.
* **Propagation**: OMPL's propagation step is our physics step (``Propagator.dt``); the state
  propagator is a plain Python function running one step of Alg. 2
  (:meth:`~planner.propagation.Propagator.next_configuration` then
  :meth:`~planner.physics.PushingModel.step`) — exactly the loop body of
  :meth:`~planner.propagation.Propagator.propagate`. Control durations are whole steps between
  ``round(duration_min / dt)`` and ``round(duration_max / dt)`` (5–30 steps by default), drawn
  uniformly by OMPL (ours draws a continuous duration and rounds it: the end counts have half
  the weight there).
* **Validity**: a step whose projection fails or whose physics is invalid (collision, jam,
  pressing from above, an object off the table) marks its result state invalid, so OMPL's
  ``propagateWhileValid`` stops there; any other state OMPL asks about (the start) goes to
  :meth:`~planner.collision.CollisionWorld.is_valid`. A state in the goal region cannot be
  propagated further either, so a motion that reaches the goal ends on it (our RRT checks the
  goal after every physics step; OMPL's RRT checks the end of each motion).
* **Goal**: a ``GoalSampleableRegion`` whose distance is :func:`planner.rrt.goal_distance`
  (satisfied exactly when it is 0). With ``settings.goal_bias > 0`` OMPL's goal bias draws a
  uniform state with the goal object in the goal disc, as our sampler's goal bias does; 0 (the
  paper) turns it off — OMPL's own default of 0.05 is overridden.
* **Extraction**: the solution ``PathControl``'s controls and durations are re-propagated from
  the start with :meth:`~planner.propagation.Propagator.propagate`, so the states (with their
  contacts) are ours; ``stats["ompl_path_exact"]`` records that they equal OMPL's path states
  bit for bit.

Differences from :func:`planner.rrt.plan_rrt` that remain (OMPL's RRT as shipped):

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
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ...errors import RearrangementError
from ..propagation import Action
from ..rrt import (
    Cancel,
    PlanAction,
    PlannerSettings,
    PlanResult,
    PlanState,
    Tree,
    _finish,
    _goal_xy,
    check_problem,
    goal_distance,
    make_propagator,
)
from ...registry import PlannerInfo, register
from ...scene import ObjectGoal, Scene

__all__ = ["OMPL_MISSING", "plan_ompl_rrt"]

OMPL_MISSING = "ompl_rrt needs the optional OMPL package: pip install 'whole-arm-rearrangement[peers]'"
"""The message of the :class:`~planner.errors.RearrangementError` raised when ``ompl`` is not installed."""

ALGORITHM = "ompl_rrt"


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
    return Action((radius * math.cos(angle), radius * math.sin(angle)), float(values[2]), float(duration),
                  tuple(float(v) for v in values[3:]))


def _wrap(theta: float) -> float:
    return math.remainder(theta, 2.0 * math.pi)


def plan_ompl_rrt(scene: Scene, *, time_budget: float = 60.0, max_iterations: int | None = None, seed: int | None = 0,
                  settings: PlannerSettings = PlannerSettings(), progress: Callable[[dict], None] | None = None,
                  cancel: Cancel | None = None) -> PlanResult:
    """Plan with OMPL's control-based RRT on our propagator and validity check (see the module docstring).

    The same arguments and result as :func:`planner.rrt.plan_rrt` (``reason`` ``"budget spent"``,
    ``"iteration budget spent"`` or ``"cancelled"`` when not solved; ``max_iterations`` counts
    OMPL's iterations, one extension each). One control is sampled per extension (k = 1).

    Raises:
        InvalidStateError: the start state is invalid or the goal cannot be reached by the arm.
        RearrangementError: a budget is not positive, or ``ompl`` is not installed.
    """
    if not time_budget > 0:
        raise RearrangementError(f"the time budget must be positive, got {time_budget!r}")
    if max_iterations is not None and max_iterations <= 0:
        raise RearrangementError(f"the iteration budget must be positive, got {max_iterations!r}")
    ob, oc, ou = _import_ompl()
    started = time.perf_counter()
    propagator, search_scene, _, _ = make_propagator(scene, ALGORITHM, settings)
    world, model, robot = propagator.model.world, propagator.model, propagator.robot
    check_problem(search_scene, world, propagator)

    q0, p0 = np.asarray(search_scene.robot.start, dtype=float), search_scene.start_poses()
    nq, m = len(q0), len(p0)
    result = PlanResult(False, "", 0.0, ALGORITHM, seed, scene)
    if goal_distance(search_scene, q0, p0) == 0.0:
        tree = Tree(nq, m)
        tree.add(q0, p0, -1, None)
        result.success, result.states = True, [PlanState(0.0, q0, p0, ())]
        return _finish(result, scene, search_scene, tree, 0, 0, started)

    level = ou.getLogLevel()
    try:
        return _solve(ob, oc, ou, scene, search_scene, propagator, world, model, robot, q0, p0, nq, m, result, started,
                      time_budget, max_iterations, seed, settings, progress, cancel)
    finally:
        ou.setLogLevel(level)


def _solve(ob, oc, ou, scene, search_scene, propagator, world, model, robot, q0, p0, nq, m, result, started,
           time_budget, max_iterations, seed, settings, progress, cancel) -> PlanResult:
    dt = propagator.dt
    bounds_a = settings.actions
    speed = float(bounds_a.max_speed)
    (x0, y0), (sx, sy) = search_scene.table.position, search_scene.table.size
    table_lo, table_hi = (x0 - sx / 2, y0 - sy / 2), (x0 + sx / 2, y0 + sy / 2)
    goal_index = search_scene.object_index(search_scene.goal.object) if isinstance(search_scene.goal, ObjectGoal) else None

    # Seeding: OMPL seeds every generator it creates from one process-wide seed generator;
    # re-seeding it after generators exist works but logs an error, hence the silence here.
    ou.setLogLevel(ou.LOG_NONE)
    if seed is not None:
        ou.RNG.setSeed(int(seed) % 0xFFFFFFFE + 1)  # OMPL refuses 0
    rng = np.random.default_rng(seed)  # for goal samples only (goal bias)
    ou.setLogLevel(ou.LOG_WARN)

    # ---------------------------------------------------------------- state space
    def real_bounds(lo, hi) -> ob.RealVectorBounds:
        b = ob.RealVectorBounds(len(lo))
        for i, (a, c) in enumerate(zip(lo, hi)):
            b.setLow(i, float(a))
            b.setHigh(i, float(c))
        return b

    space = ob.CompoundStateSpace()
    arm_space = ob.RealVectorStateSpace(nq)
    arm_space.setBounds(real_bounds(robot.lower, robot.upper))
    space.addSubspace(arm_space, float(settings.weight_arm))
    for j in range(m):
        se2 = ob.SE2StateSpace()
        se2.setBounds(real_bounds(table_lo, table_hi))
        se2.setSubspaceWeight(1, float(settings.angle_scale))  # metres per radian of the heading
        w = settings.weight_goal_object if j == goal_index else settings.weight_object
        space.addSubspace(se2, float(w))
    if m:
        headings = ob.RealVectorStateSpace(m)  # unwrapped headings: not in the metric
        headings.setBounds(real_bounds([-1e4] * m, [1e4] * m))
        space.addSubspace(headings, 0.0)

    # States are read and written through their real values, in the compound's order (the arm's
    # joints; x, y, yaw of each object; the unwrapped headings), never through ``state[i]``: the
    # nanobind bindings sometimes hand a component back as the base ``CompoundState`` instead of
    # its SE(2) type, which has no ``getX`` (a failure seen only now and then, in fresh processes).
    space.computeLocations()  # where copyFromReals / getValueAddressAtIndex find each value (calling setup() here changed the seeded search)
    dim = space.getDimension()
    value = space.getValueAddressAtIndex

    def read(state) -> tuple[np.ndarray, np.ndarray]:
        reals = [value(state, i) for i in range(dim)]
        q = np.array(reals[:nq])
        poses = np.empty((m, 3))
        if m:
            se2 = np.array(reals[nq:nq + 3 * m]).reshape(m, 3)
            poses[:, :2] = se2[:, :2]
            poses[:, 2] = reals[nq + 3 * m:]
        return q, poses

    def write(state, q: np.ndarray, poses: np.ndarray) -> None:
        reals = q.tolist()
        for x, y, th in poses.tolist():
            reals += (x, y, _wrap(th))
        reals += poses[:, 2].tolist()
        space.copyFromReals(state, reals)

    # ---------------------------------------------------------------- controls
    control_space = oc.RealVectorControlSpace(space, 3 + nq)
    yaw = float(bounds_a.max_yaw_rate)
    ns = float(bounds_a.nullspace)
    control_space.setBounds(real_bounds([0.0, -math.pi, -yaw] + [-ns] * nq, [1.0, math.pi, yaw] + [ns] * nq))
    n_controls = 3 + nq
    min_steps = max(1, round(bounds_a.duration[0] / dt))
    max_steps = max(min_steps, round(bounds_a.duration[1] / dt))

    # ---------------------------------------------------------------- search bookkeeping
    # One iteration of OMPL's RRT = one termination-condition check + one motion of up to
    # max_steps physics steps; the counters below follow it from the callbacks.
    st = {"iterations": 0, "physics_steps": 0, "iter_steps": 0, "iter_final": None, "tree_size": 1,
          "best_goal": goal_distance(search_scene, q0, p0), "reason": "", "error": None, "last_report": started,
          "last_valid": None}
    new_nodes: list[tuple[np.ndarray, np.ndarray]] = []

    def reached(q: np.ndarray, poses: np.ndarray) -> bool:
        return goal_distance(search_scene, q, poses) == 0.0

    nan_state = [math.nan] * dim

    def mark_invalid(state) -> None:
        space.copyFromReals(state, nan_state)
        st["last_valid"] = None

    def propagate(state, control, duration, out) -> None:
        try:
            q, poses = read(state)
            if math.isnan(q[0]) or reached(q, poses):  # a goal state ends the motion on it
                mark_invalid(out)
                return
            action = _action([control[i] for i in range(n_controls)], speed, dt)
            q_new, ok = propagator.next_configuration(q, action)
            if ok:
                step = model.step(q, q_new, poses)
                ok = step.valid
            if not ok:
                mark_invalid(out)
                return
            write(out, q_new, step.poses)
            st["last_valid"] = (q_new, step.poses)
            st["physics_steps"] += 1
            st["iter_steps"] += 1
            st["iter_final"] = (q_new, step.poses)
        except BaseException as e:  # noqa: BLE001 - carried out of OMPL, raised after solve()
            st["error"] = st["error"] or e
            mark_invalid(out)

    def is_valid(state) -> bool:
        try:
            q, poses = read(state)
            if math.isnan(q[0]):
                return False
            last = st["last_valid"]
            if last is not None and np.array_equal(q, last[0]) and np.array_equal(poses, last[1]):
                return True  # the physics step that made it checked it
            return bool(world.is_valid(q, poses))
        except BaseException as e:  # noqa: BLE001
            st["error"] = st["error"] or e
            return False

    def end_iteration() -> None:
        """Account for the motion of the iteration just finished (OMPL keeps it if long enough)."""
        if st["iter_steps"] >= min_steps and st["iter_final"] is not None:
            q, poses = st["iter_final"]
            st["tree_size"] += 1
            new_nodes.append((q, poses))
            st["best_goal"] = min(st["best_goal"], goal_distance(search_scene, q, poses))
        st["iter_steps"], st["iter_final"] = 0, None

    def report(now: float) -> None:
        elapsed = now - started
        its = st["iterations"]
        nodes = list(new_nodes)
        new_nodes.clear()
        Q = np.array([n[0] for n in nodes]).reshape(len(nodes), nq)
        P = np.array([n[1] for n in nodes]).reshape(len(nodes), m, 3)
        progress({"elapsed": elapsed, "iterations": its, "tree_size": st["tree_size"], "propagations": its,
                  "propagations_per_second": its / max(elapsed, 1e-9), "best_goal_distance": st["best_goal"],
                  "new_q": Q, "new_goal_xy": _goal_xy(search_scene, P)})

    def terminate() -> bool:
        try:
            if st["iterations"]:
                end_iteration()
            now = time.perf_counter()
            if progress is not None and now - st["last_report"] >= settings.progress_interval:
                report(now)
                st["last_report"] = now
            if st["error"] is not None:
                return True
            if cancel is not None and cancel.is_set():
                st["reason"] = "cancelled"
                return True
            if now - started >= time_budget:
                st["reason"] = "budget spent"
                return True
            if max_iterations is not None and st["iterations"] >= max_iterations:
                st["reason"] = "iteration budget spent"
                return True
            st["iterations"] += 1
            return False
        except BaseException as e:  # noqa: BLE001
            st["error"] = st["error"] or e
            return True

    # ---------------------------------------------------------------- goal
    goal_radius = search_scene.goal.radius if goal_index is not None else 0.0  # type: ignore[union-attr]
    goal_centre = np.asarray(search_scene.goal.position, dtype=float) if goal_index is not None else None  # type: ignore[union-attr]
    threshold_holder: dict = {}

    class _Goal(ob.GoalSampleableRegion):
        """Satisfied exactly when :func:`goal_distance` is 0 (OMPL tests ``distance < threshold``)."""

        def distanceGoal(self, state) -> float:
            try:
                d = goal_distance(search_scene, *read(state))
            except BaseException as e:  # noqa: BLE001
                st["error"] = st["error"] or e
                return math.inf
            return d if d == 0.0 else max(d, threshold_holder["eps"])

        def sampleGoal(self, state) -> None:
            """A uniform state with the goal object uniform in the goal disc (our sampler's goal bias)."""
            try:
                q = rng.uniform(robot.lower, robot.upper)
                poses = np.column_stack([rng.uniform(table_lo[0], table_hi[0], m), rng.uniform(table_lo[1], table_hi[1], m),
                                         rng.uniform(-np.pi, np.pi, m)])
                r = goal_radius * math.sqrt(rng.uniform())
                a = rng.uniform(-math.pi, math.pi)
                poses[goal_index, :2] = goal_centre + r * np.array([math.cos(a), math.sin(a)])
                write(state, q, poses)
            except BaseException as e:  # noqa: BLE001
                st["error"] = st["error"] or e

        def maxSampleCount(self) -> int:
            return 1 if goal_index is not None else 0

    # ---------------------------------------------------------------- set up and solve
    ss = oc.SimpleSetup(control_space)
    ss.setStatePropagator(propagate)
    ss.setStateValidityChecker(is_valid)
    si = ss.getSpaceInformation()
    si.setPropagationStepSize(dt)
    si.setMinMaxControlDuration(min_steps, max_steps)
    goal = _Goal(si)
    threshold_holder["eps"] = max(goal.getThreshold(), 1e-300) * 2.0
    ss.setGoal(goal)
    start = space.allocState()
    write(start, q0, p0)
    ss.setStartState(start)
    rrt = oc.RRT(si)
    rrt.setGoalBias(float(settings.goal_bias))
    rrt.setIntermediateStates(False)
    ss.setPlanner(rrt)
    status = ss.solve(ob.PlannerTerminationCondition(terminate))
    end_iteration()  # the last iteration (the one that solved) never returns to the termination check
    if st["error"] is not None:
        raise st["error"]
    exact = status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION

    # ---------------------------------------------------------------- the tree, for drawing
    data = ob.PlannerData(si)
    ss.getPlannerData(data)
    n = data.numVertices()
    start_index = data.getStartIndex(0) if data.numStartVertices() else 0
    order = [start_index] + [v for v in range(n) if v != start_index]
    position = {v: i for i, v in enumerate(order)}
    tree = Tree(nq, m, capacity=max(1, n))
    for v in order:
        q, poses = read(data.getVertex(v).getState())
        parents = data.getIncomingEdges(v)
        tree.add(q, poses, position[parents[0]] if parents else -1, None)

    # ---------------------------------------------------------------- the path, re-propagated by us
    if exact:
        path = ss.getSolutionPath()
        states = [PlanState(0.0, q0, p0, ())]
        actions: list[PlanAction] = []
        same = True
        steps_total = 0
        for i in range(path.getControlCount()):
            c = path.getControl(i)
            steps = round(path.getControlDuration(i) / dt)
            action = _action([c[k] for k in range(n_controls)], speed, steps * dt)
            prop = propagator.propagate(states[-1].q, states[-1].poses, action,
                                        stop=lambda s: reached(s.q, s.poses))
            begin = len(states) - 1
            for s in prop.steps:
                states.append(PlanState(states[-1].t + dt, s.q, s.poses, s.contacts))
            steps_total += len(prop.steps)
            actions.append(PlanAction(replace(action, duration=len(prop.steps) * dt), begin, len(states) - 1))
            q_o, p_o = read(path.getState(i + 1))
            same = same and len(prop.steps) == steps and np.array_equal(states[-1].q, q_o) and np.array_equal(states[-1].poses, p_o)
            if not prop.steps or prop.stopped == "goal":
                break
        result.success = reached(states[-1].q, states[-1].poses)
        result.states, result.actions = states, actions
        if not result.success:
            result.reason = "the OMPL solution did not reach the goal when re-propagated"
    else:
        result.reason = st["reason"] or f"OMPL: {status.asString()}"

    out = _finish(result, scene, search_scene, tree, st["iterations"], st["iterations"], started, st["physics_steps"])
    out.stats.update(k=1, ompl_status=status.asString(), ompl_version=_ompl_version())
    if exact:
        out.stats["ompl_path_exact"] = bool(same)
    return out


def _ompl_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ompl")
    except PackageNotFoundError:  # pragma: no cover - a build without metadata
        return "unknown"


register(PlannerInfo("ompl_rrt", "OMPL RRT", "OMPL's control-based RRT driven by this package's physics (a peer)",
                     extra="peers", module="ompl", color="#ff7f0e"), plan_ompl_rrt)
