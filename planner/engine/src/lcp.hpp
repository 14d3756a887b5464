// The quasistatic contact problems: Lemke's method, one island's LCP, and the gain iteration of touching bodies.
//
// The same algorithms as planner/physics/lcp.py and planner/physics/compiled.py (the reference engine's
// numba kernels), written in the same order of operations:
//  * lemke(): complementary pivoting from the slacks' basis with the lexicographic minimum ratio test (Cottle,
//    Pang & Stone 1992, 4.4 and 4.9);
//  * lcp(): q scaled to unit size, Lemke's pivots, the final basis refined from the original data, and the
//    checks that refuse a near-solution of a problem that has none (a jam);
//  * island(): the LCP of the bodies of one island with fixed gains (V_j = s_j A_j w_j);
//  * coupled(): the gain iteration that puts every moving body's wrench on its limit surface and keeps every
//    resting body's inside.
// Contacts: a, b body indices (a = -1: a pusher), point, normal (from a into b), motion (the pusher's over the
// step), mu, gap, in the world plane (m). Limit surfaces: the diagonal of A, (1/f_max^2, 1/f_max^2, 1/m_max^2).
#pragma once

#include <vector>

#include "vec.hpp"

namespace engine {

enum LcpStatus { SOLVED = 0, RAY = 1, CYCLING = 2, NOT_A_SOLUTION = 3, INCONSISTENT = 4 };

struct Contacts {  // structure of arrays, K contacts
  std::vector<int> a, b;
  std::vector<double> px, py, nx, ny, mu, mx, my, gap;
  int K = 0;
  void reserve(int n) {
    a.resize(n); b.resize(n); px.resize(n); py.resize(n); nx.resize(n); ny.resize(n);
    mu.resize(n); mx.resize(n); my.resize(n); gap.resize(n);
  }
  void set(int k, int a_, int b_, double px_, double py_, double nx_, double ny_, double mu_, double mx_, double my_,
           double gap_) {
    a[k] = a_; b[k] = b_; px[k] = px_; py[k] = py_; nx[k] = nx_; ny[k] = ny_; mu[k] = mu_; mx[k] = mx_; my[k] = my_;
    gap[k] = gap_;
  }
};

// Lemke's pivoting on the tableau T (n rows, 2n + 2 columns, row-major) in place; basis updated in place.
inline int lemke(std::vector<double>& T, std::vector<int>& basis, int n, double eps, int max_pivots) {
  const int z0 = 2 * n, last = 2 * n + 1, width = 2 * n + 2;
  static thread_local std::vector<int> rows;  // scratch: a step solves many small problems
  static thread_local std::vector<double> ratios, factors;
  rows.resize(n);
  ratios.resize(n);
  factors.resize(n);
  auto pivot = [&](int row, int column) {
    double p = T[row * width + column];
    for (int j = 0; j < width; ++j) T[row * width + j] /= p;
    for (int i = 0; i < n; ++i) factors[i] = T[i * width + column];
    factors[row] = 0;
    for (int i = 0; i < n; ++i) {
      double f = factors[i];
      for (int j = 0; j < width; ++j) T[i * width + j] -= f * T[row * width + j];
    }
  };
  int row = 0;
  for (int i = 1; i < n; ++i)
    if (T[i * width + last] < T[row * width + last]) row = i;
  pivot(row, z0);
  int leaving = basis[row];
  basis[row] = z0;
  for (int it = 0; it < max_pivots; ++it) {
    int entering = leaving < n ? leaving + n : leaving - n;
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (T[i * width + entering] > eps) rows[m++] = i;
    if (m == 0) return RAY;
    // the leaving row: the smallest ratio on the right-hand side, then on columns 0..n-1 among ties
    int chosen = -1;
    for (int j = -1; j < n; ++j) {
      int column = j < 0 ? last : j;
      double best = kInf;
      for (int r = 0; r < m; ++r) {
        ratios[r] = T[rows[r] * width + column] / T[rows[r] * width + entering];
        if (ratios[r] < best) best = ratios[r];
      }
      double bound = best + 1e-11 * fmax_(1.0, std::fabs(best));
      int kept = 0;
      for (int r = 0; r < m; ++r)
        if (ratios[r] <= bound) rows[kept++] = rows[r];
      m = kept;
      for (int r = 0; r < m; ++r)
        if (basis[rows[r]] == z0) {
          chosen = rows[r];
          break;
        }
      if (chosen >= 0) break;
      if (m == 1) {
        chosen = rows[0];
        break;
      }
    }
    if (chosen < 0) chosen = rows[0];
    pivot(chosen, entering);
    leaving = basis[chosen];
    basis[chosen] = entering;
    if (leaving == z0) return SOLVED;
  }
  return CYCLING;
}

// Solve B x = b (n x n, row-major; both overwritten) by LU with partial pivoting; false when singular.
inline bool lu_solve(std::vector<double>& B, std::vector<double>& b, int n) {
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(B[r * n + c]) > std::fabs(B[p * n + c])) p = r;
    if (B[p * n + c] == 0.0) return false;
    if (p != c) {
      for (int k = 0; k < n; ++k) std::swap(B[c * n + k], B[p * n + k]);
      std::swap(b[c], b[p]);
    }
    for (int r = c + 1; r < n; ++r) {
      double f = B[r * n + c] / B[c * n + c];
      if (f == 0.0) continue;
      for (int k = c; k < n; ++k) B[r * n + k] -= f * B[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < n; ++k) s -= B[r * n + k] * b[k];
    b[r] = s / B[r * n + r];
  }
  return true;
}

// z solving the LCP (M (n x n row-major), q): w = M z + q >= 0, z >= 0, z.w = 0 (planner/physics/lcp.py).
inline int lcp(const std::vector<double>& M, const std::vector<double>& q, int n, double tol, std::vector<double>& z) {
  z.assign(n, 0.0);
  if (n == 0) return SOLVED;
  double qmin = kInf, qscale = 0, scale = 1.0;
  for (int i = 0; i < n; ++i) {
    qmin = fmin_(qmin, q[i]);
    qscale = fmax_(qscale, std::fabs(q[i]));
  }
  if (qmin >= 0) return SOLVED;
  for (int i = 0; i < n * n; ++i) scale = fmax_(scale, std::fabs(M[i]));
  static thread_local std::vector<double> qs, T, T0, x, B, sol, Mz;
  static thread_local std::vector<int> basis;
  qs.resize(n);
  for (int i = 0; i < n; ++i) qs[i] = q[i] / qscale;
  const int width = 2 * n + 2;
  T.assign(n * width, 0.0);
  for (int i = 0; i < n; ++i) {
    T[i * width + i] = 1.0;
    for (int j = 0; j < n; ++j) T[i * width + n + j] = -M[i * n + j];
    T[i * width + 2 * n] = -1.0;
    T[i * width + width - 1] = qs[i];
  }
  T0 = T;  // [I, -M, -e, q]: the original columns, for the refinement
  basis.resize(n);
  for (int i = 0; i < n; ++i) basis[i] = i;
  int status = lemke(T, basis, n, tol * scale, 50 * (n + 1));
  if (status != SOLVED) return status;
  // refine: solve for the final basis from the original data, free of pivoting round-off
  x.assign(2 * n + 1, 0.0);
  B.resize(n * n);
  sol = qs;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i) B[i * n + k] = T0[i * width + basis[k]];
  bool ok = lu_solve(B, sol, n);
  for (int k = 0; k < n; ++k) x[basis[k]] = ok ? sol[k] : T[k * width + width - 1];
  for (int i = 0; i < n; ++i) z[i] = fmax_(x[n + i], 0.0);
  double size = 1.0, wmin = kInf, zw = 0, zmax = 0;
  Mz.resize(n);
  for (int i = 0; i < n; ++i) {
    double s = 0;
    for (int j = 0; j < n; ++j) s += M[i * n + j] * z[j];
    Mz[i] = s;
    size = fmax_(size, std::fabs(s));
  }
  for (int i = 0; i < n; ++i) {
    double w = Mz[i] + qs[i];
    wmin = fmin_(wmin, w);
    zw += z[i] * w;
    zmax = fmax_(zmax, z[i]);
  }
  // a larger residual than round-off, or a solution of enormous size for a unit q: a jam
  if (zmax > 1e6 || wmin < -1e-10 * size || std::fabs(zw) > 1e-10 * size * fmax_(1.0, zmax)) return NOT_A_SOLUTION;
  for (int i = 0; i < n; ++i) z[i] *= qscale;
  return SOLVED;
}

// The LCP of n bodies with fixed gains: twists V (n x 3), wrenches W (n x 3), forces f_n, f_t (K).
inline int island(int n, const double* centres, const double* adiag, const double* gains, const Contacts& c,
                  std::vector<double>& V, std::vector<double>& W, std::vector<double>& fn, std::vector<double>& ft) {
  const int K = c.K;
  V.assign(3 * n, 0.0);
  W.assign(3 * n, 0.0);
  fn.assign(K, 0.0);
  ft.assign(K, 0.0);
  const int cols = 3 * n;
  static thread_local std::vector<double> B, cn, ct, At, P, M, q, z;
  B.assign(2 * K * cols, 0.0);
  cn.resize(K);
  ct.resize(K);
  bool closes = false;
  for (int k = 0; k < K; ++k) {
    double nx = c.nx[k], ny = c.ny[k], tx = -ny, ty = nx;
    for (int side = 0; side < 2; ++side) {
      int body = side == 0 ? c.b[k] : c.a[k];
      double sign = side == 0 ? 1.0 : -1.0;
      if (body < 0) continue;
      int j = 3 * body;
      double rx = c.px[k] - centres[2 * body], ry = c.py[k] - centres[2 * body + 1];
      B[k * cols + j] += sign * nx;
      B[k * cols + j + 1] += sign * ny;
      B[k * cols + j + 2] += sign * (rx * ny - ry * nx);
      B[(K + k) * cols + j] += sign * tx;
      B[(K + k) * cols + j + 1] += sign * ty;
      B[(K + k) * cols + j + 2] += sign * (rx * ty - ry * tx);
    }
    if (c.a[k] < 0) {
      cn[k] = c.gap[k] - (nx * c.mx[k] + ny * c.my[k]);
      ct[k] = -(tx * c.mx[k] + ty * c.my[k]);
    } else {
      cn[k] = c.gap[k];
      ct[k] = 0;
    }
    if (cn[k] < 0) closes = true;
  }
  if (!closes) return SOLVED;  // no contact closes: no force, no motion
  At.resize(cols);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) At[3 * i + d] = gains[i] * adiag[3 * i + d];
  const int R = 2 * K, N = 4 * K;
  P.assign(R * R, 0.0);
  for (int r = 0; r < R; ++r)
    for (int s = r; s < R; ++s) {
      double acc = 0;
      for (int d = 0; d < cols; ++d) acc += B[r * cols + d] * At[d] * B[s * cols + d];
      P[r * R + s] = acc;
      P[s * R + r] = acc;
    }
  M.assign(N * N, 0.0);
  q.assign(N, 0.0);
  for (int r = 0; r < R; ++r) {
    for (int s = 0; s < R; ++s) M[r * N + s] = P[r * R + s];
    for (int s = 0; s < K; ++s) M[r * N + 2 * K + s] = -P[r * R + K + s];
  }
  for (int r = 0; r < K; ++r) {
    for (int s = 0; s < R; ++s) M[(2 * K + r) * N + s] = -P[(K + r) * R + s];
    for (int s = 0; s < K; ++s) M[(2 * K + r) * N + 2 * K + s] = P[(K + r) * R + K + s];
  }
  for (int k = 0; k < K; ++k) {
    M[(K + k) * N + 3 * K + k] = 1.0;
    M[(2 * K + k) * N + 3 * K + k] = 1.0;
    M[(3 * K + k) * N + k] = c.mu[k];
    M[(3 * K + k) * N + K + k] = -1.0;
    M[(3 * K + k) * N + 2 * K + k] = -1.0;
    q[k] = cn[k];
    q[K + k] = ct[k];
    q[2 * K + k] = -ct[k];
  }
  int status = lcp(M, q, N, 1e-10, z);
  if (status != SOLVED) return status;
  for (int k = 0; k < K; ++k) {
    fn[k] = z[k];
    ft[k] = z[K + k] - z[2 * K + k];
  }
  for (int d = 0; d < cols; ++d) {
    double w = 0;
    for (int k = 0; k < K; ++k) w += B[k * cols + d] * fn[k] + B[(K + k) * cols + d] * ft[k];
    W[d] = w;
    V[d] = At[d] * w;
  }
  return SOLVED;
}

// Twists V (n x 3) of the touching bodies of one island: every moving body's wrench on its limit surface, every
// resting one's inside (planner/physics/compiled.py: coupled).
inline int coupled(int n, const double* centres, const double* adiag, const Contacts& c, int max_iterations,
                   double tolerance, std::vector<double>& V) {
  const int K0 = c.K;
  std::vector<double> gains(n, 1.0), w_static(3 * n), e(n);
  std::vector<char> is_static(n, 0), calibrated(n, 0), pushed(n, 0), moving(n);
  std::vector<int> remap(n), active(n), on(K0);
  Contacts sub;
  sub.reserve(K0);
  std::vector<double> sub_c, sub_a, sub_g, Va, Wa, fn, ft;
  V.assign(3 * n, 0.0);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    int na = 0;
    for (int j = 0; j < n; ++j)
      if (!is_static[j]) {
        remap[j] = na;
        active[na++] = j;
      }
    std::fill(V.begin(), V.end(), 0.0);
    if (na == 0) return SOLVED;
    int K = 0;
    std::fill(pushed.begin(), pushed.end(), 0);
    for (int k = 0; k < K0; ++k) {
      int ca = c.a[k], cb = c.b[k];
      double nx = c.nx[k], ny = c.ny[k], mx = c.mx[k], my = c.my[k];
      int ka, kb, kon;
      if (is_static[cb]) {
        if (ca < 0) {
          if (c.gap[k] - (nx * mx + ny * my) < 0) pushed[cb] = 1;  // a pusher closes on a resting body
          continue;
        }
        if (is_static[ca]) continue;
        ka = -1; kb = remap[ca]; kon = cb;  // the moving body a runs against the resting b: b an obstacle for a
        nx = -nx; ny = -ny; mx = 0; my = 0;
      } else if (ca >= 0 && is_static[ca]) {
        ka = -1; kb = remap[cb]; kon = ca;
        mx = 0; my = 0;
      } else {
        ka = ca < 0 ? -1 : remap[ca]; kb = remap[cb]; kon = -1;
      }
      sub.set(K, ka, kb, c.px[k], c.py[k], nx, ny, c.mu[k], mx, my, c.gap[k]);
      on[K] = kon;
      ++K;
    }
    sub.K = K;
    sub_c.resize(2 * na);
    sub_a.resize(3 * na);
    sub_g.resize(na);
    for (int i = 0; i < na; ++i) {
      int j = active[i];
      sub_c[2 * i] = centres[2 * j]; sub_c[2 * i + 1] = centres[2 * j + 1];
      for (int d = 0; d < 3; ++d) sub_a[3 * i + d] = adiag[3 * j + d];
      sub_g[i] = gains[j];
    }
    int status = island(na, sub_c.data(), sub_a.data(), sub_g.data(), sub, Va, Wa, fn, ft);
    if (status != SOLVED) return status;
    for (int i = 0; i < na; ++i)
      for (int d = 0; d < 3; ++d) V[3 * active[i] + d] = Va[3 * i + d];
    // the wrench each resting body receives: the reaction to what it exerts on the moving ones
    std::fill(w_static.begin(), w_static.end(), 0.0);
    for (int k = 0; k < K; ++k) {
      int j = on[k];
      if (j < 0) continue;
      double nx = sub.nx[k], ny = sub.ny[k];
      double Fx = -(fn[k] * nx + ft[k] * -ny), Fy = -(fn[k] * ny + ft[k] * nx);
      double rx = sub.px[k] - centres[2 * j], ry = sub.py[k] - centres[2 * j + 1];
      w_static[3 * j] += Fx;
      w_static[3 * j + 1] += Fy;
      w_static[3 * j + 2] += rx * Fy - ry * Fx;
    }
    bool converged = true;
    for (int i = 0; i < na; ++i) {
      int j = active[i];
      double s = 0;
      for (int d = 0; d < 3; ++d) s += Wa[3 * i + d] * adiag[3 * j + d] * Wa[3 * i + d];
      e[i] = std::sqrt(fmax_(s, 0.0));
      moving[i] = std::sqrt(Va[3 * i] * Va[3 * i] + Va[3 * i + 1] * Va[3 * i + 1] + Va[3 * i + 2] * Va[3 * i + 2]) > 1e-15;
      if (moving[i] && !(std::fabs(e[i] - 1.0) < tolerance)) converged = false;
      if (!moving[i] && !(e[i] <= 1.0 + tolerance)) converged = false;
    }
    bool released = false;
    for (int j = 0; j < n; ++j) {
      if (!is_static[j]) continue;
      double s = 0;
      for (int d = 0; d < 3; ++d) s += w_static[3 * j + d] * adiag[3 * j + d] * w_static[3 * j + d];
      double ej = std::sqrt(fmax_(s, 0.0));
      if (ej > 1.0 + tolerance || pushed[j]) {
        released = true;
        is_static[j] = 0;
        gains[j] = ej > 0 ? 1.0 / fmax_(ej, 1e-12) : 1.0;
      }
    }
    if (converged && !released) return SOLVED;
    for (int i = 0; i < na; ++i) {
      int j = active[i];
      if (calibrated[j] && moving[i] && e[i] < 0.5 && na > 1) {
        is_static[j] = 1;  // well inside its limit surface after calibration: try it at rest
      } else if (e[i] > 0) {
        gains[j] *= e[i];
        calibrated[j] = 1;
      }
      if (gains[j] < 1e-9) is_static[j] = 1;
    }
  }
  return INCONSISTENT;
}

}  // namespace engine
