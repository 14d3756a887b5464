"""Open-loop execution of plans in MuJoCo: does a quasistatic plan still work under full dynamics?

The paper ran its plans open-loop on the real robot (Table I). Here :func:`execute_plan` builds a
MuJoCo model of the plan's scene and follows the planned joint trajectory with position servos,
slowly enough to be quasistatic, then reports whether the goal object ended in the goal region,
each object's final pose error against the plan, and the arm's largest tracking error.

The model is written from the same sources the planner uses (one truth):

* **the arm** from the Pinocchio model (joint placements, axes, limits, link inertias) and its
  collision geometry (cylinders, spheres, boxes, capsules), with a position servo per joint and
  gravity compensation (an arm controller would provide it);
* **the table** as a box; **obstacles** as fixed geoms;
* **each movable object** as a free body with its mass, standing on a set of small support
  spheres laid out as the planner's pressure model assumes (``uniform``: a grid over the
  footprint; ``rim``: the outline; ``corners``: the footprint's corners). A box resting on its
  face touches MuJoCo's plane at its corners only (a box-plane contact has at most 4 points), which would change the
  friction torque; the spheres make the support what the planner assumed (the outline on the
  footprint's, so that it tips about the footprint's edge; :func:`support_layout`). Only the spheres touch
  the table (friction = the object's ``friction``); the object's solid touches the arm and the
  other objects (friction = its ``contact_friction``). Elliptic friction cones with a high
  ``impratio``, as MuJoCo's documentation advises for sliding friction.

``mujoco`` is an optional extra (``pip install 'whole-arm-rearrangement[mujoco]'``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..errors import RearrangementError
from ..planning.problem import PlanningProblem
from ..planning.types import PlanResult, PlanState, PlanStats, StopReason
from ..scene import ObjectGoal, Robot, Scene
from ..scene.robot import LinkShape, PrimitiveKind, link_shape
from ..util import wrap_angle

__all__ = ["Perturbation", "PerturbationDraw", "ExecutionSettings", "TrialResult", "Simulation", "parse_perturbation",
           "draw_perturbation", "build_mjcf", "execute_plan", "run_trials", "require_mujoco", "executed_plan", "divergence",
           "support_layout"]

_ARM, _OBJECT, _SUPPORT = 2, 4, 1   # contype bits: arm links, object solids, the table's support contacts


def require_mujoco():
    """Import and return ``mujoco``, or raise a one-line error telling how to install it."""
    try:
        import mujoco
    except ImportError:
        raise RearrangementError("executing in MuJoCo needs the mujoco package: "
                                 "pip install 'whole-arm-rearrangement[mujoco]'") from None
    return mujoco


@dataclass(frozen=True)
class Perturbation:
    """Relative spreads of friction and mass, and the start-pose spread in metres (uniform, ±)."""

    friction: float = 0.0
    mass: float = 0.0
    pose: float = 0.0

    @property
    def any(self) -> bool:
        return bool(self.friction or self.mass or self.pose)


def parse_perturbation(text: str | None) -> Perturbation:
    """``"friction=0.2,mass=0.2,pose=0.005"`` → :class:`Perturbation`; one-line error otherwise."""
    if not text:
        return Perturbation()
    values: dict[str, float] = {}
    for part in str(text).split(","):
        key, _, value = part.partition("=")
        key = key.strip()
        if key not in ("friction", "mass", "pose"):
            raise RearrangementError(f"--perturb: unknown parameter {key!r} (friction, mass, pose), in {text!r}")
        try:
            v = float(value)
        except ValueError:
            raise RearrangementError(f"--perturb: {key} needs a number, got {value!r}") from None
        if not (math.isfinite(v) and v >= 0) or (key != "pose" and v >= 1):
            raise RearrangementError(f"--perturb: {key} needs a number >= 0{' and < 1' if key != 'pose' else ''}, got {v}")
        values[key] = v
    return Perturbation(**values)


@dataclass(frozen=True)
class PerturbationDraw:
    """One trial's draw of a :class:`Perturbation`, per object: friction and mass scales, start offsets (M, 3) m."""

    friction: np.ndarray
    mass: np.ndarray
    offset: np.ndarray

    def to_dict(self) -> dict:
        return {"friction_scale": self.friction.tolist(), "mass_scale": self.mass.tolist(),
                "pose_offset": self.offset[:, :2].tolist()}


def draw_perturbation(perturbation: Perturbation, objects: int, seed: int | None, trial: int = 0) -> PerturbationDraw:
    """Trial ``trial``'s draw from ``seed``: the same numbers for open-loop, closed-loop and robustness runs,
    so that they can be compared trial by trial (``numpy.random.default_rng([seed, trial])``)."""
    rng = np.random.default_rng(None if seed is None else [seed, trial])
    m, p = objects, perturbation
    friction = 1 + rng.uniform(-p.friction, p.friction, m) if p.friction else np.ones(m)
    mass = 1 + rng.uniform(-p.mass, p.mass, m) if p.mass else np.ones(m)
    offset = np.zeros((m, 3))
    if p.pose:
        offset[:, :2] = rng.uniform(-p.pose, p.pose, (m, 2))
    return PerturbationDraw(friction, mass, offset)


@dataclass(frozen=True)
class ExecutionSettings:
    """How the plan is followed. SI units."""

    slowdown: float = 2.0          # the plan's timing stretched this much (quasistatic: slow)
    settle: float = 1.0            # seconds held at the end before judging
    timestep: float = 0.002
    kp: float = 20000.0            # servo stiffness, N m / rad (a stiff position-controlled arm)
    kv: float = 600.0              # servo damping, N m s / rad
    # Damping on the velocity error (a velocity servo fed the plan's joint velocities beside each
    # position servo): without it the damping acts on the joint velocity itself and the arm lags
    # the plan by kv / kp · q̇, 0.039 rad on joint 7 at 1.3 rad/s (measured).
    velocity_feedforward: bool = True
    # s of simulated time over which the fed-forward joint velocity passes from one plan step's to the
    # next: the centred difference (q(t + b/2) - q(t - b/2)) / b of the plan's piecewise-linear path,
    # continuous, equal to each step's slope at its middle when b is at most a step long. 0: the step's
    # own slope, jumping at every step; a jump is a torque step of kv times
    # it, which a link touching an object passes on as a kick (56 N in one 2 ms step was measured: the
    # box spun at 6.7 rad/s and toppled). The position reference is the plan's path either way.
    velocity_blend: float = 0.0
    support_radius: float = 0.004  # the support spheres, m
    support_grid: int = 5          # uniform pressure: this many spheres per side of the footprint's box
    # The support's outline on the footprint's outline, so that objects tip about their footprint's edge
    # (:func:`support_layout`); False: inset by the spheres' radius and scaled with the rest (a 3.3 cm
    # can then stands on 2.6 cm).
    support_outline: bool = True


@dataclass
class TrialResult:
    """One execution: the verdict and how far things ended from the plan."""

    success: bool
    goal_distance: float                      # m from the goal region's edge (0 inside)
    object_errors: dict[str, tuple[float, float]] = field(default_factory=dict)   # name → (position m, heading rad)
    max_tracking_error: float = 0.0           # rad, largest |q - q_planned| over the run (any joint, any time)
    median_tracking_error: float = 0.0        # rad, the median over the run of the largest joint error at each step
    perturbation: dict = field(default_factory=dict)
    final_poses: np.ndarray | None = None     # (M, 3) in the world
    paths: np.ndarray | None = None           # (M, K, 2) object positions over the run, subsampled
    closed_loop: bool = False                 # watched and corrected (planner.execution.closed_loop)
    repairs: int = 0                          # closed loop: drifts whose re-propagated actions still reached the goal
    replans: int = 0                          # closed loop: new plans made from an observed state
    planning_time: float = 0.0                # closed loop: wall-clock seconds spent re-propagating and replanning
    events: list = field(default_factory=list)  # closed loop: {"t", "kind" (a Correction), "drift", "turn", "object", "detail"}, in order (t: s of the run)
    failure: str = ""                         # why a closed-loop trial gave up early ("" if it did not)
    executed: list | None = None              # closed loop: the references followed, [(t_start s, PlanResult)], in order
    retreats: int = 0                         # closed loop: times the arm backed off along its motion (a tilt, a state no correction could start from)
    trajectory: list | None = None            # the run every 50 ms of simulated time as plan states (t in plan time: simulated / slowdown)

    def to_dict(self) -> dict:
        out = {"success": self.success, "goal_distance": self.goal_distance,
               "object_errors": {k: {"position": p, "heading": h} for k, (p, h) in self.object_errors.items()},
               "max_tracking_error": self.max_tracking_error, "median_tracking_error": self.median_tracking_error,
               "perturbation": self.perturbation,
               "final_poses": None if self.final_poses is None else self.final_poses.tolist()}
        if self.closed_loop:
            out.update(closed_loop=True, repairs=self.repairs, replans=self.replans, retreats=self.retreats,
                       planning_time=self.planning_time,
                       events=self.events, failure=self.failure)
        return out


# ---------------------------------------------------------------------- the model
def _f(v: Sequence[float]) -> str:
    return " ".join(f"{float(x):.9g}" for x in v)


def _quat(R: np.ndarray) -> str:
    import pinocchio as pin

    q = pin.Quaternion(np.asarray(R, dtype=float))
    return _f((q.w, q.x, q.y, q.z))


def _geom_xml(shape: LinkShape | None, placement, name: str, extra: str) -> str | None:
    """The MJCF geom of a link's shape (meshes are not executed: None)."""
    if shape is None or shape.kind is PrimitiveKind.MESH:
        return None
    pos, quat = _f(placement.translation), _quat(placement.rotation)
    if shape.kind is PrimitiveKind.SPHERE:
        size = f"{shape.radius:.9g}"
    elif shape.kind is PrimitiveKind.BOX:
        size = _f(shape.half_extents)
    else:  # cylinder, capsule: radius and half length, along z
        size = f"{shape.radius:.9g} {shape.half_length:.9g}"
    return f'<geom name="{name}" type="{shape.kind}" size="{size}" pos="{pos}" quat="{quat}" {extra}/>'


def _arm_xml(robot: Robot, settings: ExecutionSettings) -> tuple[str, list[str]]:
    """Nested bodies of the arm (joint frames from Pinocchio), and the joint names in order."""
    model = robot.model
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)
    geoms: dict[int, list] = {}
    for g in robot.collision_model.geometryObjects:
        geoms.setdefault(int(g.parentJoint), []).append(g)
    names = []
    arm_geom = f'contype="{_ARM}" conaffinity="{_OBJECT}" friction="0 0.005 0.0001" rgba="0.8 0.8 0.8 1"'

    def axis_of(j: int) -> tuple[str, tuple[float, float, float]]:
        short = model.joints[j].shortname()
        kind = "slide" if "Prismatic" in short or short.startswith("JointModelP") else "hinge"
        if short.endswith("X"):
            return kind, (1.0, 0.0, 0.0)
        if short.endswith("Y"):
            return kind, (0.0, 1.0, 0.0)
        if short.endswith("Z"):
            return kind, (0.0, 0.0, 1.0)
        axis = getattr(model.joints[j], "axis", None)
        if axis is None:
            raise RearrangementError(f"{robot.urdf}: joint {model.names[j]}: type {short} cannot be executed in MuJoCo")
        return kind, tuple(float(a) for a in axis)  # type: ignore[return-value]

    def body(j: int) -> str:
        M = model.jointPlacements[j]
        kind, axis = axis_of(j)
        names.append(model.names[j])
        I = model.inertias[j]
        inertia = np.asarray(I.inertia)
        mass = max(float(I.mass), 1e-3)
        full = _f((max(inertia[0, 0], 1e-5), max(inertia[1, 1], 1e-5), max(inertia[2, 2], 1e-5),
                   inertia[0, 1], inertia[0, 2], inertia[1, 2]))
        lo, hi = robot.lower[j - 1], robot.upper[j - 1]
        parts = [f'<body name="{model.names[j]}_body" pos="{_f(M.translation)}" quat="{_quat(M.rotation)}" gravcomp="1">',
                 f'<joint name="{model.names[j]}" type="{kind}" axis="{_f(axis)}" range="{lo:.9g} {hi:.9g}" '
                 f'limited="true" damping="2" armature="0.1"/>',
                 f'<inertial pos="{_f(I.lever)}" mass="{mass:.9g}" fullinertia="{full}"/>']
        for g in geoms.get(j, []):
            xml = _geom_xml(link_shape(g), g.placement, f"arm_{g.name}", arm_geom)
            if xml is not None:
                parts.append(xml)
        for c in children.get(j, []):
            parts.append(body(c))
        parts.append("</body>")
        return "\n".join(parts)

    bodies = "\n".join(body(j) for j in children.get(0, []))
    base = [_geom_xml(link_shape(g), g.placement, f"arm_{g.name}", arm_geom) for g in geoms.get(0, [])]
    return "\n".join([x for x in base if x] + [bodies]), names


def support_layout(obj, settings: ExecutionSettings | None = None) -> np.ndarray:
    """(K, 2) support sphere centres of a :class:`~planner.scene.MovableObject` in its frame (m).

    Laid out as its pressure model assumes (``uniform``: a grid over the footprint; ``rim``: about 16
    points on the outline; ``corners``: the footprint's corners) and matched to the planner's limit
    surface: their mean distance from the centre of pressure is the planner's ``c`` (so MuJoCo's
    object resists turning as the planner's does). With ``settings.support_outline`` (the default)
    the outline's points stand on the footprint's outline itself (a sphere touches the table right
    below its centre), so MuJoCo's object tips about its footprint's edge, as the planner's tipping
    check and a real object do; for ``uniform`` only the points inside are moved to match ``c``.
    Without it every point is inset by the sphere's
    radius and all are moved to match ``c``: the support's hull then reached 70-82% of the
    footprint's (a 3.3 cm can stood on 2.6 cm) and MuJoCo's objects tipped under pushes the planner
    rightly let through.
    """
    from ..physics import LimitSurface

    settings = ExecutionSettings() if settings is None else settings
    g = obj.geometry()
    fp = np.asarray(g.footprint, dtype=float)
    ls = LimitSurface.for_object(obj)
    centre = np.asarray(ls.centre, dtype=float)
    ring = fp if (obj.pressure == "corners" or len(fp) <= 4) else fp[::max(1, len(fp) // 16)]
    if not settings.support_outline:
        inset = settings.support_radius
        middle = fp.mean(axis=0)
        shrink = lambda p: middle + (p - middle) * max(0.0, 1 - inset / max(np.linalg.norm(p - middle), 1e-9))  # noqa: E731
        pts = _grid_support(fp, settings) if obj.pressure == "uniform" else np.array([shrink(p) for p in ring])
        return _scaled(pts, centre, ls.c, np.ones(len(pts), dtype=bool))
    if obj.pressure != "uniform":   # the outline (its points' mean distance is the ring's c up to the sampling)
        return _scaled(ring, centre, ls.c, np.ones(len(ring), dtype=bool)) if obj.pressure == "rim" else ring
    inner = _grid_support(fp, settings, inset=2 * settings.support_radius)
    pts = np.concatenate([ring, inner])
    return _scaled(pts, centre, ls.c, np.arange(len(pts)) >= len(ring))


def _scaled(points: np.ndarray, centre: np.ndarray, c: float, movable: np.ndarray) -> np.ndarray:
    """``points`` (K, 2) with the ``movable`` ones moved radially about ``centre`` so that the mean distance of all
    from it is ``c`` (m); the others stay. Moved ones come no farther out than they were (so they stay inside a convex
    footprint about a centre inside it): with fixed points on the outline, farther than ``c`` on average, that
    always matches ``c``."""
    d = np.linalg.norm(points - centre, axis=1)
    if movable.all():   # the old layout's formula, so that it is the same to the last bit
        mean = float(d.mean())
        return centre + (points - centre) * (c / mean) if mean > 1e-9 else points
    fixed_sum, moving_sum = float(d[~movable].sum()), float(d[movable].sum())
    if moving_sum <= 1e-12:
        return points
    scale = min(1.0, max(0.0, (c * len(points) - fixed_sum) / moving_sum))
    out = points.copy()
    out[movable] = centre + (points[movable] - centre) * scale
    return out


def _grid_support(fp: np.ndarray, settings: ExecutionSettings, inset: float | None = None) -> np.ndarray:
    """A ``support_grid`` × ``support_grid`` grid over the box of the (convex) footprint ``fp`` (K, 2), inset by
    ``inset`` (default: the spheres' radius), the points inside the footprint kept (farther than ``inset`` from its
    outline when ``inset`` is given)."""
    margin = settings.support_radius if inset is None else inset
    lo, hi = fp.min(axis=0) + margin, fp.max(axis=0) - margin
    n = settings.support_grid
    xs, ys = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    inside = np.ones(len(pts), dtype=bool)
    for a, b in zip(fp, np.roll(fp, -1, axis=0)):
        edge = b - a
        cross = edge[0] * (pts[:, 1] - a[1]) - edge[1] * (pts[:, 0] - a[0])
        inside &= cross >= (-1e-12 if inset is None else margin * float(np.linalg.norm(edge)))
    return pts[inside]


def _object_xml(scene: Scene, index: int, pose: np.ndarray, mass_scale: float, friction_scale: float,
                settings: ExecutionSettings, assets: list[str]) -> str:
    o = scene.objects[index]
    g = o.geometry()
    h = g.height
    mass = o.mass * mass_scale
    mu, mu_c = o.friction * friction_scale, o.contact_friction * friction_scale
    solid = f'contype="{_OBJECT}" conaffinity="{_OBJECT | _ARM}" friction="{mu_c:.9g} 0.005 0.0001" mass="0"'
    r, gcol = hex_rgba(o.color), settings.support_radius
    if o.shape == "box":
        sx, sy, sz = o.size  # type: ignore[misc]
        shape = f'<geom name="{o.name}" type="box" size="{sx / 2:.9g} {sy / 2:.9g} {sz / 2:.9g}" pos="0 0 {sz / 2:.9g}" rgba="{r}" {solid}/>'
        inertia = (mass / 12 * (sy**2 + sz**2), mass / 12 * (sx**2 + sz**2), mass / 12 * (sx**2 + sy**2))
    elif o.shape == "cylinder":
        rad, height = o.size  # type: ignore[misc]
        shape = (f'<geom name="{o.name}" type="cylinder" size="{rad:.9g} {height / 2:.9g}" pos="0 0 {height / 2:.9g}" '
                 f'rgba="{r}" {solid}/>')
        inertia = (mass * (3 * rad**2 + height**2) / 12, mass * (3 * rad**2 + height**2) / 12, mass * rad**2 / 2)
    else:
        hull = g.mesh.convex_hull
        assets.append(f'<mesh name="mesh_{o.name}" vertex="{_f(np.asarray(hull.vertices).ravel())}" '
                      f'face="{" ".join(str(int(i)) for i in np.asarray(hull.faces).ravel())}"/>')
        shape = f'<geom name="{o.name}" type="mesh" mesh="mesh_{o.name}" rgba="{r}" {solid}/>'
        ext = np.asarray(g.half_extents) * 2
        inertia = (mass / 12 * (ext[1]**2 + ext[2]**2), mass / 12 * (ext[0]**2 + ext[2]**2), mass / 12 * (ext[0]**2 + ext[1]**2))
    pts = support_layout(o, settings)
    support = "\n".join(f'<geom name="{o.name}_support{k}" type="sphere" size="{gcol:.9g}" pos="{p[0]:.9g} {p[1]:.9g} {gcol:.9g}" '
                        f'contype="0" conaffinity="{_SUPPORT}" friction="{mu:.9g} 0.005 0.0001" mass="0" rgba="0.2 0.2 0.2 1"/>'
                        for k, p in enumerate(pts))
    com = np.asarray(g.com_xy, dtype=float)
    z0 = scene.table.height
    half = pose[2] / 2
    return (f'<body name="obj_{o.name}" pos="{pose[0]:.9g} {pose[1]:.9g} {z0:.9g}" quat="{math.cos(half):.9g} 0 0 {math.sin(half):.9g}">\n'
            f'<freejoint name="free_{o.name}"/>\n'
            f'<inertial pos="{com[0]:.9g} {com[1]:.9g} {h / 2:.9g}" mass="{mass:.9g}" diaginertia="{_f(inertia)}"/>\n'
            f'{shape}\n{support}\n</body>')


def hex_rgba(color: str) -> str:
    c = color.lstrip("#")
    return _f((int(c[0:2], 16) / 255, int(c[2:4], 16) / 255, int(c[4:6], 16) / 255, 1.0))


def build_mjcf(scene: Scene, robot: Robot, *, poses: np.ndarray | None = None, mass_scales: Sequence[float] | None = None,
               friction_scales: Sequence[float] | None = None, settings: ExecutionSettings = ExecutionSettings()
               ) -> tuple[str, list[str]]:
    """Return the MJCF text of the scene (objects at ``poses``) and the arm's joint names."""
    m = len(scene.objects)
    poses = scene.start_poses() if poses is None else np.asarray(poses, dtype=float)
    mass_scales = [1.0] * m if mass_scales is None else list(mass_scales)
    friction_scales = [1.0] * m if friction_scales is None else list(friction_scales)
    arm, joints = _arm_xml(robot, settings)
    t = scene.table
    assets: list[str] = []
    objects = "\n".join(_object_xml(scene, i, poses[i], mass_scales[i], friction_scales[i], settings, assets) for i in range(m))
    obstacles = []
    for ob in scene.obstacles:
        if ob.shape == "box":
            sx, sy, sz = ob.size  # type: ignore[misc]
            half = ob.pose[3] / 2
            obstacles.append(f'<geom name="obstacle_{ob.name}" type="box" size="{sx / 2:.9g} {sy / 2:.9g} {sz / 2:.9g}" '
                             f'pos="{_f(ob.pose[:3])}" quat="{math.cos(half):.9g} 0 0 {math.sin(half):.9g}" '
                             f'contype="{_SUPPORT}" conaffinity="{_OBJECT | _ARM}"/>')
        elif ob.shape == "cylinder":
            rad, height = ob.size  # type: ignore[misc]
            obstacles.append(f'<geom name="obstacle_{ob.name}" type="cylinder" size="{rad:.9g} {height / 2:.9g}" '
                             f'pos="{_f(ob.pose[:3])}" contype="{_SUPPORT}" conaffinity="{_OBJECT | _ARM}"/>')
        else:
            raise RearrangementError(f"obstacle {ob.name!r}: a {ob.shape} obstacle is not supported in MuJoCo execution "
                                     "(boxes and cylinders are)")
    if settings.velocity_feedforward:  # controls: the joints' positions, then their velocities
        actuators = "\n".join([f'<position name="servo_{j}" joint="{j}" kp="{settings.kp:.9g}"/>' for j in joints]
                              + [f'<velocity name="damper_{j}" joint="{j}" kv="{settings.kv:.9g}"/>' for j in joints])
    else:
        actuators = "\n".join(f'<position name="servo_{j}" joint="{j}" kp="{settings.kp:.9g}" kv="{settings.kv:.9g}"/>'
                              for j in joints)
    xml = f"""<mujoco model="{scene.name}">
<compiler angle="radian" autolimits="true"/>
<option timestep="{settings.timestep:.9g}" cone="elliptic" impratio="10" integrator="implicitfast"/>
<asset>{"".join(assets)}</asset>
<worldbody>
<light pos="0.5 0 3" dir="0 0 -1"/>
<geom name="table" type="box" size="{t.size[0] / 2:.9g} {t.size[1] / 2:.9g} 0.02" pos="{t.position[0]:.9g} {t.position[1]:.9g} {t.height - 0.02:.9g}"
      contype="{_SUPPORT}" conaffinity="0" friction="0 0.005 0.0001" rgba="0.8 0.7 0.6 1"/>
{chr(10).join(obstacles)}
{arm}
{objects}
</worldbody>
<actuator>
{actuators}
</actuator>
</mujoco>"""
    return xml, joints


# ---------------------------------------------------------------------- running
def _yaw(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _reference(T: np.ndarray, Q: np.ndarray, t: float, blend: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The servos' references at t (s): Q (K, n) linearly interpolated over T (K,), and its velocity.

    The velocity is the slope of the segment (``blend = 0``), or with ``blend > 0`` the centred
    difference over ``blend`` seconds, continuous (:attr:`ExecutionSettings.velocity_blend`). The path
    holds its ends: the velocity is zero outside [T[0], T[-1]] (``blend = 0``), or further than
    ``blend / 2`` outside them (``blend > 0``: it ramps down to zero there)."""
    q = _interpolate(T, Q, t)
    if blend > 0.0:
        h = 0.5 * blend
        return q, (_interpolate(T, Q, t + h) - _interpolate(T, Q, t - h)) / blend
    i = int(np.searchsorted(T, t, side="right"))
    if i <= 0 or i >= len(T):
        return q, np.zeros(Q.shape[1])
    return q, (Q[i] - Q[i - 1]) / (T[i] - T[i - 1])


def _interpolate(T: np.ndarray, Q: np.ndarray, t: float) -> np.ndarray:
    """Q (K, n) linearly interpolated over T (K,) at t, held at its ends outside them."""
    i = int(np.searchsorted(T, t, side="right"))
    if i <= 0:
        return Q[0]
    if i >= len(T):
        return Q[-1]
    w = (t - T[i - 1]) / (T[i] - T[i - 1])
    return Q[i - 1] + w * (Q[i] - Q[i - 1])


def hold(data, q: np.ndarray) -> None:
    """Set a model's controls (from :func:`build_mjcf`) to hold the arm still at ``q``."""
    data.ctrl[:len(q)] = q
    data.ctrl[len(q):] = 0.0


class Simulation:
    """A plan's scene in MuJoCo under one perturbation draw, stepped by its caller (open or closed loop).

    The arm starts at ``q0`` with its servos holding it there; :meth:`step` advances one timestep with
    the servos' references; :meth:`poses` are the objects' (M, 3) world poses (x, y, heading), ``t``
    the simulated time (s).
    """

    def __init__(self, scene: Scene, robot: Robot, draw: PerturbationDraw, settings: ExecutionSettings,
                 q0: np.ndarray) -> None:
        mujoco = require_mujoco()
        self._mj = mujoco
        self.settings = settings
        start = scene.start_poses() + draw.offset
        xml, joints = build_mjcf(scene, robot, poses=start, mass_scales=draw.mass, friction_scales=draw.friction,
                                 settings=settings)
        try:
            self.model = mujoco.MjModel.from_xml_string(xml)
        except ValueError as exc:
            raise RearrangementError(f"MuJoCo cannot load the scene {scene.name!r}: {str(exc).splitlines()[0]}") from None
        self.data = mujoco.MjData(self.model)
        self.qadr = np.array([self.model.jnt_qposadr[self.model.joint(j).id] for j in joints])
        self.nq = len(joints)
        self.data.qpos[self.qadr] = q0
        hold(self.data, np.asarray(q0, dtype=float))
        mujoco.mj_forward(self.model, self.data)
        self.bodies = [self.model.body(f"obj_{o.name}").id for o in scene.objects]
        self.steps = 0
        # Who a geom belongs to, for the contacts: an arm link (its name) or an object (its name).
        self._owner: dict[int, str] = {}
        self._links: set[str] = set()
        for g in robot.collision_model.geometryObjects:
            gid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, f"arm_{g.name}")
            if gid >= 0:
                self._owner[gid] = robot.model.frames[g.parentFrame].name
                self._links.add(self._owner[gid])
        object_body = {b: o.name for b, o in zip(self.bodies, scene.objects)}
        for gid in range(self.model.ngeom):
            name = object_body.get(int(self.model.geom_bodyid[gid]))
            if name is not None:
                self._owner[gid] = name

    @property
    def t(self) -> float:
        return self.steps * self.settings.timestep

    def step(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> float:
        """One timestep towards the references; returns the arm's largest joint error from ``q_ref`` after it (rad)."""
        data = self.data
        data.ctrl[:self.nq] = q_ref
        if self.settings.velocity_feedforward:
            data.ctrl[self.nq:] = qd_ref
        self._mj.mj_step(self.model, data)
        self.steps += 1
        return float(np.abs(data.qpos[self.qadr] - q_ref).max())

    def poses(self) -> np.ndarray:
        """The objects' (M, 3) world poses: x, y (m) and heading (rad)."""
        return np.array([[*self.data.xpos[b, :2], _yaw(self.data.xquat[b])] for b in self.bodies])

    def heights(self) -> np.ndarray:
        """The objects' (M,) origin heights (m, world z): below the table top once one has fallen."""
        return self.data.xpos[self.bodies, 2].copy()

    def tilts(self) -> np.ndarray:
        """The objects' (M,) tilts (rad): the angle between each body's z axis and the world's (0 upright)."""
        zz = self.data.xmat[self.bodies, 8]   # the z-z entry of each body's rotation matrix
        return np.arccos(np.clip(zz, -1.0, 1.0))

    def contacts(self) -> tuple[tuple[str, str], ...]:
        """The pairs in contact now, as a plan's states name them: (link, object) and (object, object), sorted."""
        data, owner, links = self.data, self._owner, self._links
        pairs = set()
        for i in range(data.ncon):
            c = data.contact[i]
            a, b = owner.get(int(c.geom1)), owner.get(int(c.geom2))
            if a is None or b is None or a == b or (a in links and b in links):
                continue
            if b in links or (a not in links and b < a):
                a, b = b, a
            pairs.add((a, b))
        return tuple(sorted(pairs))

    def sample(self, slowdown: float) -> PlanState:
        """The simulation now as a plan state: plan time (s, the simulated time over ``slowdown``), the arm's
        configuration, the objects' world poses (M, 3) and the contacts."""
        return PlanState(self.t / slowdown, self.q(), self.poses(), self.contacts())

    def q(self) -> np.ndarray:
        """The arm's joint positions (rad)."""
        return self.data.qpos[self.qadr].copy()


def judge(plan_scene: Scene, final: np.ndarray, planned: np.ndarray) -> tuple[bool, float, dict[str, tuple[float, float]]]:
    """Whether the goal object ended in the goal region (its full radius), how far outside it (m; 0 inside),
    and each object's (position m, heading rad) error against ``planned`` (M, 3)."""
    scene = plan_scene
    errors = {o.name: (float(np.linalg.norm(final[i, :2] - planned[i, :2])), abs(wrap_angle(final[i, 2] - planned[i, 2])))
              for i, o in enumerate(scene.objects)}
    gi = scene.object_index(scene.goal.object)
    dist = float(np.linalg.norm(final[gi, :2] - np.asarray(scene.goal.position)))
    return dist <= scene.goal.radius, max(0.0, dist - scene.goal.radius), errors


def check_executable(plan: PlanResult) -> None:
    """Refuse, in one line, a plan that no execution can judge: no states, or a goal that is not an object's."""
    if not plan.states:
        raise RearrangementError("the plan has no states to execute")
    if not isinstance(plan.scene.goal, ObjectGoal):
        raise RearrangementError("execution judges object goals only (the goal names an object and a region)")


def execute_plan(plan: PlanResult, *, perturbation: Perturbation = Perturbation(), seed: int | None = 0,
                 settings: ExecutionSettings = ExecutionSettings(), trial: int = 0,
                 progress: Callable[[float], None] | None = None, problem: PlanningProblem | None = None) -> TrialResult:
    """Follow ``plan``'s joint trajectory open-loop in MuJoCo once; return the verdict and errors.

    ``problem``: the plan's scene, already built (its robot gives the MuJoCo arm); built here if absent.
    ``progress(fraction)`` is called about every 50 ms of simulated time.
    """
    check_executable(plan)
    scene = plan.scene
    draw = draw_perturbation(perturbation, len(scene.objects), seed, trial)
    robot = (problem or PlanningProblem(scene)).robot
    Q = np.array([s.q for s in plan.states], dtype=float)
    T = np.array([s.t for s in plan.states], dtype=float) * settings.slowdown
    sim = Simulation(scene, robot, draw, settings, Q[0])
    duration = float(T[-1]) + settings.settle
    n_steps = int(math.ceil(duration / settings.timestep))
    tracking = np.empty(n_steps)
    trajectory = [sim.sample(settings.slowdown)]
    every = max(1, int(round(0.05 / settings.timestep)))
    for k in range(n_steps):
        t = k * settings.timestep
        q_ref, qd_ref = _reference(T, Q, t, settings.velocity_blend)
        tracking[k] = sim.step(q_ref, qd_ref)
        if k % every == 0:
            trajectory.append(sim.sample(settings.slowdown))
            if progress is not None:
                progress(t / duration)
    final = sim.poses()
    success, distance, errors = judge(scene, final, np.asarray(plan.states[-1].poses, dtype=float))
    return TrialResult(success=success, goal_distance=distance, object_errors=errors,
                       max_tracking_error=float(tracking.max()), median_tracking_error=float(np.median(tracking)),
                       perturbation=draw.to_dict(), final_poses=final, paths=sampled_paths(trajectory),
                       trajectory=trajectory)


def sampled_paths(trajectory: list[PlanState]) -> np.ndarray | None:
    """The objects' (M, K, 2) positions at a run's samples after its first (its start): ``TrialResult.paths``."""
    if len(trajectory) < 2:
        return None
    return np.transpose(np.array([s.poses for s in trajectory[1:]], dtype=float)[:, :, :2], (1, 0, 2))


def executed_plan(plan: PlanResult, run: TrialResult) -> PlanResult:
    """A MuJoCo run of ``plan`` as a plan of its own, to scrub like one: its recorded states (every 50 ms of
    simulated time, timed in plan time), no actions, ``success`` the run's verdict; ``algorithm`` is the plan's."""
    if not run.trajectory:
        raise RearrangementError("this run recorded no trajectory")
    reason = StopReason.SOLVED if run.success else StopReason.NO_SOLUTION
    detail = "" if run.success else f"the goal object ended {100 * run.goal_distance:.1f} cm outside the goal region"
    return PlanResult(run.success, reason, run.planning_time, plan.algorithm, plan.seed, plan.scene, list(run.trajectory),
                      [], PlanStats(), None, detail, plan.settings)


def divergence(plan: PlanResult, run: TrialResult, threshold: float = 0.02) -> tuple[float, str, float] | None:
    """When (plan time, s) the run first has an object ``threshold`` m or more from where the plan has it at the same
    time (the plan's last state after it ends), which object, and by how much (m); None if it never does."""
    if not run.trajectory:
        return None
    T = np.array([s.t for s in plan.states], dtype=float)
    P = np.array([s.poses for s in plan.states], dtype=float)
    names = plan.scene.object_names
    for s in run.trajectory:
        i = min(len(T) - 1, int(np.searchsorted(T, s.t + 1e-9)))
        d = np.hypot(*(np.asarray(s.poses, dtype=float)[:, :2] - P[i][:, :2]).T)
        worst = int(np.argmax(d))
        if d[worst] >= threshold:
            return float(s.t), names[worst], float(d[worst])
    return None


def run_trials(plan: PlanResult, trials: int, *, perturbation: Perturbation = Perturbation(), seed: int | None = 0,
               settings: ExecutionSettings = ExecutionSettings(), loop=None,
               progress: Callable[[int, TrialResult], None] | None = None) -> list[TrialResult]:
    """``trials`` executions (each its own draw of the perturbation from ``seed``), open-loop, or closed-loop
    with ``loop`` (:class:`~.closed_loop.ClosedLoopSettings`) given: the same draws either way.
    ``progress(i, result)`` after each trial."""
    if trials < 1:
        raise RearrangementError(f"--trials: needs at least 1, got {trials}")
    check_executable(plan)
    problem = PlanningProblem.for_plan(plan)
    out = []
    for i in range(trials):
        if loop is None:
            result = execute_plan(plan, perturbation=perturbation, seed=seed, settings=settings, trial=i, problem=problem)
        else:
            from .closed_loop import execute_closed_loop

            result = execute_closed_loop(plan, perturbation=perturbation, seed=seed, trial=i, settings=settings,
                                         loop=loop, problem=problem)
        out.append(result)
        if progress is not None:
            progress(i, result)
    return out
