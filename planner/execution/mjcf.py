"""The MJCF text of a plan's scene: the arm, the table, the obstacles and the movable objects on their supports.

The model is written from the same sources the planner uses (one truth):

* **the arm** from the Pinocchio model (joint placements, axes, limits, link inertias) and its collision
  geometry (cylinders, spheres, boxes, capsules; meshes as the convex hulls planning collides), with a
  position servo per joint (and, with :attr:`~.settings.ExecutionSettings.velocity_feedforward`, a velocity
  servo) and gravity compensation (an arm controller would provide it);
* **the table** as a box; **obstacles** as fixed geoms;
* **each movable object** as a free body with its mass, standing on a set of small support spheres laid
  out as the planner's pressure model assumes (:func:`support_layout`). A box resting on its face touches
  MuJoCo's plane at its corners only (a box-plane contact has at most 4 points), which would change the
  friction torque; the spheres make the support what the planner assumed. Only the spheres touch the
  table (friction = the object's ``friction``); the object's solid touches the arm and the other objects
  (friction = its ``contact_friction``).

Elliptic friction cones with a high ``impratio``, as MuJoCo's documentation advises for sliding friction.
Lengths in metres, angles in radians, masses in kilograms.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import RearrangementError
from ..scene import Pressure, Robot, Scene, ShapeKind
from ..scene.link_shapes import LinkShape, PrimitiveKind, link_hull, link_shape
from .settings import ExecutionSettings

__all__ = ["build_mjcf", "hex_rgba", "joint_axis", "object_inertia", "support_layout"]

_ARM, _OBJECT, _SUPPORT = 2, 4, 1   # contype bits: arm links, object solids, the table's support contacts


def _f(v: Sequence[float]) -> str:
    return " ".join(f"{float(x):.9g}" for x in v)


def _quat(R: np.ndarray) -> str:
    import pinocchio as pin

    q = pin.Quaternion(np.asarray(R, dtype=float))
    return _f((q.w, q.x, q.y, q.z))


def _hull_asset(name: str, vertices: np.ndarray, faces: np.ndarray) -> str:
    """An MJCF mesh asset of a convex hull (vertices (V, 3) m, faces (F, 3) indices)."""
    return (f'<mesh name="{name}" vertex="{_f(np.asarray(vertices).ravel())}" '
            f'face="{" ".join(str(int(i)) for i in np.asarray(faces).ravel())}"/>')


def _geom_xml(shape: LinkShape | None, placement, name: str, extra: str, assets: list[str]) -> str | None:
    """The MJCF geom of a link's shape (None for a kind this package does not use). A mesh is its convex hull, as
    coal collides it in planning (:mod:`planner.collision.coal_pairs`), added to ``assets``."""
    if shape is None:
        return None
    pos, quat = _f(placement.translation), _quat(placement.rotation)
    if shape.kind is PrimitiveKind.MESH:
        hull = link_hull(shape)
        assets.append(_hull_asset(f"mesh_{name}", hull.vertices, hull.faces))
        return f'<geom name="{name}" type="mesh" mesh="mesh_{name}" pos="{pos}" quat="{quat}" {extra}/>'
    if shape.kind is PrimitiveKind.SPHERE:
        size = f"{shape.radius:.9g}"
    elif shape.kind is PrimitiveKind.BOX:
        size = _f(shape.half_extents)
    else:  # cylinder, capsule: radius and half length, along z
        size = f"{shape.radius:.9g} {shape.half_length:.9g}"
    return f'<geom name="{name}" type="{shape.kind}" size="{size}" pos="{pos}" quat="{quat}" {extra}/>'


def joint_axis(robot: Robot, j: int) -> tuple[str, tuple[float, float, float]]:
    """Pinocchio joint ``j``'s kind (``"hinge"`` or ``"slide"``) and unit axis in its own frame; a one-line error for
    a joint type a simulator cannot take."""
    model = robot.model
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
        raise RearrangementError(f"{robot.urdf}: joint {model.names[j]}: type {short} cannot be simulated "
                                 "(revolute and prismatic joints can)")
    return kind, tuple(float(a) for a in axis)  # type: ignore[return-value]


def _arm_xml(robot: Robot, settings: ExecutionSettings, assets: list[str]) -> tuple[str, list[str]]:
    """Nested bodies of the arm (joint frames from Pinocchio), and the joint names in order (mesh hulls go to
    ``assets``)."""
    model = robot.model
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)
    geoms: dict[int, list] = {}
    for g in robot.collision_model.geometryObjects:
        geoms.setdefault(int(g.parentJoint), []).append(g)
    names = []
    arm_geom = f'contype="{_ARM}" conaffinity="{_OBJECT}" friction="0 0.005 0.0001" rgba="0.8 0.8 0.8 1"'

    def body(j: int) -> str:
        M = model.jointPlacements[j]
        kind, axis = joint_axis(robot, j)
        names.append(model.names[j])
        I = model.inertias[j]
        inertia = np.asarray(I.inertia)
        mass = max(float(I.mass), 1e-3)
        full = _f((max(inertia[0, 0], 1e-5), max(inertia[1, 1], 1e-5), max(inertia[2, 2], 1e-5),
                   inertia[0, 1], inertia[0, 2], inertia[1, 2]))
        lo, hi = robot.lower[j - 1], robot.upper[j - 1]
        parts = [f'<body name="{model.names[j]}_body" pos="{_f(M.translation)}" quat="{_quat(M.rotation)}" gravcomp="1">',
                 (f'<joint name="{model.names[j]}" type="{kind}" axis="{_f(axis)}" range="{lo:.9g} {hi:.9g}" '
                  f'limited="true" damping="2" armature="0.1"/>'),
                 f'<inertial pos="{_f(I.lever)}" mass="{mass:.9g}" fullinertia="{full}"/>']
        for g in geoms.get(j, []):
            xml = _geom_xml(link_shape(g), g.placement, f"arm_{g.name}", arm_geom, assets)
            if xml is not None:
                parts.append(xml)
        for c in children.get(j, []):
            parts.append(body(c))
        parts.append("</body>")
        return "\n".join(parts)

    bodies = "\n".join(body(j) for j in children.get(0, []))
    base = [_geom_xml(link_shape(g), g.placement, f"arm_{g.name}", arm_geom, assets) for g in geoms.get(0, [])]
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
    Without it every point is inset by the sphere's radius and all are moved to match ``c``, so the
    support's hull is smaller than the footprint and MuJoCo's objects tip under pushes the planner lets
    through.
    """
    from ..physics import LimitSurface

    settings = ExecutionSettings() if settings is None else settings
    g = obj.geometry()
    fp = np.asarray(g.footprint, dtype=float)
    ls = LimitSurface.for_object(obj)
    centre = np.asarray(ls.centre, dtype=float)
    ring = fp if (obj.pressure is Pressure.CORNERS or len(fp) <= 4) else fp[::max(1, len(fp) // 16)]
    if not settings.support_outline:
        inset = settings.support_radius
        middle = fp.mean(axis=0)
        shrink = lambda p: middle + (p - middle) * max(0.0, 1 - inset / max(np.linalg.norm(p - middle), 1e-9))
        pts = _grid_support(fp, settings) if obj.pressure is Pressure.UNIFORM else np.array([shrink(p) for p in ring])
        return _scaled(pts, centre, ls.c, np.ones(len(pts), dtype=bool))
    if obj.pressure != "uniform":   # the outline (its points' mean distance is the ring's c up to the sampling)
        return _scaled(ring, centre, ls.c, np.ones(len(ring), dtype=bool)) if obj.pressure is Pressure.RIM else ring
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


def object_inertia(obj, mass: float) -> tuple[float, float, float]:
    """The principal moments (kg m², about the centre of mass, body axes) of a movable object of ``mass`` kg: its
    box or cylinder, or a mesh's bounding box."""
    if obj.shape is ShapeKind.BOX:
        sx, sy, sz = obj.size
        return mass / 12 * (sy**2 + sz**2), mass / 12 * (sx**2 + sz**2), mass / 12 * (sx**2 + sy**2)
    if obj.shape is ShapeKind.CYLINDER:
        rad, height = obj.size
        return mass * (3 * rad**2 + height**2) / 12, mass * (3 * rad**2 + height**2) / 12, mass * rad**2 / 2
    ext = np.asarray(obj.geometry().half_extents) * 2
    return mass / 12 * (ext[1]**2 + ext[2]**2), mass / 12 * (ext[0]**2 + ext[2]**2), mass / 12 * (ext[0]**2 + ext[1]**2)


def _object_xml(scene: Scene, index: int, pose: np.ndarray, mass_scale: float, friction_scale: float,
                settings: ExecutionSettings, assets: list[str]) -> str:
    o = scene.objects[index]
    g = o.geometry()
    h = g.height
    mass = o.mass * mass_scale
    mu, mu_c = o.friction * friction_scale, o.contact_friction * friction_scale
    solid = f'contype="{_OBJECT}" conaffinity="{_OBJECT | _ARM}" friction="{mu_c:.9g} 0.005 0.0001" mass="0"'
    r, gcol = hex_rgba(o.color), settings.support_radius
    if o.shape is ShapeKind.BOX:
        sx, sy, sz = o.size  # type: ignore[misc]
        shape = f'<geom name="{o.name}" type="box" size="{sx / 2:.9g} {sy / 2:.9g} {sz / 2:.9g}" pos="0 0 {sz / 2:.9g}" rgba="{r}" {solid}/>'
    elif o.shape is ShapeKind.CYLINDER:
        rad, height = o.size  # type: ignore[misc]
        shape = (f'<geom name="{o.name}" type="cylinder" size="{rad:.9g} {height / 2:.9g}" pos="0 0 {height / 2:.9g}" '
                 f'rgba="{r}" {solid}/>')
    else:
        hull = g.mesh.convex_hull
        assets.append(_hull_asset(f"mesh_{o.name}", hull.vertices, hull.faces))
        shape = f'<geom name="{o.name}" type="mesh" mesh="mesh_{o.name}" rgba="{r}" {solid}/>'
    inertia = object_inertia(o, mass)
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
               friction_scales: Sequence[float] | None = None, settings: ExecutionSettings | None = None
               ) -> tuple[str, list[str]]:
    """The MJCF text of the scene (objects at ``poses`` (M, 3), world frame; masses and frictions scaled per object)
    and the arm's joint names in control order. ``settings``: the servos and supports (default: the defaults)."""
    settings = ExecutionSettings() if settings is None else settings
    m = len(scene.objects)
    poses = scene.start_poses() if poses is None else np.asarray(poses, dtype=float)
    mass_scales = [1.0] * m if mass_scales is None else list(mass_scales)
    friction_scales = [1.0] * m if friction_scales is None else list(friction_scales)
    assets: list[str] = []
    arm, joints = _arm_xml(robot, settings, assets)
    t = scene.table
    objects = "\n".join(_object_xml(scene, i, poses[i], mass_scales[i], friction_scales[i], settings, assets) for i in range(m))
    obstacles = []
    for ob in scene.obstacles:
        if ob.shape is ShapeKind.BOX:
            sx, sy, sz = ob.size  # type: ignore[misc]
            half = ob.pose[3] / 2
            obstacles.append(f'<geom name="obstacle_{ob.name}" type="box" size="{sx / 2:.9g} {sy / 2:.9g} {sz / 2:.9g}" '
                             f'pos="{_f(ob.pose[:3])}" quat="{math.cos(half):.9g} 0 0 {math.sin(half):.9g}" '
                             f'contype="{_SUPPORT}" conaffinity="{_OBJECT | _ARM}"/>')
        elif ob.shape is ShapeKind.CYLINDER:
            rad, height = ob.size  # type: ignore[misc]
            obstacles.append(f'<geom name="obstacle_{ob.name}" type="cylinder" size="{rad:.9g} {height / 2:.9g}" '
                             f'pos="{_f(ob.pose[:3])}" contype="{_SUPPORT}" conaffinity="{_OBJECT | _ARM}"/>')
        else:
            raise RearrangementError(f"obstacle {ob.name!r}: a {ob.shape} obstacle is not supported in MuJoCo execution "
                                     "(boxes and cylinders are)")
    kp = robot.servo.kp if settings.kp is None else settings.kp
    kv = robot.servo.kv if settings.kv is None else settings.kv
    if settings.velocity_feedforward:  # controls: the joints' positions, then their velocities
        actuators = "\n".join([f'<position name="servo_{j}" joint="{j}" kp="{kp:.9g}"/>' for j in joints]
                              + [f'<velocity name="damper_{j}" joint="{j}" kv="{kv:.9g}"/>' for j in joints])
    else:
        actuators = "\n".join(f'<position name="servo_{j}" joint="{j}" kp="{kp:.9g}" kv="{kv:.9g}"/>'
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
