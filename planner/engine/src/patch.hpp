// Contact patches: the points along which two solids touch, as coal's computeContactPatch gives them.
//
// Given a pair's normal n (from the first solid into the second), signed distance sd and witness point p1 on
// the first solid (pair_distance), the patch lies in the plane through pos = p1 + sd/2 n, normal to n:
//  1. each solid's support set in that plane: the first solid's points within kPatchTolerance (1 mm) of its
//     support plane in direction n, the second's in direction -n, projected into the plane (a box: its corners
//     there; a cylinder's side: two points on its end circles; its end: 12 points of the circle; a hull: its
//     vertices there), each made a counter-clockwise polygon by a Graham scan;
//  2. their intersection: Sutherland-Hodgman clipping, the set with more points clipping the other; two
//     segments: the projections of the first's ends onto the second;
//  3. each point moved onto the first solid (by -sd/2 along n), in world coordinates.
// A sphere (strictly convex), a support set of one point or an empty intersection give p1 alone. Steps,
// thresholds and orders are coal's (coal 3, contact_patch/contact_patch_solver.hxx and
// narrowphase/support_functions.cpp), including its two-segment case, which returns one point whenever the
// segments' cross product is not negative (parallel segments included).
#pragma once

#include <algorithm>

#include "geometry.hpp"

namespace engine {

constexpr double kPatchTolerance = 1e-3;  // coal's default patch tolerance (m)
constexpr int kCurvedSamples = 12;        // coal's default samples of a cylinder's end circle
constexpr int kMaxPatch = 64;

struct P2 {
  double x = 0, y = 0;
};

struct PatchWork {
  P2 A[kMaxPatch], B[kMaxPatch], C[kMaxPatch], D[kMaxPatch];
  bool added[2 * kMaxPatch];
};

inline V3 unit_orthogonal(V3 v) {  // Eigen's unitOrthogonal
  if (!(std::fabs(v.x) <= std::fabs(v.z) * kDummy) || !(std::fabs(v.y) <= std::fabs(v.z) * kDummy)) {
    double inv = 1.0 / std::sqrt(v.x * v.x + v.y * v.y);
    return {-v.y * inv, v.x * inv, 0};
  }
  double inv = 1.0 / std::sqrt(v.y * v.y + v.z * v.z);
  return {0, -v.z * inv, v.y * inv};
}

// coal's cylinder support point, dotted with the local direction d.
inline double cylinder_support_value(double r, double hl, V3 d) {
  bool aligned = std::fabs(d.x) <= kDummy && std::fabs(d.y) <= kDummy;
  if (aligned) hl *= 1 + 1e-10;
  double z;
  if (d.z > kDummy) z = hl;
  else if (d.z < -kDummy) z = -hl;
  else { z = 0; r *= 1 + 1e-10; }
  if (aligned) return d.z * z;
  return r * std::sqrt(d.x * d.x + d.y * d.y) + d.z * z;
}

// The counter-clockwise convex hull of cloud[0..m) into hull (coal's Graham scan); returns its size.
inline int graham(P2* cloud, int m, P2* hull) {
  if (m <= 2) {
    for (int i = 0; i < m; ++i) hull[i] = cloud[i];
    return m;
  }
  if (m == 3) {
    if (cloud[0].y > cloud[1].y) std::swap(cloud[0], cloud[1]);
    if (cloud[0].y > cloud[2].y) std::swap(cloud[0], cloud[2]);
    double det = (cloud[1].x - cloud[0].x) * (cloud[2].y - cloud[0].y) - (cloud[1].y - cloud[0].y) * (cloud[2].x - cloud[0].x);
    if (det < 0) std::swap(cloud[1], cloud[2]);
    for (int i = 0; i < 3; ++i) hull[i] = cloud[i];
    return 3;
  }
  int low = 0;
  for (int i = 1; i < m; ++i)
    if (cloud[i].y < cloud[low].y) low = i;
  std::swap(cloud[0], cloud[low]);
  const P2 v = cloud[0];
  std::stable_sort(cloud + 1, cloud + m, [&v](const P2& p1, const P2& p2) {
    double det = (p1.x - v.x) * (p2.y - v.y) - (p1.y - v.y) * (p2.x - v.x);
    if (std::fabs(det) <= kDummy)
      return (p1.x - v.x) * (p1.x - v.x) + (p1.y - v.y) * (p1.y - v.y) <=
             (p2.x - v.x) * (p2.x - v.x) + (p2.y - v.y) * (p2.y - v.y);
    return det > 0;
  });
  hull[0] = v;
  int h = 1, i = 1;
  while (h < 3 && i < m) {
    double dx = hull[h - 1].x - cloud[i].x, dy = hull[h - 1].y - cloud[i].y;
    if (dx * dx + dy * dy > kEps) hull[h++] = cloud[i];
    ++i;
  }
  for (; i < m; ++i) {
    P2 p = cloud[i];
    while (h > 1) {
      P2 a = hull[h - 2], b = hull[h - 1];
      if ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) > kDummy) break;
      --h;
    }
    hull[h++] = p;
  }
  return h;
}

struct PatchFrame {
  V3 pos, ex, ey;
  P2 project(V3 p) const {
    V3 d = p - pos;
    return {dot(d, ex), dot(d, ey)};
  }
};

// The solid's support set in world direction d, as a polygon of the patch frame in `out`; returns its size.
inline int support_set(const Solid& s, V3 d, const PatchFrame& fr, P2* cloud, P2* out) {
  const M3& R = s.pose.R;
  V3 dl = R.tmul(d);
  int m = 0;
  if (s.kind == SPHERE) {
    out[0] = fr.project(s.pose.t + d * s.s0);
    return 1;
  }
  if (s.kind == BOX) {
    double hx = s.s0, hy = s.s1, hz = s.s2;
    double value = std::fabs(dl.x) * hx + std::fabs(dl.y) * hy + std::fabs(dl.z) * hz;
    const double cx[8] = {hx, -hx, -hx, hx, hx, -hx, -hx, hx}, cy[8] = {hy, hy, -hy, -hy, hy, hy, -hy, -hy};
    for (int k = 0; k < 8; ++k) {
      V3 c{cx[k], cy[k], k < 4 ? hz : -hz};
      if (value - dot(c, dl) < kPatchTolerance) cloud[m++] = fr.project(s.pose * c);
    }
    return graham(cloud, m, out);
  }
  if (s.kind == CYLINDER) {
    double r = s.s0, hl = s.s1;
    double value = cylinder_support_value(r, hl, dl);
    double z = dl.z <= 0 ? -hl : hl;
    V3 p1{r * dl.x, r * dl.y, z}, p2{-r * dl.x, -r * dl.y, z};
    if (value - dot(dl, p1) <= kPatchTolerance && value - dot(dl, p2) <= kPatchTolerance) {
      double step = 2.0 * M_PI / kCurvedSamples;
      for (int i = 0; i < kCurvedSamples; ++i)
        out[m++] = fr.project(s.pose * V3{r * cos_(i * step), r * sin_(i * step), z});
      return m;
    }
    for (double zz : {-hl, hl}) {
      V3 q{r * dl.x, r * dl.y, zz};
      if (value - dot(dl, q) <= kPatchTolerance) out[m++] = fr.project(s.pose * q);
    }
    return m;
  }
  if (s.kind == CAPSULE) {
    double r = s.s0, hl = s.s1;
    double zs = dl.z > 0 ? hl : -hl;
    double value = dl.z * zs + r * dot(dl, dl);
    V3 top{r * dl.x, r * dl.y, hl}, bottom{r * dl.x, r * dl.y, -hl};
    if (value - dot(dl, top) <= kPatchTolerance && value - dot(dl, bottom) <= kPatchTolerance) {
      out[0] = fr.project(s.pose * top);
      out[1] = fr.project(s.pose * bottom);
      return 2;
    }
    out[0] = fr.project(s.pose * V3{r * dl.x, r * dl.y, zs + r * dl.z});
    return 1;
  }
  double value = -kInf;  // a hull: its vertices within the tolerance of its support plane
  for (int i = 0; i < s.nv; ++i) {
    const double* v = s.verts + 3 * i;
    value = fmax_(value, v[0] * dl.x + v[1] * dl.y + v[2] * dl.z);
  }
  for (int i = 0; i < s.nv && m < kMaxPatch; ++i) {
    const double* v = s.verts + 3 * i;
    if (value - (v[0] * dl.x + v[1] * dl.y + v[2] * dl.z) <= kPatchTolerance)
      cloud[m++] = fr.project(s.pose * V3{v[0], v[1], v[2]});
  }
  return graham(cloud, m, out);
}

// Where the line through a, b meets the segment c-d (coal's computeLineSegmentIntersection).
inline P2 line_segment(P2 a, P2 b, P2 c, P2 d) {
  double nx = -(b.y - a.y), ny = b.x - a.x;
  double den = nx * (c.x - d.x) + ny * (c.y - d.y);
  if (std::fabs(den) < kEps) return d;
  double alpha = (nx * (a.x - d.x) + ny * (a.y - d.y)) / den;
  alpha = fmin_(1.0, fmax_(0.0, alpha));
  return {alpha * c.x + (1 - alpha) * d.x, alpha * c.y + (1 - alpha) * d.y};
}

// Sutherland-Hodgman: current[0..n) clipped by clipper[0..nc); the result in *result (one of current, other).
inline int clip(const P2* clipper, int nc, P2* current, int n, P2* other, bool* added, P2** result) {
  P2* prev = other;
  P2* cur = current;
  int size = n;
  for (int i = 0; i < nc; ++i) {
    std::swap(prev, cur);  // prev: the last iterate
    if (i == 0) {
      prev = current;
      cur = other;
    }
    *result = cur;
    int m = 0;
    P2 a = clipper[i], b = clipper[(i + 1) % nc];
    double abx = b.x - a.x, aby = b.y - a.y;
    if (size == 2) {
      P2 p1 = prev[0], p2 = prev[1];
      double det1 = abx * (p1.y - a.y) - aby * (p1.x - a.x), det2 = abx * (p2.y - a.y) - aby * (p2.x - a.x);
      if (det1 < 0 && det2 < 0) return 0;
      if (det1 >= 0 && det2 >= 0) {
        cur[0] = p1;
        cur[1] = p2;
        continue;
      }
      if (det1 >= 0) {
        if (det1 > kDummy) {
          cur[0] = p1;
          cur[1] = line_segment(a, b, p1, p2);
          continue;
        }
        cur[0] = p1;
        return 1;
      }
      if (det2 > kDummy) {
        cur[0] = p2;
        cur[1] = line_segment(a, b, p1, p2);
        continue;
      }
      cur[0] = p2;
      return 1;
    }
    for (int j = 0; j < size; ++j) added[j] = false;
    for (int j = 0; j < size && m + 2 <= kMaxPatch; ++j) {
      int j2 = (j + 1) % size;
      P2 p1 = prev[j], p2 = prev[j2];
      double det1 = abx * (p1.y - a.y) - aby * (p1.x - a.x), det2 = abx * (p2.y - a.y) - aby * (p2.x - a.x);
      if (det1 < 0 && det2 < 0) continue;
      if (det1 >= 0 && det2 >= 0) {
        if (!added[j]) {
          cur[m++] = p1;
          added[j] = true;
        }
        continue;
      }
      if (det1 >= 0) {
        if (!added[j]) {
          cur[m++] = p1;
          added[j] = true;
        }
        if (det1 > kDummy) cur[m++] = line_segment(a, b, p1, p2);
      } else if (det2 > kDummy) {
        cur[m++] = line_segment(a, b, p1, p2);
      } else if (!added[j2]) {
        cur[m++] = p2;
        added[j2] = true;
      }
    }
    size = m;
    if (size <= 1) return size;
  }
  return size;
}

// The contact patch of a pair into out (world points on s1); returns the number of points.
inline int contact_patch(const Solid& s1, const Solid& s2, V3 n, V3 p1, double sd, V3* out, PatchWork& w) {
  if (s1.kind == SPHERE || s2.kind == SPHERE) {
    out[0] = p1;
    return 1;
  }
  PatchFrame fr;
  fr.pos = p1 + n * (0.5 * sd);
  fr.ey = unit_orthogonal(n) * -1.0;
  fr.ex = cross(fr.ey, n);
  int n1 = support_set(s1, n, fr, w.C, w.A);
  int n2 = support_set(s2, -n, fr, w.D, w.B);
  P2* poly = w.A;
  int size = 0;
  if (n1 <= 1 || n2 <= 1) {
    size = 0;
  } else if (n1 == 2 && n2 == 2) {
    P2 a = w.A[0], b = w.A[1], c = w.B[0], d = w.B[1];
    bool flag = (b.x - a.x) * (d.y - c.y) >= (b.y - a.y) * (d.x - c.x);  // coal compares instead of subtracting
    double cd2 = (c.x - d.x) * (c.x - d.x) + (c.y - d.y) * (c.y - d.y);
    double ab2 = (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y);
    if (!(flag || cd2 < kDummy || ab2 < kDummy)) {
      double ux = d.x - c.x, uy = d.y - c.y, len = ux * ux + uy * uy;
      double t1 = (a.x - c.x) * ux + (a.y - c.y) * uy;
      t1 = t1 >= len ? 1.0 : (t1 <= 0 ? 0.0 : t1 / len);
      double t2 = (b.x - c.x) * ux + (b.y - c.y) * uy;
      t2 = t2 >= len ? 1.0 : (t2 <= 0 ? 0.0 : t2 / len);
      w.C[0] = {c.x + t1 * ux, c.y + t1 * uy};
      w.C[1] = {c.x + t2 * ux, c.y + t2 * uy};
      double gap2 = (w.C[0].x - w.C[1].x) * (w.C[0].x - w.C[1].x) + (w.C[0].y - w.C[1].y) * (w.C[0].y - w.C[1].y);
      size = gap2 >= kDummy ? 2 : 1;
      poly = w.C;
    }
  } else if (n1 < n2) {  // the clipper is the support set with more points
    size = clip(w.B, n2, w.A, n1, w.C, w.added, &poly);
  } else {
    size = clip(w.A, n1, w.B, n2, w.C, w.added, &poly);
  }
  if (size <= 1) {
    out[0] = p1;
    return 1;
  }
  V3 base = fr.pos - n * (0.5 * sd);
  for (int k = 0; k < size; ++k) out[k] = base + fr.ex * poly[k].x + fr.ey * poly[k].y;
  return size;
}

}  // namespace engine
