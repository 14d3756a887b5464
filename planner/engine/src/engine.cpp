// The compiled propagation engine's C interface (loaded by planner/engine/native.py through ctypes).
//
// One engine_new() per planning problem copies the model (planner/engine/model.py: EngineModel) into a World;
// engine_step() is one physics step, engine_propagate() one whole action (Alg. 2) and engine_follow() a joint
// path, each in one call: nothing returns to Python within them. The geometry_* and lcp_* functions expose the
// parts to the tests, which check them against Pinocchio, coal and the reference engine's kernels.
#include <cstring>

#include "nearest.hpp"
#include "step.hpp"

using namespace engine;

namespace {

Pose pose_of(const double* R, const double* t) {
  Pose p;
  for (int i = 0; i < 9; ++i) p.R.m[i] = R[i];
  p.t = {t[0], t[1], t[2]};
  return p;
}

}  // namespace

extern "C" {

// Everything engine_new() reads; the arrays are C-contiguous (numpy), int64 for indices. See model.py.
struct ModelIn {
  int64_t nj, nq, G, M, S, P, L, nverts, fpmax;
  const double *jR, *jp;
  const int64_t *jkind, *parent, *qidx;
  const double *jaxis, *lower, *upper;
  int64_t ee_joint;
  const double *ee_R, *ee_p;
  const int64_t* skind;
  const double* ssize;
  const int64_t *sv0, *sv1;
  const double* verts;
  const int64_t *gjoint, *glink;
  const double *gR, *gp, *gradius;
  const int64_t* ljoint;
  const double *lR, *lp;
  const int64_t* self_pairs;
  const double *obj_offset, *obj_box_centre, *obj_half, *obj_com, *cop, *adiag, *ls_c, *mu;
  const double* fp_radius;
  const int64_t* fp_count;
  const double *fp_verts, *fp_edges, *fp_len, *fp_out;
  const double *stat_R, *stat_t, *stat_lo, *stat_hi;
  double table_z;
  const double *com_lo, *com_hi, *table_lo, *table_hi;
  double tol, margin, sin_max;
  int64_t object_contact, resting, patch_mean;
  double corner_snap;
  int64_t tipping, judge_objects, tip_table;  // tipping (PhysicsSettings.tipping, tipping_model)
  const double *table_pos, *table_size, *mu_support, *tip_safety, *heights, *gbox_lo, *gbox_hi;
  const double* tfp_radius;
  const int64_t* tfp_count;
  const double *tfp_verts, *tfp_edges, *tfp_len, *tfp_out;
  int64_t portable_math;  // PhysicsSettings.portable_math
  int64_t coal_touch;     // PhysicsSettings.coal_touch
  int64_t epa_repair;     // PhysicsSettings.epa_repair
  int64_t support_load, load_refinements, ls_kmax;  // PhysicsSettings.support_load (support_load.hpp)
  const int64_t* ls_count;
  const double* ls_samples;
};

// The propagator's constants (planner/planning/propagation.py): the physics step's duration (s), the push plane's
// height (m), the paddle's local up axis, the pseudoinverse's rcond, the projection's tolerance, and each joint's
// largest motion per step (speed_limited: whether it applies).
struct PropagationIn {
  double dt, plane_z, up[3], rcond, tolerance;
  const double* max_step;
  int64_t speed_limited;
};

static void write_touching(const World& w, int64_t step, int64_t* touch, int64_t cap, int64_t* nt) {
  for (size_t t = 0; t < w.touching.size(); t += 2) {
    if (*nt >= cap) return;
    touch[3 * *nt] = step;
    touch[3 * *nt + 1] = w.touching[t];
    touch[3 * *nt + 2] = w.touching[t + 1];
    ++*nt;
  }
}

static void write_info(const World& w, double* info) {
  info[0] = w.info.kind;
  info[1] = w.info.a;
  info[2] = w.info.b;
  info[3] = w.info.depth;
  info[4] = w.info.extra;
}

static Footprint footprint_in(const double* radius, const int64_t* count, const double* verts, const double* edges,
                              const double* len, const double* out, int64_t K, int i) {
  Footprint f;
  f.radius = radius[i];
  f.n = (int)count[i];
  f.v.assign(verts + 2 * K * i, verts + 2 * K * i + 2 * f.n);
  f.e.assign(edges + 2 * K * i, edges + 2 * K * i + 2 * f.n);
  f.len.assign(len + K * i, len + K * i + f.n);
  f.out.assign(out + 2 * K * i, out + 2 * K * i + 2 * f.n);
  return f;
}

int64_t engine_abi_version() { return 11; }

// The engine an entry point works on, with its choice of elementary functions made the thread's.
static World& world(void* e) {
  World& w = *static_cast<World*>(e);
  portable_math = w.portable_math;
  coal_touch = w.coal_touch;
  epa_repair = w.epa_repair;
  return w;
}

void* engine_new(const ModelIn* in) {
  World* w = new World();
  Kinematics& k = w->arm.kin;
  k.nj = (int)in->nj;
  k.nq = (int)in->nq;
  for (int j = 0; j < k.nj; ++j) {
    k.placement.push_back(pose_of(in->jR + 9 * j, in->jp + 3 * j));
    k.kind.push_back((int)in->jkind[j]);
    k.parent.push_back((int)in->parent[j]);
    k.qidx.push_back((int)in->qidx[j]);
    k.axis.push_back({in->jaxis[3 * j], in->jaxis[3 * j + 1], in->jaxis[3 * j + 2]});
  }
  k.lower.assign(in->lower, in->lower + k.nq);
  k.upper.assign(in->upper, in->upper + k.nq);
  k.ee_joint = (int)in->ee_joint;
  k.ee_placement = pose_of(in->ee_R, in->ee_p);
  w->G = (int)in->G;
  w->M = (int)in->M;
  w->S = (int)in->S;
  const int N = w->G + w->M + w->S, G = w->G, M = w->M, S = w->S;
  w->verts.assign(in->verts, in->verts + 3 * in->nverts);
  w->solids.resize(N);
  for (int i = 0; i < N; ++i) {
    Solid& s = w->solids[i];
    s.kind = (int)in->skind[i];
    s.s0 = in->ssize[3 * i];
    s.s1 = in->ssize[3 * i + 1];
    s.s2 = in->ssize[3 * i + 2];
    s.verts = w->verts.data() + 3 * in->sv0[i];
    s.nv = (int)(in->sv1[i] - in->sv0[i]);
  }
  for (int g = 0; g < G; ++g) {
    w->gjoint.push_back((int)in->gjoint[g]);
    w->glink.push_back((int)in->glink[g]);
    w->gplace.push_back(pose_of(in->gR + 9 * g, in->gp + 3 * g));
    w->gradius.push_back(in->gradius[g]);
  }
  for (int l = 0; l < in->L; ++l) {
    w->ljoint.push_back((int)in->ljoint[l]);
    w->lplace.push_back(pose_of(in->lR + 9 * l, in->lp + 3 * l));
  }
  for (int p = 0; p < 2 * in->P; ++p) w->self_pairs.push_back((int)in->self_pairs[p]);
  for (int i = 0; i < M; ++i) {
    w->obj_offset.push_back({in->obj_offset[3 * i], in->obj_offset[3 * i + 1], in->obj_offset[3 * i + 2]});
    w->obj_box_centre.push_back({in->obj_box_centre[3 * i], in->obj_box_centre[3 * i + 1], in->obj_box_centre[3 * i + 2]});
    w->obj_half.push_back({in->obj_half[3 * i], in->obj_half[3 * i + 1], in->obj_half[3 * i + 2]});
    w->footprints.push_back(footprint_in(in->fp_radius, in->fp_count, in->fp_verts, in->fp_edges, in->fp_len, in->fp_out,
                                         in->fpmax, i));
    if (in->tipping)
      w->tip_footprints.push_back(footprint_in(in->tfp_radius, in->tfp_count, in->tfp_verts, in->tfp_edges, in->tfp_len,
                                               in->tfp_out, in->fpmax, i));
  }
  w->obj_com.assign(in->obj_com, in->obj_com + 2 * M);
  w->cop.assign(in->cop, in->cop + 2 * M);
  w->adiag.assign(in->adiag, in->adiag + 3 * M);
  w->ls_c.assign(in->ls_c, in->ls_c + M);
  w->mu.assign(in->mu, in->mu + M);
  for (int s = 0; s < S; ++s) {
    w->solids[G + M + s].pose = pose_of(in->stat_R + 9 * s, in->stat_t + 3 * s);
    w->stat_lo.push_back({in->stat_lo[3 * s], in->stat_lo[3 * s + 1], in->stat_lo[3 * s + 2]});
    w->stat_hi.push_back({in->stat_hi[3 * s], in->stat_hi[3 * s + 1], in->stat_hi[3 * s + 2]});
  }
  w->table_z = in->table_z;
  for (int a = 0; a < 2; ++a) {
    w->com_lo[a] = in->com_lo[a];
    w->com_hi[a] = in->com_hi[a];
    w->table_lo[a] = in->table_lo[a];
    w->table_hi[a] = in->table_hi[a];
  }
  w->tol = in->tol;
  w->margin = in->margin;
  w->sin_max = in->sin_max;
  w->object_contact = in->object_contact != 0;
  w->resting = in->resting != 0;
  w->patch_mean = in->patch_mean != 0;
  w->corner_snap = in->corner_snap;
  w->portable_math = in->portable_math != 0;
  w->coal_touch = in->coal_touch != 0;
  w->epa_repair = in->epa_repair != 0;
  portable_math = w->portable_math;
  coal_touch = w->coal_touch;
  epa_repair = w->epa_repair;
  w->tipping = in->tipping != 0;
  w->judge_objects = in->judge_objects != 0;
  w->tip_table = in->tip_table != 0;
  w->support_load = in->support_load != 0;
  w->load_refinements = (int)in->load_refinements;
  if (w->support_load)
    for (int i = 0; i < M; ++i) {
      w->ls_count.push_back((int)in->ls_count[i]);
      const double* p = in->ls_samples + 2 * in->ls_kmax * i;
      w->ls_samples.emplace_back(p, p + 2 * in->ls_count[i]);
    }
  if (w->tipping) {
    for (int a = 0; a < 2; ++a) {
      w->table_pos[a] = in->table_pos[a];
      w->table_size[a] = in->table_size[a];
    }
    w->tip_safety.assign(in->tip_safety, in->tip_safety + M);
  }
  if (w->tipping || w->support_load) {
    w->mu_support.assign(in->mu_support, in->mu_support + M);
    w->heights.assign(in->heights, in->heights + M);
    for (int g = 0; g < G; ++g) {
      w->gbox_lo.push_back({in->gbox_lo[3 * g], in->gbox_lo[3 * g + 1], in->gbox_lo[3 * g + 2]});
      w->gbox_hi.push_back({in->gbox_hi[3 * g], in->gbox_hi[3 * g + 1], in->gbox_hi[3 * g + 2]});
    }
  }
  w->init();
  return w;
}

void engine_free(void* e) { delete static_cast<World*>(e); }

// One physics step: the status (StepStatus); out (M, 3) the poses after it; touching (cap, 3) rows (0, link,
// object), *nt their count; moved (M) flags; info (4) what a failing step names.
int64_t engine_step(void* e, const double* q, const double* q_new, const double* poses, double* out, int64_t* touch,
                    int64_t cap, int64_t* nt, uint8_t* moved, double* info) {
  World& w = world(e);
  int status = w.step(q, q_new, poses, out);
  *nt = 0;
  write_touching(w, 0, touch, cap, nt);
  for (int i = 0; i < w.M; ++i) moved[i] = (uint8_t)w.moved[i];
  write_info(w, info);
  return status;
}

enum End { COMPLETED = 0, GOAL = 1, PROJECTION_FAILED = 2, TOO_FAST = 3, INVALID = 4 };

struct GoalIn {
  int64_t kind;     // 0: none; 1: object `index` within `radius` of (x, y); 2: the arm within `radius` of q_goal
  int64_t index;
  double x, y, radius;  // radius: the goal region's, less the goal margin
  const double* q_goal;
};

static bool reached(const World& w, const GoalIn* goal, const double* q, const double* poses) {
  if (goal == nullptr || goal->kind == 0) return false;
  if (goal->kind == 1) {
    double dx = poses[3 * goal->index] - goal->x, dy = poses[3 * goal->index + 1] - goal->y;
    return hypot_(dx, dy) - goal->radius <= 0.0;
  }
  double s = 0;
  for (int k = 0; k < w.arm.kin.nq; ++k) s += (q[k] - goal->q_goal[k]) * (q[k] - goal->q_goal[k]);
  return std::sqrt(s) - goal->radius <= 0.0;
}

// One action (Alg. 2): n_steps physics steps of the hand velocity (vx, vy), yaw rate and nullspace term z from
// (q0, poses0). qs (n_steps, nq), ps (n_steps, M, 3): the states after each step done; touch (cap, 3) rows
// (step, link, object). Returns the End; *done the steps done; *status and info the failing step's.
int64_t engine_propagate(void* e, const PropagationIn* pr, const double* q0, const double* poses0, double vx, double vy,
                         double yaw, const double* z, int64_t n_steps, const GoalIn* goal, double* qs, double* ps,
                         int64_t* touch, int64_t cap, int64_t* nt, int64_t* done, int64_t* status, double* info) {
  World& w = world(e);
  const int nq = w.arm.kin.nq, M = w.M;
  w.arm.kin.up = {pr->up[0], pr->up[1], pr->up[2]};
  std::vector<double> q(q0, q0 + nq), q_new(nq), poses(poses0, poses0 + 3 * M), out(3 * M);
  *nt = 0;
  *done = 0;
  *status = OK;
  for (int s = 0; s < n_steps; ++s) {
    bool ok = w.arm.next_configuration(q.data(), vx, vy, yaw, z, pr->dt, pr->plane_z, pr->rcond, pr->tolerance,
                                       q_new.data());
    bool fast = false;
    if (pr->speed_limited)
      for (int k = 0; k < nq; ++k)
        if (std::fabs(q_new[k] - q[k]) > pr->max_step[k]) fast = true;
    if (!ok || fast) return fast ? TOO_FAST : PROJECTION_FAILED;
    int st = w.step(q.data(), q_new.data(), poses.data(), out.data());
    if (st != OK) {  // its touching pairs too (rows of step s): a jam's reason names them
      *status = st;
      write_info(w, info);
      write_touching(w, s, touch, cap, nt);
      return INVALID;
    }
    q = q_new;
    poses = out;
    std::memcpy(qs + (size_t)s * nq, q.data(), sizeof(double) * nq);
    std::memcpy(ps + (size_t)s * 3 * M, poses.data(), sizeof(double) * 3 * M);
    write_touching(w, s, touch, cap, nt);
    *done = s + 1;
    if (reached(w, goal, q.data(), poses.data())) return GOAL;
  }
  return COMPLETED;
}

// The physics along a joint path qs (n + 1, nq) from poses0: ps (n, M, 3) after each step; stops at the first
// invalid step (*status, info) unless `carry_on`, which continues from the poses that step computed.
int64_t engine_follow(void* e, const double* qs, int64_t n, const double* poses0, double* ps, int64_t* touch,
                      int64_t cap, int64_t* nt, int64_t carry_on, int64_t* status, double* info) {
  World& w = world(e);
  const int nq = w.arm.kin.nq, M = w.M;
  std::vector<double> poses(poses0, poses0 + 3 * M), out(3 * M);
  *nt = 0;
  *status = OK;
  int64_t done = 0;
  for (int64_t s = 0; s < n; ++s) {
    int st = w.step(qs + s * nq, qs + (s + 1) * nq, poses.data(), out.data());
    if (st != OK && *status == OK) {
      *status = st;
      write_info(w, info);
    }
    if (st != OK && !carry_on) {
      write_touching(w, s, touch, cap, nt);
      break;
    }
    poses = out;
    std::memcpy(ps + (size_t)s * 3 * M, poses.data(), sizeof(double) * 3 * M);
    write_touching(w, s, touch, cap, nt);
    done = s + 1;
  }
  return done;
}

// Profiling counters since the last call: steps, validity pair queries, contact pair queries, patches, quasistatic
// solves, GJK runs, GJK iterations, EPA runs, EPA iterations (out: 9); reset to zero.
void engine_counters(void* e, int64_t* out) {
  World& w = world(e);
  int64_t vals[9] = {w.steps, w.validity_pairs, w.contact_pairs, w.patches, w.solves, w.epa.gjk_calls,
                     w.epa.gjk_iterations, w.epa.epa_calls, w.epa.epa_iterations};
  std::memcpy(out, vals, sizeof(vals));
  w.steps = w.validity_pairs = w.contact_pairs = w.patches = w.solves = 0;
  w.epa.gjk_calls = w.epa.gjk_iterations = w.epa.epa_calls = w.epa.epa_iterations = 0;
}

// ------------------------------------------------------------------ queries on a state (the tests' cross-checks)
// The raw contacts of a state within the contact margin (arm geometries against objects, objects against objects
// and obstacles), before the planar projection: kind, the two indices (PairKind's numbering), the point on the
// first, the normal from the first into the second, the depth (negative: the gap). Returns their count.
int64_t engine_query(void* e, const double* q, const double* poses, int64_t cap, int64_t* kind, int64_t* ia,
                     int64_t* ib, double* point, double* normal, double* depth) {
  World& w = world(e);
  w.place_objects(poses);
  w.place_arm(q, w.o_new);
  w.nraw = 0;
  w.link_object_contacts();
  w.object_contacts();
  int n = 0;
  for (; n < w.nraw && n < cap; ++n) {
    kind[n] = w.raw_kind[n];
    ia[n] = w.raw_i[n];
    ib[n] = w.raw_j[n];
    V3 p = w.raw_point[n], nn = w.raw_normal[n];
    point[3 * n] = p.x; point[3 * n + 1] = p.y; point[3 * n + 2] = p.z;
    normal[3 * n] = nn.x; normal[3 * n + 1] = nn.y; normal[3 * n + 2] = nn.z;
    depth[n] = w.raw_depth[n];
  }
  w.contacts_valid = w.clean_valid = false;  // the caches describe the steps' poses, not this query's
  return n;
}

// The first joint of q outside its limits (to 1e-9) as a JOINT_LIMIT failure, or OK.
static int joint_limit_violation(World& w, const double* q) {
  const auto& kin = w.arm.kin;
  for (int k = 0; k < kin.nq; ++k)
    if (!(kin.lower[k] - 1e-9 <= q[k] && q[k] <= kin.upper[k] + 1e-9)) return w.fail(JOINT_LIMIT, 0, k, 0, q[k]);
  return OK;
}

// Whether a state is in the free state space (CollisionWorld.is_valid): OK or why not (info as a step's). An
// edge_margin >= 0 (m) replaces the model's for the centres of mass (the sampler judges with 0).
int64_t engine_valid(void* e, const double* q, const double* poses, double edge_margin, double* info) {
  World& w = world(e);
  w.clean_valid = w.contacts_valid = false;  // the caches describe the steps' poses, not this query's
  int code = joint_limit_violation(w, q);
  if (code == OK) {
    double lo[2] = {w.com_lo[0], w.com_lo[1]}, hi[2] = {w.com_hi[0], w.com_hi[1]};
    if (edge_margin >= 0)
      for (int a = 0; a < 2; ++a) {
        w.com_lo[a] = w.table_lo[a] + edge_margin;
        w.com_hi[a] = w.table_hi[a] - edge_margin;
      }
    int off = w.place_objects(poses);
    for (int a = 0; a < 2; ++a) {
      w.com_lo[a] = lo[a];
      w.com_hi[a] = hi[a];
    }
    if (off >= 0) code = w.fail(OFF_TABLE, 0, off, 0, 0.0);
  }
  if (code == OK) code = w.object_violation(false);
  if (code == OK) {
    w.place_arm(q, w.o_new);
    code = w.fixed_violation();
  }
  for (int g = 0; g < w.G && code == OK; ++g)
    for (int i = 0; i < w.M && code == OK; ++i)
      if (World::sphere_meets_box(w.solids[g].pose.t, w.gradius[g], w.box_lo[i], w.box_hi[i])) {
        double d = w.depth(g, w.G + i);
        if (d > w.tol) code = w.fail(PENETRATION, LINK_OBJECT, g, i, d);
      }
  write_info(w, info);
  return code;
}

// Whether the arm alone is valid at q: within its joint limits, clear of the table, the obstacles and itself (the
// objects are not looked at). OK or why not (info as a step's).
int64_t engine_arm_valid(void* e, const double* q, double* info) {
  World& w = world(e);
  w.clean_valid = w.contacts_valid = false;  // the caches describe the steps' poses, not this query's
  int code = joint_limit_violation(w, q);
  if (code == OK) {
    w.place_arm(q, w.o_new);
    code = w.fixed_violation();
  }
  write_info(w, info);
  return code;
}

// The planar contacts of an arm step q -> q_new at poses (a, b, point (2), normal (2), mu, motion (2), gap), as the
// physics step projects them; returns their count, or -1 - status when the step is invalid before they exist.
int64_t engine_planar(void* e, const double* q, const double* q_new, const double* poses, int64_t cap, int64_t* a,
                      int64_t* b, double* point, double* normal, double* mu, double* motion, double* gap) {
  World& w = world(e);
  w.clean_valid = w.contacts_valid = false;
  w.place_objects(poses);
  w.place_arm(q_new, w.o_new);
  w.nraw = 0;
  w.link_object_contacts();
  w.object_contacts();
  w.arm.kin.forward(q, w.o_old.data());
  int code = w.planar_contacts(poses);
  w.contacts_valid = w.clean_valid = false;
  if (code != OK) return -1 - code;
  const Contacts& c = w.planar;
  int n = 0;
  for (; n < c.K && n < cap; ++n) {
    a[n] = c.a[n];
    b[n] = c.b[n];
    point[2 * n] = c.px[n]; point[2 * n + 1] = c.py[n];
    normal[2 * n] = c.nx[n]; normal[2 * n + 1] = c.ny[n];
    mu[n] = c.mu[n];
    motion[2 * n] = c.mx[n]; motion[2 * n + 1] = c.my[n];
    gap[n] = c.gap[n];
  }
  return n;
}

// ------------------------------------------------------------------ parts, for the tests
void engine_forward(void* e, const double* q, double* R, double* t) {  // every joint's world placement
  World& w = world(e);
  w.arm.kin.forward(q, w.o_new.data());
  for (int j = 0; j < w.arm.kin.nj; ++j) {
    std::memcpy(R + 9 * j, w.o_new[j].R.m, sizeof(double) * 9);
    t[3 * j] = w.o_new[j].t.x;
    t[3 * j + 1] = w.o_new[j].t.y;
    t[3 * j + 2] = w.o_new[j].t.z;
  }
}

void engine_hand_jacobian(void* e, const double* q, double* J) {  // (6, nq), LOCAL_WORLD_ALIGNED
  World& w = world(e);
  w.arm.kin.forward(q, w.o_new.data());
  Pose h = compose(w.o_new[w.arm.kin.ee_joint], w.arm.kin.ee_placement);
  w.arm.kin.frame_jacobian(w.o_new.data(), w.arm.kin.ee_joint, h.t, J);
}

// Propagator.project: q (in place) onto the push plane with the hand at (x, y) and its paddle upright, in at
// most `iterations` damped Gauss-Newton steps; returns whether it converged.
int64_t engine_project(void* e, const PropagationIn* pr, double* q, double x, double y, int64_t iterations) {
  World& w = world(e);
  w.arm.kin.up = {pr->up[0], pr->up[1], pr->up[2]};
  return w.arm.project(q, {x, y, pr->plane_z}, pr->tolerance, (int)iterations) ? 1 : 0;
}

int64_t engine_next_configuration(void* e, const PropagationIn* pr, const double* q, double vx, double vy, double yaw,
                                  const double* z, double* q_new) {
  World& w = world(e);
  w.arm.kin.up = {pr->up[0], pr->up[1], pr->up[2]};
  return w.arm.next_configuration(q, vx, vy, yaw, z, pr->dt, pr->plane_z, pr->rcond, pr->tolerance, q_new) ? 1 : 0;
}

static Solid solid_in(int64_t kind, const double* size, const double* R, const double* t, const double* verts, int64_t nv) {
  Solid s;
  s.kind = (int)kind;
  s.s0 = size[0];
  s.s1 = size[1];
  s.s2 = size[2];
  s.pose = pose_of(R, t);
  s.verts = verts;
  s.nv = (int)nv;
  return s;
}

// Signed distance of two solids: out = [status, sd, n(3), p1(3), p2(3)].
void geometry_pair(int64_t k1, const double* size1, const double* R1, const double* t1, const double* v1, int64_t nv1,
                   int64_t k2, const double* size2, const double* R2, const double* t2, const double* v2, int64_t nv2,
                   double upper, double* out) {
  portable_math = true;
  coal_touch = true;
  epa_repair = true;
  static thread_local EpaWork ws;
  Distance d = pair_distance(solid_in(k1, size1, R1, t1, v1, nv1), solid_in(k2, size2, R2, t2, v2, nv2), upper, ws);
  double vals[11] = {double(d.status), d.sd, d.n.x, d.n.y, d.n.z, d.p1.x, d.p1.y, d.p1.z, d.p2.x, d.p2.y, d.p2.z};
  std::memcpy(out, vals, sizeof(vals));
}

// The contact patch of two solids (after geometry_pair): points (kMaxPatch, 3); returns their count.
int64_t geometry_patch(int64_t k1, const double* size1, const double* R1, const double* t1, const double* v1, int64_t nv1,
                       int64_t k2, const double* size2, const double* R2, const double* t2, const double* v2, int64_t nv2,
                       const double* n, const double* p1, double sd, double* points) {
  portable_math = true;
  coal_touch = true;
  epa_repair = true;
  static thread_local PatchWork pw;
  V3 pts[kMaxPatch];
  int m = contact_patch(solid_in(k1, size1, R1, t1, v1, nv1), solid_in(k2, size2, R2, t2, v2, nv2), {n[0], n[1], n[2]},
                        {p1[0], p1[1], p1[2]}, sd, pts, pw);
  for (int k = 0; k < m; ++k) {
    points[3 * k] = pts[k].x;
    points[3 * k + 1] = pts[k].y;
    points[3 * k + 2] = pts[k].z;
  }
  return m;
}

// The LCP (M (n, n), q): z into z; returns the status (lcp.hpp).
void portable_functions(double x, double* out) {  // sin, cos, atan: for tests of planner/util.py's twins
  engine::portable::sincos(x, out[0], out[1]);
  out[2] = engine::portable::atan(x);
}
int64_t lcp_solve(const double* M, const double* q, int64_t n, double tol, double* z) {
  std::vector<double> Mv(M, M + n * n), qv(q, q + n), zv;
  int status = lcp(Mv, qv, (int)n, tol, zv);
  for (int i = 0; i < n; ++i) z[i] = zv[i];
  return status;
}

// The quasistatic solve of one step (solve.hpp) for n bodies and K contacts: twists (n, 3); returns the status.
int64_t quasistatic_solve(int64_t n, const double* centres, const double* adiag, const double* ls_c, int64_t K,
                          const int64_t* a, const int64_t* b, const double* point, const double* normal,
                          const double* mu, const double* motion, const double* gap, double* twists) {
  portable_math = true;
  coal_touch = true;
  epa_repair = true;
  Solver s;
  s.init((int)n, (int)K);
  s.centres.assign(centres, centres + 2 * n);
  s.adiag.assign(adiag, adiag + 3 * n);
  s.ls_c.assign(ls_c, ls_c + n);
  Contacts c;
  c.reserve((int)K);
  for (int k = 0; k < K; ++k)
    c.set(k, (int)a[k], (int)b[k], point[2 * k], point[2 * k + 1], normal[2 * k], normal[2 * k + 1], mu[k],
          motion[2 * k], motion[2 * k + 1], gap[k]);
  c.K = (int)K;
  int status = s.solve(c);
  for (int i = 0; i < 3 * n; ++i) twists[i] = s.twists[i];
  return status;
}

// Nearest neighbour under the planner's metric (nearest.hpp): w_q, the objects' weights (m,), s_theta.
void* nn_new(int64_t nq, int64_t m, double weight_arm, const double* weights, double angle_scale) {
  return new nn::Tree((int)nq, (int)m, weight_arm, weights, angle_scale);
}

void nn_free(void* t) { delete static_cast<nn::Tree*>(t); }

// Append states (count, nq) and (count, m, 3); returns the index of the first.
int64_t nn_add(void* t, const double* q, const double* poses, int64_t count) {
  nn::Tree* tree = static_cast<nn::Tree*>(t);
  int64_t first = tree->n;
  for (int64_t i = 0; i < count; ++i) tree->add(q + i * tree->nq, poses + i * 3 * tree->m);
  return first;
}

// Rebuild the tree over every state added so far (the same answers, better cells).
void nn_rebuild(void* t) { static_cast<nn::Tree*>(t)->rebuild(); }

// The index of the state nearest (q, poses), the lowest of equals (-1 when empty); visited (2,): states evaluated, cells bounded.
int64_t nn_nearest(void* t, const double* q, const double* poses, int64_t* visited) {
  nn::Tree* tree = static_cast<nn::Tree*>(t);
  int64_t i = tree->nearest(q, poses);
  if (visited) {
    visited[0] = tree->visited;
    visited[1] = tree->bounded;
  }
  return i;
}

// The metric from each stored state to (q, poses), into out (n,): what nn_nearest minimises.
void nn_distances(void* t, const double* q, const double* poses, double* out) {
  nn::Tree* tree = static_cast<nn::Tree*>(t);
  for (int64_t i = 0; i < tree->n; ++i) out[i] = tree->distance(i, q, poses);
}

}  // extern "C"
