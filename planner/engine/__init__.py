"""The compiled propagation engine: the pushing physics and Alg. 2's propagation in numba, one call per action.

The reference engine (:class:`planner.physics.PushingModel` with coal, :class:`planner.planning.propagation.Propagator`)
runs every contact through Python. This package computes the same model in compiled code:

* :mod:`.model`: the problem's numbers, read once from Pinocchio, coal and the scene;
* :mod:`.kinematics`: forward kinematics, the hand Jacobian, one step of Alg. 2 on the push plane;
* :mod:`.geometry`, :mod:`.patch`: signed distances and contact patches of the collision solids, as coal's;
* :mod:`.solve`: the quasistatic solve (active set, islands, motion cones, LCPs, coupled objects);
* :mod:`.step`: one physics step, :func:`.step.physics_step`.

:class:`CompiledEngine` is the Python face: :meth:`CompiledEngine.step` answers as
:meth:`PushingModel.step` does. Which engine a plan ran on is a physics setting
(``PhysicsSettings.engine``), recorded in plan files.
"""

from __future__ import annotations

import numpy as np

from .model import EngineModel, EngineUnsupported, build_model

__all__ = ["CompiledEngine", "EngineModel", "EngineUnsupported", "build_model", "supports"]

_KIND_NAMES = ("link-object", "object-object", "link-table", "link-obstacle", "object-obstacle", "link-link")


def supports(settings) -> str:
    """Why the compiled engine cannot run these :class:`~planner.physics.PhysicsSettings` ("" when it can)."""
    from ..collision import CollisionBackend
    from ..physics.pushing import ContactNormals, Pseudoinverse

    if settings.collision_backend != CollisionBackend.COAL:
        return f"collision_backend={settings.collision_backend.value} (the engine computes coal's model)"
    if settings.contact_normals != ContactNormals.FOOTPRINT:
        return f"contact_normals={settings.contact_normals.value}"
    if settings.pseudoinverse != Pseudoinverse.EIGH:
        return f"pseudoinverse={settings.pseudoinverse.value}"
    if settings.tipping:
        return "tipping=true"
    return ""


class CompiledEngine:
    """The compiled engine of one :class:`~planner.physics.PushingModel` (its scene, world and settings).

    Raises:
        EngineUnsupported: the physics' settings or the robot's model are not the engine's (the message says what).
    """

    def __init__(self, physics, *, dt: float | None = None, plane_z: float | None = None,
                 up_axis=(1.0, 0.0, 0.0), projection_tolerance: float = 1e-4, rcond: float = 1e-4,
                 max_joint_step: np.ndarray | None = None) -> None:
        why = supports(physics.settings)
        if why:
            raise EngineUnsupported(why)
        from . import step as _step

        self.physics = physics
        self.world = physics.world
        settings = physics.settings
        self.model: EngineModel = build_model(
            physics, dt=settings.step_duration if dt is None else dt,
            plane_z=physics.scene.push_plane_z if plane_z is None else plane_z, up_axis=up_axis,
            projection_tolerance=projection_tolerance, rcond=rcond, max_joint_step=max_joint_step)
        self.ws = _step.make_workspace(self.model)
        self._step = _step
        world = self.world
        self._links = tuple(sorted(set(world.link_geometry_names), key=world.link_geometry_names.index))
        self._new = np.zeros((max(self.model.M, 1), 3))

    # ------------------------------------------------------------------ one step
    def step(self, q: np.ndarray, q_new: np.ndarray, poses: np.ndarray):
        """One physics step, as :meth:`planner.physics.PushingModel.step` (a :class:`~planner.physics.StepResult`)."""
        from ..physics.pushing import StepResult

        q = np.ascontiguousarray(q, dtype=float)
        q_new = np.ascontiguousarray(q_new, dtype=float)
        poses = np.ascontiguousarray(np.asarray(poses, dtype=float).reshape(-1, 3))
        M = self.model.M
        new = np.empty((M, 3))
        status, T = self._step.physics_step(self.model, self.ws, q, q_new, poses, new)
        touching = self._touching(T)
        moved = tuple(int(i) for i in np.nonzero(self.ws.moved[:M])[0]) if M else ()
        if status == self._step.OK:
            return StepResult(new if moved else poses, True, "", touching, moved)
        reason = self.describe(status, touching, q_new)
        attempted = new if moved else None
        return StepResult(poses, False, reason, touching, moved if attempted is not None else (), attempted=attempted)

    def _touching(self, T: int) -> tuple[tuple[str, str], ...]:
        names = self.world.object_names
        return tuple(sorted((self._links[int(l)], names[int(b)]) for l, b in self.ws.touching[:T]))

    # ------------------------------------------------------------------ reasons
    def describe(self, status: int, touching, q_new) -> str:
        """The reference engine's one-line reason for a step status (and ``self.ws.info``)."""
        from ..collision import ContactKind, Violation, ViolationKind

        s = self._step
        kind, a, b, depth = (float(v) for v in self.ws.info)
        a, b = int(a), int(b)
        world = self.world
        tol = world.settings.penetration_tolerance
        if status == s.JOINT_LIMIT:
            return Violation(ViolationKind.JOINT_LIMIT, world.robot.joint_names[a], "", detail=f"{q_new[a]:g}").describe(tol)
        if status == s.OFF_TABLE:
            margin = world.settings.edge_margin
            detail = f"or within {margin * 100:g} cm of its edge" if margin > 0 else ""
            return Violation(ViolationKind.OFF_TABLE, world.object_names[a], "table", detail=detail).describe(tol)
        if status == s.PRESSES:
            return f"link {world.link_geometry_names[a]!r} presses object {world.object_names[b]!r} from above"
        if status == s.JAMMED:
            who = ", ".join(f"{x}-{y}" for x, y in touching) or "contacts"
            return f"jammed: no quasistatic motion for {who}"
        k = int(kind)
        links, objects, statics = world.link_geometry_names, world.object_names, world.static_names
        names = {s.LINK_OBJECT: (links, objects), s.OBJECT_OBJECT: (objects, objects), s.LINK_TABLE: (links, statics),
                 s.LINK_OBSTACLE: (links, statics), s.OBJECT_OBSTACLE: (objects, statics), s.LINK_LINK: (links, links)}[k]
        return Violation(ContactKind(_KIND_NAMES[k]), names[0][a], names[1][b], depth).describe(tol)
