// The quasistatic solve of one step: planner/physics/quasistatic.py's solve_quasistatic, in the same order.
//
//  1. an active set: the contacts that close or overlap first; a contact the resulting motion would close is
//     added and the step solved again;
//  2. islands of bodies joined by active object-object contacts, each solved on its own: one body with one pusher
//     contact by the motion cone's closed form (Lynch, Tanaka & Mason 1992), one body with several by one LCP,
//     touching bodies by the gain iteration (lcp.hpp: coupled).
// Twists are per step, about each body's centre of pressure, world axes.
#pragma once

#include <numeric>

#include "lcp.hpp"

namespace engine {

constexpr int kCoupledIterations = 60;
constexpr double kCoupledTolerance = 1e-7;

// The twist (object frame at the centre of pressure) of one point push: planner.physics.quasistatic's
// motion_cone_twist. c: the limit surface's characteristic length; r the contact point, n its inward normal,
// v the pusher's motion.
inline void motion_cone(double c, double rx, double ry, double nx, double ny, double vx, double vy, double mu,
                        double* out) {
  out[0] = out[1] = out[2] = 0;
  double vn = vx * nx + vy * ny;
  if (vn <= 0) return;
  double c2 = c * c, half = atan_(mu);
  double cs = cos_(half), sn = sin_(half), cs2 = cos_(-half), sn2 = sin_(-half);
  double fLx = cs * nx - sn * ny, fLy = sn * nx + cs * ny;
  double fRx = cs2 * nx - sn2 * ny, fRy = sn2 * nx + cs2 * ny;
  double VL[3] = {fLx, fLy, (-ry * fLx + rx * fLy) / c2}, VR[3] = {fRx, fRy, (-ry * fRx + rx * fRy) / c2};
  double vL[2] = {VL[0] - ry * VL[2], VL[1] + rx * VL[2]}, vR[2] = {VR[0] - ry * VR[2], VR[1] + rx * VR[2]};
  double cross_lr = vL[0] * vR[1] - vL[1] * vR[0];
  if (mu <= 0 || std::fabs(cross_lr) <= 1e-14 * hypot_(vL[0], vL[1]) * hypot_(vR[0], vR[1])) {
    double Vn[3] = {nx, ny, (-ry * nx + rx * ny) / c2};
    double vnn = (Vn[0] - ry * Vn[2]) * nx + (Vn[1] + rx * Vn[2]) * ny;
    double k = vn / vnn;
    for (int i = 0; i < 3; ++i) out[i] = k * Vn[i];
    return;
  }
  bool beyond_l = (vL[0] * vy - vL[1] * vx) * cross_lr < 0;
  bool beyond_r = (vR[0] * vy - vR[1] * vx) * -cross_lr < 0;
  if (!(beyond_l || beyond_r)) {
    double d = c2 + rx * rx + ry * ry;
    double ox = ((c2 + rx * rx) * vx + rx * ry * vy) / d, oy = (rx * ry * vx + (c2 + ry * ry) * vy) / d;
    out[0] = ox;
    out[1] = oy;
    out[2] = (rx * oy - ry * ox) / c2;
    return;
  }
  const double* Vb = beyond_l ? VL : VR;
  const double* vb = beyond_l ? vL : vR;
  double k = vn / (vb[0] * nx + vb[1] * ny);
  for (int i = 0; i < 3; ++i) out[i] = k * Vb[i];
}

struct Solver {
  int n = 0;                      // bodies
  std::vector<double> centres;    // (n, 2) world, centres of pressure
  std::vector<double> adiag;      // (n, 3)
  std::vector<double> ls_c;       // (n)
  std::vector<double> twists;     // (n, 3) the result
  // scratch
  std::vector<int> active, pending, parent, root, members, local, idx;
  std::vector<char> done;
  Contacts sub;
  std::vector<double> sub_c, sub_a, ones, Vs, Ws, fn, ft;

  void init(int bodies, int max_contacts) {
    n = bodies;
    centres.assign(2 * n, 0.0);
    twists.assign(3 * n, 0.0);
    active.resize(max_contacts);
    pending.resize(max_contacts);
    idx.resize(max_contacts);
    parent.resize(n);
    root.resize(n);
    members.resize(n);
    local.resize(n);
    done.resize(n);
    sub.reserve(max_contacts);
    ones.assign(1, 1.0);
  }

  static double closing(const Contacts& c, int k) {
    return c.a[k] < 0 ? c.gap[k] - (c.nx[k] * c.mx[k] + c.ny[k] * c.my[k]) : c.gap[k];
  }

  double gap_after(const Contacts& c, int k) const {
    int j = c.b[k];
    double rx = c.px[k] - centres[2 * j], ry = c.py[k] - centres[2 * j + 1];
    double ux = twists[3 * j] - twists[3 * j + 2] * ry, uy = twists[3 * j + 1] + twists[3 * j + 2] * rx;
    int i = c.a[k];
    if (i >= 0) {
      rx = c.px[k] - centres[2 * i];
      ry = c.py[k] - centres[2 * i + 1];
      ux -= twists[3 * i] - twists[3 * i + 2] * ry;
      uy -= twists[3 * i + 1] + twists[3 * i + 2] * rx;
    } else {
      ux -= c.mx[k];
      uy -= c.my[k];
    }
    return c.gap[k] + c.nx[k] * ux + c.ny[k] * uy;
  }

  int find(int i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }

  void gather(const Contacts& c, int m) {
    for (int r = 0; r < m; ++r) {
      int k = idx[r];
      sub.set(r, c.a[k] < 0 ? -1 : local[c.a[k]], local[c.b[k]], c.px[k], c.py[k], c.nx[k], c.ny[k], c.mu[k], c.mx[k],
              c.my[k], c.gap[k]);
    }
    sub.K = m;
  }

  // Twists for the contacts active[0..na) all taken as active, island by island; a status (0: solved).
  int solve_active(const Contacts& c, int na) {
    std::fill(twists.begin(), twists.end(), 0.0);
    std::iota(parent.begin(), parent.end(), 0);
    for (int r = 0; r < na; ++r) {
      int k = active[r];
      if (c.a[k] >= 0) parent[find(c.a[k])] = find(c.b[k]);
    }
    for (int i = 0; i < n; ++i) root[i] = find(i);
    std::fill(done.begin(), done.end(), 0);
    for (int first = 0; first < n; ++first) {  // islands in the order of their first body
      if (done[root[first]]) continue;
      done[root[first]] = 1;
      int nm = 0;
      for (int i = first; i < n; ++i)
        if (root[i] == root[first]) {
          members[nm] = i;
          local[i] = nm++;
        }
      int m = 0;
      bool closes = false;
      for (int r = 0; r < na; ++r) {
        int k = active[r];
        if (root[c.b[k]] == root[first]) {
          idx[m++] = k;
          if (closing(c, k) < 0) closes = true;
        }
      }
      if (m == 0 || !closes) continue;  // nothing closes or overlaps: no force, no motion
      if (nm == 1) {
        int j = members[0];
        if (m == 1) {  // one pusher contact: the motion cone's closed form
          int k = idx[0];
          double nx = c.nx[k], ny = c.ny[k], tx = -ny, ty = nx;
          double cl = closing(c, k), along = tx * c.mx[k] + ty * c.my[k];
          motion_cone(ls_c[j], c.px[k] - centres[2 * j], c.py[k] - centres[2 * j + 1], nx, ny, -cl * nx + along * tx,
                      -cl * ny + along * ty, c.mu[k], &twists[3 * j]);
          continue;
        }
        gather(c, m);
        int status = island(1, &centres[2 * j], &adiag[3 * j], ones.data(), sub, Vs, Ws, fn, ft);
        if (status != SOLVED) return status;
        for (int d = 0; d < 3; ++d) twists[3 * j + d] = Vs[d];
        continue;
      }
      sub_c.resize(2 * nm);
      sub_a.resize(3 * nm);
      for (int i = 0; i < nm; ++i) {
        sub_c[2 * i] = centres[2 * members[i]];
        sub_c[2 * i + 1] = centres[2 * members[i] + 1];
        for (int d = 0; d < 3; ++d) sub_a[3 * i + d] = adiag[3 * members[i] + d];
      }
      gather(c, m);
      int status = coupled(nm, sub_c.data(), sub_a.data(), sub, kCoupledIterations, kCoupledTolerance, Vs);
      if (status != SOLVED) return status;
      for (int i = 0; i < nm; ++i)
        for (int d = 0; d < 3; ++d) twists[3 * members[i] + d] = Vs[3 * i + d];
    }
    return SOLVED;
  }

  // The bodies' twists for one step (into `twists`); a status (0: solved, else a jam).
  int solve(const Contacts& c) {
    int na = 0, np = 0;
    for (int k = 0; k < c.K; ++k) {
      if (closing(c, k) < 0) active[na++] = k;
      else pending[np++] = k;
    }
    const int rounds = np + 1;
    for (int round = 0; round < rounds; ++round) {
      int status = solve_active(c, na);
      if (status != SOLVED) return status;
      int kept = 0, closed = 0;
      for (int r = 0; r < np; ++r) {
        int k = pending[r];
        if (gap_after(c, k) < -1e-12) active[na + closed++] = k;
        else pending[kept++] = k;
      }
      if (closed == 0) return SOLVED;
      na += closed;
      np = kept;
    }
    return SOLVED;
  }
};

}  // namespace engine
