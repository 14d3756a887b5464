// The push's moment on an object's support (PhysicsSettings.support_load), as planner/physics/support_load.py
// computes it: a pushed object's support pressure tipped linearly towards the push until its centre has moved by
// F h / (m g), the rear lifting off when it must; the loaded support's centre of pressure and c.
#pragma once

#include <cmath>
#include <vector>

#include "portable_math.hpp"

namespace engine {

constexpr int kLoadBisections = 52;  // support_load.BISECTIONS

// How far (the twist's axes, m) the centre of pressure moves under the push that gives the twist (vx, vy, om about
// it), pushed h m above the table, support friction mu, limit surface c (support_load.load_shift).
inline void load_shift(double vx, double vy, double om, double c, double h, double mu, double* dx, double* dy) {
  double norm = std::sqrt(vx * vx + vy * vy + c * c * om * om);
  if (norm <= 0.0 || h <= 0.0) {
    *dx = *dy = 0.0;
    return;
  }
  double k = mu * h / norm;
  *dx = k * vx;
  *dy = k * vy;
}

// The loaded support of the K samples p (object frame, (K, 2)) shifted by (sx, sy) (object frame): its centre of
// pressure relative to the samples' mean into (*cx, *cy) and its c over the unloaded one into *ratio
// (support_load.loaded_support: weights max(0, 1 + k x_j), k by bisection on u = k span / (1 + k span)).
inline void loaded_support(const std::vector<double>& p, double sx, double sy, double* cx, double* cy, double* ratio) {
  int K = (int)p.size() / 2;
  double mx = 0, my = 0;
  for (int j = 0; j < K; ++j) {
    mx += p[2 * j];
    my += p[2 * j + 1];
  }
  mx /= K;
  my /= K;
  double c0 = 0;
  for (int j = 0; j < K; ++j) c0 += std::sqrt((p[2 * j] - mx) * (p[2 * j] - mx) + (p[2 * j + 1] - my) * (p[2 * j + 1] - my));
  c0 /= K;
  *cx = 0;
  *cy = 0;
  *ratio = 1.0;
  double s = std::sqrt(sx * sx + sy * sy);
  if (s <= 0.0 || c0 <= 0.0) return;
  double ux = sx / s, uy = sy / s, xmin = 1e300, xmax = -1e300;
  std::vector<double> x(K);
  for (int j = 0; j < K; ++j) {
    x[j] = (p[2 * j] - mx) * ux + (p[2 * j + 1] - my) * uy;
    xmin = x[j] < xmin ? x[j] : xmin;
    xmax = x[j] > xmax ? x[j] : xmax;
  }
  double span = xmax - xmin;
  if (span <= 0.0) return;
  auto mean_x = [&](double u) {
    double k = u / ((1.0 - u) * span), sw = 0, swx = 0;
    for (int j = 0; j < K; ++j) {
      double w = 1.0 + k * x[j];
      w = w > 0.0 ? w : 0.0;
      sw += w;
      swx += w * x[j];
    }
    return swx / sw;
  };
  double lo = 0.0, hi = 1.0 - 1e-9, u = hi;
  if (mean_x(hi) > s) {
    for (int it = 0; it < kLoadBisections; ++it) {
      double mid = 0.5 * (lo + hi);
      if (mean_x(mid) < s) lo = mid;
      else hi = mid;
    }
    u = 0.5 * (lo + hi);
  }
  double k = u / ((1.0 - u) * span), sw = 0, swpx = 0, swpy = 0;
  std::vector<double> w(K);
  for (int j = 0; j < K; ++j) {
    w[j] = 1.0 + k * x[j];
    w[j] = w[j] > 0.0 ? w[j] : 0.0;
    sw += w[j];
    swpx += w[j] * p[2 * j];
    swpy += w[j] * p[2 * j + 1];
  }
  double ccx = swpx / sw, ccy = swpy / sw, c = 0;
  for (int j = 0; j < K; ++j) c += w[j] * std::sqrt((p[2 * j] - ccx) * (p[2 * j] - ccx) + (p[2 * j + 1] - ccy) * (p[2 * j + 1] - ccy));
  c /= sw;
  *cx = ccx - mx;
  *cy = ccy - my;
  *ratio = c / c0;
}

}  // namespace engine
