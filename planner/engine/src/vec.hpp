// Small fixed-size linear algebra for the engine: 3-vectors, row-major 3x3 rotations, 2-vectors.
// SI units throughout; frames are named at the call sites.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "portable_math.hpp"

namespace engine {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 2.220446049250313e-16;  // machine epsilon
constexpr double kDummy = 1e-12;                // Eigen's dummy_precision for double (coal's thresholds)

// max and min without libm's NaN handling (a call each; the engine's values are never NaN)
inline double fmax_(double a, double b) { return a > b ? a : b; }
inline double fmin_(double a, double b) { return a < b ? a : b; }

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline V3 operator*(double s, V3 a) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }
inline double at(V3 a, int i) { return i == 0 ? a.x : (i == 1 ? a.y : a.z); }

// A rotation, row-major: world = R * local.
struct M3 {
  double m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  V3 operator*(V3 v) const {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z};
  }
  V3 tmul(V3 v) const {  // R^T v
    return {m[0] * v.x + m[3] * v.y + m[6] * v.z, m[1] * v.x + m[4] * v.y + m[7] * v.z,
            m[2] * v.x + m[5] * v.y + m[8] * v.z};
  }
  V3 col(int k) const { return {m[k], m[3 + k], m[6 + k]}; }
};
inline M3 mul(const M3& a, const M3& b) {
  M3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[3 * i + j] = a.m[3 * i] * b.m[j] + a.m[3 * i + 1] * b.m[3 + j] + a.m[3 * i + 2] * b.m[6 + j];
  return r;
}
inline M3 transpose(const M3& a) {
  M3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[3 * i + j] = a.m[3 * j + i];
  return r;
}

// A rigid placement: p_world = R p + t.
struct Pose {
  M3 R;
  V3 t;
  V3 operator*(V3 p) const { return R * p + t; }
};
inline Pose compose(const Pose& a, const Pose& b) { return {mul(a.R, b.R), a.R * b.t + a.t}; }

}  // namespace engine
