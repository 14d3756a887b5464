"""A plan's scene in Drake, stepped by its caller: a second, independent engine beside MuJoCo.

:class:`DrakeSimulation` has :class:`~.simulation.Simulation`'s interface (``step``, ``poses``, ``heights``,
``tilts``, ``contacts``, ``sample``, ``q``), so the open loop (:mod:`.open_loop`) follows a plan in either. It
is built from the same sources as the MuJoCo model (:mod:`.mjcf`), with Drake's own contact physics:

* **the arm** from the Pinocchio model: one rigid body per joint with its inertia, revolute (or prismatic)
  joints at Pinocchio's placements, the collision geometry (meshes as the convex hulls planning collides),
  and a PD servo per joint solved implicitly by Drake's SAP solver (the same gains as MuJoCo's servos, fed
  the plan's joint positions and velocities), plus gravity compensation from Pinocchio (MuJoCo's
  ``gravcomp``);
* **the table** as a box; **obstacles** as fixed boxes and cylinders;
* **each movable object** as a free body with its mass, standing on small support spheres laid out as the
  planner's pressure model assumes (:func:`~.mjcf.support_layout`, the same points as MuJoCo's). Only the
  spheres touch the table and the obstacles; the object's solid touches the arm and the other objects.

Contact is Drake's: :attr:`DrakeContact.POINT` (compliant point contact) or :attr:`DrakeContact.HYDROELASTIC`
(pressure fields over contact patches, with point contact where a pair has no hydroelastic representation).
Drake combines two geometries' friction coefficients as ``2 a b / (a + b)``; each geometry's coefficient is
chosen so that every pair gets the coefficient MuJoCo's model gives it (the object's ``friction`` on the
table, its ``contact_friction`` against the arm). ``drake`` is an optional extra for benchmarks and tests
(``pip install 'whole-arm-rearrangement[drake]'``). SI units.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import RearrangementError
from ..planning.types import PlanState
from ..scene import Robot, Scene, ShapeKind
from ..scene.link_shapes import LinkShape, PrimitiveKind, link_hull, link_shape
from ..util import StrEnum
from .mjcf import joint_axis, object_inertia, support_layout
from .settings import ExecutionSettings
from .simulation import named_pairs

__all__ = ["DrakeContact", "DrakeSimulation", "require_drake"]

TIME_STEP = 1e-3           # s, Drake's discrete step (SAP)
POINT_STIFFNESS = 1e5      # N/m, point contact's stiffness
HYDRO_MODULUS = 1e7        # Pa, the hydroelastic modulus of the compliant geometries (objects, their supports)
DISSIPATION = 5.0          # s/m, Hunt–Crossley dissipation
RELAXATION = 0.01          # s, SAP's linear-model relaxation time
ARM_FRICTION = 1.0         # every arm link's (and the table's) coefficient; the others are solved to match pairs


class DrakeContact(StrEnum):
    """Drake's contact model for :class:`DrakeSimulation`."""

    POINT = "point"
    HYDROELASTIC = "hydroelastic"


def require_drake():
    """Import and return ``pydrake.all``, or raise a one-line error telling how to install it."""
    try:
        import pydrake.all as drake
    except ImportError:
        raise RearrangementError("simulating in Drake needs the drake package: "
                                 "pip install 'whole-arm-rearrangement[drake]'") from None
    return drake


def _matched(mu: float, other: float = ARM_FRICTION) -> float:
    """The coefficient a geometry needs so that Drake's combination ``2 a b / (a + b)`` with ``other`` gives ``mu``."""
    if mu <= 0:
        return 0.0
    return mu * other / (2 * other - mu)


def _yaw_of(R: np.ndarray) -> float:
    return math.atan2(float(R[1, 0]), float(R[0, 0]))


class DrakeSimulation:
    """A plan's scene in Drake under one perturbation draw (``draw``: a :class:`~.simulation.PerturbationDraw`), the arm
    starting at ``q0`` with its servos holding it there."""

    def __init__(self, scene: Scene, robot: Robot, draw, settings: ExecutionSettings, q0: np.ndarray,
                 contact: DrakeContact = DrakeContact.POINT) -> None:
        d = require_drake()
        import pinocchio as pin

        self._d, self._pin = d, pin
        self.settings, self.robot, self.contact = settings, robot, contact
        self._pin_data = robot.model.createData()
        builder = d.DiagramBuilder()
        config = d.MultibodyPlantConfig(time_step=TIME_STEP, discrete_contact_approximation="sap",
                                        contact_model="point" if contact is DrakeContact.POINT
                                        else "hydroelastic_with_fallback")
        plant, scene_graph = d.AddMultibodyPlant(config, builder)
        self.plant = plant
        self._owner: dict[object, str] = {}     # geometry id → the arm link or object that owns it
        self._links: set[str] = set()
        groups: dict[str, list] = {"arm": [], "table": [], "solid": [], "support": [], "obstacle": []}
        self._arm = plant.AddModelInstance("arm")
        self._objects = plant.AddModelInstance("objects")
        self._joints = self._add_arm(robot, settings, groups)
        self._add_table(scene, groups)
        start = scene.start_poses() + draw.offset
        self._bodies = [self._add_object(scene, i, draw.mass[i], draw.friction[i], settings, groups)
                        for i in range(len(scene.objects))]
        plant.Finalize()
        self._filter(scene_graph, groups)
        diagram = builder.Build()
        self._simulator = d.Simulator(diagram)
        self._context = self._simulator.get_mutable_context()
        self._plant_context = plant.GetMyMutableContextFromRoot(self._context)
        ctx = self._plant_context
        for body, pose, obj in zip(self._bodies, start, scene.objects):
            X = d.RigidTransform(d.RotationMatrix.MakeZRotation(float(pose[2])),
                                 [float(pose[0]), float(pose[1]), scene.table.height])
            plant.SetFreeBodyPose(ctx, body, X)
        q0 = np.asarray(q0, dtype=float)
        for joint, qi in zip(self._joints, q0):
            if isinstance(joint, d.RevoluteJoint):
                joint.set_angle(ctx, float(qi))
            else:
                joint.set_translation(ctx, float(qi))
        self._desired = plant.get_desired_state_input_port(self._arm)
        self._actuation = plant.get_actuation_input_port(self._arm)
        self._hold(q0, np.zeros_like(q0))
        self._simulator.Initialize()
        self.steps = 0
        self.nq = len(q0)

    # The model ------------------------------------------------------------------------------------------------

    def _shape(self, shape: LinkShape, name: str):
        d = self._d
        if shape.kind is PrimitiveKind.SPHERE:
            return d.Sphere(shape.radius)
        if shape.kind is PrimitiveKind.BOX:
            return d.Box(*(2 * np.asarray(shape.half_extents)))
        if shape.kind is PrimitiveKind.CYLINDER:
            return d.Cylinder(shape.radius, 2 * shape.half_length)
        if shape.kind is PrimitiveKind.CAPSULE:
            return d.Capsule(shape.radius, 2 * shape.half_length)
        hull = link_hull(shape)
        return d.Convex(d.MeshSource(d.InMemoryMesh(d.MemoryFile(_obj_text(hull.vertices, hull.faces), ".obj", name))))

    def _props(self, mu: float, compliant: bool, resolution: float):
        d = self._d
        props = d.ProximityProperties()
        d.AddContactMaterial(dissipation=DISSIPATION, point_stiffness=POINT_STIFFNESS,
                             friction=d.CoulombFriction(mu, mu), properties=props)
        props.AddProperty("material", "relaxation_time", RELAXATION)
        if self.contact is DrakeContact.HYDROELASTIC:
            if compliant:
                d.AddCompliantHydroelasticProperties(resolution_hint=resolution, hydroelastic_modulus=HYDRO_MODULUS,
                                                     properties=props)
            else:
                d.AddRigidHydroelasticProperties(resolution_hint=resolution, properties=props)
        return props

    def _register(self, body, X, shape, name: str, props, owner: str | None, group: list) -> None:
        gid = self.plant.RegisterCollisionGeometry(body, X, shape, name, props)
        group.append(gid)
        if owner is not None:
            self._owner[gid] = owner

    def _add_arm(self, robot: Robot, settings: ExecutionSettings, groups) -> list:
        d, plant, model = self._d, self.plant, robot.model
        kp = robot.servo.kp if settings.kp is None else settings.kp
        kv = robot.servo.kv if settings.kv is None else settings.kv
        bodies = {0: plant.world_body()}
        joints = []
        for j in range(1, model.njoints):
            I = model.inertias[j]
            inertia = np.asarray(I.inertia)
            mass = max(float(I.mass), 1e-3)
            rot = d.RotationalInertia(max(inertia[0, 0], 1e-5), max(inertia[1, 1], 1e-5), max(inertia[2, 2], 1e-5),
                                      inertia[0, 1], inertia[0, 2], inertia[1, 2])
            body = plant.AddRigidBody(f"{model.names[j]}_body", self._arm,
                                      d.SpatialInertia.MakeFromCentralInertia(mass, np.asarray(I.lever), rot))
            bodies[j] = body
            M = model.jointPlacements[j]
            parent = bodies[int(model.parents[j])]
            frame = plant.AddFrame(d.FixedOffsetFrame(f"{model.names[j]}_frame", parent.body_frame(),
                                                      d.RigidTransform(d.RotationMatrix(M.rotation), M.translation)))
            kind, axis = joint_axis(robot, j)
            make = d.RevoluteJoint if kind == "hinge" else d.PrismaticJoint
            joint = plant.AddJoint(make(model.names[j], frame, body.body_frame(), np.asarray(axis), 2.0))
            actuator = plant.AddJointActuator(f"servo_{model.names[j]}", joint)
            actuator.set_controller_gains(d.PdControllerGains(p=kp, d=kv))
            actuator.set_default_rotor_inertia(0.1)
            actuator.set_default_gear_ratio(1.0)
            joints.append(joint)
        props = self._props(ARM_FRICTION, False, 0.02)
        for g in robot.collision_model.geometryObjects:
            shape = link_shape(g)
            if shape is None:
                continue
            owner = robot.model.frames[g.parentFrame].name
            self._links.add(owner)
            P = g.placement
            self._register(bodies[int(g.parentJoint)], d.RigidTransform(d.RotationMatrix(P.rotation), P.translation),
                           self._shape(shape, f"arm_{g.name}"), f"arm_{g.name}", props, owner, groups["arm"])
        return joints

    def _add_table(self, scene: Scene, groups) -> None:
        d, plant, t = self._d, self.plant, scene.table
        world = plant.world_body()
        props = self._props(ARM_FRICTION, False, 0.05)
        self._register(world, d.RigidTransform([t.position[0], t.position[1], t.height - 0.02]),
                       d.Box(t.size[0], t.size[1], 0.04), "table", props, None, groups["table"])
        for ob in scene.obstacles:
            if ob.shape is ShapeKind.BOX:
                shape = d.Box(*ob.size)
            elif ob.shape is ShapeKind.CYLINDER:
                shape = d.Cylinder(ob.size[0], ob.size[1])
            else:
                raise RearrangementError(f"obstacle {ob.name!r}: a {ob.shape} obstacle is not supported in Drake "
                                         "(boxes and cylinders are)")
            X = d.RigidTransform(d.RotationMatrix.MakeZRotation(float(ob.pose[3]) if len(ob.pose) > 3 else 0.0),
                                 list(ob.pose[:3]))
            self._register(world, X, shape, f"obstacle_{ob.name}", props, None, groups["obstacle"])

    def _add_object(self, scene: Scene, index: int, mass_scale: float, friction_scale: float,
                    settings: ExecutionSettings, groups):
        d, plant = self._d, self.plant
        o = scene.objects[index]
        g = o.geometry()
        mass = o.mass * mass_scale
        com = np.asarray(g.com_xy, dtype=float)
        Ixx, Iyy, Izz = object_inertia(o, mass)
        body = plant.AddRigidBody(f"obj_{o.name}", self._objects, d.SpatialInertia.MakeFromCentralInertia(
            mass, [com[0], com[1], g.height / 2], d.RotationalInertia(Ixx, Iyy, Izz)))
        mu, mu_c = o.friction * friction_scale, o.contact_friction * friction_scale
        solid = self._props(_matched(mu_c), True, 0.01)
        if o.shape is ShapeKind.BOX:
            shape, X = d.Box(*o.size), d.RigidTransform([0.0, 0.0, o.size[2] / 2])
        elif o.shape is ShapeKind.CYLINDER:
            shape, X = d.Cylinder(o.size[0], o.size[1]), d.RigidTransform([0.0, 0.0, o.size[1] / 2])
        else:
            hull = g.mesh.convex_hull
            shape = d.Convex(d.MeshSource(d.InMemoryMesh(d.MemoryFile(_obj_text(hull.vertices, hull.faces), ".obj",
                                                                      o.name))))
            X = d.RigidTransform()
        self._register(body, X, shape, o.name, solid, o.name, groups["solid"])
        r = settings.support_radius
        support = self._props(_matched(mu), True, r)
        for k, p in enumerate(support_layout(o, settings)):
            self._register(body, d.RigidTransform([float(p[0]), float(p[1]), r]), d.Sphere(r), f"{o.name}_support{k}",
                           support, o.name, groups["support"])
        return body

    def _filter(self, scene_graph, groups) -> None:
        """The pairs MuJoCo's contype/conaffinity bits allow, and no others: solids with solids, the arm and the
        obstacles; supports with the table and the obstacles; the arm with the obstacles."""
        d = self._d
        sets = {k: d.GeometrySet(v) for k, v in groups.items()}
        decl = d.CollisionFilterDeclaration()
        decl.ExcludeWithin(sets["arm"]).ExcludeWithin(sets["support"])
        decl.ExcludeBetween(sets["arm"], sets["table"]).ExcludeBetween(sets["arm"], sets["support"])
        decl.ExcludeBetween(sets["solid"], sets["table"]).ExcludeBetween(sets["solid"], sets["support"])
        scene_graph.collision_filter_manager().Apply(decl)

    # Stepping -------------------------------------------------------------------------------------------------

    def _hold(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> None:
        ctx = self._plant_context
        self._desired.FixValue(ctx, np.concatenate([q_ref, qd_ref]))
        g = self._pin.computeGeneralizedGravity(self.robot.model, self._pin_data, self.q())
        self._actuation.FixValue(ctx, np.asarray(g, dtype=float))

    @property
    def t(self) -> float:
        return self.steps * self.settings.timestep

    def step(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> float:
        """``settings.timestep`` s towards the references (in Drake's own steps); the arm's largest joint error after."""
        self._hold(np.asarray(q_ref, dtype=float), np.asarray(qd_ref, dtype=float))
        self.steps += 1
        self._simulator.AdvanceTo(self.steps * self.settings.timestep)
        return float(np.abs(self.q() - q_ref).max())

    def _X(self, body):
        return self.plant.EvalBodyPoseInWorld(self._plant_context, body)

    def poses(self) -> np.ndarray:
        """The objects' (M, 3) world poses: x, y (m) and heading (rad)."""
        out = []
        for b in self._bodies:
            X = self._X(b)
            out.append([*X.translation()[:2], _yaw_of(X.rotation().matrix())])
        return np.array(out, dtype=float).reshape(len(self._bodies), 3)

    def heights(self) -> np.ndarray:
        """The objects' (M,) origin heights (m, world z)."""
        return np.array([self._X(b).translation()[2] for b in self._bodies])

    def tilts(self) -> np.ndarray:
        """The objects' (M,) tilts (rad): the angle between each body's z axis and the world's."""
        return np.array([math.acos(max(-1.0, min(1.0, float(self._X(b).rotation().matrix()[2, 2]))))
                         for b in self._bodies])

    def contacts(self) -> tuple[tuple[str, str], ...]:
        """The pairs in contact now, as a plan's states name them: (link, object) and (object, object), sorted."""
        results = self.plant.get_contact_results_output_port().Eval(self._plant_context)
        ids = [(results.point_pair_contact_info(i).point_pair().id_A,
                results.point_pair_contact_info(i).point_pair().id_B) for i in range(results.num_point_pair_contacts())]
        ids += [(results.hydroelastic_contact_info(i).contact_surface().id_M(),
                 results.hydroelastic_contact_info(i).contact_surface().id_N())
                for i in range(results.num_hydroelastic_contacts())]
        return named_pairs(self._owner, self._links, ids)

    def sample(self, slowdown: float) -> PlanState:
        """The simulation now as a plan state (plan time: the simulated time over ``slowdown``)."""
        return PlanState(self.t / slowdown, self.q(), self.poses(), self.contacts())

    def q(self) -> np.ndarray:
        """The arm's joint positions (rad)."""
        return np.asarray(self.plant.GetPositions(self._plant_context, self._arm), dtype=float).copy()


def _obj_text(vertices: np.ndarray, faces: np.ndarray) -> str:
    """A Wavefront OBJ of a mesh (vertices (V, 3) m, faces (F, 3) indices)."""
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in np.asarray(vertices, dtype=float)]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in np.asarray(faces, dtype=int)]
    return "\n".join(lines) + "\n"
