// Angle-of-repose scenarios: the paper's lifting cylinder (and, sharing the same population,
// insertion and rest logic, the box with a lifted baffle).
//
// Protocol (cylinder_lift): N seeds are drawn (per species: count, template, volume ~ normal
// with the species' std, truncated at ±3 std, template scaled by (V/V_mean)^(1/3)), placed by
// random sequential addition without overlap (sub-sphere by sub-sphere) inside the tube's
// cross-section up to the height that gives `fill_fraction` — above the tube's rim if need be,
// so that they fall in — and released. Settling ends when every body is slower than `settle_speed`
// (after at least `settle_min_s`) or at `settle_max_s`. The tube is then lifted at `lift_speed`
// until its bottom rim is one particle diameter above the highest seed, and parked. The pile is
// at rest when every body has stayed slower than `rest_speed` for `rest_window_s` after the
// tube has cleared; a run that reaches `max_time_s` first reports settled = false. A lab's
// protocol can fix instead the height the tube's rim (the baffle's edge) ends at
// (`lift_end_height`) and the time it waits after the lift before measuring (`rest_time_s`).
// The pile is measured from `measure_azimuths` views (dem/measure/repose.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/body/particle_template.h"
#include "dem/measure/box_slope.h"
#include "dem/measure/repose.h"
#include "dem/measure/vtu_writer.h"
#include "dem/world.h"

namespace demcal::dem {

struct PopulationEntry {
  int species = 0;
  int count = 0;
  ParticleTemplate shape;          ///< at the mean volume
  double volume_std_fraction = 0;  ///< std of the seed volume / mean (unit: dimensionless)
};

enum class ContainerKind { kCylinder, kBox };

struct ReposeTestDef {
  WorldDef world;  ///< materials, species, interactions, numerics; walls are added here
  std::vector<PopulationEntry> population;
  ContainerKind container = ContainerKind::kCylinder;
  int container_material = 0;
  int plate_material = 0;
  double tube_inner_diameter = 0.054;  ///< (unit: m)
  double tube_height = 0.300;          ///< (unit: m)
  Vec3 box_size = Vec3(0.100, 0.060, 0.110);  ///< length (x), width (y), height (unit: m)
  double lift_speed = 0.020;           ///< (unit: m/s)
  double fill_fraction = 0.25;         ///< solid fraction of the insertion column (unit: dimensionless)
  double settle_min_s = 0.2, settle_max_s = 1.0;  ///< (unit: s)
  double settle_speed = 0.02;          ///< (unit: m/s)
  double rest_speed = 0.005;           ///< (unit: m/s)
  double rest_window_s = 0.1;          ///< (unit: s)
  double lift_end_height = 0;          ///< rim height above the plate that ends the lift; 0 = one particle diameter above the highest seed (unit: m)
  double rest_time_s = 0;              ///< fixed wait after the lift before measuring; 0 = until at rest (rest_speed for rest_window_s) (unit: s)
  int measure_azimuths = 16;           ///< views averaged into the pile's angle (dem::ReposeSettings::azimuths)
  double max_time_s = 10.0;            ///< (unit: s)
  double sample_interval_s = 0.01;     ///< time-series cadence (unit: s)
  std::uint64_t seed = 1;
  /// When not empty, these bodies are the initial state instead of a drawn population (e.g. a
  /// packing read from another engine's data file, for side-by-side runs).
  std::vector<BodyDef> initial_bodies;
};

struct TimeSample {
  double t;             ///< (unit: s)
  int phase;            ///< 0 settle, 1 lift, 2 rest
  double wall_z;        ///< lifted wall's displacement (unit: m)
  int plate_contacts;   ///< bodies touching the bottom plate
  int contacts;         ///< touching sub-sphere pairs
  double ke_trans, ke_rot, pe;  ///< (unit: J); pe = Σ m g (z − plate)
  double max_speed;     ///< fastest body (unit: m/s)
};

struct Progress {
  double t = 0;            ///< simulated (unit: s)
  double t_max = 0;        ///< time limit (unit: s)
  int phase = 0;
  std::int64_t steps = 0;
  double wall_s = 0;       ///< elapsed wall-clock (unit: s)
};

struct ReposeTestResult {
  ReposeMeasurement measurement;   ///< the pile on the plate, as the cylinder test measures it
  bool box = false;                ///< box_baffle: the angle is the slope left in the box
  BoxSlopeMeasurement box_slope;
  std::vector<TimeSample> series;
  PileSpheres pile;
  VtuPoints points;
  int n_bodies = 0, n_subs = 0;
  double dt = 0, rayleigh_time = 0;
  std::int64_t steps = 0, rebuilds = 0;
  double simulated_s = 0, settle_end_s = 0, lift_end_s = 0;
  bool settled = false;
  double wall_s = 0;                   ///< the whole run: insertion, set-up, steps, measurement (unit: s)
  double setup_s = 0;                  ///< of which the insertion and the world's set-up (unit: s)
  double sub_sphere_steps_per_s = 0;   ///< over wall_s
  int threads = 1;
  std::uint64_t state_hash = 0;
};

/// Draw the population and place it; returns the bodies in insertion order. Throws
/// SimulationError if the container cannot hold them at the requested fill fraction.
std::vector<BodyDef> insert_population(const ReposeTestDef& def);

ReposeTestResult run_repose_test(const ReposeTestDef& def,
                                 const std::function<void(const Progress&)>& progress = {},
                                 const std::atomic<bool>* stop = nullptr);

}  // namespace demcal::dem
