// The DEM world: rigid bodies made of sub-spheres (a sphere is a body of one), walls, the
// contact law, and the step pipeline.
//
// Guarantees
//  - SI units throughout; the time step is never above the Rayleigh time of the smallest
//    sub-sphere (the critical step): a larger one is refused with a SimulationError at creation.
//  - One step is allocation-free except when the Verlet list is rebuilt and outgrows its
//    capacity (reserved generously at creation).
//  - Determinism: for the same WorldDef, bodies and inputs the state after n steps is
//    bit-identical for ANY thread count. Threads compute per-contact results into the
//    contact's own slot; each body then sums its own contacts in contact order (the sorted
//    (i, j) pair list), then its walls in sub-sphere order — the order in which one thread adds
//    them as it goes. See docs/architecture.md.
//  - Stable numbering: a body keeps the index add_body gave it, a sub-sphere its index in
//    add order, in every accessor. Internally bodies and their sub-spheres are stored in
//    spatial order (a Morton curve over the body centres, re-sorted at the first neighbour-list
//    rebuild after every `sort_interval` steps), so that a contact's two bodies, a body's
//    contacts and a thread's share of the pair list lie close in memory; the storage order is a
//    function of the state and the step count only, so it keeps the determinism above.
//
// Step pipeline (World::step): walls move → per body, half kick and drift (position,
// orientation, sub-sphere positions) → neighbour list update if any sub-sphere moved more than
// skin/2 → pair contacts → wall contacts → sum onto bodies (+ gravity) → half kick. With
// several threads one OpenMP team runs the whole step, every phase shared out (in a rebuild the
// re-sort, the history merge and the per-body index run on one thread).
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "dem/contact/geometry.h"
#include "dem/contact/lanes.h"
#include "dem/material.h"
#include "dem/math.h"
#include "dem/neighbour/cell_grid.h"
#include "dem/walls/wall.h"

namespace demcal::dem {

struct SpeciesDef {
  std::string name;
  int material = 0;  ///< index into WorldDef::materials
};

/// Symmetric interaction table: species × species, and species × wall material.
struct InteractionTable {
  int n_species = 0;
  int n_materials = 0;
  std::vector<InteractionDef> pair;  ///< n_species² entries, symmetric
  std::vector<InteractionDef> wall;  ///< n_species × n_materials entries

  void resize(int species, int materials);
  void set_pair(int a, int b, const InteractionDef& d);
  void set_wall(int species, int material, const InteractionDef& d);
  const InteractionDef& get_pair(int a, int b) const { return pair[a * n_species + b]; }
  const InteractionDef& get_wall(int s, int m) const { return wall[s * n_materials + m]; }
};

struct WorldDef {
  std::vector<MaterialDef> materials;
  std::vector<SpeciesDef> species;
  InteractionTable interactions;
  std::vector<WallDef> walls;
  Vec3 gravity = Vec3(0, 0, -9.81);  ///< (unit: m/s^2)
  double rayleigh_fraction = 0.2;    ///< dt = fraction × T_R when dt is 0 (unit: dimensionless)
  double dt = 0;                     ///< explicit time step, 0 = from rayleigh_fraction (unit: s)
  double skin = 0;                   ///< Verlet skin, 0 = half the smallest sub-sphere radius (unit: m)
  LeverArm lever_arm = LeverArm::kCentreOfMass;
  int threads = 1;
  int sort_interval = 1000;          ///< steps between spatial re-sorts of the storage, 0 = add order
  /// The commonest pair law four contacts at a time (dem/contact/lanes.h): the same bits as one
  /// at a time, so false only for the tests and benchmarks that compare the two.
  bool contact_lanes = true;
};

/// A rigid body about to be added: sub-spheres in the body frame, centred on the centre of mass,
/// whose axes are the principal axes.
struct BodyDef {
  int species = 0;
  Vec3 position = Vec3::Zero();               ///< centre of mass (unit: m)
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero();               ///< (unit: m/s)
  Vec3 omega = Vec3::Zero();                  ///< angular velocity, world frame (unit: rad/s)
  std::vector<Vec3> offsets{Vec3::Zero()};    ///< sub-sphere centres, body frame (unit: m)
  std::vector<double> radii;                  ///< sub-sphere radii (unit: m)
  double mass = 0;                            ///< (unit: kg)
  Vec3 inertia = Vec3::Zero();                ///< principal moments (unit: kg m^2)
};

/// A solid sphere as a body: m = ρ 4/3 π r³, I = 2/5 m r².
BodyDef sphere_body(int species, double radius, double density, const Vec3& position);

struct Energies {
  double kinetic_translation = 0;  ///< (unit: J)
  double kinetic_rotation = 0;     ///< (unit: J)
  double potential = 0;            ///< gravity, relative to z = 0 (unit: J)
  double elastic = 0;              ///< Hertz energy stored in contacts (unit: J)
  double cohesion = 0;             ///< sjkr cohesion potential of contacts, ≤ 0 (unit: J)
};

class World {
 public:
  explicit World(WorldDef def);

  int add_body(const BodyDef& b);
  /// Sizes all buffers, computes the time step (throws SimulationError above the critical
  /// step) and the first forces. Bodies cannot be added afterwards.
  void finalize();

  void step();
  void run(double duration);  ///< round(duration / dt) steps, through run_steps
  /// The loop `while (time() < until) step();` cut after `n` steps, the same steps and bits;
  /// with several threads one team runs them all, its two barriers per step the only
  /// synchronisation (step() opens a team per step). Returns the steps taken.
  std::int64_t run_steps(std::int64_t n, double until);

  // --- read access (hot arrays, index = body or sub-sphere) ---
  int n_bodies() const { return static_cast<int>(x_.size()); }
  int n_subs() const { return static_cast<int>(sub_body_.size()); }
  double time() const { return time_; }
  double dt() const { return dt_; }
  double rayleigh_time() const { return rayleigh_time_; }
  std::int64_t steps() const { return steps_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  const Vec3& position(int b) const { return x_[body_slot_[b]]; }
  const Vec3& velocity(int b) const { return v_[body_slot_[b]]; }
  const Vec3& omega(int b) const { return w_[body_slot_[b]]; }
  const Quat& orientation(int b) const { return q_[body_slot_[b]]; }
  const Vec3& force(int b) const { return f_[body_slot_[b]]; }
  double mass(int b) const { return m_[body_slot_[b]]; }
  int species_of(int b) const { return species_[body_slot_[b]]; }
  int sub_begin(int b) const { return id_sub_begin_[b]; }
  int sub_count(int b) const { return id_sub_begin_[b + 1] - id_sub_begin_[b]; }
  const Vec3& sub_position(int s) const { return sub_x_[sub_slot_[s]]; }
  double sub_radius(int s) const { return sub_r_[sub_slot_[s]]; }
  int sub_body(int s) const { return id_sub_body_[s]; }
  /// Sum of wall contact forces on sub-sphere s this step (zero when it touches no wall).
  Vec3 sub_wall_force(int s) const {
    const int t = sub_slot_[s];
    return wall_touch_[t] ? wall_force_[t] : Vec3::Zero();
  }
  const Vec3& angular_momentum(int b) const { return L_[body_slot_[b]]; }
  const Vec3& torque(int b) const { return tau_[body_slot_[b]]; }
  /// Spatial re-sorts of the storage so far (the first build's included), and where body b is
  /// stored now (for tests and diagnostics: the accessors above never need it).
  std::int64_t sorts() const { return sorts_; }
  int slot_of(int b) const { return body_slot_[b]; }
  /// A body's state by storage slot (0 ≤ slot < n_bodies()): for scans over every body whose
  /// result does not depend on the order, which then read the arrays front to back.
  const Vec3& position_at_slot(int slot) const { return x_[slot]; }
  const Vec3& velocity_at_slot(int slot) const { return v_[slot]; }
  Wall& wall(int k) { return walls_[k]; }
  const Wall& wall(int k) const { return walls_[k]; }
  int n_walls() const { return static_cast<int>(walls_.size()); }
  int wall_index(const std::string& name) const;  ///< −1 if absent
  /// Number of bodies with at least one sub-sphere touching wall k.
  int bodies_touching_wall(int k) const;
  int n_touching_pairs() const;
  /// Kinetic and potential energy; the Hertz elastic energy and the cohesion potential too when
  /// `with_elastic` (it queries every contact and every wall, so time series that do not need it
  /// leave it out). Without damping and friction the sum of all five fields is conserved.
  Energies energies(bool with_elastic = true) const;
  /// FNV-1a hash of every body's position, velocity, angular momentum and orientation bits.
  std::uint64_t state_hash() const;

  // --- write access for scenarios and tests ---
  void set_velocity(int b, const Vec3& v) { v_[body_slot_[b]] = v; }
  void set_omega(int b, const Vec3& w);
  void set_gravity(const Vec3& g) { def_.gravity = g; }
  /// Raised by another thread to stop a long run; checked by scenario loops.
  void set_stop_flag(const std::atomic<bool>* flag) { stop_ = flag; }
  bool stop_requested() const { return stop_ && stop_->load(std::memory_order_relaxed); }

  const WorldDef& def() const { return def_; }

 private:
  struct PairResult {         // what a touching pair does, for the threads' summation
    Vec3 force;              // on body of i (unit: N)
    Vec3 torque_i, torque_j; // about the bodies' centres of mass (unit: N m)
  };

  // The step's phases. Loops marked "shared" are OpenMP worksharing loops: inside the team of
  // step() or run_steps() each thread takes its share; called outside a team (finalize, one
  // thread) they run whole.
  void run_team(std::int64_t count);          // threads > 1: `count` steps in one team
  void step_team(std::exception_ptr& error, bool walls_for_next);  // the step's phases, run by every thread of the team
  void move_walls();                          // a step's wall motion, before its phases (one thread)
  bool kick_and_drift(bool check_skin, bool gravity);  // shared, per body: half kick, drift, skin test and forces reset to gravity if asked (no barrier)
  bool subs_moved_past_skin(int s0, int s1) const;  // a sub-sphere in [s0, s1) moved > skin/2 since the build
  void update_neighbours(bool moved);         // rebuild if a sub-sphere (`moved`) or a wall moved past skin/2
  bool walls_moved_past_skin() const;         // a wall moved > skin/2 since the last build
  void update_neighbours_team(bool moved, std::exception_ptr& error);  // the team decides and rebuilds together
  void rebuild_neighbours();                  // shared: wall masks, cell search, pair constants
  void index_body_pairs();                    // several threads: the team's cut, each body's pairs (or those it sums from slots), for gather_forces
  void cut_team();                            // index_body_pairs' first part: team_body_cut_, team_pair_cut_ (scratch: body_pair_fill_)
  struct TeamShare {  // a thread's bodies [b0, b1), their sub-spheres [s0, s1), the pairs [p0, p1) of its bodies as i
    int b0, b1, s0, s1, p0, p1;
  };
  TeamShare team_share() const;               // this thread's (everything outside a team)
  void sort_storage();
  void pair_forces();                         // shared, per pair (no barrier after it)
  void wall_forces();                         // shared, per sub-sphere
  /// Sub-sphere s against the walls near it, in wall order: on_touch(k, hit, history) for each
  /// it touches; the others' histories reset where it touched them at the last step (bits of
  /// `touched`).
  template <class OnTouch>
  void touching_walls(int s, std::uint32_t touched, OnTouch&& on_touch);
  void gather_forces(bool and_kick);          // several threads, shared per body: gravity + pairs + walls (no barrier: the team's end is one)
  void add_gravity();
  void kick(int b) {  // half a step of the force and torque onto body b's momenta
    const double h = 0.5 * dt_;
    v_[b] += (h * inv_m_[b]) * f_[b];
    L_[b] += h * tau_[b];
    update_omega(b);
  }
  void update_omega(int b) {  // ω = R I⁻¹ Rᵀ L; a sphere's I is isotropic
    if (single_sphere_[b]) {
      w_[b] = L_[b] * inv_I_[b].x();
    } else {
      update_omega_rigid(b);
    }
  }
  void update_omega_rigid(int b);
  void add_pair_result(int bi, int bj, const PairResult& r) {  // onto the two bodies, in this order
    f_[bi] += r.force;
    f_[bj] -= r.force;
    tau_[bi] += r.torque_i;
    tau_[bj] += r.torque_j;
  }
  void add_walls_of(int b, Vec3& f, Vec3& t) const {  // body b's sub-spheres' wall results onto f, t, in sub-sphere order
    for (int s = sub_begin_[b]; s < sub_begin_[b + 1]; ++s) {
      if (!wall_touch_[s]) continue;
      f += wall_force_[s];
      t += wall_torque_[s];
    }
  }
  void add_wall_results();  // every body's add_walls_of onto its force and torque
  void walls_and_kick();    // one thread: per body, add_wall_results' additions, then its half kick
  bool kick_and_drift_spheres(bool check_skin, bool gravity);  // the two above for a world of spheres
  void walls_and_kick_spheres();
  static constexpr int kLanes = 4;           // clumps turned together in rotate_bodies
  void rotate_bodies(const int* b, int n);    // n <= kLanes bodies' orientation updates in lockstep
  void compute_time_step();

  WorldDef def_;
  std::vector<ContactConstants> pair_constants_;  // n_species²
  std::vector<char> pair_needs_I_roll_;            // n_species²: its rolling row's uses_rolling_inertia
  std::vector<ContactConstants> wall_constants_;  // n_species × n_walls (wall's material)
  std::vector<lanes::LawConstants> lane_law_;      // n_species²: the lanes' constants
  std::vector<char> lane_ok_;                      // n_species²: the lanes serve this species pair
  bool lanes_all_ = false;                         // they serve every species pair
  std::vector<lanes::LawConstants> wall_lane_law_; // n_species × n_walls
  const lanes::Kernels* lanes_ = nullptr;          // the lanes' build; null: none
  bool pair_lanes_ = false;                        // pairs through the lanes (some species pair is served)
  bool wall_lanes_ = false;                        // walls through the lanes (every species and wall is served)
  bool results_in_slots_ = false;                  // pair results go to pair_result_ (see finalize)
  bool team_adds_ = false;                         // a team's lanes add onto the bodies (see index_body_pairs)
  bool all_spheres_ = false;                       // every body is one sphere: sub-sphere slot = body slot
  struct WallLanes {                               // a thread's wall contacts, a chunk at a time
    std::vector<lanes::WallContact> contacts;
    std::vector<double> out;
  };
  std::vector<WallLanes> wall_lanes_by_thread_;
  lanes::Arrays lane_arrays() const;               // the lanes' view of the arrays as they are now
  void wall_forces_lanes();                        // wall_forces through the lanes
  std::vector<Wall> walls_;

  // Body state (hot).
  std::vector<Vec3> x_, v_, w_, L_, f_, tau_;
  std::vector<Quat> q_;
  std::vector<Eigen::Matrix3d> R_;  // q_'s rotation matrix, set wherever q_ is (add, drift, sort)
  std::vector<double> m_, inv_m_;
  std::vector<Vec3> I_, inv_I_;  // principal moments and inverses
  std::vector<double> inv_I_min_, I_mean_;
  std::vector<int> species_, sub_begin_{0};
  std::vector<char> single_sphere_;  // body is one sphere at its centre of mass

  // Sub-sphere state (hot).
  std::vector<int> sub_body_;
  std::vector<double> sub_r_;
  std::vector<Vec3> sub_offset_, sub_x_, sub_x_built_;

  // Contacts: the Verlet list as structure of arrays, sorted by (i, j) of sub-sphere slots,
  // i < j. Every listed pair is tested each step (8 bytes of indices read); the constants R*, m* (16 bytes), the history (48
  // bytes) and the results (72) are touched only while the pair touches.
  std::vector<std::pair<int, int>> pair_ij_, candidates_;
  std::vector<char> pair_touch_, touch_scratch_;
  HistoryStore pair_hist_, hist_scratch_;
  struct PairStar {                      // constants of a listed pair, set at each build
    double R_star, m_star;               // r_i r_j / (r_i + r_j), m_i m_j / (m_i + m_j) (unit: m, kg)
  };
  std::vector<PairStar> pair_star_;
  std::vector<PairResult> pair_result_;  // written when results_in_slots_ (see pair_forces)
  std::vector<int> lane_pairs_;          // with the lanes: each thread's touching pairs, in its share's slots
  std::vector<int> body_pair_begin_, body_pair_, body_pair_fill_;  // threads > 1: per body, p * 2 + side
  std::vector<char> pair_slot_side_;      // team_adds_: per pair, bit 0 / 1: the i / j side goes to the result slot
  std::vector<int> body_share_;           // team_adds_, scratch of index_body_pairs: per body, the first share with a pair of it
  std::vector<int> team_body_cut_, team_pair_cut_;  // threads > 1: share t's first body and pair, t = 0..threads
  std::vector<int> team_interface_;  // team_adds_: the bodies a share before their own has pairs of, in slot order (index_body_pairs)
  void prefetch_interface() const;  // this thread's interface bodies' lines, for the kick and drift
  std::vector<char> moved_by_thread_;     // the team's skin check, one slot per thread
#ifdef DEMCAL_PHASE_TIMES
  struct alignas(64) PhaseTimes {  // one thread's time in each phase of a team's steps (unit: ns), summed; a line of its own
    double ns[5] = {0, 0, 0, 0, 0};  // kick and drift, skin barrier (and rebuild), pairs, walls (and their barrier), sum and half kick
    std::int64_t steps = 0;
  };
  std::vector<PhaseTimes> phase_times_;
#endif
  bool walls_past_skin_ = false;          // move_walls: a wall moved > skin/2 since the last build
  bool rebuild_failed_ = false;           // a shared part of the rebuild ran out of memory
  CellGrid grid_;
  HistoryStore wall_hist_;  // n_subs × n_walls
  std::vector<Vec3> wall_force_, wall_torque_;  // per sub-sphere, summed over walls
  std::vector<std::uint32_t> wall_touch_;       // per sub-sphere, bit k = touches wall k
  std::vector<std::uint32_t> wall_near_;        // per sub-sphere, bit k = within reach + skin at the last build
  std::vector<Vec3> wall_disp_built_;           // wall displacements at the last build
  std::vector<Vec3> wall_velocity_;             // the walls' velocities this step, for the lanes

  // Stable numbering (ids, in add order) against storage slots (spatial order).
  std::vector<int> body_slot_, body_id_;     // id → slot, slot → id
  std::vector<int> sub_slot_;                // sub-sphere id → slot
  std::vector<int> id_sub_begin_{0};         // body id → its first sub-sphere id
  std::vector<int> id_sub_body_;             // sub-sphere id → body id
  struct SortScratch {                       // reused by every re-sort: no allocation after the first
    std::vector<std::pair<std::uint64_t, int>> keys;
    std::vector<std::pair<int, int>> ij;
    std::vector<int> body_order, sub_order, sub_new;  // new slot → old slot; old sub slot → new
    std::vector<Vec3> vec3;
    std::vector<Quat> quat;
    std::vector<Eigen::Matrix3d> mat3;
    std::vector<double> real;
    std::vector<int> integer;
    std::vector<char> flag;
    std::vector<std::uint32_t> mask;
    HistoryStore hist;
  } sort_;

  double time_ = 0, dt_ = 0, rayleigh_time_ = 0, skin_ = 0;
  std::int64_t steps_ = 0, rebuilds_ = 0, sorts_ = 0, sorted_at_step_ = 0;
  bool finalized_ = false;
  const std::atomic<bool>* stop_ = nullptr;
};

}  // namespace demcal::dem
