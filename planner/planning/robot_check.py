"""Checking an arm before planning with it: ``rearrange robot check`` and :func:`check_robot`.

An arm is usable when its ready configuration is a start (the hand on the push plane, upright,
the arm touching neither itself nor the table), when its hand reaches its workspace's table on
the push plane, and when the compiled engine computes its kinematics as Pinocchio does (the
engine evaluates the model Pinocchio built; the check measures it on random configurations).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..collision import CollisionWorld
from ..errors import RearrangementError
from ..physics import PushingModel
from ..scene import MovableObject, ObjectGoal, RobotSpec, Scene, ShapeKind, Table, build_robot
from ..scene.description import RobotDescription
from .propagation import Propagator

__all__ = ["ENGINE_TOLERANCE", "RobotCheck", "check_robot"]

ENGINE_TOLERANCE = 1e-9
"""Largest difference (m, or rad for rotations and the Jacobian's angular rows) between the compiled engine's
kinematics and Pinocchio's that the check accepts; on the shipped arms it is below 1e-12."""


@dataclass(frozen=True)
class RobotCheck:
    """What :func:`check_robot` found.

    Attributes:
        name: the robot.
        joints: its configuration's size.
        end_effector: the frame held on the push plane.
        start_problem: why its ready configuration is no start, or None.
        reach_points: grid points over the workspace's table (5 cm apart, 5 cm inside its edges).
        unreached: the ``(x, y)`` points the hand does not reach on the push plane, upright, the arm touching nothing.
        engine_error: largest difference between the compiled engine's joint placements and hand Jacobian and
            Pinocchio's, over the random configurations checked (None: the engine cannot be built here).
        samples: random configurations compared.
    """

    name: str
    joints: int
    end_effector: str
    start_problem: str | None
    reach_points: int
    unreached: tuple[tuple[float, float], ...]
    engine_error: float | None
    samples: int

    @property
    def ok(self) -> bool:
        """Whether every check passed."""
        return (self.start_problem is None and not self.unreached
                and (self.engine_error is None or self.engine_error <= ENGINE_TOLERANCE))

    def lines(self) -> list[str]:
        """The report, a line per check."""
        out = [f"{self.name}: {self.joints} joints, end effector {self.end_effector!r}",
               f"start      {'valid' if self.start_problem is None else 'INVALID: ' + self.start_problem}"]
        reached = self.reach_points - len(self.unreached)
        reach = f"reach      {reached} of {self.reach_points} table points on the push plane"
        if self.unreached:
            shown = ", ".join(f"[{x:.2f}, {y:.2f}]" for x, y in self.unreached[:6])
            reach += f"; not reached: {shown}" + (" ..." if len(self.unreached) > 6 else "")
        out.append(reach)
        if self.engine_error is None:
            out.append("engine     not built here (no C++ compiler): the planner runs the reference physics")
        else:
            verdict = "agrees" if self.engine_error <= ENGINE_TOLERANCE else "DISAGREES"
            out.append(f"engine     {verdict} with Pinocchio on {self.samples} random configurations "
                       f"(largest difference {self.engine_error:.1e})")
        return out


def _check_scene(description: RobotDescription) -> Scene:
    """The robot at its ready configuration over its workspace's table, one small box at the table's far corner."""
    w = description.workspace
    if w is None or description.ready is None:
        raise RearrangementError(f"{description.name}: its robot file gives no workspace and ready configuration "
                                 "to check (keys 'workspace' and 'ready')")
    table = Table(position=w.table_position, size=w.table_size, height=w.table_height)
    corner = (w.table_position[0] + w.table_size[0] / 2 - 0.04, w.table_position[1] + w.table_size[1] / 2 - 0.04)
    box = MovableObject(name="target", shape=ShapeKind.BOX, size=(0.03, 0.03, 0.03), pose=(*corner, 0.0))
    spec = RobotSpec(model=None, urdf=description.urdf, end_effector=description.end_effector or "",
                     base=description.base, start=description.ready, options=description.options)
    return Scene(name=f"{description.name}_check", robot=spec, table=table, objects=(box,),
                 goal=ObjectGoal(object="target", position=w.goal, radius=w.goal_radius), push_height=w.push_height)


def check_robot(description: RobotDescription, *, samples: int = 200, seed: int = 0) -> RobotCheck:
    """Check a shipped robot's description: its start, its reach over its workspace and the engine's kinematics.

    Raises:
        RearrangementError: the description gives no workspace or ready configuration.
    """
    scene = _check_scene(description)
    robot = build_robot(scene)
    world = CollisionWorld(scene, robot)
    propagator = Propagator(scene)
    q0 = np.asarray(description.ready, dtype=float)
    why = robot.check_configuration(q0)
    if why is None and not world.arm_is_valid(q0):
        v = world.violations(q0, scene.start_poses())
        why = v[0].describe(world.settings.penetration_tolerance) if v else "the arm collides"
    if why is None and propagator.plane_error(q0) > 10 * propagator.tolerance:
        why = f"the hand is off the push plane or not upright (by {propagator.plane_error(q0):.3g})"

    w = scene.table
    half = np.asarray(w.size) / 2 - 0.05
    xs = np.arange(w.position[0] - half[0], w.position[0] + half[0] + 1e-9, 0.05)
    ys = np.arange(w.position[1] - half[1], w.position[1] + half[1] + 1e-9, 0.05)
    rng = np.random.default_rng(seed)
    seeds = [q0] + [robot.random_configuration(rng) for _ in range(8)]
    unreached = []
    for x in xs:
        for y in ys:
            if robot.reach_upright((x, y, scene.push_plane_z), seeds, accept=world.arm_is_valid, max_iterations=150,
                                   tolerance=1e-6) is None:
                unreached.append((float(x), float(y)))

    engine = PushingModel(scene).engine
    error = None
    if engine is not None:
        error = 0.0
        data = robot.model.createData()
        for _ in range(samples):
            q = robot.random_configuration(rng)
            R, t = engine.joint_placements(q)
            pin.forwardKinematics(robot.model, data, q)
            for j in range(robot.model.njoints):
                error = max(error, float(np.abs(R[j] - data.oMi[j].rotation).max()),
                            float(np.abs(t[j] - data.oMi[j].translation).max()))
            J = pin.computeFrameJacobian(robot.model, data, q, robot.end_effector, pin.LOCAL_WORLD_ALIGNED)
            error = max(error, float(np.abs(engine.hand_jacobian(q) - J).max()))
    return RobotCheck(name=description.name, joints=robot.nq, end_effector=robot.end_effector_name,
                      start_problem=why, reach_points=len(xs) * len(ys), unreached=tuple(unreached),
                      engine_error=error, samples=samples)
