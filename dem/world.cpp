#include "dem/world.h"

#include <omp.h>

#include <algorithm>
#ifdef DEMCAL_PHASE_TIMES
#include <chrono>
#include <cstdio>
#endif
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <sstream>

#include "dem/contact/model.h"
#include "dem/errors.h"
#include "dem/team.h"

namespace demcal::dem {

namespace {

/// The table row of a contact's rolling kind, or null where it has none.
const SubModelInfo* rolling_row(const ContactConstants& c) {
  const int row = c[Kind::kRolling].model;
  return row >= 0 ? rows(Kind::kRolling)[row] : nullptr;
}

/// Whether any of `constants` keeps a rolling spring torque in its history.
bool keeps_spring_torque(const std::vector<ContactConstants>& constants) {
  return std::any_of(constants.begin(), constants.end(), [](const ContactConstants& c) {
    const SubModelInfo* row = rolling_row(c);
    return row != nullptr && row->keeps_spring_torque;
  });
}

}  // namespace

void InteractionTable::resize(int species, int materials) {
  n_species = species;
  n_materials = materials;
  pair.assign(static_cast<size_t>(species) * species, InteractionDef{});
  wall.assign(static_cast<size_t>(species) * materials, InteractionDef{});
}

void InteractionTable::set_pair(int a, int b, const InteractionDef& d) {
  pair[a * n_species + b] = d;
  pair[b * n_species + a] = d;
}

void InteractionTable::set_wall(int s, int m, const InteractionDef& d) {
  wall[s * n_materials + m] = d;
}

BodyDef sphere_body(int species, double radius, double density, const Vec3& position) {
  BodyDef b;
  b.species = species;
  b.position = position;
  b.radii = {radius};
  b.mass = density * (4.0 / 3.0) * kPi * radius * radius * radius;
  const double I = 0.4 * b.mass * radius * radius;
  b.inertia = Vec3(I, I, I);
  return b;
}

World::World(WorldDef def) : def_(std::move(def)) {
  for (const WallDef& wd : def_.walls) {
    Wall w;
    w.def = wd;
    w.velocity = wd.velocity;
    walls_.push_back(w);
  }
}

int World::add_body(const BodyDef& b) {
  DEMCAL_ASSERT(!finalized_, "add_body after finalize");
  DEMCAL_ASSERT(b.offsets.size() == b.radii.size(), "one offset per radius");
  const int id = n_bodies();
  x_.push_back(b.position);
  v_.push_back(b.velocity);
  q_.push_back(b.orientation.normalized());
  R_.push_back(q_.back().toRotationMatrix());
  m_.push_back(b.mass);
  inv_m_.push_back(1.0 / b.mass);
  I_.push_back(b.inertia);
  inv_I_.push_back(b.inertia.cwiseInverse());
  inv_I_min_.push_back(1.0 / b.inertia.minCoeff());
  I_mean_.push_back(b.inertia.sum() / 3.0);
  species_.push_back(b.species);
  bool single = b.radii.size() == 1 && b.offsets[0].squaredNorm() == 0.0;
  single_sphere_.push_back(single ? 1 : 0);
  for (size_t k = 0; k < b.radii.size(); ++k) {
    sub_slot_.push_back(n_subs());
    id_sub_body_.push_back(id);
    sub_body_.push_back(id);
    sub_r_.push_back(b.radii[k]);
    sub_offset_.push_back(b.offsets[k]);
  }
  sub_begin_.push_back(n_subs());
  id_sub_begin_.push_back(n_subs());
  body_slot_.push_back(id);
  body_id_.push_back(id);
  // Angular momentum from ω: L = R I Rᵀ ω.
  const Eigen::Matrix3d& R = R_[id];
  L_.push_back(R * b.inertia.cwiseProduct(R.transpose() * b.omega));
  w_.push_back(b.omega);
  return id;
}

void World::set_omega(int id, const Vec3& w) {
  const int b = body_slot_[id];
  const Eigen::Matrix3d& R = R_[b];
  L_[b] = R * I_[b].cwiseProduct(R.transpose() * w);
  w_[b] = w;
}

void World::update_omega_rigid(int b) {
  const Eigen::Matrix3d& R = R_[b];
  w_[b] = R * inv_I_[b].cwiseProduct(R.transpose() * L_[b]);
}

namespace {

/// The lanes' constants of a contact whose law they serve (Hertz, EDEM, Mindlin, cdt or no
/// rolling, no cohesion: lanes.h); false when they do not serve it.
bool lane_constants(const ContactConstants& c, lanes::LawConstants& out) {
  static_assert(NormalModels::size == 1 && DampingModels::size == 1 && TangentialModels::size == 1,
                "the lanes (dem/contact/lanes_kernel.inc) know one row of these kinds");
  static const int cdt = model_index(Kind::kRolling, "cdt");
  const int rolling = c[Kind::kRolling].model;
  out = {c[Kind::kNormal].k[0], c[Kind::kDamping].k[0], c[Kind::kTangential].k[0], c[Kind::kTangential].k[1],
         rolling == cdt ? c[Kind::kRolling].k[0] : 0.0, rolling == cdt ? 1.0 : 0.0};
  return c[Kind::kCohesion].model < 0 && (rolling < 0 || rolling == cdt);
}

/// Fills the last group of lanes::kWidth after list[0..n) with list[n − 1] again (a repeated
/// contact computes the same values and writes them to the same slots); the filled length.
template <class T>
int fill_last_group(T* list, int n) {
  const int filled = (n + lanes::kWidth - 1) / lanes::kWidth * lanes::kWidth;
  for (int k = n; k < filled; ++k) list[k] = list[n - 1];
  return filled;
}

/// Wall contacts a thread hands to the lanes at once (its buffers hold this many, and a
/// sub-sphere's walls more).
constexpr int kWallChunk = 256;

/// Sub-spheres from which the pair lanes prefetch (lanes::Arrays::prefetch): below it a pile's
/// list and bodies stay in the caches and the prefetches only cost (bench/scaling.sh on the 2-core
/// EPYC host: 1–2 % slower at 10⁴–3·10⁴ sub-spheres, 2 % faster at 6·10⁴, 6–10 % at 10⁵–2·10⁵).
constexpr int kPrefetchFrom = 50000;

/// The rolling lever arm to the centre of mass: |arm|, or for a sphere (arm −(r − δ/2) n̂)
/// r − δ/2 without the square root.
double lever_to_centre(bool sphere, double r, double delta, const Vec3& arm) {
  return sphere ? r - 0.5 * delta : arm.norm();
}

/// exp(t ω) q: rotation by angle |ω| t about ω̂, then q. For the small angles of a DEM step
/// the half-angle sine and cosine come from their Taylor series (error < 1e-17 below 1e-2 rad).
[[gnu::always_inline]] inline Quat rotated(const Quat& q, const Vec3& w, double t) {
  const double w2 = w.squaredNorm();
  if (w2 <= 0.0) return q;
  const double h2 = 0.25 * w2 * t * t;  // (angle/2)²
  double c, s_over;                     // cos(angle/2), sin(angle/2) / |ω|
  if (h2 < 2.5e-5) {
    c = 1.0 - h2 * (0.5 - h2 / 24.0);
    s_over = 0.5 * t * (1.0 - h2 * (1.0 / 6.0 - h2 / 120.0));
  } else {
    const double half = std::sqrt(h2), wn = std::sqrt(w2);
    c = std::cos(half);
    s_over = std::sin(half) / wn;
  }
  const Quat dq(c, s_over * w.x(), s_over * w.y(), s_over * w.z());
  return (dq * q).normalized();
}

}  // namespace

void World::rotate_bodies(const int* b, int n) {
  // Implicit midpoint on the orientation with the half-kicked angular momentum L held fixed:
  // q_{n+1} = exp(dt ω(q_{n+1/2})) q_n, with ω(q) = R(q) I⁻¹ R(q)ᵀ L and q_{n+1/2} found by two
  // fixed-point passes from exp(dt/2 ω(q_n)) q_n. Second order and time-symmetric; L itself
  // changes only through torques, so a torque-free body keeps it to round-off
  // (verification: clump_free_rotation_*).
  //
  // Up to kLanes bodies in lockstep: each stage is written once per body, one after another,
  // so the bodies' chains of dependent square roots and divisions overlap in the core instead
  // of waiting one after the other. Every body sees exactly rotate-one-body's operations.
  Quat q0[kLanes], q[kLanes];
  Vec3 w_half[kLanes];
  Eigen::Matrix3d R[kLanes];
  for (int k = 0; k < n; ++k) {
    q0[k] = q_[b[k]];
    w_half[k] = w_[b[k]];
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k < n; ++k) q[k] = rotated(q0[k], w_half[k], 0.5 * dt_);
    for (int k = 0; k < n; ++k) R[k] = q[k].toRotationMatrix();
    for (int k = 0; k < n; ++k) w_half[k] = R[k] * inv_I_[b[k]].cwiseProduct(R[k].transpose() * L_[b[k]]);
  }
  for (int k = 0; k < n; ++k) q_[b[k]] = rotated(q0[k], w_half[k], dt_);
  // Once per step: the drift, both half kicks and the next step's first read R_.
  for (int k = 0; k < n; ++k) R_[b[k]] = q_[b[k]].toRotationMatrix();
  for (int k = 0; k < n; ++k) update_omega_rigid(b[k]);
}

void World::compute_time_step() {
  // Rayleigh time of each sub-sphere: T_R = π r sqrt(ρ/G) / (0.1631 ν + 0.8766).
  rayleigh_time_ = 1e300;
  for (int s = 0; s < n_subs(); ++s) {
    const MaterialDef& mat = def_.materials[def_.species[species_[sub_body_[s]]].material];
    const double T_R = kPi * sub_r_[s] * std::sqrt(mat.density / mat.shear_modulus) /
                       (0.1631 * mat.poisson + 0.8766);
    rayleigh_time_ = std::min(rayleigh_time_, T_R);
  }
  if (def_.dt > 0.0) {
    dt_ = def_.dt;
  } else {
    dt_ = def_.rayleigh_fraction * rayleigh_time_;
  }
  if (!(dt_ > 0.0) || dt_ > rayleigh_time_) {
    std::ostringstream msg;
    msg << "time step " << dt_ << " s is above the critical step, the Rayleigh time "
        << rayleigh_time_ << " s of the smallest sub-sphere; lower time.rayleigh_fraction "
        << "(0.1-0.4 is usual) or time.dt_s, or scale the stiffness down explicitly";
    throw SimulationError(msg.str());
  }
}

void World::finalize() {
  DEMCAL_ASSERT(!finalized_, "finalize twice");
  const int ns = static_cast<int>(def_.species.size());
  pair_constants_.resize(static_cast<size_t>(ns) * ns);
  for (int a = 0; a < ns; ++a) {
    for (int b = 0; b < ns; ++b) {
      pair_constants_[a * ns + b] = make_contact_constants(
          def_.materials[def_.species[a].material], def_.materials[def_.species[b].material],
          def_.interactions.get_pair(a, b));
    }
  }
  pair_needs_I_roll_.resize(pair_constants_.size());
  for (size_t k = 0; k < pair_constants_.size(); ++k) {
    const SubModelInfo* row = rolling_row(pair_constants_[k]);
    pair_needs_I_roll_[k] = row != nullptr && row->uses_rolling_inertia;
  }
  pair_hist_.keep_spring_torque(keeps_spring_torque(pair_constants_));
  hist_scratch_.keep_spring_torque(pair_hist_.keeps_spring_torque());
  // The species pairs (and walls) the four-lane law serves.
  lane_law_.assign(pair_constants_.size(), lanes::LawConstants{});
  lane_ok_.assign(pair_constants_.size(), 0);
  lanes_all_ = true;
  bool lanes_any = false;
  for (size_t k = 0; k < pair_constants_.size(); ++k) {
    lane_ok_[k] = lane_constants(pair_constants_[k], lane_law_[k]);
    lanes_all_ = lanes_all_ && lane_ok_[k];
    lanes_any = lanes_any || lane_ok_[k];
  }
  const int nw = n_walls();
  wall_constants_.resize(static_cast<size_t>(ns) * nw);
  for (int a = 0; a < ns; ++a) {
    for (int k = 0; k < nw; ++k) {
      const int wm = walls_[k].def.material;
      wall_constants_[a * nw + k] = make_contact_constants(
          def_.materials[def_.species[a].material], def_.materials[wm],
          def_.interactions.get_wall(a, wm));
    }
  }
  wall_lane_law_.resize(wall_constants_.size());
  bool walls_all = true;
  for (size_t k = 0; k < wall_constants_.size(); ++k) walls_all = lane_constants(wall_constants_[k], wall_lane_law_[k]) && walls_all;
  lanes_ = def_.contact_lanes ? &lanes::kernels() : nullptr;
  pair_lanes_ = lanes_ && lanes_any;
  wall_lanes_ = lanes_ && walls_all && nw > 0;
  if (wall_lanes_) {
    wall_lanes_by_thread_.resize(static_cast<size_t>(std::max(def_.threads, 1)));
    for (WallLanes& t : wall_lanes_by_thread_) {
      t.contacts.resize(kWallChunk + nw + lanes::kWidth);
      t.out.resize(6 * (kWallChunk + nw + lanes::kWidth));
    }
  }
  compute_time_step();
  double r_min = 1e300;
  for (double r : sub_r_) r_min = std::min(r_min, r);
  skin_ = def_.skin > 0.0 ? def_.skin : 0.5 * r_min;

  const int n = n_subs();
  sub_x_.resize(n);
  sub_x_built_.resize(n);
  f_.assign(n_bodies(), Vec3::Zero());
  tau_.assign(n_bodies(), Vec3::Zero());
  wall_hist_.keep_spring_torque(keeps_spring_torque(wall_constants_));
  wall_hist_.assign(static_cast<size_t>(n) * nw);
  wall_force_.assign(n, Vec3::Zero());
  wall_torque_.assign(n, Vec3::Zero());
  wall_touch_.assign(n, 0);
  wall_near_.assign(n, 0);
  wall_disp_built_.assign(nw, Vec3::Zero());
  wall_velocity_.resize(nw);
  for (int k = 0; k < nw; ++k) wall_velocity_[k] = walls_[k].velocity;
  if (nw > 32) throw SimulationError("at most 32 walls are supported");
  const size_t capacity = static_cast<size_t>(n) * 8;
  for (auto* v : {&pair_ij_, &candidates_}) v->reserve(capacity);
  for (auto* v : {&pair_touch_, &touch_scratch_}) v->reserve(capacity);
  pair_hist_.reserve(capacity);
  hist_scratch_.reserve(capacity);
  pair_star_.reserve(capacity);
  // Result slots: for the gather of several threads, or for one thread's list when some pairs run
  // one at a time beside the lanes (with every pair in the lanes they add as they go).
  results_in_slots_ = def_.threads > 1 || (pair_lanes_ && !lanes_all_);
  team_adds_ = def_.threads > 1 && pair_lanes_ && lanes_all_;
  if (results_in_slots_) pair_result_.reserve(capacity);
  if (team_adds_) team_interface_.reserve(static_cast<size_t>(n_bodies()));
  if (pair_lanes_) lane_pairs_.reserve(capacity + lanes::kWidth * static_cast<size_t>(std::max(def_.threads, 1)));
  if (def_.threads > 1) moved_by_thread_.assign(static_cast<size_t>(def_.threads), 0);
#ifdef DEMCAL_PHASE_TIMES
  phase_times_.assign(static_cast<size_t>(std::max(def_.threads, 1)), PhaseTimes{});
#endif
  for (int b = 0; b < n_bodies(); ++b) {
    if (single_sphere_[b]) {
      sub_x_[sub_begin_[b]] = x_[b];  // as kick_and_drift sets it: the body's position to the bit
      continue;
    }
    for (int s = sub_begin_[b]; s < sub_begin_[b + 1]; ++s) sub_x_[s] = x_[b] + q_[b] * sub_offset_[s];
  }
  all_spheres_ = std::all_of(single_sphere_.begin(), single_sphere_.end(), [](char c) { return c != 0; });
  finalized_ = true;
  rebuilds_ = 0;
  rebuild_neighbours();
  add_gravity();
  pair_forces();
  wall_forces();
  if (def_.threads > 1) {
    gather_forces(false);
  } else {
    add_wall_results();
  }
}

int World::wall_index(const std::string& name) const {
  for (int k = 0; k < n_walls(); ++k) {
    if (walls_[k].def.name == name) return k;
  }
  return -1;
}

bool World::subs_moved_past_skin(int s0, int s1) const {
  const double limit2 = 0.25 * skin_ * skin_;
  for (int s = s0; s < s1; ++s) {
    if ((sub_x_[s] - sub_x_built_[s]).squaredNorm() > limit2) return true;
  }
  return false;
}

namespace {

/// The plain doubles of a vector of Vec3 (three per element).
double* flat(std::vector<Vec3>& v) { return reinterpret_cast<double*>(v.data()); }

}  // namespace

bool World::kick_and_drift_spheres(bool check_skin, bool gravity) {
  // kick_and_drift's operations for a world of spheres (body slot = sub-sphere slot), in their
  // order, on the plain arrays in locals.
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "flat() reads a Vec3 as three doubles");
  const double h = 0.5 * dt_, dt = dt_, limit2 = 0.25 * skin_ * skin_;
  const double g[3] = {def_.gravity.x(), def_.gravity.y(), def_.gravity.z()};
  double *x = flat(x_), *v = flat(v_), *w = flat(w_), *L = flat(L_), *f = flat(f_), *tau = flat(tau_);
  double* sx = flat(sub_x_);
  const double *built = flat(sub_x_built_), *inv_I = flat(inv_I_);
  const double *m = m_.data(), *inv_m = inv_m_.data();
  bool moved = false;
  const TeamShare share = team_share();
  for (int b = share.b0; b < share.b1; ++b) {
    const double a = h * inv_m[b];  // World::kick
    const double inv_I_b = inv_I[3 * b];
    double d2[3];
    for (int k = 0; k < 3; ++k) {
      const int e = 3 * b + k;
      v[e] += a * f[e];
      L[e] += h * tau[e];
      w[e] = L[e] * inv_I_b;
      if (gravity) {
        f[e] = m[b] * g[k];
        tau[e] = 0.0;
      }
      x[e] += dt * v[e];  // drift
      sx[e] = x[e];
      const double u = sx[e] - built[e];
      d2[k] = u * u;
    }
    moved = moved || (check_skin && (d2[0] + d2[1]) + d2[2] > limit2);  // squaredNorm's order
  }
  return moved;
}

void World::walls_and_kick_spheres() {
  const int nb = n_bodies();
  const double h = 0.5 * dt_;
  double *v = flat(v_), *w = flat(w_), *L = flat(L_), *f = flat(f_), *tau = flat(tau_);
  const double *wf = flat(wall_force_), *wt = flat(wall_torque_), *inv_I = flat(inv_I_);
  const double* inv_m = inv_m_.data();
  const std::uint32_t* touch = wall_touch_.data();
  for (int b = 0; b < nb; ++b) {
    const double a = h * inv_m[b];  // World::kick after add_wall_results
    const double inv_I_b = inv_I[3 * b];
    const bool walls = touch[b] != 0;
    for (int k = 0; k < 3; ++k) {
      const int e = 3 * b + k;
      if (walls) {
        f[e] += wf[e];
        tau[e] += wt[e];
      }
      v[e] += a * f[e];
      L[e] += h * tau[e];
      w[e] = L[e] * inv_I_b;
    }
  }
}

bool World::kick_and_drift(bool check_skin, bool gravity) {
  if (all_spheres_) return kick_and_drift_spheres(check_skin, gravity);
  // Each body alone: its half kick, then its drift (positions, orientation, sub-sphere
  // positions); walls move in step() before this. With `check_skin`, whether a sub-sphere of
  // this thread's bodies moved more than skin/2 since the last build. With `gravity`, the body's
  // force and torque start again from gravity once the kick has used them (add_gravity's values;
  // a team's gather_forces sets them whole instead unless its lanes add onto them). No barrier
  // at the end.
  // Clumps are turned kLanes at a time (rotate_bodies): a clump waits, kicked and moved, until
  // the next ones join it or this thread's share of bodies ends.
  bool moved = false;
  int waiting[kLanes];
  int n_waiting = 0;
  auto check = [&](int b) {
    moved = moved || (check_skin && subs_moved_past_skin(sub_begin_[b], sub_begin_[b + 1]));
  };
  auto turn_waiting = [&] {
    rotate_bodies(waiting, n_waiting);
    for (int k = 0; k < n_waiting; ++k) {
      const int b = waiting[k];
      const Eigen::Matrix3d& R = R_[b];
      for (int s = sub_begin_[b]; s < sub_begin_[b + 1]; ++s) sub_x_[s] = x_[b] + R * sub_offset_[s];
      check(b);
    }
    n_waiting = 0;
  };
  const TeamShare share = team_share();
  for (int b = share.b0; b < share.b1; ++b) {
    kick(b);
    if (gravity) {
      f_[b] = m_[b] * def_.gravity;
      tau_[b].setZero();
    }
    x_[b] += dt_ * v_[b];
    if (single_sphere_[b]) {
      sub_x_[sub_begin_[b]] = x_[b];
      check(b);
    } else {
      waiting[n_waiting++] = b;
      if (n_waiting == kLanes) turn_waiting();
    }
  }
  if (n_waiting > 0) turn_waiting();
  return moved;
}

namespace {

/// The bits of a 21-bit integer spread to every third bit (for a 63-bit Morton code).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

/// v[k] = old v[order[k]], through a scratch vector of the same type (swapped in, so both keep
/// their capacity: no allocation after the first call at one size).
template <typename T>
void permute(std::vector<T>& v, const std::vector<int>& order, std::vector<T>& scratch) {
  scratch.resize(v.size());
  for (size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}

}  // namespace

void World::sort_storage() {
  // Morton order of the body centres on cells of the neighbour grid's width (2 r_max + skin),
  // ties broken by the current slot: a pure function of the state.
  const int nb = n_bodies(), n = n_subs(), nw = n_walls();
  SortScratch& t = sort_;
  Vec3 lo = x_[0];
  double r_max = 0;
  for (int b = 0; b < nb; ++b) lo = lo.cwiseMin(x_[b]);
  for (double r : sub_r_) r_max = std::max(r_max, r);
  const double inv_h = 1.0 / (2.0 * r_max + skin_);
  t.keys.resize(nb);
  for (int b = 0; b < nb; ++b) {
    auto cell = [&](double u) { return static_cast<std::uint64_t>(std::min(u * inv_h, 2097151.0)); };
    const Vec3 u = x_[b] - lo;
    t.keys[b] = {spread_bits(cell(u.x())) | spread_bits(cell(u.y())) << 1 | spread_bits(cell(u.z())) << 2, b};
  }
  std::sort(t.keys.begin(), t.keys.end());
  sorted_at_step_ = steps_;
  ++sorts_;
  t.body_order.resize(nb);
  bool moved = false;
  for (int k = 0; k < nb; ++k) {
    t.body_order[k] = t.keys[k].second;
    moved = moved || t.body_order[k] != k;
  }
  if (!moved) return;

  // Sub-spheres follow their bodies, each body's block in its own order.
  t.sub_order.resize(n);
  t.sub_new.resize(n);
  int next = 0;
  for (int k = 0; k < nb; ++k) {
    const int old = t.body_order[k];
    for (int s = sub_begin_[old]; s < sub_begin_[old + 1]; ++s) {
      t.sub_order[next] = s;
      t.sub_new[s] = next++;
    }
  }
  for (std::vector<Vec3>* v : {&x_, &v_, &w_, &L_, &f_, &tau_, &I_, &inv_I_}) permute(*v, t.body_order, t.vec3);
  permute(q_, t.body_order, t.quat);
  permute(R_, t.body_order, t.mat3);
  for (std::vector<double>* v : {&m_, &inv_m_, &inv_I_min_, &I_mean_}) permute(*v, t.body_order, t.real);
  permute(species_, t.body_order, t.integer);
  permute(body_id_, t.body_order, t.integer);
  permute(single_sphere_, t.body_order, t.flag);
  for (std::vector<Vec3>* v : {&sub_offset_, &sub_x_, &wall_force_, &wall_torque_}) permute(*v, t.sub_order, t.vec3);
  permute(sub_r_, t.sub_order, t.real);
  for (std::vector<std::uint32_t>* v : {&wall_touch_, &wall_near_}) permute(*v, t.sub_order, t.mask);
  t.hist.shape_like(wall_hist_);
  for (int s = 0; s < n; ++s) t.hist.copy(wall_hist_, static_cast<size_t>(t.sub_order[s]) * nw, static_cast<size_t>(s) * nw, nw);
  wall_hist_.swap(t.hist);
  t.integer.resize(nb);  // sub-sphere counts in the new order
  for (int k = 0; k < nb; ++k) t.integer[k] = sub_begin_[t.body_order[k] + 1] - sub_begin_[t.body_order[k]];
  for (int k = 0; k < nb; ++k) {
    body_slot_[body_id_[k]] = k;
    sub_begin_[k + 1] = sub_begin_[k] + t.integer[k];  // sub_begin_[0] stays 0
  }
  for (int k = 0; k < nb; ++k) {
    for (int s = sub_begin_[k]; s < sub_begin_[k + 1]; ++s) sub_body_[s] = k;
  }
  for (int& slot : sub_slot_) slot = t.sub_new[slot];

  // The pair list in the new numbering, i < j again and sorted for the merge; a pair whose ends
  // swap sees its history from the other side: the tangential elongation and the rolling spring
  // torque, both taken on i, change sign.
  const int np = static_cast<int>(pair_ij_.size());
  for (int p = 0; p < np; ++p) {
    auto& [i, j] = pair_ij_[p];
    i = t.sub_new[i];
    j = t.sub_new[j];
    if (i > j) {
      std::swap(i, j);
      pair_hist_.flip(p);
    }
  }
  t.integer.resize(np);
  for (int p = 0; p < np; ++p) t.integer[p] = p;
  std::sort(t.integer.begin(), t.integer.end(), [&](int a, int b) { return pair_ij_[a] < pair_ij_[b]; });
  permute(pair_ij_, t.integer, t.ij);
  permute(pair_touch_, t.integer, t.flag);
  pair_hist_.permute(t.integer, t.hist);
}

bool World::walls_moved_past_skin() const {
  const double limit2 = 0.25 * skin_ * skin_;
  for (int k = 0; k < n_walls(); ++k) {
    if ((walls_[k].displacement - wall_disp_built_[k]).squaredNorm() > limit2) return true;
  }
  return false;
}

void World::update_neighbours(bool moved) {
  if (moved || walls_past_skin_) rebuild_neighbours();  // the walls checked by move_walls
}

void World::update_neighbours_team(bool moved, std::exception_ptr& error) {
  // Every thread has checked its own bodies' sub-spheres (`moved`); the walls were checked by
  // move_walls before the step's phases. After the barrier all read the same flags, so all
  // rebuild together or none does.
  moved_by_thread_[static_cast<size_t>(omp_get_thread_num())] = moved ? 1 : 0;
#pragma omp barrier
  bool any = walls_past_skin_;
  for (char m : moved_by_thread_) any = any || m;
  if (!any) return;
  try {
    rebuild_neighbours();
  } catch (...) {  // thrown on every thread (rebuild_neighbours), so every thread leaves the step
#pragma omp critical(demcal_rebuild_error)
    if (!error) error = std::current_exception();
  }
}

void World::rebuild_neighbours() {
  // Every thread of the step's team, or one thread alone (the OpenMP constructs then bind to a
  // team of one): the re-sort, the merge of the histories and the per-body index on one thread,
  // the wall masks, the cell search and the pair constants shared out. Nothing depends on the
  // thread count: the same list, histories and constants. Out of memory, every thread throws
  // std::bad_alloc (a thread may not leave the others at a barrier).
  const int n = n_subs();
#pragma omp single
  {
    try {
      if (def_.sort_interval > 0 && (sorts_ == 0 || steps_ - sorted_at_step_ >= def_.sort_interval)) sort_storage();
      for (int k = 0; k < n_walls(); ++k) wall_disp_built_[k] = walls_[k].displacement;
      rebuild_failed_ = false;
    } catch (...) {
      rebuild_failed_ = true;
    }
  }
  if (rebuild_failed_) throw std::bad_alloc();
  // Walls a sub-sphere may reach before the next build (it and the wall each move < skin/2).
#pragma omp for schedule(static)
  for (int s = 0; s < n; ++s) {
    std::uint32_t near = 0;
    for (int k = 0; k < n_walls(); ++k) {
      const WallHit hit = walls_[k].query(sub_x_[s]);
      if (hit.distance < sub_r_[s] + skin_ && hit.distance > -sub_r_[s] - skin_) near |= 1u << k;
    }
    wall_near_[s] = near;
  }
  grid_.find_pairs(sub_x_, sub_r_, sub_body_, skin_, candidates_);
  on_one_thread(rebuild_failed_, [&] {
    touch_scratch_.resize(candidates_.size());
    hist_scratch_.resize(candidates_.size());
  });
  {
    // Merge: both lists are sorted by (i, j); histories of surviving pairs carry over. Each
    // thread merges the pairs whose i is one of its bodies at the last build's cut (the next
    // cut is close to it), so that it writes the lines its own steps will read.
    const TeamShare share = team_share();
    const auto from = [&](const std::vector<std::pair<int, int>>& list, int s) {
      return static_cast<size_t>(std::lower_bound(list.begin(), list.end(), std::pair<int, int>(s, INT_MIN)) - list.begin());
    };
    const size_t c1 = from(candidates_, share.s1);
    size_t k = from(pair_ij_, share.s0);
    for (size_t c = from(candidates_, share.s0); c < c1; ++c) {
      const auto& ij = candidates_[c];
      while (k < pair_ij_.size() && pair_ij_[k] < ij) ++k;
      if (k < pair_ij_.size() && pair_ij_[k] == ij) {
        touch_scratch_[c] = pair_touch_[k];
        hist_scratch_.copy(pair_hist_, k, c, 1);
      } else {
        touch_scratch_[c] = 0;
        hist_scratch_.reset(c);
      }
    }
    std::copy(sub_x_.begin() + share.s0, sub_x_.begin() + share.s1, sub_x_built_.begin() + share.s0);
  }
#pragma omp barrier
#pragma omp single
  {
    try {
      pair_ij_.swap(candidates_);
      pair_touch_.swap(touch_scratch_);
      pair_hist_.swap(hist_scratch_);
      pair_star_.resize(pair_ij_.size());
      if (results_in_slots_) pair_result_.resize(pair_ij_.size());
      if (pair_lanes_) lane_pairs_.resize(pair_ij_.size() + lanes::kWidth * static_cast<size_t>(std::max(def_.threads, 1)));
      if (def_.threads > 1) index_body_pairs();
      ++rebuilds_;
      rebuild_failed_ = false;
    } catch (...) {
      rebuild_failed_ = true;
    }
  }
  if (rebuild_failed_) throw std::bad_alloc();
  // A pair's effective radius and mass are constants of the pair: two divisions once per
  // build instead of once per touching step.
  // Each thread its own pairs at the new cut.
  const TeamShare share = team_share();
  for (int p = share.p0; p < share.p1; ++p) {
    const auto [i, j] = pair_ij_[p];
    const double mi = m_[sub_body_[i]], mj = m_[sub_body_[j]];
    pair_star_[p] = {sub_r_[i] * sub_r_[j] / (sub_r_[i] + sub_r_[j]), mi * mj / (mi + mj)};
  }
#pragma omp barrier
}

void World::cut_team() {
  const int nb = n_bodies(), np = static_cast<int>(pair_ij_.size());
  const int nt = std::max(def_.threads, 1);
  // The team's cut (team_share): every phase gives a thread the same bodies, and the list's
  // pairs of those bodies as i (the list is in i order), so that the pairs a thread computes
  // are mostly its own bodies' and the lines it reads and writes stay in its core's caches.
  // The cut balances the step's cost as one thread's profile shares it out (docs/BENCHMARKS.md
  // §18): a listed pair's test 1, a touching pair's law 8 more (the flags of the last step:
  // the merge kept them), a body's kick, drift and walls 8.
  constexpr std::int64_t kListed = 1, kTouching = 8, kBody = 8;
  auto pair_cost = [&](int p) { return kListed + (pair_touch_[p] ? kTouching : 0); };
  std::vector<int>& own = body_pair_fill_;  // scratch: own[b] = the first pair of body b as i
  own.assign(static_cast<size_t>(nb) + 1, 0);
  for (const auto& ij : pair_ij_) ++own[sub_body_[ij.first] + 1];
  for (int b = 0; b < nb; ++b) own[b + 1] += own[b];
  std::int64_t total = kBody * nb;
  for (int p = 0; p < np; ++p) total += pair_cost(p);
  team_body_cut_.assign(static_cast<size_t>(nt) + 1, nb);
  team_pair_cut_.assign(static_cast<size_t>(nt) + 1, np);
  team_body_cut_[0] = team_pair_cut_[0] = 0;
  std::int64_t cost = 0;  // of the bodies before `next` and their pairs
  int next = 0;
  for (int k = 1; k < nt; ++k) {
    const std::int64_t target = total * k / nt;
    for (; next < nb && cost < target; ++next) {
      cost += kBody;
      for (int p = own[next]; p < own[next + 1]; ++p) cost += pair_cost(p);
    }
    team_body_cut_[k] = next;
    team_pair_cut_[k] = own[next];
  }
}

void World::index_body_pairs() {
  // Each body's pairs in pair order, tagged with its side: p * 2 (i) or p * 2 + 1 (j) — all of
  // them, or with team_adds_ only those it sums from the result slots. There a side of a pair
  // goes onto its body straight from the lanes when the pair lies in the first share of the
  // list (pair_forces' cut among the team) that has a pair of that body: the body's first
  // additions are then all that share's, in list order, made by one thread; the later shares'
  // go to the slots, which the body's own thread adds after the pairs' barrier in pair order —
  // the one thread's order of additions again. Only bodies at a cut between shares have any.
  const int nb = n_bodies(), np = static_cast<int>(pair_ij_.size());
  const int nt = std::max(def_.threads, 1);
  cut_team();
  auto summed = [&](int p, int side) { return !team_adds_ || (pair_slot_side_[p] >> side & 1); };
  if (team_adds_) {
    // Shares in order: a body's first share is the first to reach it.
    body_share_.assign(static_cast<size_t>(nb), -1);
    pair_slot_side_.resize(static_cast<size_t>(np));
    for (int t = 0; t < nt; ++t) {
      for (int p = team_pair_cut_[t]; p < team_pair_cut_[t + 1]; ++p) {
        char side = 0;
        for (const int k : {0, 1}) {
          int& first = body_share_[sub_body_[k == 0 ? pair_ij_[p].first : pair_ij_[p].second]];
          if (first < 0) first = t;
          if (first < t) side |= static_cast<char>(1 << k);
        }
        pair_slot_side_[p] = side;
      }
    }
    team_interface_.clear();
    for (int t = 1; t < nt; ++t) {
      for (int b = team_body_cut_[t]; b < team_body_cut_[t + 1]; ++b) {
        if (body_share_[b] >= 0 && body_share_[b] < t) team_interface_.push_back(b);
      }
    }
  }
  body_pair_begin_.assign(static_cast<size_t>(nb) + 1, 0);
  for (int p = 0; p < np; ++p) {
    if (summed(p, 0)) ++body_pair_begin_[sub_body_[pair_ij_[p].first] + 1];
    if (summed(p, 1)) ++body_pair_begin_[sub_body_[pair_ij_[p].second] + 1];
  }
  for (int b = 0; b < nb; ++b) body_pair_begin_[b + 1] += body_pair_begin_[b];
  body_pair_.resize(static_cast<size_t>(body_pair_begin_[nb]));
  body_pair_fill_.assign(body_pair_begin_.begin(), body_pair_begin_.end() - 1);
  for (int p = 0; p < np; ++p) {
    if (summed(p, 0)) body_pair_[body_pair_fill_[sub_body_[pair_ij_[p].first]]++] = 2 * p;
    if (summed(p, 1)) body_pair_[body_pair_fill_[sub_body_[pair_ij_[p].second]]++] = 2 * p + 1;
  }
}

void World::prefetch_interface() const {
  // This thread's bodies that an earlier share's pairs read and add onto (their lines then sit
  // in the other core's cache): the lines of those bodies that the kick and drift writes, asked
  // for writing all at once before it, so that they cross between the cores together instead of
  // one at a time as the stores reach them (docs/BENCHMARKS.md §19).
  auto write = [](const void* p) {
#if defined(__x86_64__) || defined(__i386__)
    asm volatile("prefetchw %0" : : "m"(*static_cast<const char*>(p)));  // a no-op where the processor lacks it
#else
    __builtin_prefetch(p, 1);
#endif
  };
  const TeamShare share = team_share();  // its bodies: a range of the list, which is in slot order
  const auto first = std::lower_bound(team_interface_.begin(), team_interface_.end(), share.b0);
  const auto last = std::lower_bound(first, team_interface_.end(), share.b1);
  for (auto it = first; it != last; ++it) {
    const int b = *it;
    write(&x_[b]);
    write(&v_[b]);
    write(&w_[b]);
    write(&f_[b]);
    write(&tau_[b]);
    for (int k = sub_begin_[b]; k < sub_begin_[b + 1]; ++k) write(&sub_x_[k]);
  }
}

World::TeamShare World::team_share() const {
  // Outside a team (or a team of one) everything; in a team the cut index_body_pairs made at
  // the last build (finalize makes the first; run_team refuses a team of another size).
  const int nb = n_bodies(), np = static_cast<int>(pair_ij_.size());
  const int nt = omp_get_num_threads(), t = omp_get_thread_num();
  if (nt == 1) return {0, nb, 0, n_subs(), 0, np};
  DEMCAL_ASSERT(team_body_cut_.size() == static_cast<size_t>(nt) + 1 && team_pair_cut_[nt] == np, "a cut for this team");
  const int b0 = team_body_cut_[t], b1 = team_body_cut_[t + 1];
  return {b0, b1, sub_begin_[b0], sub_begin_[b1], team_pair_cut_[t], team_pair_cut_[t + 1]};
}

lanes::Arrays World::lane_arrays() const {
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(PairResult) == 9 * sizeof(double) &&
                    sizeof(PairStar) == 2 * sizeof(double) &&
                    sizeof(std::pair<int, int>) == 2 * sizeof(int),
                "the lanes read these as plain arrays (lanes.h)");
  // The kernels write the histories and results through these: the world's own arrays.
  auto in = [](const auto& v) { return reinterpret_cast<const double*>(v.data()); };
  auto out = [](const auto& v) { return const_cast<double*>(reinterpret_cast<const double*>(v.data())); };
  lanes::Arrays a;
  a.sub_x = in(sub_x_);
  a.sub_r = sub_r_.data();
  a.sub_body = sub_body_.data();
  a.x = in(x_);
  a.v = in(v_);
  a.w = in(w_);
  a.single_sphere = single_sphere_.data();
  a.inv_I_min = inv_I_min_.data();
  a.species = species_.data();
  a.pair_ij = reinterpret_cast<const int*>(pair_ij_.data());
  a.pair_star = in(pair_star_);
  a.hist = const_cast<HistoryStore&>(pair_hist_).delta_t_data();
  a.result = out(pair_result_);
  a.law = lane_law_.data();
  a.n_species = static_cast<int>(def_.species.size());
  a.lever = static_cast<int>(def_.lever_arm);
  a.spheres = all_spheres_;
  a.prefetch = n_subs() >= kPrefetchFrom;
  a.dt = dt_;
  a.m = m_.data();
  a.wall_velocity = in(wall_velocity_);
  a.wall_law = wall_lane_law_.data();
  a.wall_hist = const_cast<HistoryStore&>(wall_hist_).delta_t_data();
  a.n_walls = n_walls();
  return a;
}

void World::pair_forces() {
  // One thread adds each touching pair's force and torques to its bodies as it goes; several
  // store them in the pair's result slot for gather_forces. Either way the additions happen in pair
  // order with the same operands, so the state is the same bits for every thread count.
  // With the lanes, a thread first tests its share of the list, then runs the law on its
  // touching pairs four at a time (the species pairs the lanes do not serve one at a time, into
  // their result slots); one thread alone has the lanes add onto the bodies in list order, or
  // adds the slots in pair order: the same operands in the same order again.
  const int np = static_cast<int>(pair_ij_.size());
  const int ns = static_cast<int>(def_.species.size());
  const LeverArm lever = def_.lever_arm;
  const double dt = dt_;
  const bool direct = def_.threads <= 1 && !pair_lanes_;
  auto touching = [&](int p) __attribute__((always_inline)) {  // the distance test; resets a pair that parted
    const auto [i, j] = pair_ij_[p];
    const double reach = sub_r_[i] + sub_r_[j];
    if ((sub_x_[i] - sub_x_[j]).squaredNorm() < reach * reach) return true;
    if (pair_touch_[p]) {
      pair_hist_.reset(p);
      pair_touch_[p] = 0;
    }
    return false;
  };
  auto law = [&](int p) __attribute__((always_inline)) {  // one touching pair
    const auto [i, j] = pair_ij_[p];
    const Vec3 d = sub_x_[i] - sub_x_[j];
    const double r_i = sub_r_[i], r_j = sub_r_[j];
    const double reach = r_i + r_j;
    const int bi = sub_body_[i], bj = sub_body_[j];
    const double dist = std::sqrt(d.squaredNorm());
    ContactGeometry g;
    g.n = d * (1.0 / dist);  // one division, not three
    g.delta = reach - dist;
    g.R_star = pair_star_[p].R_star;
    g.r_i = r_i;
    g.r_j = r_j;
    g.m_star = pair_star_[p].m_star;
    const Vec3 c = sub_x_[i] - (r_i - 0.5 * g.delta) * g.n;  // contact point
    const Vec3 arm_i = c - x_[bi], arm_j = c - x_[bj];
    g.v_rel = (v_[bi] + w_[bi].cross(arm_i)) - (v_[bj] + w_[bj].cross(arm_j));
    g.w_i = &w_[bi];
    g.w_j = &w_[bj];
    switch (lever) {
      case LeverArm::kCentreOfMass:
        g.lever_i = lever_to_centre(single_sphere_[bi], r_i, g.delta, arm_i);
        g.lever_j = lever_to_centre(single_sphere_[bj], r_j, g.delta, arm_j);
        break;
      case LeverArm::kSubSphereRadius:
        g.lever_i = r_i;
        g.lever_j = r_j;
        break;
      case LeverArm::kEffectiveRadius:
        g.lever_i = g.lever_j = g.R_star;
        break;
    }
    g.inv_I_i = inv_I_min_[bi];
    g.inv_I_j = inv_I_min_[bj];
    const int ci = species_[bi] * ns + species_[bj];
    if (pair_needs_I_roll_[ci]) {  // only the rolling rows that use it (epsd): three divisions
      const double a = I_mean_[bi] + m_[bi] * g.lever_i * g.lever_i;
      const double b = I_mean_[bj] + m_[bj] * g.lever_j * g.lever_j;
      g.I_roll = a * b / (a + b);
    }
    const ContactConstants& cc = pair_constants_[ci];
    ContactHistory h = pair_hist_.get(p);
    const ContactResult r = compute_contact(cc, g, h, dt);
    pair_hist_.set(p, h);
    const Vec3 torque_i = arm_i.cross(r.force) + r.torque_roll_i;
    const Vec3 torque_j = arm_j.cross(-r.force) + r.torque_roll_j;
    pair_touch_[p] = 1;
    if (direct) {
      add_pair_result(bi, bj, {r.force, torque_i, torque_j});
    } else {
      pair_result_[p] = {r.force, torque_i, torque_j};
    }
  };
  if (!pair_lanes_) {  // this thread's share of the list (outside a team: all of it)
    const TeamShare share = team_share();
    for (int p = share.p0; p < share.p1; ++p) {
      if (touching(p)) law(p);
    }
    return;
  }
  // The lanes: this thread's share [p0, p1) of the list, its touching pairs listed in
  // lane_pairs_[p0, p0 + n) (outside a team: all of it).
  const int t = omp_get_thread_num();
  const TeamShare share = team_share();
  const int p0 = share.p0, p1 = share.p1;
  // Each thread's list has room for its share and a group more (lane_pairs_ holds np + kWidth × threads).
  int* listed = lane_pairs_.data() + p0 + lanes::kWidth * t;
  int n = 0;
  if (lanes_all_) {  // every touching pair to the lanes: listed without a branch
    // The arrays in locals: a store through the char flags could alias the vectors' own pointers.
    const std::pair<int, int>* ij = pair_ij_.data();
    const double* r = sub_r_.data();
    const Vec3* x = sub_x_.data();
    char* touch = pair_touch_.data();
    for (int p = p0; p < p1; ++p) {
      const auto [i, j] = ij[p];
      const double reach = r[i] + r[j];
      const char touches = (x[i] - x[j]).squaredNorm() < reach * reach;
      // Met or parted (seldom): the flag is stored only when it changes, so that a line of
      // flags that another thread's sum reads stays shared; a parted pair's history is reset.
      if (touch[p] != touches) {
        if (touches == 0) pair_hist_.reset(p);
        touch[p] = touches;
      }
      listed[n] = p;
      n += touches;
    }
  } else {
    for (int p = p0; p < p1; ++p) {
      if (!touching(p)) continue;
      if (lane_ok_[species_[sub_body_[pair_ij_[p].first]] * ns + species_[sub_body_[pair_ij_[p].second]]]) {
        pair_touch_[p] = 1;
        listed[n++] = p;
      } else {
        law(p);  // sets the flag too
      }
    }
  }
  // Without result slots (one thread, every touching pair in the list) the lanes add each
  // group's results onto the bodies, lane after lane, as they go: the list's order.
  if (n > 0) {
    fill_last_group(listed, n);  // its extra lanes are not added
    lanes::Arrays a = lane_arrays();
    if (!results_in_slots_ || team_adds_) {
      a.f = reinterpret_cast<double*>(f_.data());
      a.tau = reinterpret_cast<double*>(tau_.data());
      if (team_adds_) a.slot_side = pair_slot_side_.data();
    }
    lanes_->pairs(a, listed, n);
  }
  if (def_.threads > 1 || !results_in_slots_) return;  // gather_forces adds them, or the lanes did
  for (int p = 0; p < np; ++p) {
    if (pair_touch_[p]) add_pair_result(sub_body_[pair_ij_[p].first], sub_body_[pair_ij_[p].second], pair_result_[p]);
  }
}

template <class OnTouch>
[[gnu::always_inline]] inline void World::touching_walls(int s, std::uint32_t touched, OnTouch&& on_touch) {
  // A history is not zero only where the sub-sphere touched the wall at the last step
  // (`touched`, its wall_touch_ bits then): only those are reset.
  const int nw = n_walls();
  const double r = sub_r_[s];
  const std::uint32_t near = wall_near_[s];
  for (int k = 0; k < nw; ++k) {
    const size_t h = static_cast<size_t>(s) * nw + k;  // the history's slot
    if (!(near & (1u << k))) {
      if (touched & (1u << k)) wall_hist_.reset(h);
      continue;
    }
    const WallHit hit = walls_[k].query(sub_x_[s]);
    if (hit.distance >= r || hit.distance <= -r) {
      if (touched & (1u << k)) wall_hist_.reset(h);
      continue;
    }
    on_touch(k, hit, h);
  }
}

void World::wall_forces_lanes() {
  // A thread's share of the sub-spheres: each one's walls queried and tested in wall order, the
  // touching ones listed; every kWallChunk contacts (at a sub-sphere's end) the lanes run them
  // and each sub-sphere sums its walls' results in wall order, as wall_forces does one by one.
  const int t = omp_get_thread_num();
  const TeamShare share = team_share();
  const int s0 = share.s0, s1 = share.s1;
  WallLanes& buf = wall_lanes_by_thread_[t];
  lanes::WallContact* listed = buf.contacts.data();
  const lanes::Arrays a = lane_arrays();
  int m = 0;
  auto flush = [&] {
    if (m == 0) return;
    lanes_->walls(a, listed, buf.out.data(), fill_last_group(listed, m));
    for (int q = 0; q < m;) {
      const int s = listed[q].sub;
      Vec3 F_sum = Vec3::Zero(), T_sum = Vec3::Zero();
      std::uint32_t touch = 0;
      for (; q < m && listed[q].sub == s; ++q) {
        const double* r = &buf.out[6 * q];
        F_sum += Vec3(r[0], r[1], r[2]);
        T_sum += Vec3(r[3], r[4], r[5]);
        touch |= 1u << listed[q].wall;
      }
      wall_force_[s] = F_sum;
      wall_torque_[s] = T_sum;
      wall_touch_[s] = touch;
    }
    m = 0;
  };
  for (int s = s0; s < s1; ++s) {
    const std::uint32_t near = wall_near_[s];
    const std::uint32_t touched = wall_touch_[s];
    if (near == 0 && touched == 0) continue;
    wall_touch_[s] = 0;  // until its contacts are summed
    touching_walls(s, touched, [&](int k, const WallHit& hit, size_t) {
      listed[m++] = {s, k, {hit.normal.x(), hit.normal.y(), hit.normal.z(), hit.distance}};
    });
    if (m >= kWallChunk) flush();
  }
  flush();
#pragma omp barrier
}

void World::wall_forces() {
  if (wall_lanes_) {
    wall_forces_lanes();
    return;
  }
  const int nw = n_walls();
  const bool lever_com = def_.lever_arm == LeverArm::kCentreOfMass;
  const double dt = dt_;
  const TeamShare share = team_share();
  for (int s = share.s0; s < share.s1; ++s) {
    Vec3 F_sum = Vec3::Zero(), T_sum = Vec3::Zero();
    std::uint32_t touch = 0;
    const int b = sub_body_[s];
    const double r = sub_r_[s];
    const std::uint32_t touched = wall_touch_[s];
    if (wall_near_[s] == 0 && touched == 0) continue;
    touching_walls(s, touched, [&](int k, const WallHit& hit, size_t slot) {
      ContactGeometry g;
      g.n = hit.normal;
      g.delta = r - hit.distance;
      g.R_star = r;
      g.r_i = r;
      g.r_j = 0.0;  // a wall
      g.m_star = m_[b];
      const Vec3 c = sub_x_[s] - (r - 0.5 * g.delta) * g.n;
      const Vec3 arm = c - x_[b];
      g.v_rel = v_[b] + w_[b].cross(arm) - walls_[k].velocity;
      g.w_i = &w_[b];
      g.w_j = &kWallOmega;
      g.lever_i = lever_com ? lever_to_centre(single_sphere_[b], r, g.delta, arm) : r;  // R* = r against a wall
      g.lever_j = 0.0;
      g.inv_I_i = inv_I_min_[b];
      g.inv_I_j = 0.0;
      g.I_roll = I_mean_[b] + m_[b] * g.lever_i * g.lever_i;
      const ContactConstants& cc = wall_constants_[species_[b] * nw + k];
      ContactHistory h = wall_hist_.get(slot);
      const ContactResult res = compute_contact(cc, g, h, dt);
      wall_hist_.set(slot, h);
      F_sum += res.force;
      T_sum += arm.cross(res.force) + res.torque_roll_i;
      touch |= 1u << k;
    });
    wall_force_[s] = F_sum;
    wall_torque_[s] = T_sum;
    wall_touch_[s] = touch;
  }
#pragma omp barrier
}

void World::add_wall_results() {
  const int nb = n_bodies();
  for (int b = 0; b < nb; ++b) add_walls_of(b, f_[b], tau_[b]);
}

void World::walls_and_kick() {
  if (all_spheres_) {
    walls_and_kick_spheres();
    return;
  }
  const int nb = n_bodies();
  for (int b = 0; b < nb; ++b) {
    add_walls_of(b, f_[b], tau_[b]);
    kick(b);
  }
}

void World::add_gravity() {
  const int nb = n_bodies();
  for (int b = 0; b < nb; ++b) {
    f_[b] = m_[b] * def_.gravity;
    tau_[b].setZero();
  }
}

void World::gather_forces(bool and_kick) {
  // Several threads: each body sums its own pairs' results in pair order, then its sub-spheres'
  // wall results in sub-sphere order, onto gravity — the additions one thread makes as it goes
  // (pair_forces, wall_forces), in the same order on every body, so the same bits. With
  // team_adds_ the lanes have added the body's first share of pairs onto gravity already, and
  // the body's list holds the rest (index_body_pairs).
  const TeamShare share = team_share();
  for (int b = share.b0; b < share.b1; ++b) {
    Vec3 f = team_adds_ ? f_[b] : Vec3(m_[b] * def_.gravity);
    Vec3 t = team_adds_ ? tau_[b] : Vec3::Zero();
    for (int k = body_pair_begin_[b]; k < body_pair_begin_[b + 1]; ++k) {
      const int e = body_pair_[k], p = e >> 1;
      if (!pair_touch_[p]) continue;
      const PairResult& r = pair_result_[p];
      if (e & 1) {
        f -= r.force;
        t += r.torque_j;
      } else {
        f += r.force;
        t += r.torque_i;
      }
    }
    add_walls_of(b, f, t);
    f_[b] = f;
    tau_[b] = t;
    if (and_kick) kick(b);
  }
}

void World::move_walls() {
  for (Wall& w : walls_) w.displacement += dt_ * w.velocity;
  for (int k = 0; k < n_walls(); ++k) wall_velocity_[k] = walls_[k].velocity;
  walls_past_skin_ = walls_moved_past_skin();
}

void World::step_team(std::exception_ptr& error, bool walls_for_next) {
  // Kick and drift, the skin check, pairs and walls, and each body's sum and second half kick
  // are shared out; only a neighbour rebuild runs on one thread. After the walls' barrier
  // nothing reads the clock or the walls until the next step's first barrier, so the master
  // advances them there while the team sums its bodies (and a thread that is done may start
  // the next step's kick and drift: its own bodies only).
#ifdef DEMCAL_PHASE_TIMES
  // bench/team_phases.sh: the time from mark to mark, per thread.
  PhaseTimes& times = phase_times_[static_cast<size_t>(omp_get_thread_num())];
  auto last = std::chrono::steady_clock::now();
  auto mark = [&](int phase) {
    const auto now = std::chrono::steady_clock::now();
    times.ns[phase] += std::chrono::duration<double, std::nano>(now - last).count();
    last = now;
  };
#else
  auto mark = [](int) {};
#endif
  if (team_adds_) prefetch_interface();
  const bool moved = kick_and_drift(true, team_adds_);
  mark(0);
  update_neighbours_team(moved, error);
  mark(1);
  if (error) return;  // set in the single construct, seen by every thread after its barrier
  pair_forces();
  mark(2);
  wall_forces();  // ends with a barrier
  mark(3);
#pragma omp master
  {
    time_ += dt_;
    ++steps_;
    if (walls_for_next) move_walls();
  }
  gather_forces(true);
  mark(4);
#ifdef DEMCAL_PHASE_TIMES
  if (++times.steps % 20000 == 0) {
    const TeamShare s = team_share();
    const double n = static_cast<double>(times.steps);
    std::fprintf(stderr,
                 "team phases: thread %d, %d bodies, %d listed pairs, ns per step: kick and drift %.0f, skin barrier %.0f, "
                 "pairs %.0f, walls %.0f, sum %.0f (%lld steps)\n",
                 omp_get_thread_num(), s.b1 - s.b0, s.p1 - s.p0, times.ns[0] / n, times.ns[1] / n, times.ns[2] / n,
                 times.ns[3] / n, times.ns[4] / n, static_cast<long long>(times.steps));
  }
#endif
}

void World::run_team(std::int64_t count) {
  move_walls();
  std::exception_ptr error;
  int team = def_.threads;
#pragma omp parallel num_threads(def_.threads)
  {
    // The list's shares that add onto the bodies were cut for def_.threads (index_body_pairs):
    // a smaller team (the runtime's thread limit) would race on them, so it takes no step.
    const bool whole = omp_get_num_threads() == def_.threads;
#pragma omp master
    team = omp_get_num_threads();
    for (std::int64_t k = 0; whole && k < count; ++k) {
      step_team(error, k + 1 < count);
      if (error) break;  // every thread threw (rebuild_neighbours): all leave together
    }
  }
  if (error) std::rethrow_exception(error);
  if (team != def_.threads) {
    throw SimulationError("asked for " + std::to_string(def_.threads) + " threads, the OpenMP runtime gave " +
                          std::to_string(team) + " (OMP_THREAD_LIMIT?)");
  }
}

void World::step() {
  DEMCAL_ASSERT(finalized_, "step before finalize");
  if (def_.threads > 1) {
    run_team(1);
    return;
  }
  move_walls();
  update_neighbours(kick_and_drift(true, true));
  pair_forces();
  wall_forces();
  walls_and_kick();
  time_ += dt_;
  ++steps_;
}

std::int64_t World::run_steps(std::int64_t n, double until) {
  DEMCAL_ASSERT(finalized_, "step before finalize");
  std::int64_t count = 0;  // the steps the loop takes: the clock advanced as step() advances it
  for (double t = time_; count < n && t < until; ++count) t += dt_;
  if (def_.threads > 1) {
    if (count > 0) run_team(count);
  } else {
    for (std::int64_t k = 0; k < count; ++k) step();
  }
  return count;
}

void World::run(double duration) {
  run_steps(std::llround(duration / dt_), std::numeric_limits<double>::infinity());
}

int World::bodies_touching_wall(int k) const {
  int count = 0;
  for (int b = 0; b < n_bodies(); ++b) {
    for (int s = sub_begin_[b]; s < sub_begin_[b + 1]; ++s) {
      if (wall_touch_[s] & (1u << k)) {
        ++count;
        break;
      }
    }
  }
  return count;
}

int World::n_touching_pairs() const {
  int c = 0;
  for (char t : pair_touch_) c += t ? 1 : 0;
  return c;
}

Energies World::energies(bool with_elastic) const {
  Energies e;
  for (const int b : body_slot_) {  // id order: the sums do not depend on the storage order
    e.kinetic_translation += 0.5 * m_[b] * v_[b].squaredNorm();
    e.kinetic_rotation += 0.5 * w_[b].dot(L_[b]);
    e.potential -= m_[b] * def_.gravity.dot(x_[b]);
  }
  if (!with_elastic) return e;
  const int ns = static_cast<int>(def_.species.size());
  for (size_t p = 0; p < pair_ij_.size(); ++p) {
    if (!pair_touch_[p]) continue;
    const auto [i, j] = pair_ij_[p];
    const double r_i = sub_r_[i], r_j = sub_r_[j];
    const double delta = r_i + r_j - (sub_x_[i] - sub_x_[j]).norm();
    if (delta <= 0) continue;
    const ContactConstants& cc = pair_constants_[species_[sub_body_[i]] * ns + species_[sub_body_[j]]];
    const ContactEnergy ce = contact_energy(cc, r_i, r_j, delta);
    e.elastic += ce.elastic;
    e.cohesion += ce.cohesion;
  }
  const int nw = n_walls();
  for (int s = 0; s < n_subs(); ++s) {
    for (int k = 0; k < nw; ++k) {
      const WallHit hit = walls_[k].query(sub_x_[s]);
      const double delta = sub_r_[s] - hit.distance;
      if (delta <= 0 || hit.distance <= -sub_r_[s]) continue;
      const ContactConstants& cc = wall_constants_[species_[sub_body_[s]] * nw + k];
      const ContactEnergy ce = contact_energy(cc, sub_r_[s], 0.0, delta);
      e.elastic += ce.elastic;
      e.cohesion += ce.cohesion;
    }
  }
  return e;
}

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t k = 0; k < bytes; ++k) {
      h ^= p[k];
      h *= 1099511628211ull;
    }
  };
  for (const int b : body_slot_) {  // id order
    mix(x_[b].data(), sizeof(double) * 3);
    mix(v_[b].data(), sizeof(double) * 3);
    mix(L_[b].data(), sizeof(double) * 3);
    mix(q_[b].coeffs().data(), sizeof(double) * 4);
  }
  return h;
}

}  // namespace demcal::dem
