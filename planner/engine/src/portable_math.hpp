// sin, cos, atan and hypot from additions, multiplications, divisions and square roots alone, so that the engine
// computes the same bits on every CPU. glibc's libm picks an implementation by CPU at load time (FMA and AVX2
// variants on CPUs that have them, SSE2 code on others), and those differ in the last bit; IEEE 754 arithmetic
// with -ffp-contract=off does not. Accuracy is within a few units in the last place of libm's for the engine's
// arguments (angles of a few turns at most); tests/test_engine_parts.py checks both, and planner/util.py's twins.
#pragma once

#include <cmath>

namespace engine {

// PhysicsSettings.portable_math: these functions (true), or libm's (plans made before the setting).
// Set by every entry point from its World, per thread (ctypes calls run without the GIL).
inline thread_local bool portable_math = true;

namespace portable {

// pi/2 = kPio2a + kPio2b + kPio2c; the first two have 33 significant bits, so k * them is exact for |k| < 2^20.
constexpr double kPio2a = 0x1.921fb54400000p+0;
constexpr double kPio2b = 0x1.0b4611a600000p-34;
constexpr double kPio2c = 0x1.3198a2e037073p-69;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kPio2 = 0x1.921fb54442d18p+0;

// Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!: on |r| <= pi/4 the first omitted terms are below 1e-19.
constexpr double kS[8] = {-0x1.5555555555555p-3, 0x1.1111111111111p-7,  -0x1.a01a01a01a01ap-13, 0x1.71de3a556c734p-19,
                          -0x1.ae64567f544e4p-26, 0x1.6124613a86d09p-33, -0x1.ae7f3e733b81fp-41, 0x1.952c77030ad4ap-49};
constexpr double kC[9] = {-0x1.0000000000000p-1, 0x1.5555555555555p-5,  -0x1.6c16c16c16c17p-10,
                          0x1.a01a01a01a01ap-16,  -0x1.27e4fb7789f5cp-22, 0x1.1eed8eff8d898p-29,
                          -0x1.93974a8c07c9dp-37, 0x1.ae7f3e733b81fp-45,  -0x1.6827863b97d97p-53};
// (-1)^k / (2k+1): atan's series, used on |t| <= tan(pi/16) ~ 0.199 (first omitted term below 1e-18 of t).
constexpr double kA[13] = {-0x1.5555555555555p-2, 0x1.999999999999ap-3,  -0x1.2492492492492p-3, 0x1.c71c71c71c71cp-4,
                           -0x1.745d1745d1746p-4, 0x1.3b13b13b13b14p-4,  -0x1.1111111111111p-4, 0x1.e1e1e1e1e1e1ep-5,
                           -0x1.af286bca1af28p-5, 0x1.8618618618618p-5,  -0x1.642c8590b2164p-5, 0x1.47ae147ae147bp-5,
                           -0x1.2f684bda12f68p-5};

inline void sincos(double x, double& s, double& c) {
  if (!(std::fabs(x) < 1e5)) {  // far outside any angle the engine sees (and NaN): libm's
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  double t = x * kTwoOverPi;
  long long k = (long long)(t >= 0 ? t + 0.5 : t - 0.5);
  double kd = (double)k;
  double r = ((x - kd * kPio2a) - kd * kPio2b) - kd * kPio2c;  // x - k pi/2, |r| <= pi/4 (+ round-off)
  double r2 = r * r;
  double ps = kS[7];
  for (int i = 6; i >= 0; --i) ps = kS[i] + r2 * ps;
  double pc = kC[8];
  for (int i = 7; i >= 0; --i) pc = kC[i] + r2 * pc;
  double sr = r + r * (r2 * ps), cr = 1.0 + r2 * pc;
  switch (k & 3) {
    case 0: s = sr; c = cr; break;
    case 1: s = cr; c = -sr; break;
    case 2: s = -sr; c = -cr; break;
    default: s = -cr; c = sr; break;
  }
}

inline double atan(double x) {
  if (x != x) return x;
  if (x < 0) return -atan(-x);
  bool inverted = x > 1.0;
  double t = inverted ? 1.0 / x : x;                    // [0, 1]
  for (int i = 0; i < 2; ++i) t = t / (1.0 + std::sqrt(1.0 + t * t));  // atan(t) = 2 atan(t / (1 + sqrt(1 + t^2)))
  double t2 = t * t, p = kA[12];
  for (int i = 11; i >= 0; --i) p = kA[i] + t2 * p;
  double a = 4.0 * (t + t * (t2 * p));
  return inverted ? kPio2 - a : a;
}

}  // namespace portable

// The engine's elementary functions: portable (the default) or libm's, by the thread's setting.
inline double sin_(double x) {
  if (!portable_math) return std::sin(x);
  double s, c;
  portable::sincos(x, s, c);
  return s;
}
inline double cos_(double x) {
  if (!portable_math) return std::cos(x);
  double s, c;
  portable::sincos(x, s, c);
  return c;
}
inline void sincos_(double x, double& s, double& c) {
  if (!portable_math) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  portable::sincos(x, s, c);
}
inline double atan_(double x) { return portable_math ? portable::atan(x) : std::atan(x); }
inline double hypot_(double x, double y) { return portable_math ? std::sqrt(x * x + y * y) : std::hypot(x, y); }

}  // namespace engine
