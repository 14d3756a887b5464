// One physics step of the whole arm (PushingModel.step), and the actions built from it (Alg. 2).
//
// step() takes an arm step q -> q_new and the objects' poses and computes the poses after it, in the reference
// engine's order:
//  1. the state's own problems, which pushing cannot resolve: joint limits at q_new, an object's centre of mass
//     beyond the table's edge margin, objects in each other or in obstacles, the arm in the table, an obstacle or
//     itself;
//  2. the contacts within the contact margin: arm geometries against objects, objects against objects and against
//     obstacles, each pair's contact patch reduced to its two ends along the table plane;
//  3. each projected into the plane with its footprint normal and (a link's) the tangential part of the link's
//     motion over the step at its point; contacts at the same planar point merged, the deeper kept;
//  4. the objects' twists (solve.hpp), each moved object along its SE(2) exponential about its centre of
//     pressure (an untouched object keeps its pose bit for bit);
//  5. the moved objects checked: the edge margin, objects in each other and in obstacles, links in them.
// Broad phases (a link's bounding sphere against an axis-aligned box, two links' spheres) only skip pairs that
// cannot be within the margin: which pairs reach the narrow phase, and so the answers, do not depend on them.
#pragma once

#include <cstring>

#include "kinematics.hpp"
#include "patch.hpp"
#include "solve.hpp"
#include "support_load.hpp"

namespace engine {

enum StepStatus { OK = 0, JOINT_LIMIT = 1, OFF_TABLE = 2, PENETRATION = 3, PRESSES = 4, JAMMED = 5, TIPPED = 6 };
enum PairKind { LINK_OBJECT = 0, OBJECT_OBJECT = 1, LINK_TABLE = 2, LINK_OBSTACLE = 3, OBJECT_OBSTACLE = 4, LINK_LINK = 5 };

constexpr int kMaxContacts = 128;
constexpr double kTouching = 1e-6;      // a gap this small (m) counts as touching
constexpr double kThreshold = 1e-12;    // coal's collision_distance_threshold
constexpr double kEdgeTolerance = 1e-4; // a point this close to a footprint's corner (along its edge) is at it

struct Info {  // what a failing step names: the pair kind, two indices, a depth (m) or a value, and one more
  double kind = 0, a = 0, b = 0, depth = 0, extra = 0;
};

struct Footprint {
  double radius = 0;  // > 0: a circle about the origin
  int n = 0;          // else a counter-clockwise polygon
  std::vector<double> v, e, len, out;  // corners, edge vectors, lengths, outward unit normals (object frame)
};

struct World {
  Arm arm;
  int G = 0, M = 0, S = 0;
  std::vector<double> verts;
  std::vector<Solid> solids;  // arm [0, G), objects [G, G + M), statics after (the table first)
  std::vector<int> gjoint, glink, ljoint, self_pairs;
  std::vector<Pose> gplace, lplace;
  std::vector<double> gradius;
  std::vector<V3> obj_offset, obj_box_centre, obj_half;
  std::vector<double> obj_com, cop, adiag, ls_c, mu;  // (M,2) (M,2) (M,3) (M) (M)
  std::vector<Footprint> footprints;
  std::vector<V3> stat_lo, stat_hi;
  double table_z = 0, com_lo[2] = {0, 0}, com_hi[2] = {0, 0}, table_lo[2] = {0, 0}, table_hi[2] = {0, 0};
  double tol = 1e-3, margin = 0.01, sin_max = 0.866;
  bool object_contact = true, resting = false, patch_mean = true;
  double corner_snap = 0;  // rad (PhysicsSettings.corner_snap)
  bool portable_math = true;  // PhysicsSettings.portable_math (portable_math.hpp)
  bool coal_touch = true;     // PhysicsSettings.coal_touch (geometry.hpp)
  bool epa_repair = true;     // PhysicsSettings.epa_repair (geometry.hpp)

  // scratch
  std::vector<Pose> o_new, o_old;
  std::vector<V3> box_lo, box_hi;
  EpaWork epa;
  PatchWork pw;
  V3 patch[kMaxPatch];
  int nraw = 0;
  int raw_kind[kMaxContacts], raw_i[kMaxContacts], raw_j[kMaxContacts];
  V3 raw_point[kMaxContacts], raw_normal[kMaxContacts];
  double raw_depth[kMaxContacts];
  Contacts planar;
  std::vector<int> touching;  // (T, 2): link, object
  std::vector<double> deep;   // (G, M) depths beyond the tolerance at the step's start
  std::vector<char> moved;
  Solver solver;
  Info info;
  // What depends on the objects' poses alone, kept for the poses it was found at (free-space steps repeat them,
  // and a step's start repeats the last step's end): no object penetrates another or an obstacle at clean_poses;
  // the object-object and object-obstacle contacts at contact_poses are raw contacts [nlink_raw, ...) of cached.
  std::vector<double> clean_poses, contact_poses;
  bool clean_valid = false, contacts_valid = false;
  int cached_n = 0;
  int cached_kind[kMaxContacts], cached_i[kMaxContacts], cached_j[kMaxContacts];
  V3 cached_point[kMaxContacts], cached_normal[kMaxContacts];
  double cached_depth[kMaxContacts];
  int64_t steps = 0, validity_pairs = 0, contact_pairs = 0, patches = 0, solves = 0;  // counters, for profiling

  void init() {
    arm.init();
    o_new.resize(arm.kin.nj);
    o_old.resize(arm.kin.nj);
    box_lo.resize(M);
    box_hi.resize(M);
    planar.reserve(kMaxContacts);
    touching.reserve(2 * kMaxContacts);
    deep.assign(G * M, 0.0);
    moved.assign(M, 0);
    solver.init(M, kMaxContacts);
    solver.adiag = adiag;
    solver.ls_c = ls_c;
    step_cop.assign(2 * M, 0.0);
    load_dx.assign(M, 0.0);
    load_dy.assign(M, 0.0);
  }

  int fail(int code, int kind, int a, int b, double depth, double extra = 0) {
    info = {double(kind), double(a), double(b), depth, extra};
    return code;
  }

  // ------------------------------------------------------------------ tipping (PhysicsSettings.tipping)
  // A push on an object at height h above the table along (nx, ny) tips it when safety * mu h exceeds the reach of
  // its support from its centre of mass in that direction (cut by the table's edge with the support model).
  bool tipping = false, judge_objects = false, tip_table = false;
  std::vector<Footprint> tip_footprints;
  std::vector<double> mu_support, tip_safety, heights;
  double table_pos[2] = {0, 0}, table_size[2] = {0, 0};
  std::vector<V3> gbox_lo, gbox_hi;  // each arm geometry's local bounding box
  std::vector<int> push_link, push_obj, opush_a, opush_b;  // this step's pushes: link (link, object), object (a, b)
  std::vector<double> push_nx, push_ny, opush_nx, opush_ny, opush_z;

  // How far (m) from p (inside, object frame) the footprint's edge is along the unit direction d (0 outside).
  static double reach(const Footprint& f, double px, double py, double dx, double dy) {
    if (f.radius > 0) {
      double b = px * dx + py * dy, c = px * px + py * py - f.radius * f.radius, disc = b * b - c;
      return disc > 0 ? fmax_(0.0, -b + std::sqrt(disc)) : 0.0;
    }
    double best = kInf;
    for (int k = 0; k < f.n; ++k) {
      double ox = f.out[2 * k], oy = f.out[2 * k + 1], towards = ox * dx + oy * dy;
      if (towards > 1e-12) best = fmin_(best, (ox * (f.v[2 * k] - px) + oy * (f.v[2 * k + 1] - py)) / towards);
    }
    return std::isfinite(best) ? fmax_(0.0, best) : 0.0;
  }

  // How far the ray from (px, py) along the unit (dx, dy) runs before it leaves the table top (0 from outside it).
  double ray_to_table_edge(double px, double py, double dx, double dy) const {
    double best = kInf, p[2] = {px, py}, d[2] = {dx, dy};
    for (int a = 0; a < 2; ++a) {
      double c = table_pos[a], half = table_size[a] / 2;
      if (std::fabs(p[a] - c) > half) return 0.0;
      if (d[a] > 1e-12) best = fmin_(best, (c + half - p[a]) / d[a]);
      else if (d[a] < -1e-12) best = fmin_(best, (c - half - p[a]) / d[a]);
    }
    return best;
  }

  // The height (m above the table) of link `link`'s push on object b at q_new: the middle of the heights both span.
  double push_height(int link, int b) const {
    double lo = kInf, hi = -kInf;
    for (int g = 0; g < G; ++g) {
      if (glink[g] != link) continue;
      const Pose& P = solids[g].pose;
      for (int k = 0; k < 8; ++k) {
        V3 c{(k & 4) ? gbox_hi[g].x : gbox_lo[g].x, (k & 2) ? gbox_hi[g].y : gbox_lo[g].y, (k & 1) ? gbox_hi[g].z : gbox_lo[g].z};
        double z = P.R.m[6] * c.x + P.R.m[7] * c.y + P.R.m[8] * c.z + P.t.z;
        lo = fmin_(lo, z);
        hi = fmax_(hi, z);
      }
    }
    lo = fmax_(lo - table_z, 0.0);
    hi = fmin_(hi - table_z, heights[b]);
    return hi > lo ? 0.5 * (lo + hi) : fmax_(lo, 0.0);
  }

  // Whether a push on object b at height h along the world direction (nx, ny) would tip it (reach into *r).
  bool tips(int b, double h, double nx, double ny, const double* poses, double* r) const {
    double x = poses[3 * b], y = poses[3 * b + 1], th = poses[3 * b + 2], c = cos_(th), s = sin_(th);
    double dlx = c * nx + s * ny, dly = -s * nx + c * ny;
    double mx = obj_com[2 * b], my = obj_com[2 * b + 1];
    double rch = reach(tip_footprints[b], mx, my, dlx, dly);
    if (tip_table) rch = fmin_(rch, ray_to_table_edge(x + c * mx - s * my, y + s * mx + c * my, nx, ny));
    *r = rch;
    return !(tip_safety[b] * mu_support[b] * h <= rch);
  }

  // The height (m above the table) of object push p's pair (a, b): the mean of their patch points' heights; -1
  // when an earlier push is of the same pair (each pair counts once).
  double pair_height(size_t p) const {
    int a = opush_a[p], b = opush_b[p];
    for (size_t q = 0; q < p; ++q)
      if (opush_a[q] == a && opush_b[q] == b) return -1.0;
    double z = 0;
    int n = 0;
    for (size_t q = p; q < opush_a.size(); ++q)
      if (opush_a[q] == a && opush_b[q] == b) {
        z += opush_z[q];
        ++n;
      }
    return fmax_(0.0, z / n - table_z);
  }

  // TIPPED (info: kind 0 a link push / 1 an object's, the pusher, the pushed object, the height, the reach) or OK.
  int tipping_check(const double* poses, const double* out) {
    double r;
    for (size_t p = 0; p < push_link.size(); ++p) {
      int link = push_link[p], b = push_obj[p];
      if (!moved[b]) continue;
      bool seen = false;
      for (size_t q = 0; q < p; ++q)
        if (push_link[q] == link && push_obj[q] == b) seen = true;
      if (seen) continue;
      double h = push_height(link, b);
      if (tips(b, h, push_nx[p], push_ny[p], poses, &r)) return fail(TIPPED, 0, link, b, h, r);
    }
    for (size_t p = 0; judge_objects && p < opush_a.size(); ++p) {  // each touching pair once, at its patch's mean height
      int a = opush_a[p], b = opush_b[p];
      double h = pair_height(p);
      if (h < 0) continue;
      double nx = opush_nx[p], ny = opush_ny[p];
      for (int side = 0; side < 2; ++side) {  // the force on each, away from the other
        int pushed = side == 0 ? b : a, pusher = side == 0 ? a : b;
        double sx = side == 0 ? nx : -nx, sy = side == 0 ? ny : -ny;
        if (!moved[pushed]) continue;
        double stepx = out[3 * pushed] - poses[3 * pushed], stepy = out[3 * pushed + 1] - poses[3 * pushed + 1];
        if (stepx * sx + stepy * sy <= 0) continue;
        if (tips(pushed, h, sx, sy, poses, &r)) return fail(TIPPED, 1, pusher, pushed, h, r);
      }
    }
    return OK;
  }

  // ------------------------------------------------------------------ the push's moment (PhysicsSettings.support_load)
  bool support_load = false;
  int load_refinements = 0;
  std::vector<int> ls_count;
  std::vector<std::vector<double>> ls_samples;  // each object's support samples (K, 2), object frame
  std::vector<double> load_h, load_n, step_cop, load_dx, load_dy;  // scratch: (M) heights, counts; (M, 2) cops

  // Each object's push height in this step (support_load.push_heights): the mean over its pushers.
  void push_heights() {
    load_h.assign(M, 0.0);
    load_n.assign(M, 0.0);
    for (size_t t = 0; t < touching.size(); t += 2) {
      int b = touching[t + 1];
      load_h[b] += push_height(touching[t], b);
      load_n[b] += 1;
    }
    for (size_t p = 0; p < opush_a.size(); ++p) {  // each touching pair once, at its patch's mean height
      int a = opush_a[p], b = opush_b[p];
      double h = pair_height(p);
      if (h < 0) continue;
      load_h[a] += h;
      load_n[a] += 1;
      load_h[b] += h;
      load_n[b] += 1;
    }
    for (int i = 0; i < M; ++i) load_h[i] = load_n[i] > 0 ? load_h[i] / load_n[i] : 0.0;
  }

  // The step solved again load_refinements times with each pushed object's support loaded by its last twist
  // (support_load.loaded_solve): the solver's twists and centres, and step_cop, the centres in the objects' frames.
  // The solver's limit surfaces are the unloaded ones again after it. SOLVED or the solve's failure.
  int loaded_solve(const double* poses) {
    push_heights();
    std::vector<double>& C = solver.ls_c;
    std::vector<double>& A = solver.adiag;
    int status = SOLVED;
    for (int r = 0; r < load_refinements && status == SOLVED; ++r) {
      for (int i = 0; i < M; ++i) {
        double vx = solver.twists[3 * i], vy = solver.twists[3 * i + 1], om = solver.twists[3 * i + 2];
        load_dx[i] = load_dy[i] = 0;
        if (load_h[i] > 0 && (vx != 0 || vy != 0 || om != 0))
          load_shift(vx, vy, om, C[i], load_h[i], mu_support[i], &load_dx[i], &load_dy[i]);
      }
      for (int i = 0; i < M; ++i) {
        double th = poses[3 * i + 2], c = cos_(th), s = sin_(th), ox = 0, oy = 0, ratio = 1.0;
        if (load_dx[i] != 0 || load_dy[i] != 0)
          loaded_support(ls_samples[i], c * load_dx[i] + s * load_dy[i], -s * load_dx[i] + c * load_dy[i], &ox, &oy, &ratio);
        step_cop[2 * i] = cop[2 * i] + ox;
        step_cop[2 * i + 1] = cop[2 * i + 1] + oy;
        bool loaded = load_dx[i] != 0 || load_dy[i] != 0;
        C[i] = loaded ? ls_c[i] * ratio : ls_c[i];
        A[3 * i + 2] = loaded ? A[3 * i] / (C[i] * C[i]) : adiag[3 * i + 2];
        solver.centres[2 * i] = poses[3 * i] + c * step_cop[2 * i] - s * step_cop[2 * i + 1];
        solver.centres[2 * i + 1] = poses[3 * i + 1] + s * step_cop[2 * i] + c * step_cop[2 * i + 1];
      }
      ++solves;
      status = solver.solve(planar);
    }
    for (int i = 0; i < M; ++i) {
      C[i] = ls_c[i];
      A[3 * i + 2] = adiag[3 * i + 2];
    }
    return status;
  }

  // ------------------------------------------------------------------ placing solids
  void place_arm(const double* q, std::vector<Pose>& o) {
    arm.kin.forward(q, o.data());
    for (int g = 0; g < G; ++g) solids[g].pose = compose(o[gjoint[g]], gplace[g]);
  }

  // The objects' solids, bounding boxes; returns the first object whose centre of mass is off the table, or -1.
  int place_objects(const double* poses) {
    int off = -1;
    for (int i = 0; i < M; ++i) {
      double x = poses[3 * i], y = poses[3 * i + 1], th = poses[3 * i + 2];
      double c = cos_(th), s = sin_(th);
      Pose& P = solids[G + i].pose;
      P.R.m[0] = c; P.R.m[1] = -s; P.R.m[2] = 0;
      P.R.m[3] = s; P.R.m[4] = c; P.R.m[5] = 0;
      P.R.m[6] = 0; P.R.m[7] = 0; P.R.m[8] = 1;
      V3 o = obj_offset[i];
      P.t = {c * o.x - s * o.y + x, s * o.x + c * o.y + y, o.z + table_z};
      V3 b = obj_box_centre[i], h = obj_half[i];
      double cx = c * b.x - s * b.y + x, cy = s * b.x + c * b.y + y, cz = b.z + table_z;
      double ex = std::fabs(c) * h.x + std::fabs(s) * h.y, ey = std::fabs(s) * h.x + std::fabs(c) * h.y;
      box_lo[i] = {cx - ex, cy - ey, cz - h.z};
      box_hi[i] = {cx + ex, cy + ey, cz + h.z};
      double mx = obj_com[2 * i], my = obj_com[2 * i + 1];
      double px = x + c * mx - s * my, py = y + s * mx + c * my;
      if (off < 0 && !(com_lo[0] <= px && px <= com_hi[0] && com_lo[1] <= py && py <= com_hi[1])) off = i;
    }
    return off;
  }

  static bool sphere_meets_box(V3 c, double r, V3 lo, V3 hi) {
    double dx = fmax_(fmax_(lo.x - c.x, 0.0), c.x - hi.x);
    double dy = fmax_(fmax_(lo.y - c.y, 0.0), c.y - hi.y);
    double dz = fmax_(fmax_(lo.z - c.z, 0.0), c.z - hi.z);
    return dx * dx + dy * dy + dz * dz < r * r;
  }
  static bool boxes_meet(V3 lo1, V3 hi1, V3 lo2, V3 hi2, double m) {
    return lo1.x - m <= hi2.x + m && lo2.x - m <= hi1.x + m && lo1.y - m <= hi2.y + m && lo2.y - m <= hi1.y + m &&
           lo1.z - m <= hi2.z + m && lo2.z - m <= hi1.z + m;
  }

  // The penetration (m) of solids i, j when it exceeds the tolerance, else -1 (coal's validity: margin -tol).
  double depth(int i, int j) {
    ++validity_pairs;
    Distance d = pair_distance(solids[i], solids[j], 0.0, epa);
    if (d.status == 0 && d.sd + tol <= kThreshold) return -d.sd;
    return -1.0;
  }

  // The first penetration among objects and obstacles (with only_moved, of pairs with a moved object), or OK.
  int object_violation(bool only_moved) {
    for (int i = 0; i < M; ++i)
      for (int j = i + 1; j < M; ++j) {
        if (only_moved && !(moved[i] || moved[j])) continue;
        if (boxes_meet(box_lo[i], box_hi[i], box_lo[j], box_hi[j], 0.0)) {
          double d = depth(G + i, G + j);
          if (d > tol) return fail(PENETRATION, OBJECT_OBJECT, i, j, d);
        }
      }
    for (int i = 0; i < M; ++i) {
      if (only_moved && !moved[i]) continue;
      for (int s = 1; s < S; ++s)
        if (boxes_meet(box_lo[i], box_hi[i], stat_lo[s], stat_hi[s], 0.0)) {
          double d = depth(G + i, G + M + s);
          if (d > tol) return fail(PENETRATION, OBJECT_OBSTACLE, i, s, d);
        }
    }
    return OK;
  }

  // The first penetration of the arm into the table, an obstacle or itself, or OK.
  int fixed_violation() {
    for (int g = 0; g < G; ++g)
      for (int s = 0; s < S; ++s)
        if (sphere_meets_box(solids[g].pose.t, gradius[g], stat_lo[s], stat_hi[s])) {
          double d = depth(g, G + M + s);
          if (d > tol) return fail(PENETRATION, s == 0 ? LINK_TABLE : LINK_OBSTACLE, g, s, d);
        }
    for (size_t p = 0; p < self_pairs.size(); p += 2) {
      int g = self_pairs[p], h = self_pairs[p + 1];
      V3 d = solids[g].pose.t - solids[h].pose.t;
      double reach = gradius[g] + gradius[h];
      if (dot(d, d) < reach * reach) {
        double dd = depth(g, h);
        if (dd > tol) return fail(PENETRATION, LINK_LINK, g, h, dd);
      }
    }
    return OK;
  }

  // ------------------------------------------------------------------ contacts
  // The contacts of solids si, sj if within the margin, appended to the raw contacts (their patch's ends along
  // the table plane); returns the pair's depth (-inf when farther apart).
  double add_contacts(int kind, int i, int j, int si, int sj) {
    ++contact_pairs;
    Distance d = pair_distance(solids[si], solids[sj], margin, epa);
    if (d.status != 0 || d.sd - margin > kThreshold) return -kInf;
    ++patches;
    int np = contact_patch(solids[si], solids[sj], d.n, d.p1, d.sd, patch, pw);
    // In the table plane the patch of two upright solids is a segment (or a point): its two ends along the plane's
    // tangent carry every planar wrench the patch can. Points that share an end (a face's vertical edge: one plane
    // point at several heights) give their mean (PatchEnds.MEAN), or the first of them in the patch's order.
    V3 ends[2] = {patch[0], patch[0]};
    int nends = 1;
    if (np > 1) {
      double tx = -d.n.y, ty = d.n.x, best_lo = kInf, best_hi = -kInf;
      int lo = 0, hi = 0;
      for (int k = 0; k < np; ++k) {
        double along = tx * patch[k].x + ty * patch[k].y;
        if (along < best_lo) { best_lo = along; lo = k; }
        if (along > best_hi) { best_hi = along; hi = k; }
      }
      nends = best_hi - best_lo < 1e-6 ? 1 : 2;
      ends[0] = patch[lo];
      ends[1] = patch[hi];
      if (patch_mean)
        for (int e = 0; e < 2; ++e) {
          double target = e == 0 ? best_lo : best_hi;
          V3 sum{0, 0, 0};
          int count = 0;
          for (int k = 0; k < np; ++k)
            if (std::fabs(tx * patch[k].x + ty * patch[k].y - target) <= 1e-9) {
              sum = sum + patch[k];
              ++count;
            }
          if (count > 1) ends[e] = sum * (1.0 / count);
        }
    }
    for (int c = 0; c < nends && nraw < kMaxContacts; ++c) {
      raw_kind[nraw] = kind; raw_i[nraw] = i; raw_j[nraw] = j;
      raw_point[nraw] = ends[c];
      raw_normal[nraw] = d.n;
      raw_depth[nraw] = -d.sd;
      ++nraw;
    }
    return -d.sd;
  }

  void link_object_contacts() {
    for (int g = 0; g < G; ++g)
      for (int i = 0; i < M; ++i) {
        deep[g * M + i] = 0;
        if (!sphere_meets_box(solids[g].pose.t, gradius[g] + margin, box_lo[i], box_hi[i])) continue;
        double dd = add_contacts(LINK_OBJECT, g, i, g, G + i);
        if (dd > tol) deep[g * M + i] = dd;
      }
  }

  void object_contacts() {
    if (object_contact)
      for (int i = 0; i < M; ++i)
        for (int j = i + 1; j < M; ++j)
          if (boxes_meet(box_lo[i], box_hi[i], box_lo[j], box_hi[j], margin)) add_contacts(OBJECT_OBJECT, i, j, G + i, G + j);
    for (int i = 0; i < M; ++i)
      for (int s = 1; s < S; ++s)
        if (boxes_meet(box_lo[i], box_hi[i], stat_lo[s], stat_hi[s], margin)) add_contacts(OBJECT_OBSTACLE, i, s, G + i, G + M + s);
  }

  // ------------------------------------------------------------------ footprint normals
  // Object i's inward unit footprint normal at its local point p, hint h into it; rank 2 edge, 1 circle, 0 corner.
  int footprint_normal_local(int i, double px, double py, double hx, double hy, double dep, double& nx, double& ny) const {
    const Footprint& f = footprints[i];
    if (f.radius > 0) {
      double d = hypot_(-px, -py);
      if (d < 1e-9) { nx = hx; ny = hy; }
      else { nx = -px / d; ny = -py / d; }
      return 1;
    }
    double best = kInf, along = 0;
    int e = 0;
    for (int k = 0; k < f.n; ++k) {
      double vx = f.v[2 * k], vy = f.v[2 * k + 1], ex = f.e[2 * k], ey = f.e[2 * k + 1], length = f.len[k];
      double t = ((px - vx) * ex + (py - vy) * ey) / (length * length);
      t = t < 0 ? 0 : (t > 1 ? 1 : t);
      double dx = vx + t * ex - px, dy = vy + t * ey - py, d2 = dx * dx + dy * dy;
      if (d2 < best) { best = d2; e = k; along = t * length; }
    }
    double length = f.len[e], slack = kEdgeTolerance + fmax_(dep, 0.0);
    if (slack < along && along < length - slack) {
      nx = -f.out[2 * e];
      ny = -f.out[2 * e + 1];
      return 2;
    }
    int corner = along <= length / 2 ? e : (e + 1) % f.n;
    int prev = corner > 0 ? corner - 1 : f.n - 1;
    double bx = f.out[2 * prev], by = f.out[2 * prev + 1], ax = f.out[2 * corner], ay = f.out[2 * corner + 1];
    double ox = -hx, oy = -hy, nrm = hypot_(ox, oy);  // the hint, outward
    if (nrm > 1e-9 && corner_snap > 0) {  // a hint within corner_snap of an edge's normal is that edge's
      double limit = sin_(corner_snap) * nrm;
      for (int k = 0; k < 2; ++k) {
        double ex = k == 0 ? bx : ax, ey = k == 0 ? by : ay;
        if (ox * ex + oy * ey > 0 && std::fabs(ox * ey - oy * ex) <= limit) {
          nx = -ex;
          ny = -ey;
          return 2;
        }
      }
    }
    if (nrm > 1e-9 && bx * oy - by * ox >= 0 && ox * ay - oy * ax >= 0) {
      nx = -ox / nrm;
      ny = -oy / nrm;
    } else if (ox * bx + oy * by >= ox * ax + oy * ay) {
      nx = -bx; ny = -by;
    } else {
      nx = -ax; ny = -ay;
    }
    return 0;
  }

  int local_normal(int i, double px, double py, double nx, double ny, double dep, const double* poses, double& ox,
                   double& oy) const {
    double x = poses[3 * i], y = poses[3 * i + 1], th = poses[3 * i + 2], c = cos_(th), s = sin_(th);
    double dx = px - x, dy = py - y, lx, ly;
    int rank = footprint_normal_local(i, c * dx + s * dy, -s * dx + c * dy, c * nx + s * ny, -s * nx + c * ny, dep, lx, ly);
    ox = c * lx - s * ly;
    oy = s * lx + c * ly;
    return rank;
  }

  // The planar normal from a (-1: a link or an obstacle) into object b at world (px, py), from the footprints.
  void footprint_normal(int a, int b, double px, double py, double& nx, double& ny, double dep, const double* poses) const {
    double bx, by, ax, ay;
    int rb = local_normal(b, px, py, nx, ny, dep, poses, bx, by);
    if (a >= 0) {
      int ra = local_normal(a, px, py, -nx, -ny, dep, poses, ax, ay);
      if (ra > rb) { nx = -ax; ny = -ay; return; }
    }
    nx = bx;
    ny = by;
  }

  // ------------------------------------------------------------------ planar contacts
  // How far the point of `link` now at world p moved over the step (q -> q_new).
  V3 link_motion(int link, V3 p) const {
    int j = ljoint[link];
    Pose f0 = compose(o_old[j], lplace[link]), f1 = compose(o_new[j], lplace[link]);
    V3 local = f1.R.tmul(p - f1.t);
    return p - f0 * local;
  }

  // The raw contacts in the table plane (`planar`) and the touching (link, object) pairs; OK or PRESSES.
  int planar_contacts(const double* poses) {
    int K = 0;
    touching.clear();
    push_link.clear(); push_obj.clear(); push_nx.clear(); push_ny.clear();
    opush_a.clear(); opush_b.clear(); opush_nx.clear(); opush_ny.clear(); opush_z.clear();
    for (int r = 0; r < nraw; ++r) {
      V3 p = raw_point[r], n = raw_normal[r];
      double nx = n.x, ny = n.y, gap = -raw_depth[r], mx = 0, my = 0, mu_ = 0;
      int kind = raw_kind[r], a = -1, b = 0, link = -1;
      bool tangential = false;
      if (kind == LINK_OBJECT) {
        int g = raw_i[r];
        b = raw_j[r];
        link = glink[g];
        V3 m = link_motion(link, p);
        mx = m.x;
        my = m.y;
        mu_ = mu[b];
        bool pushing_in = gap <= kTouching;
        if (std::fabs(n.z) > sin_max) {
          if (pushing_in && dot(m, n) > 0) return fail(PRESSES, 0, g, b, 0.0);
          continue;
        }
        if (pushing_in) {
          bool seen = false;
          for (size_t t = 0; t < touching.size(); t += 2)
            if (touching[t] == link && touching[t + 1] == b) seen = true;
          if (!seen) {
            touching.push_back(link);
            touching.push_back(b);
          }
        }
        tangential = true;
      } else if (kind == OBJECT_OBJECT) {
        a = raw_i[r];
        b = raw_j[r];
        mu_ = (mu[a] + mu[b]) / 2;
      } else {  // an object against an obstacle: the obstacle is a pusher that does not move
        b = raw_i[r];
        nx = -nx;
        ny = -ny;
        mu_ = mu[b];
      }
      double nn = hypot_(nx, ny);
      if (nn < 1e-9) continue;
      nx /= nn;
      ny /= nn;
      footprint_normal(a, b, p.x, p.y, nx, ny, -gap, poses);
      if ((judge_objects || support_load) && a >= 0 && gap <= kTouching) {  // an object pushes another: each point of the patch
        opush_a.push_back(a); opush_b.push_back(b); opush_nx.push_back(nx); opush_ny.push_back(ny); opush_z.push_back(p.z);
      }
      if (tipping && tangential && gap <= kTouching) {
        push_link.push_back(link); push_obj.push_back(b); push_nx.push_back(nx); push_ny.push_back(ny);
      }
      if (resting && !tangential && gap < 0) gap = 0;
      if (tangential) {  // keep only the tangential part of the motion
        double along = -ny * mx + nx * my;
        mx = -ny * along;
        my = nx * along;
      }
      long k2 = (long)(p.x * 1000.0), k3 = (long)(p.y * 1000.0), k4 = (long)(nx * 100.0), k5 = (long)(ny * 100.0);
      int found = -1;
      for (int k = 0; k < K; ++k)
        if (planar.a[k] == a && planar.b[k] == b && (long)(planar.px[k] * 1000.0) == k2 &&
            (long)(planar.py[k] * 1000.0) == k3 && (long)(planar.nx[k] * 100.0) == k4 && (long)(planar.ny[k] * 100.0) == k5) {
          found = k;
          break;
        }
      int k;
      if (found >= 0) {
        if (gap >= planar.gap[found]) continue;  // the same planar contact at another height: keep the deeper
        k = found;
      } else {
        if (K >= kMaxContacts) continue;
        k = K++;
      }
      planar.set(k, a, b, p.x, p.y, nx, ny, mu_, mx, my, gap);
    }
    planar.K = K;
    return OK;
  }

  // ------------------------------------------------------------------ the step
  // One physics step: the poses after it into `out` (M, 3). When the step is invalid, `out` holds the poses it
  // computed before its final check refused them (the input when it refused before anything moved).
  int step(const double* q, const double* q_new, const double* poses, double* out) {
    ++steps;
    for (int i = 0; i < 3 * M; ++i) out[i] = poses[i];
    for (int i = 0; i < M; ++i) moved[i] = 0;
    touching.clear();
    const auto& kin = arm.kin;
    for (int k = 0; k < kin.nq; ++k)
      if (!(kin.lower[k] - 1e-9 <= q_new[k] && q_new[k] <= kin.upper[k] + 1e-9)) return fail(JOINT_LIMIT, 0, k, 0, q_new[k]);
    int off = place_objects(poses);
    if (off >= 0) return fail(OFF_TABLE, 0, off, 0, 0.0);
    if (!(clean_valid && same_poses(clean_poses, poses))) {
      int code = object_violation(false);
      if (code != OK) return code;
      clean_poses.assign(poses, poses + 3 * M);
      clean_valid = true;
    }
    int code;
    place_arm(q_new, o_new);
    code = fixed_violation();
    if (code != OK) return code;
    nraw = 0;
    link_object_contacts();
    int nlinks = nraw;
    if (contacts_valid && same_poses(contact_poses, poses)) {
      for (int c = 0; c < cached_n && nraw < kMaxContacts; ++c, ++nraw) {
        raw_kind[nraw] = cached_kind[c]; raw_i[nraw] = cached_i[c]; raw_j[nraw] = cached_j[c];
        raw_point[nraw] = cached_point[c]; raw_normal[nraw] = cached_normal[c]; raw_depth[nraw] = cached_depth[c];
      }
    } else {
      object_contacts();
      cached_n = nraw - nlinks;
      for (int c = 0; c < cached_n; ++c) {
        int r = nlinks + c;
        cached_kind[c] = raw_kind[r]; cached_i[c] = raw_i[r]; cached_j[c] = raw_j[r];
        cached_point[c] = raw_point[r]; cached_normal[c] = raw_normal[r]; cached_depth[c] = raw_depth[r];
      }
      contact_poses.assign(poses, poses + 3 * M);
      contacts_valid = true;
    }
    if (nraw == 0) return OK;
    if (nlinks > 0) kin.forward(q, o_old.data());
    code = planar_contacts(poses);
    if (code != OK) return code;
    bool overlap = false, any = false;
    for (int k = 0; k < planar.K; ++k)
      if (planar.gap[k] < 0) overlap = true;
    if (overlap) {  // something overlaps: something must move
      for (int i = 0; i < M; ++i) {
        double x = poses[3 * i], y = poses[3 * i + 1], th = poses[3 * i + 2], c = cos_(th), s = sin_(th);
        solver.centres[2 * i] = x + c * cop[2 * i] - s * cop[2 * i + 1];
        solver.centres[2 * i + 1] = y + s * cop[2 * i] + c * cop[2 * i + 1];
      }
      ++solves;
      int status = solver.solve(planar);
      const double* step_cops = cop.data();
      if (status == SOLVED && support_load) {
        status = loaded_solve(poses);
        step_cops = step_cop.data();
      }
      if (status != SOLVED) return fail(JAMMED, 0, status, 0, 0.0);
      for (int i = 0; i < M; ++i) {
        double vx = solver.twists[3 * i], vy = solver.twists[3 * i + 1], om = solver.twists[3 * i + 2];
        if (vx == 0 && vy == 0 && om == 0) continue;
        moved[i] = 1;
        any = true;
        double dx, dy;  // the SE(2) exponential of the twist about the centre of pressure
        if (std::fabs(om) < 1e-9) {
          double k = 1 - om * om / 6.0;
          dx = vx * k - vy * (om / 2.0);
          dy = vy * k + vx * (om / 2.0);
        } else {
          double s = sin_(om), c = cos_(om);
          dx = (s * vx - (1 - c) * vy) / om;
          dy = ((1 - c) * vx + s * vy) / om;
        }
        double cx = solver.centres[2 * i] + dx, cy = solver.centres[2 * i + 1] + dy;
        double theta = poses[3 * i + 2] + om, c = cos_(theta), s = sin_(theta);
        out[3 * i] = cx - (c * step_cops[2 * i] - s * step_cops[2 * i + 1]);
        out[3 * i + 1] = cy - (s * step_cops[2 * i] + c * step_cops[2 * i + 1]);
        out[3 * i + 2] = theta;
      }
    }
    if (any && tipping) {
      code = tipping_check(poses, out);
      if (code != OK) return code;
    }
    for (int g = 0; g < G; ++g)  // links left inside objects that did not move are not resolved by this step
      for (int i = 0; i < M; ++i)
        if (deep[g * M + i] > 0 && !moved[i]) return fail(PENETRATION, LINK_OBJECT, g, i, deep[g * M + i]);
    if (!any) return OK;
    code = moved_violation(out);
    if (code == OK) {  // the unmoved objects' pairs were clean at the start, the moved ones' are now
      clean_poses.assign(out, out + 3 * M);
      clean_valid = true;
    }
    return code;
  }

  bool same_poses(const std::vector<double>& a, const double* b) const {
    return (int)a.size() == 3 * M && std::memcmp(a.data(), b, sizeof(double) * 3 * M) == 0;
  }

  // What is wrong with the moved objects at their new poses: off the table, in each other or in obstacles, links
  // in them; OK when nothing is.
  int moved_violation(const double* poses) {
    int off = place_objects(poses);
    if (off >= 0) return fail(OFF_TABLE, 0, off, 0, 0.0);
    int code = object_violation(true);
    if (code != OK) return code;
    for (int g = 0; g < G; ++g)
      for (int i = 0; i < M; ++i) {
        if (!moved[i] || !sphere_meets_box(solids[g].pose.t, gradius[g], box_lo[i], box_hi[i])) continue;
        double d = depth(g, G + i);
        if (d > tol) return fail(PENETRATION, LINK_OBJECT, g, i, d);
      }
    return OK;
  }
};

}  // namespace engine
