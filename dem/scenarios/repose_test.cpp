// Runs the angle-of-repose test as the paper set it up (section 3, Figure 7): see
// repose_test.h for the protocol. Everything random (sizes, orientations, insertion) comes from
// one Rng seeded by def.seed, drawn in a fixed order, so a seed fixes the initial state exactly.
#include "dem/scenarios/repose_test.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "dem/errors.h"
#include "dem/random.h"

namespace demcal::dem {

namespace {

struct Seed {
  int entry;
  double scale;
};

/// Spatial hash of placed bounding spheres for the insertion's overlap test. A cell keeps its
/// spheres' centres and radii itself, so a test reads the 27 cells' lists and no other array.
class InsertionHash {
 public:
  InsertionHash(double cell, size_t expected) : cell_(cell) { cells_.reserve(expected); }
  bool overlaps(const Vec3& p, double r, double gap) const {
    const auto [cx, cy, cz] = key(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(pack(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (const Placed& k : it->second) {
            const double reach = r + k.r + gap;
            if ((k.centre - p).squaredNorm() < reach * reach) return true;
          }
        }
    return false;
  }
  void add(const Vec3& p, double r) {
    const auto [cx, cy, cz] = key(p);
    cells_[pack(cx, cy, cz)].push_back({p, r});
  }

 private:
  struct Placed {
    Vec3 centre;
    double r;
  };
  std::tuple<long, long, long> key(const Vec3& p) const {
    return {static_cast<long>(std::floor(p.x() / cell_)), static_cast<long>(std::floor(p.y() / cell_)),
            static_cast<long>(std::floor(p.z() / cell_))};
  }
  static long long pack(long x, long y, long z) {
    return ((x + 1048576LL) << 42) | ((y + 1048576LL) << 21) | (z + 1048576LL);
  }
  double cell_;
  std::unordered_map<long long, std::vector<Placed>> cells_;
};

double plate_z() { return 0.0; }

}  // namespace

std::vector<BodyDef> insert_population(const ReposeTestDef& def) {
  Rng rng(def.seed);
  // 1. Sizes, drawn per species in population order.
  std::vector<Seed> seeds;
  double solid_volume = 0;
  for (int e = 0; e < static_cast<int>(def.population.size()); ++e) {
    const PopulationEntry& pe = def.population[e];
    for (int k = 0; k < pe.count; ++k) {
      double z = 0;
      if (pe.volume_std_fraction > 0) {
        do {
          z = rng.normal();
        } while (std::abs(z) > 3.0);
      }
      const double v_rel = std::max(0.05, 1.0 + pe.volume_std_fraction * z);
      const double s = std::cbrt(v_rel);
      seeds.push_back({e, s});
      solid_volume += pe.shape.volume * v_rel;
    }
  }
  // 2. Insertion order: a shuffle (Fisher–Yates), so mixtures start mixed.
  for (int k = static_cast<int>(seeds.size()) - 1; k > 0; --k) {
    const int j = static_cast<int>(rng.uniform() * (k + 1));
    std::swap(seeds[k], seeds[std::min(j, k)]);
  }
  // 3. Region and random sequential addition, tested sphere by sphere (a clump's bounding
  // sphere would waste most of the column for elongated seeds). The column rises above the
  // container when the seeds need it; they then fall in.
  double r_sub_max = 0;
  for (const PopulationEntry& pe : def.population) {
    for (double r : pe.shape.radii) r_sub_max = std::max(r_sub_max, r);
  }
  r_sub_max *= 1.0 + 3.0 * 0.33;  // largest scale a ±3 std draw can give
  const double gap = 0.02 * r_sub_max;
  const double area = def.container == ContainerKind::kCylinder
                          ? kPi * 0.25 * def.tube_inner_diameter * def.tube_inner_diameter
                          : def.box_size.x() * def.box_size.y();
  double top = plate_z() + solid_volume / (def.fill_fraction * area);
  InsertionHash hash(2.0 * r_sub_max + gap, seeds.size());
  std::vector<BodyDef> bodies;
  bodies.reserve(seeds.size());
  const int max_tries = 2000;
  for (const Seed& sd : seeds) {
    const PopulationEntry& pe = def.population[sd.entry];
    const double rb = sd.scale * pe.shape.bounding_radius();
    bool placed = false;
    for (int attempt = 0; attempt < 8 * max_tries && !placed; ++attempt) {
      if (attempt > 0 && attempt % max_tries == 0) top *= 1.15;  // too full: let the column grow
      Vec3 p;
      if (def.container == ContainerKind::kCylinder) {
        const double R = 0.5 * def.tube_inner_diameter - rb - gap;
        if (R <= 0) break;
        const double rho = R * std::sqrt(rng.uniform()), phi = 2 * kPi * rng.uniform();
        p = Vec3(rho * std::cos(phi), rho * std::sin(phi), rng.uniform(plate_z() + rb + gap, top - rb));
      } else {
        p = Vec3(rng.uniform(rb + gap, def.box_size.x() - rb - gap),
                 rng.uniform(rb + gap, def.box_size.y() - rb - gap),
                 rng.uniform(plate_z() + rb + gap, top - rb));
      }
      const Quat q = rng.rotation();
      const Eigen::Matrix3d R = q.toRotationMatrix();
      bool clash = false;
      for (size_t k = 0; k < pe.shape.radii.size() && !clash; ++k) {
        clash = hash.overlaps(p + sd.scale * (R * pe.shape.offsets[k]), sd.scale * pe.shape.radii[k], gap);
      }
      if (clash) continue;
      for (size_t k = 0; k < pe.shape.radii.size(); ++k) {
        hash.add(p + sd.scale * (R * pe.shape.offsets[k]), sd.scale * pe.shape.radii[k]);
      }
      const MaterialDef& mat = def.world.materials[def.world.species[pe.species].material];
      bodies.push_back(make_body(pe.shape, pe.species, sd.scale, mat.density, p, q));
      placed = true;
    }
    if (!placed) {
      std::ostringstream msg;
      msg << "could not place seed " << bodies.size() + 1 << " of " << seeds.size()
          << " without overlap in the container; lower the seed count or container.fill_fraction";
      throw SimulationError(msg.str());
    }
  }
  return bodies;
}

ReposeTestResult run_repose_test(const ReposeTestDef& def,
                                 const std::function<void(const Progress&)>& progress,
                                 const std::atomic<bool>* stop) {
  const auto wall_start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };

  WorldDef wd = def.world;
  WallDef plate;
  plate.name = "plate";
  plate.kind = WallKind::kPlane;
  plate.material = def.plate_material;
  plate.origin = Vec3(0, 0, plate_z());
  wd.walls.insert(wd.walls.begin(), plate);
  std::string lifted;
  if (def.container == ContainerKind::kCylinder) {
    WallDef tube;
    tube.name = "tube";
    tube.kind = WallKind::kCylinderTube;
    tube.material = def.container_material;
    tube.origin = Vec3(0, 0, plate_z());
    tube.radius = 0.5 * def.tube_inner_diameter;
    tube.height = def.tube_height;
    wd.walls.push_back(tube);
    lifted = "tube";
  } else {
    // The box stands on the plate, which is its floor; its +x side is the baffle.
    std::vector<WallDef> box = make_box_walls(Vec3(0, 0, plate_z()), def.box_size,
                                              def.container_material, 1);
    wd.walls.insert(wd.walls.end(), box.begin() + 1, box.end());
    lifted = "baffle";
  }

  World world(wd);
  for (const BodyDef& b : def.initial_bodies.empty() ? insert_population(def) : def.initial_bodies) {
    world.add_body(b);
  }
  world.finalize();
  const double setup_s = elapsed();
  world.set_stop_flag(stop);
  const int plate_k = world.wall_index("plate");
  const int lift_k = world.wall_index(lifted);

  ReposeTestResult res;
  res.n_bodies = world.n_bodies();
  res.n_subs = world.n_subs();
  res.dt = world.dt();
  res.rayleigh_time = world.rayleigh_time();
  res.threads = wd.threads;

  double d_max = 0;
  for (int s = 0; s < world.n_subs(); ++s) d_max = std::max(d_max, 2 * world.sub_radius(s));

  const auto sample_every =
      std::max<std::int64_t>(1, std::llround(def.sample_interval_s / world.dt()));
  int phase = 0;
  double rest_since = -1;
  auto max_speed = [&] {
    double v2 = 0;
    for (int s = 0; s < world.n_bodies(); ++s) v2 = std::max(v2, world.velocity_at_slot(s).squaredNorm());
    return std::sqrt(v2);
  };
  auto highest_top = [&] {
    double z = -1e300;
    for (int s = 0; s < world.n_subs(); ++s) z = std::max(z, world.sub_position(s).z() + world.sub_radius(s));
    return z;
  };
  auto record = [&](double v_max) {
    TimeSample ts{};
    ts.t = world.time();
    ts.phase = phase;
    ts.wall_z = world.wall(lift_k).displacement.z();
    ts.plate_contacts = world.bodies_touching_wall(plate_k);
    ts.contacts = world.n_touching_pairs();
    double ke_t = 0, pe = 0;
    for (int b = 0; b < world.n_bodies(); ++b) {
      ke_t += 0.5 * world.mass(b) * world.velocity(b).squaredNorm();
      pe += world.mass(b) * 9.81 * (world.position(b).z() - plate_z());
    }
    ts.ke_trans = ke_t;
    ts.ke_rot = world.energies(false).kinetic_rotation;
    ts.pe = pe;
    ts.max_speed = v_max;
    res.series.push_back(ts);
  };

  // Numerical faults — a position or velocity that is not finite, a body far outside the test's
  // domain, a speed no pile reaches (an energy blow-up) — are found within kFaultCheckSteps
  // steps and end the run with what and where. Reading the state changes nothing.
  constexpr std::int64_t kFaultCheckSteps = 10;
  constexpr double kMaxSpeed = 50.0;  // m/s; a seed dropped from 1 m reaches 4.4 m/s
  const double domain = 20.0 * std::max({def.tube_inner_diameter, def.tube_height, def.box_size.maxCoeff(), 0.05});
  auto fault = [&](const Vec3& x, const Vec3& v) -> const char* {
    if (!x.allFinite() || !v.allFinite()) return "has a position or velocity that is not finite (NaN or Inf)";
    if (std::abs(x.x()) > domain || std::abs(x.y()) > domain || x.z() < plate_z() - 0.1 * domain ||
        x.z() > plate_z() + domain) {
      return "left the domain of the test";
    }
    if (v.squaredNorm() > kMaxSpeed * kMaxSpeed) return "moves faster than 50 m/s (the energy blew up)";
    return nullptr;
  };
  auto check_state = [&] {
    // In storage order (the arrays front to back); only where a body is at fault, again by body
    // number, so that the message names the first one.
    bool any = false;
    for (int s = 0; s < world.n_bodies() && !any; ++s) any = fault(world.position_at_slot(s), world.velocity_at_slot(s)) != nullptr;
    if (!any) return;
    for (int b = 0; b < world.n_bodies(); ++b) {
      const Vec3& x = world.position(b);
      const Vec3& v = world.velocity(b);
      if (const char* what = fault(x, v)) {
        std::ostringstream msg;
        msg << "numerical fault at t = " << world.time() << " s (step " << world.steps() << "): body " << b
            << " (species " << world.species_of(b) << ") " << what << "; position (" << x.x() << ", " << x.y()
            << ", " << x.z() << ") m, velocity (" << v.x() << ", " << v.y() << ", " << v.z()
            << ") m/s; a smaller time.rayleigh_fraction or overlap-free initial positions avoid it";
        throw SimulationError(msg.str());
      }
    }
  };

  record(max_speed());
  double next_progress = 1.0;
  while (world.time() < def.max_time_s) {
    // Up to the next fault check or sample, whichever comes first: the steps of one at a time.
    const std::int64_t s = world.steps();
    world.run_steps(std::min(kFaultCheckSteps - s % kFaultCheckSteps, sample_every - s % sample_every), def.max_time_s);
    if (world.steps() % kFaultCheckSteps == 0) check_state();
    if (world.steps() % sample_every != 0) continue;
    if (world.stop_requested()) throw Cancelled();
    const double v_max = max_speed();
    const double t = world.time();
    if (phase == 0) {
      if ((t >= def.settle_min_s && v_max < def.settle_speed) || t >= def.settle_max_s) {
        phase = 1;
        res.settle_end_s = t;
        world.wall(lift_k).velocity = Vec3(0, 0, def.lift_speed);
      }
    } else if (phase == 1) {
      const double rim = world.wall(lift_k).displacement.z();
      const bool cleared = def.lift_end_height > 0 ? rim >= def.lift_end_height : rim > highest_top() + d_max;
      if (cleared) {
        phase = 2;
        res.lift_end_s = t;
        world.wall(lift_k).velocity = Vec3::Zero();
      }
    }
    if (phase == 2) {
      if (v_max < def.rest_speed) {
        if (rest_since < 0) rest_since = t;
      } else {
        rest_since = -1;
      }
    }
    record(v_max);
    if (progress && elapsed() >= next_progress) {
      next_progress = elapsed() + 1.0;
      progress({t, def.max_time_s, phase, world.steps(), elapsed()});
    }
    const bool rested = def.rest_time_s > 0 ? t - res.lift_end_s >= def.rest_time_s
                                            : rest_since >= 0 && t - rest_since >= def.rest_window_s;
    if (phase == 2 && rested) {
      res.settled = true;
      break;
    }
  }

  res.steps = world.steps();
  res.rebuilds = world.rebuilds();
  res.simulated_s = world.time();
  res.wall_s = elapsed();
  res.setup_s = setup_s;
  res.sub_sphere_steps_per_s = res.wall_s > 0 ? double(res.n_subs) * res.steps / res.wall_s : 0;
  res.state_hash = world.state_hash();
  for (int s = 0; s < world.n_subs(); ++s) {
    res.pile.center.push_back(world.sub_position(s));
    res.pile.radius.push_back(world.sub_radius(s));
    res.pile.body.push_back(world.sub_body(s));
    res.points.position.push_back(world.sub_position(s));
    res.points.radius.push_back(world.sub_radius(s));
    res.points.body.push_back(world.sub_body(s));
    res.points.species.push_back(world.species_of(world.sub_body(s)));
    res.points.velocity.push_back(world.velocity(world.sub_body(s)));
  }
  ReposeSettings rs;
  rs.plate_z = plate_z();
  rs.azimuths = def.measure_azimuths;
  res.measurement = measure_repose(res.pile, rs);
  if (def.container == ContainerKind::kBox) {
    res.box = true;
    res.box_slope = measure_box_slope(res.pile, def.box_size.x(), def.box_size.y(), plate_z());
  }
  if (progress) progress({world.time(), def.max_time_s, phase, world.steps(), elapsed()});
  return res;
}

}  // namespace demcal::dem
