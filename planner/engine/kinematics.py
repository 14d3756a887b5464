r"""The arm's kinematics, compiled: forward kinematics, the hand's Jacobian, and one step of Alg. 2 on the push plane.

The model's numbers come from Pinocchio once per problem (:mod:`.model`): each joint's placement in its
parent (``jR`` (J, 3, 3), ``jp`` (J, 3)), its kind (``jkind``: 0 revolute, 1 prismatic) and unit axis
``jaxis`` (J, 3) in its own frame, its parent ``parent`` (J,) and the index ``qidx`` (J,) of its
coordinate in ``q``; joint 0 is the universe. Pinocchio stays the source of truth: tests check
:func:`forward` and :func:`frame_jacobian` against ``pin.forwardKinematics`` and
``pin.computeFrameJacobian`` to 1e-12.

:func:`next_configuration` is :meth:`planner.planning.propagation.Propagator.next_configuration` with
the ``eigh`` pseudoinverse:

.. math:: q_{pred} = \mathrm{clip}(q + Δt\,(z + J^\dagger(ẋ - J z))), \qquad
          q_{new} = \mathrm{Project}(q_{pred})

``J⁺`` from the eigen-decomposition of ``J Jᵀ`` (eigenvalues below ``rcond²`` of the largest dropped),
and ``Project`` the damped Gauss–Newton that brings the hand onto the push plane with its paddle
upright. All lengths in metres, angles in radians, the world frame throughout.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["forward", "frame_pose", "frame_jacobian", "joint_velocity", "project", "next_configuration"]

jit = numba.njit(cache=True, nogil=True)

REVOLUTE, PRISMATIC = 0, 1


@jit
def forward(jR, jp, jkind, jaxis, parent, qidx, q, oR, op):
    """World placements of every joint at ``q`` into ``oR`` (J, 3, 3) and ``op`` (J, 3); joint 0 is the identity."""
    J = jR.shape[0]
    for a in range(3):
        for b in range(3):
            oR[0, a, b] = 1.0 if a == b else 0.0
        op[0, a] = 0.0
    L = np.empty((3, 4))
    for j in range(1, J):
        x = q[qidx[j]]
        ux, uy, uz = jaxis[j, 0], jaxis[j, 1], jaxis[j, 2]
        # the joint's own motion: M = (Rm, tm)
        if jkind[j] == REVOLUTE:
            c, s = math.cos(x), math.sin(x)
            k = 1.0 - c
            Rm = ((c + ux * ux * k, ux * uy * k - uz * s, ux * uz * k + uy * s),
                  (uy * ux * k + uz * s, c + uy * uy * k, uy * uz * k - ux * s),
                  (uz * ux * k - uy * s, uz * uy * k + ux * s, c + uz * uz * k))
            tm = (0.0, 0.0, 0.0)
        else:
            Rm = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
            tm = (ux * x, uy * x, uz * x)
        p = parent[j]
        # liMi = placement * M (rows of a 3 x 4 matrix L); oMi = oMparent * liMi
        for a in range(3):
            for b in range(3):
                L[a, b] = jR[j, a, 0] * Rm[0][b] + jR[j, a, 1] * Rm[1][b] + jR[j, a, 2] * Rm[2][b]
            L[a, 3] = jR[j, a, 0] * tm[0] + jR[j, a, 1] * tm[1] + jR[j, a, 2] * tm[2] + jp[j, a]
        for a in range(3):
            r0, r1, r2 = oR[p, a, 0], oR[p, a, 1], oR[p, a, 2]
            for b in range(3):
                oR[j, a, b] = r0 * L[0, b] + r1 * L[1, b] + r2 * L[2, b]
            op[j, a] = r0 * L[0, 3] + r1 * L[1, 3] + r2 * L[2, 3] + op[p, a]


@jit
def frame_pose(oR, op, joint, fR, fp):
    """A frame's world placement ``(R 9-tuple row-major, t 3-tuple)`` from its parent joint's and its placement (fR, fp)."""
    R = np.empty(9)
    t = np.empty(3)
    for a in range(3):
        for b in range(3):
            R[3 * a + b] = oR[joint, a, 0] * fR[0, b] + oR[joint, a, 1] * fR[1, b] + oR[joint, a, 2] * fR[2, b]
        t[a] = oR[joint, a, 0] * fp[0] + oR[joint, a, 1] * fp[1] + oR[joint, a, 2] * fp[2] + op[joint, a]
    return (R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]), (t[0], t[1], t[2])


@jit
def frame_jacobian(jkind, jaxis, parent, qidx, oR, op, joint, point, out):
    """The (6, nq) Jacobian of a frame at world ``point`` on ``joint``, linear rows first, world axes, into ``out``.

    Pinocchio's ``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)``: column k of joint k supporting
    the frame: ``(a × (point - o_k), a)`` for a revolute joint of world axis a, ``(a, 0)`` prismatic.
    """
    out[:, :] = 0.0
    j = joint
    while j > 0:
        k = qidx[j]
        ax = oR[j, 0, 0] * jaxis[j, 0] + oR[j, 0, 1] * jaxis[j, 1] + oR[j, 0, 2] * jaxis[j, 2]
        ay = oR[j, 1, 0] * jaxis[j, 0] + oR[j, 1, 1] * jaxis[j, 1] + oR[j, 1, 2] * jaxis[j, 2]
        az = oR[j, 2, 0] * jaxis[j, 0] + oR[j, 2, 1] * jaxis[j, 1] + oR[j, 2, 2] * jaxis[j, 2]
        if jkind[j] == REVOLUTE:
            dx, dy, dz = point[0] - op[j, 0], point[1] - op[j, 1], point[2] - op[j, 2]
            out[0, k] = ay * dz - az * dy
            out[1, k] = az * dx - ax * dz
            out[2, k] = ax * dy - ay * dx
            out[3, k] = ax
            out[4, k] = ay
            out[5, k] = az
        else:
            out[0, k] = ax
            out[1, k] = ay
            out[2, k] = az
        j = parent[j]


@jit
def joint_velocity(Jac, xdot, z, rcond):
    """Alg. 2, line 5: ``q̇ = z + J⁺(ẋ − J z)`` (nq,), ``J⁺`` from the eigen-decomposition of ``J Jᵀ`` (6 × 6)."""
    nq = Jac.shape[1]
    r = xdot - Jac @ z
    lam, U = np.linalg.eigh(Jac @ Jac.T)
    y = U.T @ r
    limit = rcond * rcond * lam[-1]
    for i in range(lam.shape[0]):
        y[i] = y[i] / lam[i] if lam[i] > limit else 0.0
    qd = z + Jac.T @ (U @ y)
    return qd[:nq]


@jit
def _hand_error(oR, op, ee_joint, ee_R, ee_p, up, target):
    """The hand frame's placement and the projection's error ``[target − t, e_z − R up]`` (6,)."""
    R, t = frame_pose(oR, op, ee_joint, ee_R, ee_p)
    upw = (R[0] * up[0] + R[1] * up[1] + R[2] * up[2], R[3] * up[0] + R[4] * up[1] + R[5] * up[2],
           R[6] * up[0] + R[7] * up[1] + R[8] * up[2])
    e = np.empty(6)
    e[0], e[1], e[2] = target[0] - t[0], target[1] - t[1], target[2] - t[2]
    e[3], e[4], e[5] = -upw[0], -upw[1], 1.0 - upw[2]
    return e, upw, t


@jit
def project(model, q, target, tolerance, iterations, oR, op, Jac):
    """``(q', ok)``: ``q`` moved onto the push plane with the hand at ``target`` (3,) and its paddle upright.

    :meth:`Propagator.project`: damped Gauss–Newton on the hand's position and its ``up`` axis, joints
    clipped to their limits at every iteration. ``model`` is the kinematic part of the engine's model.
    """
    jR, jp, jkind, jaxis, parent, qidx, lower, upper, ee_joint, ee_R, ee_p, up = model
    nq = q.shape[0]
    q = q.copy()
    for _ in range(iterations):
        forward(jR, jp, jkind, jaxis, parent, qidx, q, oR, op)
        e, upw, t = _hand_error(oR, op, ee_joint, ee_R, ee_p, up, target)
        if np.abs(e).max() < tolerance:
            return q, True
        frame_jacobian(jkind, jaxis, parent, qidx, oR, op, ee_joint, t, Jac)
        A = np.empty((6, nq))
        for k in range(nq):
            A[0, k], A[1, k], A[2, k] = Jac[0, k], Jac[1, k], Jac[2, k]
            wx, wy, wz = Jac[3, k], Jac[4, k], Jac[5, k]
            # -skew(up) @ w = -(up × w)
            A[3, k] = -(upw[1] * wz - upw[2] * wy)
            A[4, k] = -(upw[2] * wx - upw[0] * wz)
            A[5, k] = -(upw[0] * wy - upw[1] * wx)
        M = A @ A.T
        for i in range(6):
            M[i, i] += 1e-6
        dq = A.T @ np.linalg.solve(M, e)
        for k in range(nq):
            q[k] = min(max(q[k] + dq[k], lower[k]), upper[k])
    forward(jR, jp, jkind, jaxis, parent, qidx, q, oR, op)
    e, upw, t = _hand_error(oR, op, ee_joint, ee_R, ee_p, up, target)
    return q, np.abs(e).max() < tolerance


@jit
def next_configuration(model, q, velocity, yaw_rate, nullspace, dt, plane_z, rcond, tolerance, oR, op, Jac):
    """One step of Alg. 2, lines 5–6: ``(q_new, ok)``, the predicted configuration projected onto the push plane.

    ``velocity`` (2,) is the hand's velocity in the plane (m/s), ``yaw_rate`` (rad/s), ``nullspace``
    (nq,) the nullspace coefficient, ``dt`` the step (s). The joint-speed test is the caller's.
    """
    jR, jp, jkind, jaxis, parent, qidx, lower, upper, ee_joint, ee_R, ee_p, up = model
    nq = q.shape[0]
    forward(jR, jp, jkind, jaxis, parent, qidx, q, oR, op)
    R, t = frame_pose(oR, op, ee_joint, ee_R, ee_p)
    target = np.empty(3)
    target[0] = t[0] + dt * velocity[0]
    target[1] = t[1] + dt * velocity[1]
    target[2] = plane_z
    frame_jacobian(jkind, jaxis, parent, qidx, oR, op, ee_joint, t, Jac)
    xdot = np.zeros(6)
    xdot[0], xdot[1], xdot[5] = velocity[0], velocity[1], yaw_rate
    qd = joint_velocity(Jac, xdot, nullspace, rcond)
    q_pred = np.empty(nq)
    for k in range(nq):
        q_pred[k] = min(max(q[k] + dt * qd[k], lower[k]), upper[k])
    return project(model, q_pred, target, tolerance, 8, oR, op, Jac)
