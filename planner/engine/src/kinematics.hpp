// The arm's kinematics: forward kinematics, the hand Jacobian and one step of Alg. 2 on the push plane.
//
// The model comes from Pinocchio once per problem (planner/engine/model.py): each joint's placement in its
// parent, its kind (revolute or prismatic) and unit axis in its own frame, its parent and its coordinate;
// joint 0 is the universe. Pinocchio stays the source of truth: tests check forward() and frame_jacobian()
// against pin.forwardKinematics and pin.computeFrameJacobian(LOCAL_WORLD_ALIGNED) to 1e-12.
//
// next_configuration() is Propagator.next_configuration with the eigh pseudoinverse:
//   q_pred = clip(q + dt (z + J+ (xdot - J z))),  q_new = Project(q_pred)
// J+ from the eigen-decomposition of J J^T (eigenvalues below rcond^2 of the largest dropped), Project the damped
// Gauss-Newton that brings the hand onto the push plane with its paddle upright. Metres, radians, world frame.
#pragma once

#include <vector>

#include "vec.hpp"

namespace engine {

enum JointKind { REVOLUTE = 0, PRISMATIC = 1 };

struct Kinematics {
  int nj = 0, nq = 0;
  std::vector<Pose> placement;  // (nj) in the parent joint's frame
  std::vector<int> kind, parent, qidx;
  std::vector<V3> axis;  // unit, in the joint's own frame
  std::vector<double> lower, upper;
  int ee_joint = 0;
  Pose ee_placement;
  V3 up{1, 0, 0};  // the paddle's local up axis

  // World placements of every joint at q (joint 0: the identity).
  void forward(const double* q, Pose* o) const {
    o[0] = Pose();
    for (int j = 1; j < nj; ++j) {
      double x = q[qidx[j]];
      Pose m;
      if (kind[j] == REVOLUTE) {
        double c = cos_(x), s = sin_(x), k = 1 - c;
        V3 u = axis[j];
        m.R.m[0] = c + u.x * u.x * k; m.R.m[1] = u.x * u.y * k - u.z * s; m.R.m[2] = u.x * u.z * k + u.y * s;
        m.R.m[3] = u.y * u.x * k + u.z * s; m.R.m[4] = c + u.y * u.y * k; m.R.m[5] = u.y * u.z * k - u.x * s;
        m.R.m[6] = u.z * u.x * k - u.y * s; m.R.m[7] = u.z * u.y * k + u.x * s; m.R.m[8] = c + u.z * u.z * k;
      } else {
        m.t = axis[j] * x;
      }
      o[j] = compose(o[parent[j]], compose(placement[j], m));
    }
  }

  // The (6, nq) Jacobian (row-major) of a point on `joint`, linear rows first, world axes.
  void frame_jacobian(const Pose* o, int joint, V3 point, double* J) const {
    for (int i = 0; i < 6 * nq; ++i) J[i] = 0;
    for (int j = joint; j > 0; j = parent[j]) {
      int k = qidx[j];
      V3 a = o[j].R * axis[j];
      if (kind[j] == REVOLUTE) {
        V3 lin = cross(a, point - o[j].t);
        J[0 * nq + k] = lin.x; J[1 * nq + k] = lin.y; J[2 * nq + k] = lin.z;
        J[3 * nq + k] = a.x; J[4 * nq + k] = a.y; J[5 * nq + k] = a.z;
      } else {
        J[0 * nq + k] = a.x; J[1 * nq + k] = a.y; J[2 * nq + k] = a.z;
      }
    }
  }
};

// Eigen-decomposition of a symmetric n x n matrix (row-major A, n <= 6) by cyclic Jacobi rotations:
// eigenvalues ascending in lam, eigenvectors in the columns of U.
inline void symmetric_eigen(const double* A_in, int n, double* lam, double* U) {
  double A[36];
  for (int i = 0; i < n * n; ++i) A[i] = A_in[i];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) U[i * n + j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 60; ++sweep) {
    double off = 0, total = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        total += A[i * n + j] * A[i * n + j];
        if (i != j) off += A[i * n + j] * A[i * n + j];
      }
    if (off <= 1e-30 * total || off == 0) break;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        double apq = A[p * n + q];
        if (apq == 0) continue;
        double app = A[p * n + p], aqq = A[q * n + q];
        double theta = (aqq - app) / (2 * apq);
        double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; ++k) {  // A <- J^T A J
          double akp = A[k * n + p], akq = A[k * n + q];
          A[k * n + p] = c * akp - s * akq;
          A[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {
          double apk = A[p * n + k], aqk = A[q * n + k];
          A[p * n + k] = c * apk - s * aqk;
          A[q * n + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; ++k) {
          double ukp = U[k * n + p], ukq = U[k * n + q];
          U[k * n + p] = c * ukp - s * ukq;
          U[k * n + q] = s * ukp + c * ukq;
        }
      }
  }
  int order[6];
  for (int i = 0; i < n; ++i) {  // insertion sort by eigenvalue, ascending
    int j = i;
    while (j > 0 && A[order[j - 1] * n + order[j - 1]] > A[i * n + i]) {
      order[j] = order[j - 1];
      --j;
    }
    order[j] = i;
  }
  double V[36];
  for (int i = 0; i < n * n; ++i) V[i] = U[i];
  for (int c = 0; c < n; ++c) {
    lam[c] = A[order[c] * n + order[c]];
    for (int r = 0; r < n; ++r) U[r * n + c] = V[r * n + order[c]];
  }
}

// Solve the 6 x 6 system M x = b by Gaussian elimination with partial pivoting (M, b overwritten).
inline void solve6(double* M, double* b, double* x) {
  const int n = 6;
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(M[r * n + c]) > std::fabs(M[p * n + c])) p = r;
    if (p != c) {
      for (int k = 0; k < n; ++k) std::swap(M[c * n + k], M[p * n + k]);
      std::swap(b[c], b[p]);
    }
    for (int r = c + 1; r < n; ++r) {
      double f = M[r * n + c] / M[c * n + c];
      for (int k = c; k < n; ++k) M[r * n + k] -= f * M[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < n; ++k) s -= M[r * n + k] * x[k];
    x[r] = s / M[r * n + r];
  }
}

struct Arm {
  Kinematics kin;
  std::vector<Pose> o;        // joint placements (scratch)
  std::vector<double> J, A, dq;  // (6, nq) scratch

  void init() {
    o.resize(kin.nj);
    J.resize(6 * kin.nq);
    A.resize(6 * kin.nq);
    dq.resize(kin.nq);
  }

  Pose hand(const Pose* joints) const { return compose(joints[kin.ee_joint], kin.ee_placement); }

  // The projection's error [target - t, e_z - R up] of the hand at the joint placements in `o`.
  void hand_error(V3 target, double* e, V3& up_world, V3& t) const {
    Pose h = hand(o.data());
    up_world = h.R * kin.up;
    t = h.t;
    e[0] = target.x - t.x; e[1] = target.y - t.y; e[2] = target.z - t.z;
    e[3] = -up_world.x; e[4] = -up_world.y; e[5] = 1 - up_world.z;
  }

  // Propagator.project: q moved onto the push plane with the hand at `target`; returns whether it converged.
  bool project(double* q, V3 target, double tolerance, int iterations) {
    const int nq = kin.nq;
    double e[6];
    V3 upw, t;
    for (int it = 0; it < iterations; ++it) {
      kin.forward(q, o.data());
      hand_error(target, e, upw, t);
      double emax = 0;
      for (double v : e) emax = fmax_(emax, std::fabs(v));
      if (emax < tolerance) return true;
      kin.frame_jacobian(o.data(), kin.ee_joint, t, J.data());
      for (int k = 0; k < nq; ++k) {
        A[0 * nq + k] = J[0 * nq + k]; A[1 * nq + k] = J[1 * nq + k]; A[2 * nq + k] = J[2 * nq + k];
        V3 w{J[3 * nq + k], J[4 * nq + k], J[5 * nq + k]};
        V3 c = cross(upw, w);  // -skew(up) w = -(up x w)
        A[3 * nq + k] = -c.x; A[4 * nq + k] = -c.y; A[5 * nq + k] = -c.z;
      }
      double M[36], y[6];
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
          double s = 0;
          for (int k = 0; k < nq; ++k) s += A[i * nq + k] * A[j * nq + k];
          M[i * 6 + j] = s + (i == j ? 1e-6 : 0.0);
        }
      solve6(M, e, y);
      for (int k = 0; k < nq; ++k) {
        double s = 0;
        for (int i = 0; i < 6; ++i) s += A[i * nq + k] * y[i];
        q[k] = fmin_(fmax_(q[k] + s, kin.lower[k]), kin.upper[k]);
      }
    }
    kin.forward(q, o.data());
    hand_error(target, e, upw, t);
    double emax = 0;
    for (double v : e) emax = fmax_(emax, std::fabs(v));
    return emax < tolerance;
  }

  // Alg. 2, line 5: qdot = z + J+ (xdot - J z) at q (J from the placements in `o`, the hand at t).
  void joint_velocity(const double* xdot, const double* z, double rcond, double* qdot) {
    const int nq = kin.nq;
    double r[6], JJ[36], lam[6], U[36], y[6];
    for (int i = 0; i < 6; ++i) {
      double s = 0;
      for (int k = 0; k < nq; ++k) s += J[i * nq + k] * z[k];
      r[i] = xdot[i] - s;
      for (int j = 0; j < 6; ++j) {
        double t = 0;
        for (int k = 0; k < nq; ++k) t += J[i * nq + k] * J[j * nq + k];
        JJ[i * 6 + j] = t;
      }
    }
    symmetric_eigen(JJ, 6, lam, U);
    double limit = rcond * rcond * lam[5];
    for (int i = 0; i < 6; ++i) {
      double s = 0;
      for (int j = 0; j < 6; ++j) s += U[j * 6 + i] * r[j];
      y[i] = lam[i] > limit ? s / lam[i] : 0.0;
    }
    double u[6];
    for (int i = 0; i < 6; ++i) {
      double s = 0;
      for (int j = 0; j < 6; ++j) s += U[i * 6 + j] * y[j];
      u[i] = s;
    }
    for (int k = 0; k < nq; ++k) {
      double s = 0;
      for (int i = 0; i < 6; ++i) s += J[i * nq + k] * u[i];
      qdot[k] = z[k] + s;
    }
  }

  // One step of Alg. 2, lines 5-6: q_new from q under the hand velocity (vx, vy), yaw rate and nullspace z over dt.
  bool next_configuration(const double* q, double vx, double vy, double yaw, const double* z, double dt,
                          double plane_z, double rcond, double tolerance, double* q_new) {
    const int nq = kin.nq;
    kin.forward(q, o.data());
    Pose h = hand(o.data());
    V3 target{h.t.x + dt * vx, h.t.y + dt * vy, plane_z};
    kin.frame_jacobian(o.data(), kin.ee_joint, h.t, J.data());
    double xdot[6] = {vx, vy, 0, 0, 0, yaw};
    joint_velocity(xdot, z, rcond, dq.data());
    for (int k = 0; k < nq; ++k) q_new[k] = fmin_(fmax_(q[k] + dt * dq[k], kin.lower[k]), kin.upper[k]);
    return project(q_new, target, tolerance, 8);
  }
};

}  // namespace engine
