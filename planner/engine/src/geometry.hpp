// Signed distance between two convex solids: the engine's narrow phase, coal's answers.
//
// A Solid is one of the scene's collision solids as coal holds it (planner/collision/coal_pairs.py):
//   SPHERE   radius                      core: its centre, swept by the radius
//   CAPSULE  radius, half length (z)     core: its axis segment, swept by the radius
//   CYLINDER radius, half length (z)
//   BOX      half sides
//   CONVEX   the hull of `verts` (local frame), in coal's vertex order
// placed by pose (world = R local + t).
//
// pair_distance() gives coal's signed distance (negative overlapping), the unit normal from the first solid
// into the second and the witness points p1, p2 = p1 + sd n. Pairs coal solves in closed form (a sphere against
// a sphere, box, cylinder or capsule) use coal's closed forms with their conventions (a sphere's centre inside a
// cylinder's slab leaves radially). Every other pair runs GJK on the cores (Gilbert, Johnson & Keerthi 1988;
// the closest point of a simplex by Voronoi regions, Ericson, Real-Time Collision Detection, 2005, 5.1) and
// EPA (van den Bergen 2001) when the cores overlap, both to tighter tolerances than coal's defaults (GJK 1e-14
// of the squared distance against 1e-9; EPA 1e-9 m against 1e-6 m): on curved solids coal's answers are the
// less exact (tests/test_engine_geometry.py measures both against an independent minimisation).
#pragma once

#include <vector>

#include "vec.hpp"

namespace engine {

enum Kind { SPHERE = 0, CAPSULE = 1, CYLINDER = 2, BOX = 3, CONVEX = 4 };

struct Solid {
  int kind = SPHERE;
  double s0 = 0, s1 = 0, s2 = 0;  // the kind's sizes (see above)
  Pose pose;
  const double* verts = nullptr;  // (nv, 3) hull vertices, local frame
  int nv = 0;
};

inline double swept_radius(const Solid& s) { return (s.kind == SPHERE || s.kind == CAPSULE) ? s.s0 : 0.0; }

// The core's support point (world) in world direction d: a point of the core farthest along d.
inline V3 support(const Solid& s, V3 d) {
  V3 l = s.pose.R.tmul(d);
  V3 p;
  switch (s.kind) {
    case SPHERE:
      p = {0, 0, 0};
      break;
    case CAPSULE:
      p = {0, 0, l.z > 0 ? s.s1 : -s.s1};
      break;
    case CYLINDER: {
      double r2 = l.x * l.x + l.y * l.y;
      double z = l.z > 0 ? s.s1 : -s.s1;
      if (r2 > 0) {
        double k = s.s0 / std::sqrt(r2);
        p = {k * l.x, k * l.y, z};
      } else {
        p = {0, 0, z};
      }
      break;
    }
    case BOX:
      p = {l.x > 0 ? s.s0 : -s.s0, l.y > 0 ? s.s1 : -s.s1, l.z > 0 ? s.s2 : -s.s2};
      break;
    default: {
      double best = -kInf;
      int k = 0;
      for (int i = 0; i < s.nv; ++i) {
        const double* v = s.verts + 3 * i;
        double val = v[0] * l.x + v[1] * l.y + v[2] * l.z;
        if (val > best) {
          best = val;
          k = i;
        }
      }
      p = {s.verts[3 * k], s.verts[3 * k + 1], s.verts[3 * k + 2]};
    }
  }
  return s.pose * p;
}

struct Distance {
  int status = 0;  // 0: computed; 1: proved farther apart than the bound asked for
  double sd = kInf;
  V3 n{1, 0, 0}, p1, p2;
};

// ------------------------------------------------------------------ closed forms (coal's)
inline Distance sphere_sphere(double r1, V3 c1, double r2, V3 c2) {
  V3 d = c2 - c1;
  double dist = norm(d);
  V3 n{1, 0, 0};
  if (dist > kEps) n = d * (1.0 / dist);
  return {0, dist - r1 - r2, n, c1 + n * r1, c2 - n * r2};
}

// (box, sphere): normal from the box into the sphere, p1 on the box, p2 on the sphere.
inline Distance box_sphere(const Solid& b, double r, V3 c) {
  const M3& R = b.pose.R;
  V3 o = R.tmul(c - b.pose.t);
  double half[3] = {b.s0, b.s1, b.s2};
  double oc[3] = {o.x, o.y, o.z};
  V3 pb = b.pose.t;
  bool outside = false;
  int axis = -1;
  double min_d = kInf;
  for (int i = 0; i < 3; ++i) {
    V3 col = R.col(i);
    if (oc[i] < -half[i]) {
      pb = pb - col * half[i];
      outside = true;
    } else if (oc[i] > half[i]) {
      pb = pb + col * half[i];
      outside = true;
    } else {
      pb = pb + col * oc[i];
      if (!outside) {
        double face = half[i] - std::fabs(oc[i]);
        if (face < min_d) {
          axis = i;
          min_d = face;
        }
      }
    }
  }
  V3 normal = pb - c;
  double pdist = norm(normal);
  double dist;
  if (outside) {
    dist = pdist - r;
    normal = normal * (-1.0 / pdist);
  } else {
    V3 col = R.col(axis);
    normal = oc[axis] >= 0 ? col : -col;
    dist = -min_d - r;
  }
  V3 ps = c - normal * r;
  if (!outside || dist <= 0) pb = ps - normal * dist;
  return {0, dist, normal, pb, ps};
}

// (sphere, cylinder): normal from the sphere into the cylinder.
inline Distance sphere_cylinder(double r1, V3 S, const Solid& cyl) {
  const double eps = 1.4901161193847656e-08;  // sqrt(machine epsilon)
  double r2 = cyl.s0, lz2 = cyl.s1;
  V3 u = cyl.pose.R.col(2);
  V3 A = cyl.pose.t - u * lz2, B = cyl.pose.t + u * lz2;
  double s = dot(u, S - A);
  V3 P = A + u * s;
  V3 PS = S - P;
  double dPS = norm(PS);
  V3 v{0, 0, 0};
  if (dPS > eps) v = PS * (1.0 / dPS);
  if (s <= 0 || s > 2 * lz2) {
    V3 E = s <= 0 ? A : B;
    V3 toward = s <= 0 ? u : -u;
    if (dPS <= r2) {  // on the end disc
      double dist = (s <= 0 ? -s : s - 2 * lz2) - r1;
      return {0, dist, toward, S + toward * r1, E + v * dPS};
    }
    V3 p2 = E + v * r2;  // on the end circle
    V3 Sp2 = p2 - S;
    double dSp2 = norm(Sp2);
    if (dSp2 > eps) {
      V3 normal = Sp2 * (1.0 / dSp2);
      return {0, dSp2 - r1, normal, S + normal * r1, p2};
    }
    V3 normal = p2 - (A + B) * 0.5;
    normal = normal * (1.0 / norm(normal));
    return {0, -r1, normal, S + normal * r1, p2};
  }
  return {0, dPS - r1 - r2, -v, S - v * r1, P + v * r2};
}

// (sphere, capsule): normal from the sphere into the capsule.
inline Distance sphere_capsule(double r1, V3 S, const Solid& cap) {
  V3 u = cap.pose.R.col(2);
  V3 top = cap.pose.t + u * cap.s1, bottom = cap.pose.t - u * cap.s1;
  V3 v = bottom - top;
  double c1 = dot(S - top, v), c2 = dot(v, v);
  V3 q = c1 <= 0 ? top : (c2 <= c1 ? bottom : top + v * (c1 / c2));
  V3 normal = q - S;
  double nn = norm(normal);
  normal = nn > kEps ? normal * (1.0 / nn) : V3{1, 0, 0};
  return {0, nn - r1 - cap.s0, normal, S + normal * r1, q - normal * cap.s0};
}

// ------------------------------------------------------------------ GJK
struct SimplexPoint {
  V3 w, a, b;  // w = a - b: a on the first core, b on the second
};
struct Simplex {
  SimplexPoint p[4];
  double lam[4] = {1, 0, 0, 0};
  int n = 0;
};

inline SimplexPoint support_pair(const Solid& s1, const Solid& s2, V3 d) {
  V3 a = support(s1, d), b = support(s2, -d);
  return {a - b, a, b};
}

// Barycentric weights of the point of triangle abc closest to the origin (Ericson 5.1.5).
inline void closest_on_triangle(V3 a, V3 b, V3 c, double* l) {
  V3 ab = b - a, ac = c - a;
  double d1 = -dot(ab, a), d2 = -dot(ac, a);
  if (d1 <= 0 && d2 <= 0) { l[0] = 1; l[1] = 0; l[2] = 0; return; }
  double d3 = -dot(ab, b), d4 = -dot(ac, b);
  if (d3 >= 0 && d4 <= d3) { l[0] = 0; l[1] = 1; l[2] = 0; return; }
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) { double v = d1 / (d1 - d3); l[0] = 1 - v; l[1] = v; l[2] = 0; return; }
  double d5 = -dot(ab, c), d6 = -dot(ac, c);
  if (d6 >= 0 && d5 <= d6) { l[0] = 0; l[1] = 0; l[2] = 1; return; }
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) { double w = d2 / (d2 - d6); l[0] = 1 - w; l[1] = 0; l[2] = w; return; }
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    l[0] = 0; l[1] = 1 - w; l[2] = w; return;
  }
  double denom = va + vb + vc;
  if (denom <= 0) {  // degenerate (a needle): the nearest vertex
    double la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
    l[0] = l[1] = l[2] = 0;
    if (la <= lb && la <= lc) l[0] = 1; else if (lb <= lc) l[1] = 1; else l[2] = 1;
    return;
  }
  double v = vb / denom, w = vc / denom;
  l[0] = 1 - v - w; l[1] = v; l[2] = w;
}

// Whether the origin lies on the other side of plane abc than d (a degenerate plane counts as outside).
inline bool outside_plane(V3 a, V3 b, V3 c, V3 d) {
  V3 n = cross(b - a, c - a);
  double sp = -dot(a, n), sd = dot(d - a, n);
  if (sd * sd < 1e-40) return true;
  return sp * sd < 0;
}

// Keep the points with positive weight, packed first.
inline void compact(Simplex& S) {
  int k = 0;
  for (int i = 0; i < S.n; ++i)
    if (S.lam[i] > 0) {
      S.p[k] = S.p[i];
      S.lam[k] = S.lam[i];
      ++k;
    }
  S.n = k;
}

// The simplex's point closest to the origin (weights in S.lam, the simplex reduced to its carriers);
// returns true when a tetrahedron holds the origin.
inline bool simplex_closest(Simplex& S) {
  if (S.n == 1) { S.lam[0] = 1; return false; }
  V3 a = S.p[0].w, b = S.p[1].w;
  if (S.n == 2) {
    V3 ab = b - a;
    double den = dot(ab, ab);
    double t = den > 0 ? -dot(a, ab) / den : 0.0;
    if (t <= 0) { S.lam[0] = 1; S.lam[1] = 0; }
    else if (t >= 1) { S.lam[0] = 0; S.lam[1] = 1; }
    else { S.lam[0] = 1 - t; S.lam[1] = t; }
    compact(S);
    return false;
  }
  V3 c = S.p[2].w;
  if (S.n == 3) {
    closest_on_triangle(a, b, c, S.lam);
    compact(S);
    return false;
  }
  double best = kInf, l[3], lam[4] = {0, 0, 0, 0};
  bool found = false;
  // faces (a b c | d), (a c d | b), (a d b | c), (b d c | a)
  const int faces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
  for (const auto& f : faces) {
    V3 p0 = S.p[f[0]].w, p1 = S.p[f[1]].w, p2 = S.p[f[2]].w;
    if (!outside_plane(p0, p1, p2, S.p[f[3]].w)) continue;
    closest_on_triangle(p0, p1, p2, l);
    V3 p = p0 * l[0] + p1 * l[1] + p2 * l[2];
    double dd = dot(p, p);
    if (dd < best) {
      best = dd;
      found = true;
      lam[f[0]] = l[0]; lam[f[1]] = l[1]; lam[f[2]] = l[2]; lam[f[3]] = 0;
    }
  }
  if (!found) return true;
  for (int i = 0; i < 4; ++i) S.lam[i] = lam[i];
  compact(S);
  return false;
}

inline V3 combine(const Simplex& S, int part) {
  V3 out{0, 0, 0};
  for (int i = 0; i < S.n; ++i) out = out + (part == 0 ? S.p[i].w : (part == 1 ? S.p[i].a : S.p[i].b)) * S.lam[i];
  return out;
}

// GJK stops when |v|^2 - v.w <= kGjkRelative |v|^2 or <= tolerance * |v| (v: the simplex's point nearest the
// origin, w: the new support point): the distance is then known to 1e-14 of itself or to `tolerance` (m). Cores
// that are polytopes (boxes, hulls, a sphere's point, a capsule's segment) converge in finitely many iterations:
// 1e-13 m. With a cylinder GJK converges linearly: 1e-11 m, where coal's own tolerance (1e-9 of |v|^2) stops for
// the separations of pushing (a few mm), a third fewer iterations than 1e-13 m.
constexpr double kGjkRelative = 1e-14;
constexpr double kGjkPolytope = 1e-13;
constexpr double kGjkCurved = 1e-11;
constexpr int kGjkMaxIterations = 128;
// Cores closer than kTouch (m) touch: coal's GJK reports contact below its tolerance (1e-9 m) and lets EPA give
// the depth (about 0). Exact gaps of a few picometres, left by the quasistatic step between objects it has put in
// contact, would otherwise stay apart, and the coupled solve meets them as closing contacts of round-off size.
constexpr double kTouch = 1e-9;
constexpr double kTouch2 = kTouch * kTouch;
constexpr double kTouchBefore2 = 1e-30;  // PhysicsSettings.coal_touch off: a squared core distance below this (m^2)
// PhysicsSettings.coal_touch: cores within kTouch touch (true), or within sqrt(kTouchBefore2) (plans made before).
// Set with portable_math by every entry point, per thread.
inline thread_local bool coal_touch = true;
// PhysicsSettings.epa_repair: a broken EPA expansion is undone (true), or kept (plans made before). Set likewise.
inline thread_local bool epa_repair = true;

// GJK on the cores: 0 apart (S gives the closest points), 1 overlapping or touching (S holds the origin),
// 2 proved farther apart than `upper`.
inline int gjk(const Solid& s1, const Solid& s2, double upper, Simplex& S, int64_t* iterations = nullptr) {
  const double tolerance = (s1.kind == CYLINDER || s2.kind == CYLINDER) ? kGjkCurved : kGjkPolytope;
  V3 d = s2.pose.t - s1.pose.t;
  if (dot(d, d) < 1e-24) d = {1, 0, 0};
  S.p[0] = support_pair(s1, s2, -d);
  S.lam[0] = 1;
  S.n = 1;
  V3 v = S.p[0].w;
  double upper2 = upper * upper;
  for (int it = 0; it < kGjkMaxIterations; ++it) {
    if (iterations) ++*iterations;
    double vv = dot(v, v);
    if (vv < (coal_touch ? kTouch2 : kTouchBefore2)) return 1;
    SimplexPoint p = support_pair(s1, s2, -v);
    double vw = dot(v, p.w);
    if (vw > 0 && vw * vw > upper2 * vv) return 2;
    if (vv - vw <= kGjkRelative * vv || vv - vw <= tolerance * std::sqrt(vv)) return 0;
    for (int i = 0; i < S.n; ++i)
      if (S.p[i].w.x == p.w.x && S.p[i].w.y == p.w.y && S.p[i].w.z == p.w.z) return 0;
    Simplex T = S;  // kept: should the new point bring no progress, the last simplex is the answer
    S.p[S.n++] = p;
    if (simplex_closest(S)) return 1;
    V3 nv = combine(S, 0);
    if (dot(nv, nv) >= vv) {  // no progress: the last simplex is as close as round-off allows
      S = T;
      return 0;
    }
    v = nv;
  }
  return 0;
}

// ------------------------------------------------------------------ EPA
constexpr double kEpaTolerance = 1e-9;  // m
constexpr int kEpaMaxIterations = 96;

struct EpaWork {
  int64_t gjk_calls = 0, gjk_iterations = 0, epa_calls = 0, epa_iterations = 0;  // counters, for profiling
  std::vector<SimplexPoint> V;
  std::vector<int> F;  // 3 per face
  std::vector<V3> FN;
  std::vector<double> FD;
  std::vector<char> alive;
  std::vector<int> edges;  // 2 per edge
  struct Saved {
    int slot, i, j, k;
    V3 n;
    double d;
  };
  std::vector<int> seen, component, removed;  // one expansion's faces
  std::vector<Saved> saved;                   // what it overwrote, to undo it
  EpaWork() {
    const int nv = kEpaMaxIterations + 4, nf = 2 * nv + 64;
    V.resize(nv);
    F.resize(3 * nf);
    FN.resize(nf);
    FD.resize(nf);
    alive.resize(nf);
    edges.resize(6 * nf);
    seen.reserve(nf);
    component.reserve(nf);
    removed.reserve(nf);
    saved.reserve(nf);
  }
};

// Grow a simplex holding the origin to a tetrahedron; returns its size (< 4: the Minkowski difference is flat).
inline int complete_simplex(const Solid& s1, const Solid& s2, Simplex& S) {
  if (S.n == 1) {
    for (int axis = 0; axis < 6 && S.n == 1; ++axis) {
      double sign = axis % 2 == 0 ? 1.0 : -1.0;
      V3 d{axis / 2 == 0 ? sign : 0, axis / 2 == 1 ? sign : 0, axis / 2 == 2 ? sign : 0};
      SimplexPoint p = support_pair(s1, s2, d);
      V3 e = p.w - S.p[0].w;
      if (dot(e, e) > 1e-24) S.p[S.n++] = p;
    }
    if (S.n == 1) return 1;
  }
  if (S.n == 2) {
    V3 u = S.p[1].w - S.p[0].w;
    u = u * (1.0 / norm(u));
    V3 q = (std::fabs(u.x) > 1e-6 || std::fabs(u.y) > 1e-6) ? V3{-u.y, u.x, 0} : V3{0, -u.z, u.y};
    q = q * (1.0 / norm(q));
    V3 r = cross(u, q);
    // cos and sin of step * M_PI / 3, correctly rounded (libm's values): constants, the same on every CPU
    static constexpr double kCos[6] = {1.0, 0x1.0000000000001p-1, -0x1.ffffffffffffcp-2, -1.0, -0x1.0000000000004p-1,
                                       0x1.0000000000001p-1};
    static constexpr double kSin[6] = {0.0, 0x1.bb67ae8584caap-1, 0x1.bb67ae8584cabp-1, 0x1.1a62633145c07p-53,
                                       -0x1.bb67ae8584ca8p-1, -0x1.bb67ae8584caap-1};
    for (int step = 0; step < 6 && S.n == 2; ++step) {
      SimplexPoint p = support_pair(s1, s2, q * kCos[step] + r * kSin[step]);
      V3 off = cross(p.w - S.p[0].w, u);
      if (dot(off, off) > 1e-24) S.p[S.n++] = p;
    }
    if (S.n == 2) return 2;
  }
  if (S.n == 3) {
    V3 a = S.p[0].w;
    V3 nrm = cross(S.p[1].w - a, S.p[2].w - a);
    for (int k = 0; k < 2; ++k) {
      SimplexPoint p = support_pair(s1, s2, nrm * (k == 0 ? 1.0 : -1.0));
      double h = dot(p.w - a, nrm);
      if (h * h > 1e-30 * dot(nrm, nrm)) {
        S.p[S.n++] = p;
        return 4;
      }
    }
    return 3;
  }
  return 4;
}

struct Penetration {
  double depth = 0;  // >= 0
  V3 n{1, 0, 0}, p1, p2;
};

inline void triangle_weights(V3 p, V3 a, V3 b, V3 c, double* l) {
  V3 v0 = b - a, v1 = c - a, v2 = p - a;
  double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
  double den = d00 * d11 - d01 * d01;
  if (den <= 0) { l[0] = l[1] = l[2] = -1; return; }
  double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  l[0] = 1 - v - w; l[1] = v; l[2] = w;
}

// EPA on the cores of two solids whose simplex holds the origin: the cores' penetration depth, the normal from
// the first into the second (the Minkowski difference's outward normal where it is nearest the origin) and the
// witness points on each core.
inline Penetration epa(const Solid& s1, const Solid& s2, Simplex S, EpaWork& ws) {
  Penetration out;
  int n = complete_simplex(s1, s2, S);
  if (n < 4) {
    out.p1 = out.p2 = S.p[0].a;
    return out;
  }
  auto& V = ws.V;
  auto& F = ws.F;
  auto& FN = ws.FN;
  auto& FD = ws.FD;
  auto& alive = ws.alive;
  auto& edges = ws.edges;
  const int maxv = (int)V.size(), maxf = (int)FD.size();
  for (int i = 0; i < 4; ++i) V[i] = S.p[i];
  V3 inner = (S.p[0].w + S.p[1].w + S.p[2].w + S.p[3].w) * 0.25;
  const int start[4][3] = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  for (int f = 0; f < 4; ++f) {
    int i = start[f][0], j = start[f][1], k = start[f][2];
    V3 a = V[i].w;
    V3 nn = cross(V[j].w - a, V[k].w - a);
    if (dot(nn, a - inner) < 0) {
      std::swap(j, k);
      nn = -nn;
    }
    double len = norm(nn);
    F[3 * f] = i; F[3 * f + 1] = j; F[3 * f + 2] = k;
    FN[f] = len > 0 ? nn * (1.0 / len) : V3{0, 0, 0};
    FD[f] = len > 0 ? dot(FN[f], a) : kInf;
    alive[f] = 1;
  }
  int nf = 4, nv = 4, best = 0;
  ++ws.epa_calls;
  // Remove the faces `drop` and add the cone from vertex nv over their horizon, recording what it overwrites;
  // false when a new face faces away from the origin.
  auto expand = [&](const std::vector<int>& drop, int& nf_) {
    ws.saved.clear();
    int ne = 0;
    for (int f : drop) {
      alive[f] = 0;
      for (int e = 0; e < 3; ++e) {
        edges[2 * ne] = F[3 * f + e];
        edges[2 * ne + 1] = F[3 * f + (e + 1) % 3];
        ++ne;
      }
    }
    ws.removed.assign(drop.begin(), drop.end());
    const V3 pw = V[nv].w;
    bool ok = true;
    int slot = 0;
    for (int e = 0; e < ne; ++e) {
      bool shared = false;
      for (int g = 0; g < ne; ++g)
        if (edges[2 * g] == edges[2 * e + 1] && edges[2 * g + 1] == edges[2 * e]) {
          shared = true;
          break;
        }
      if (shared) continue;
      while (slot < nf_ && alive[slot]) ++slot;
      if (slot >= maxf) break;
      if (slot == nf_) ++nf_;
      ws.saved.push_back({slot, F[3 * slot], F[3 * slot + 1], F[3 * slot + 2], FN[slot], FD[slot]});
      int i = edges[2 * e], j = edges[2 * e + 1];
      V3 a = V[i].w;
      V3 nn = cross(V[j].w - a, pw - a);
      double len = norm(nn);
      F[3 * slot] = i; F[3 * slot + 1] = j; F[3 * slot + 2] = nv;
      FN[slot] = len > 0 ? nn * (1.0 / len) : V3{0, 0, 0};
      FD[slot] = len > 0 ? dot(FN[slot], a) : kInf;
      alive[slot] = 1;
      ok = ok && !(epa_repair && FD[slot] < -kEpaTolerance);
    }
    return ok;
  };
  auto undo = [&](int& nf_, int nf_before) {
    for (auto it = ws.saved.rbegin(); it != ws.saved.rend(); ++it) {
      F[3 * it->slot] = it->i; F[3 * it->slot + 1] = it->j; F[3 * it->slot + 2] = it->k;
      FN[it->slot] = it->n;
      FD[it->slot] = it->d;
      alive[it->slot] = 0;
    }
    for (int f : ws.removed) alive[f] = 1;
    nf_ = nf_before;
  };
  // ws.seen reduced to the seen faces connected to face `from` through shared edges.
  auto connected = [&](int from) {
    ws.component.assign(1, from);
    for (size_t c = 0; c < ws.component.size(); ++c) {
      int f = ws.component[c];
      for (int g : ws.seen) {
        bool in = false;
        for (int h : ws.component) in = in || h == g;
        if (in) continue;
        bool adjacent = false;
        for (int e = 0; e < 3 && !adjacent; ++e)
          for (int k = 0; k < 3 && !adjacent; ++k)
            adjacent = F[3 * f + e] == F[3 * g + (k + 1) % 3] && F[3 * f + (e + 1) % 3] == F[3 * g + k];
        if (adjacent) ws.component.push_back(g);
      }
    }
    ws.seen.swap(ws.component);
  };
  for (int it = 0; it < kEpaMaxIterations; ++it) {
    ++ws.epa_iterations;
    best = -1;
    double dmin = kInf;
    for (int f = 0; f < nf; ++f)
      if (alive[f] && FD[f] < dmin) {
        dmin = FD[f];
        best = f;
      }
    if (best < 0 || nv >= maxv) break;
    SimplexPoint p = support_pair(s1, s2, FN[best]);
    if (dot(FN[best], p.w) - dmin <= kEpaTolerance) break;
    // The faces the new point sees. Replacing them by the cone from the point over their horizon (the edges no
    // other seen face shares) expands the polytope. Round-off in which faces the point sees can leave a horizon
    // that is not one loop, and then a new face turns its back on the origin: the polytope no longer bounds the
    // depth. Such an expansion is undone and tried again with only the seen faces connected to the nearest one;
    // if that breaks too, EPA stops at the last polytope, whose nearest face is within its gap of the answer.
    ws.seen.clear();
    for (int f = 0; f < nf; ++f)
      if (alive[f] && dot(FN[f], p.w - V[F[3 * f]].w) > 1e-14) ws.seen.push_back(f);
    if (ws.seen.empty()) break;
    V[nv] = p;
    int nf_before = nf;
    if (!expand(ws.seen, nf)) {
      undo(nf, nf_before);
      connected(best);
      if (!expand(ws.seen, nf)) {
        undo(nf, nf_before);
        break;
      }
    }
    ++nv;
  }
  if (best < 0) {
    out.p1 = out.p2 = S.p[0].a;
    return out;
  }
  // The closest face: the origin's projection onto it, in barycentric weights of its corners. Faces in one plane
  // (a box's face split in triangles) tie: the one holding the projection gives the witnesses.
  double dmin = FD[best];
  V3 p = FN[best] * dmin;
  double l[3];
  triangle_weights(p, V[F[3 * best]].w, V[F[3 * best + 1]].w, V[F[3 * best + 2]].w, l);
  double worst = fmin_(l[0], fmin_(l[1], l[2]));
  if (worst < 0) {
    for (int f = 0; f < nf; ++f) {
      if (!alive[f] || FD[f] > dmin + 1e-12 || f == best) continue;
      double lf[3];
      triangle_weights(p, V[F[3 * f]].w, V[F[3 * f + 1]].w, V[F[3 * f + 2]].w, lf);
      double wf = fmin_(lf[0], fmin_(lf[1], lf[2]));
      if (wf > worst) {
        best = f;
        worst = wf;
        l[0] = lf[0]; l[1] = lf[1]; l[2] = lf[2];
      }
    }
  }
  const SimplexPoint& A = V[F[3 * best]];
  const SimplexPoint& B = V[F[3 * best + 1]];
  const SimplexPoint& C = V[F[3 * best + 2]];
  if (worst < 0) closest_on_triangle(A.w - p, B.w - p, C.w - p, l);  // round-off outside the face
  out.depth = fmax_(FD[best], 0.0);
  out.n = FN[best];
  out.p1 = A.a * l[0] + B.a * l[1] + C.a * l[2];
  out.p2 = A.b * l[0] + B.b * l[1] + C.b * l[2];
  return out;
}

// ------------------------------------------------------------------ the pair
// Signed distance of two solids as coal computes it (status 1: proved farther apart than `upper`, m).
inline Distance pair_distance(const Solid& s1, const Solid& s2, double upper, EpaWork& ws) {
  int k1 = s1.kind, k2 = s2.kind;
  if (k1 == SPHERE || k2 == SPHERE) {
    if (k1 == SPHERE && k2 == SPHERE) return sphere_sphere(s1.s0, s1.pose.t, s2.s0, s2.pose.t);
    if (k1 == SPHERE && k2 == BOX) {
      Distance d = box_sphere(s2, s1.s0, s1.pose.t);
      return {0, d.sd, -d.n, d.p2, d.p1};
    }
    if (k1 == BOX && k2 == SPHERE) return box_sphere(s1, s2.s0, s2.pose.t);
    if (k1 == SPHERE && k2 == CYLINDER) return sphere_cylinder(s1.s0, s1.pose.t, s2);
    if (k1 == CYLINDER && k2 == SPHERE) {
      Distance d = sphere_cylinder(s2.s0, s2.pose.t, s1);
      return {0, d.sd, -d.n, d.p2, d.p1};
    }
    if (k1 == SPHERE && k2 == CAPSULE) return sphere_capsule(s1.s0, s1.pose.t, s2);
    if (k1 == CAPSULE && k2 == SPHERE) {
      Distance d = sphere_capsule(s2.s0, s2.pose.t, s1);
      return {0, d.sd, -d.n, d.p2, d.p1};
    }
  }
  double r1 = swept_radius(s1), r2 = swept_radius(s2);
  Simplex S;
  ++ws.gjk_calls;
  int status = gjk(s1, s2, upper + r1 + r2, S, &ws.gjk_iterations);
  Distance out;
  if (status == 2) {
    out.status = 1;
    return out;
  }
  if (status == 0) {
    V3 p1 = combine(S, 1), p2 = combine(S, 2);
    V3 d = p2 - p1;
    double dist = norm(d);
    if (coal_touch ? dist >= kTouch : dist * dist >= kTouchBefore2) {
      V3 n = d * (1.0 / dist);
      return {0, dist - r1 - r2, n, p1 + n * r1, p2 - n * r2};
    }
  }
  Penetration pen = epa(s1, s2, S, ws);
  return {0, -pen.depth - r1 - r2, pen.n, pen.p1 + pen.n * r1, pen.p2 - pen.n * r2};
}

}  // namespace engine
