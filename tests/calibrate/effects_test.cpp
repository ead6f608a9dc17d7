// The structural candidate effects of the closing loop (calibrate/effects): seed-seed friction,
// restitution (seeds, each wall material), cohesion (seeds, each wall material), the stiffness
// scale and the clump resolution. Each one, applied to a job of the paper's data set, changes
// exactly the fields it names in the canonical job document and nothing else, stays inside its
// stated physical range, and changes a small DEM case the way its physics says: the Coulomb
// impulse ratio of an oblique seed-seed impact is μ_s, a head-on impact returns e, a drop on the
// plate rebounds to e² h, cohesion holds two touching seeds and sinks one into the plate by the
// sjkr force balance, the Hertz contact time goes as E*^(−2/5), a flat horse-tooth touches the
// plate with every sub-sphere. Each DEM case is one or two bodies for a fraction of a second.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include "calibrate/data/measured.h"
#include "calibrate/effects/effect.h"
#include "calibrate/io/simulate_job.h"
#include "calibrate/simulators/dem_simulator.h"
#include "dem/body/particle_template.h"
#include "dem/contact/normal_hertz.h"
#include "dem/errors.h"
#include "dem/shapes/seed_shapes.h"
#include "dem/verify/single_body.h"
#include "dem/world.h"

namespace demcal::calib {
namespace {

using nlohmann::json;

constexpr double kG = 9.81;          // (unit: m/s^2)
constexpr double kStiffness = 0.01;  // the quick profiles' scale, as the closing-loop examples run

const MeasuredDataSet& paper() {
  static const MeasuredDataSet data = [] {
    std::ifstream in("examples/paper/paper-maize-2020.json");
    return parse_measured_data(json::parse(in), "paper");
  }();
  return data;
}

const DemSimulator& simulator() {
  static const DemSimulator sim = [] {
    DemSettings s;
    s.stiffness_scale = kStiffness;
    return DemSimulator(paper(), s, nullptr);
  }();
  return sim;
}

/// The job of one experiment with the given effects on (every rolling coefficient 0.1).
io::SimulateJob job_with(const std::string& experiment, const std::map<std::string, double>& effects = {}) {
  ParamValues p;
  for (const std::string& name : pair_names()) p[name] = 0.1;
  return simulator().job_for({experiment, p, 0, effects});
}

Effect effect(const std::string& name) {
  return find_effect(paper().raw, name, "effect", "cdt", kStiffness);
}

/// The leaves of the canonical document that differ between two jobs, with their new values.
std::map<std::string, json> changed_leaves(const io::SimulateJob& before, const io::SimulateJob& after) {
  const json a = io::encode_simulate_job(before).flatten(), b = io::encode_simulate_job(after).flatten();
  std::map<std::string, json> out;
  for (auto it = b.begin(); it != b.end(); ++it) {
    if (!a.contains(it.key()) || a[it.key()] != it.value()) out[it.key()] = it.value();
  }
  for (auto it = a.begin(); it != a.end(); ++it) {
    if (!b.contains(it.key())) out[it.key()] = nullptr;
  }
  return out;
}

/// The leaves `key` of every seed-seed pair entry, or of every wall entry on `material`.
std::set<std::string> pair_leaves(const io::SimulateJob& job, const std::string& key) {
  std::set<std::string> out;
  const json doc = io::encode_simulate_job(job);
  for (size_t i = 0; i < doc["interactions"]["pairs"].size(); ++i) {
    out.insert("/interactions/pairs/" + std::to_string(i) + "/" + key);
  }
  return out;
}
std::set<std::string> wall_leaves(const io::SimulateJob& job, const std::string& key, const std::string& material) {
  std::set<std::string> out;
  const json doc = io::encode_simulate_job(job);
  for (size_t i = 0; i < doc["interactions"]["walls"].size(); ++i) {
    if (doc["interactions"]["walls"][i]["material"] == material) {
      out.insert("/interactions/walls/" + std::to_string(i) + "/" + key);
    }
  }
  return out;
}

struct Expectation {
  std::string effect, experiment;
  std::function<std::set<std::string>(const io::SimulateJob&)> leaves;  ///< what it may change
};

/// The new candidates, each with an experiment where it acts and the leaves it must change.
std::vector<Expectation> expectations() {
  return {
      {"seed_friction", "MIX-Al", [](const auto& j) { return pair_leaves(j, "static_friction"); }},
      {"seed_restitution", "MIX-Al", [](const auto& j) { return pair_leaves(j, "restitution"); }},
      {"wall_restitution:aluminum", "MIX-Al", [](const auto& j) { return wall_leaves(j, "restitution", "aluminum"); }},
      {"wall_restitution:organic_glass", "MIX-Glass",
       [](const auto& j) { return wall_leaves(j, "restitution", "organic_glass"); }},
      {"cohesion", "MIX-Al", [](const auto& j) { return pair_leaves(j, "cohesion_energy_density_j_m3"); }},
      {"wall_cohesion:aluminum", "MIX-Al",
       [](const auto& j) { return wall_leaves(j, "cohesion_energy_density_j_m3", "aluminum"); }},
      {"wall_cohesion:organic_glass", "MIX-Glass",
       [](const auto& j) { return wall_leaves(j, "cohesion_energy_density_j_m3", "organic_glass"); }},
      {"stiffness_scale", "MIX-Al", [](const auto&) { return std::set<std::string>{"/time/stiffness_scale"}; }},
      {"clump_spheres:horse_tooth", "MIX-Al",
       [](const auto&) { return std::set<std::string>{"/species/HT/shape/n_spheres"}; }},
      {"clump_spheres:spherical_cone", "MIX-Al",
       [](const auto&) { return std::set<std::string>{"/species/SC/shape/n_spheres"}; }},
  };
}

TEST(StructuralEffects, RangesAreThePhysicalOnesAndHoldTheDeclaredValue) {
  struct Range {
    std::string name;
    double off, lo, hi;  ///< declared value (data set, runs' scale, paper's counts) and the stated range
  };
  const json& inter = paper().raw["interactions"];
  const std::vector<Range> ranges = {
      {"seed_friction", inter["maize-maize"]["static_friction"].get<double>(), 0.1, 0.6},
      {"seed_restitution", inter["maize-maize"]["restitution"].get<double>(), 0.2, 0.8},
      {"wall_restitution:aluminum", inter["maize-aluminum"]["restitution"].get<double>(), 0.2, 0.8},
      {"wall_restitution:organic_glass", inter["maize-organic_glass"]["restitution"].get<double>(), 0.2, 0.8},
      {"cohesion", 0.0, 0.0, 1e5},
      {"wall_cohesion:aluminum", 0.0, 0.0, 1e5},
      {"wall_cohesion:organic_glass", 0.0, 0.0, 1e5},
      {"stiffness_scale", kStiffness, 0.01, 1.0},
      {"clump_spheres:horse_tooth", paper().raw["shapes"]["horse_tooth"]["sub_spheres_in_paper_model"].get<double>(), 8,
       22},
      {"clump_spheres:spherical_cone",
       paper().raw["shapes"]["spherical_cone"]["sub_spheres_in_paper_model"].get<double>(), 2, 9},
  };
  for (const Range& r : ranges) {
    const Effect e = effect(r.name);
    EXPECT_EQ(e.off, r.off) << r.name;
    EXPECT_EQ(e.lo, r.lo) << r.name;
    EXPECT_EQ(e.hi, r.hi) << r.name;
    EXPECT_GT(e.step, 0.0) << r.name;
    // The closing loop's signature point (diagnose.cpp: off + step, or off − step at the top).
    const double q1 = e.off + e.step <= e.hi ? e.off + e.step : e.off - e.step;
    EXPECT_GE(q1, e.lo) << r.name;
    EXPECT_LE(q1, e.hi) << r.name;
    EXPECT_FALSE(e.verification.empty()) << r.name;
    EXPECT_FALSE(e.description.empty()) << r.name;
  }
  // The stiffness effect is absent at the runs' own scale, whatever it is.
  EXPECT_EQ(find_effect(paper().raw, "stiffness_scale", "effect", "cdt", 1.0).off, 1.0);
  EXPECT_EQ(find_effect(paper().raw, "stiffness_scale", "effect", "cdt", 1.0).step, 0.5);
  EXPECT_EQ(find_effect(paper().raw, "stiffness_scale", "effect", "cdt", 0.001).lo, 0.001);
}

TEST(StructuralEffects, AClumpEffectOnlyForAShapeSomePileHolds) {
  // The synthetic sets (examples/diagnose) pile spheres and spherical cones only.
  std::ifstream in("examples/diagnose/data-none.json");
  std::set<std::string> names;
  for (const Effect& e : effects_for(json::parse(in), "cdt", kStiffness)) names.insert(e.name);
  EXPECT_TRUE(names.count("clump_spheres:spherical_cone"));
  EXPECT_FALSE(names.count("clump_spheres:horse_tooth"));
  for (const std::string name : {"seed_friction", "seed_restitution", "wall_restitution:aluminum",
                                 "wall_cohesion:organic_glass", "stiffness_scale"}) {
    EXPECT_TRUE(names.count(name)) << name;
  }
}

TEST(StructuralEffects, EachChangesExactlyItsFields) {
  for (const Expectation& x : expectations()) {
    const Effect e = effect(x.effect);
    const io::SimulateJob base = job_with(x.experiment);
    for (double value : {e.lo, e.hi, e.off + e.step <= e.hi ? e.off + e.step : e.off - e.step}) {
      if (value == e.off) continue;
      const io::SimulateJob on = job_with(x.experiment, {{x.effect, value}});
      io::check_simulate_job(on);  // inside the codec's bounds too
      EXPECT_NO_THROW(io::parse_simulate_job(io::encode_simulate_job(on))) << x.effect << " = " << value;
      const std::map<std::string, json> changed = changed_leaves(base, on);
      std::set<std::string> keys;
      for (const auto& [k, v] : changed) keys.insert(k);
      EXPECT_EQ(keys, x.leaves(base)) << x.effect << " = " << value;
      const bool whole = x.effect.rfind("clump_spheres:", 0) == 0;
      for (const auto& [k, v] : changed) {
        ASSERT_TRUE(v.is_number()) << k;
        EXPECT_EQ(v.get<double>(), whole ? std::round(value) : value) << x.effect << " " << k;
      }
    }
  }
}

TEST(StructuralEffects, AWallEffectLeavesExperimentsOnAnotherMaterialAlone) {
  const io::SimulateJob base = job_with("MIX-Al");
  for (const std::string name : {"wall_restitution:organic_glass", "wall_cohesion:organic_glass"}) {
    EXPECT_TRUE(changed_leaves(base, job_with("MIX-Al", {{name, 0.5 * (effect(name).lo + effect(name).hi)}})).empty())
        << name;
  }
  // The seed cohesion stays off the walls, the wall cohesion off the seed pairs.
  const io::SimulateJob seeds = job_with("S-Al", {{"cohesion", 3e4}}), walls = job_with("S-Al", {{"wall_cohesion:aluminum", 3e4}});
  const int al = seeds.def.container_material;
  EXPECT_EQ(seeds.def.world.interactions.get_wall(0, al).get("cohesion.k"), 0.0);
  EXPECT_EQ(seeds.def.world.interactions.get_pair(0, 0).get("cohesion.k"), 3e4);
  EXPECT_EQ(walls.def.world.interactions.get_pair(0, 0).get("cohesion.k"), 0.0);
  EXPECT_EQ(walls.def.world.interactions.get_wall(0, al).get("cohesion.k"), 3e4);
}

// --- small DEM cases -------------------------------------------------------------------------

/// The world of a job without its container: the run's materials (stiffness scale applied),
/// species and interactions, a plane of the plate's material at z = 0 when `plate`.
dem::WorldDef bare_world(const io::SimulateJob& job, bool plate, const dem::Vec3& gravity, double rayleigh_fraction) {
  io::SimulateJob j = job;
  for (io::SpeciesSpec& sp : j.species) sp.count = 0;  // no population: templates are not built
  dem::WorldDef w = j.run_def().world;
  w.walls.clear();
  if (plate) {
    dem::WallDef p;
    p.name = "plate";
    p.kind = dem::WallKind::kPlane;
    p.material = job.def.plate_material;
    w.walls.push_back(p);
  }
  w.gravity = gravity;
  w.rayleigh_fraction = rayleigh_fraction;
  return w;
}

/// The S species (a sphere) of S-Al: index 0, its radius and material.
struct Seed {
  double radius, density;
  dem::MaterialDef material;
};
Seed s_seed(const io::SimulateJob& job) {
  const dem::WorldDef w = bare_world(job, false, dem::Vec3::Zero(), 0.2);
  const dem::MaterialDef& m = w.materials[job.species[0].material];
  return {0.5 * job.species[0].shape.diameter, m.density, m};
}

/// Two S seeds meet along x at relative speed v_n, the second spinning about z at ω; returns the
/// impulse on the first seed: normal (along x) and tangential (from its spin change: a central
/// normal force makes no torque, so I Δω / r is the friction impulse whatever the normal turns),
/// and the relative normal speed after. Rolling friction is off (no torque on the spins). A
/// spinning impact runs at e = 0.98, as Chung & Ooi's test 4 does: with the declared e = 0.37 the
/// tangential damper γ_t v_t of a 1 m/s slip is comparable to the Coulomb cap, and the Mindlin
/// rule that resets the spring with the damper part removed leaves some steps under the cap
/// (J_t / J_n 3 % under μ_s at 0.05 T_R, 1.5–2 % at 0.01 T_R): a property of the tangential law,
/// not of the effect, which this case is about.
struct Impulses {
  double normal, tangential, v_rel_out;
};
Impulses seed_impact(io::SimulateJob job, double v_n, double omega) {
  const Seed s = s_seed(job);
  io::set_parameter(job, "interactions.*-*.rolling.mu_r", 0.0);
  if (omega != 0.0) io::set_parameter(job, "interactions.*-*.damping.restitution", 0.98);
  dem::World w(bare_world(job, false, dem::Vec3::Zero(), 0.05));
  const double gap = 2.0 * s.radius + 1e-5;
  dem::BodyDef a = dem::sphere_body(0, s.radius, s.density, dem::Vec3(0, 0, 0));
  dem::BodyDef b = dem::sphere_body(0, s.radius, s.density, dem::Vec3(gap, 0, 0));
  b.velocity = dem::Vec3(-v_n, 0, 0);
  b.omega = dem::Vec3(0, 0, omega);
  w.add_body(a);
  w.add_body(b);
  w.finalize();
  while (w.time() < 0.05 && (w.position(1) - w.position(0)).norm() < gap + 1e-6) w.step();
  const double m = w.mass(0), I = 0.4 * m * s.radius * s.radius;
  const dem::Vec3 dp = m * w.velocity(0);
  const double J_t = I * std::abs(w.omega(0).z()) / s.radius;
  return {std::sqrt(std::max(0.0, dp.squaredNorm() - J_t * J_t)), J_t, (w.velocity(1) - w.velocity(0)).x()};
}

TEST(StructuralEffectsDem, SeedFrictionIsTheCoulombImpulseRatioOfASlidingImpact) {
  // Gross sliding throughout: the contact's slip (10 v_n from the spin) exceeds what friction can
  // take away, 3.5 μ (1 + e) v_n ≤ 4.2 v_n (μ ≤ 0.6, e = 0.98), so J_t = μ J_n (rigid-body Coulomb
  // impulse). Tolerance: the oblique-impact contract of docs/verification.md (2 %), which covers
  // the lever arm r − δ/2 (δ_max / 2r < 1 % here).
  constexpr double kVn = 0.1;  // (unit: m/s)
  const double omega = 10.0 * kVn / s_seed(job_with("S-Al")).radius;
  const double declared = effect("seed_friction").off;
  for (double mu : {declared, 0.6}) {
    const io::SimulateJob job = mu == declared ? job_with("S-Al") : job_with("S-Al", {{"seed_friction", mu}});
    const Impulses J = seed_impact(job, kVn, omega);
    EXPECT_NEAR(J.tangential / J.normal, mu, 0.02 * mu) << "mu_s = " << mu;
  }
}

TEST(StructuralEffectsDem, SeedRestitutionIsTheHeadOnReboundRatio) {
  // The EDEM damping returns the input e in a normal impact (docs/verification.md Test 3, 2 %).
  constexpr double kVn = 0.2;  // (unit: m/s)
  const double declared = effect("seed_restitution").off;
  for (double e : {declared, 0.2, 0.8}) {
    const io::SimulateJob job = e == declared ? job_with("S-Al") : job_with("S-Al", {{"seed_restitution", e}});
    EXPECT_NEAR(seed_impact(job, kVn, 0.0).v_rel_out / kVn, e, 0.02 * e) << "e = " << e;
  }
}

/// Highest rebound of an S seed dropped from `h` (bottom above the plate) (unit: m).
double rebound_height(const io::SimulateJob& job, double h) {
  const Seed s = s_seed(job);
  dem::World w(bare_world(job, true, dem::Vec3(0, 0, -kG), 0.05));
  w.add_body(dem::sphere_body(0, s.radius, s.density, dem::Vec3(0, 0, s.radius + h)));
  w.finalize();
  bool bounced = false;
  double top = 0;
  while (w.time() < 0.5) {
    w.step();
    bounced = bounced || w.velocity(0).z() > 0;
    if (bounced) top = std::max(top, w.position(0).z() - s.radius);
    if (bounced && w.velocity(0).z() < 0) break;
  }
  return top;
}

TEST(StructuralEffectsDem, WallRestitutionSetsTheReboundHeight) {
  // h' = e² h for a normal impact; gravity acts during the contact too, which takes about
  // g t_c / v_in off the rebound speed (t_c the Hertz contact time), so the tolerance on h' is
  // twice the restitution contract (2 %) plus twice g t_c / v_in.
  constexpr double kH = 0.01;  // (unit: m)
  const io::SimulateJob base = job_with("S-Al");
  const Seed s = s_seed(base);
  const dem::WorldDef w = bare_world(base, true, dem::Vec3::Zero(), 0.2);
  const double v_in = std::sqrt(2.0 * kG * kH);
  const double m = s.density * 4.0 / 3.0 * dem::kPi * std::pow(s.radius, 3);
  const double t_c = dem::verify::hertz_impact(dem::effective_youngs_modulus(s.material, w.materials[base.def.plate_material]),
                                               s.radius, m, v_in).t_c;
  const double tol = 2.0 * (0.02 + kG * t_c / v_in);
  const double declared = effect("wall_restitution:aluminum").off;
  std::map<double, double> heights;
  for (double e : {declared, 0.3}) {
    const io::SimulateJob job = e == declared ? base : job_with("S-Al", {{"wall_restitution:aluminum", e}});
    heights[e] = rebound_height(job, kH);
    EXPECT_NEAR(heights[e], e * e * kH, tol * e * e * kH) << "e = " << e;
  }
  EXPECT_LT(heights[0.3], heights[declared]);
}

TEST(StructuralEffectsDem, SeedCohesionHoldsTwoTouchingSeeds) {
  // Two seeds placed at a small overlap, at rest, no gravity: the Hertz force pushes them apart
  // unless cohesion holds them (at δ₀ = 2 µm the sjkr pull k π δ (4r − δ) / 4 exceeds the Hertz
  // push (4/3) E* √(r/2) δ^{3/2} for k = 5e4 J/m³: the pair stays in its well).
  const io::SimulateJob dry = job_with("S-Al"), moist = job_with("S-Al", {{"cohesion", 5e4}});
  const Seed s = s_seed(dry);
  constexpr double kDelta0 = 2e-6;  // (unit: m)
  const double E_star = dem::effective_youngs_modulus(s.material, s.material);
  const double push = 4.0 / 3.0 * E_star * std::sqrt(0.5 * s.radius) * std::pow(kDelta0, 1.5);
  const double pull = 5e4 * dem::kPi * kDelta0 * (4.0 * s.radius - kDelta0) / 4.0;
  ASSERT_GT(pull, push);  // the premise of the case
  auto distance_after = [&](const io::SimulateJob& job) {
    dem::World w(bare_world(job, false, dem::Vec3::Zero(), 0.2));
    w.add_body(dem::sphere_body(0, s.radius, s.density, dem::Vec3(0, 0, 0)));
    w.add_body(dem::sphere_body(0, s.radius, s.density, dem::Vec3(2.0 * s.radius - kDelta0, 0, 0)));
    w.finalize();
    w.run(0.05);
    return (w.position(1) - w.position(0)).norm();
  };
  EXPECT_GT(distance_after(dry), 2.0 * s.radius);   // pushed apart
  EXPECT_LT(distance_after(moist), 2.0 * s.radius); // still in contact
}

TEST(StructuralEffectsDem, WallCohesionSinksASeedIntoThePlateByTheSjkrBalance) {
  // A seed at rest on the plate: (4/3) E* √r δ^{3/2} = m g + k π (2 r δ − δ²), solved here by
  // bisection; the settled overlap within the Hertz-overlap contract of the cohesion checks (0.5 %).
  constexpr double kK = 5e4;  // (unit: J/m^3)
  const io::SimulateJob job = job_with("S-Al", {{"wall_cohesion:aluminum", kK}});
  const Seed s = s_seed(job);
  const dem::WorldDef wd = bare_world(job, true, dem::Vec3(0, 0, -kG), 0.2);
  const double m = s.density * 4.0 / 3.0 * dem::kPi * std::pow(s.radius, 3);
  const double c = 4.0 / 3.0 * dem::effective_youngs_modulus(s.material, wd.materials[job.def.plate_material]) *
                   std::sqrt(s.radius);
  auto f = [&](double d) { return c * d * std::sqrt(d) - m * kG - kK * dem::kPi * (2.0 * s.radius * d - d * d); };
  double lo = 0, hi = 1e-3;  // f(lo) < 0 < f(hi)
  for (int it = 0; it < 200; ++it) (f(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  const double expected = 0.5 * (lo + hi), hertz_only = std::pow(m * kG / c, 2.0 / 3.0);
  ASSERT_GT(expected, 1.5 * hertz_only);  // the cohesion is felt

  dem::World w(wd);
  w.add_body(dem::sphere_body(0, s.radius, s.density, dem::Vec3(0, 0, s.radius - hertz_only)));
  w.finalize();
  w.run(0.2);
  EXPECT_NEAR(s.radius - w.position(0).z(), expected, 0.005 * expected);
}

/// An S seed dropped at v onto the plate: the steps it spends touching it, and the time step.
struct Contact {
  int steps = 0;
  double dt = 0;  ///< (unit: s)
};
Contact plate_contact(const io::SimulateJob& job, double v) {
  const Seed s = s_seed(job);
  dem::World w(bare_world(job, true, dem::Vec3::Zero(), 0.01));
  dem::BodyDef b = dem::sphere_body(0, s.radius, s.density, dem::Vec3(0, 0, s.radius + 1e-5));
  b.velocity = dem::Vec3(0, 0, -v);
  w.add_body(b);
  w.finalize();
  Contact c{0, w.dt()};
  while (w.time() < 0.05) {
    w.step();
    const bool touching = w.sub_wall_force(0).norm() > 0;
    c.steps += touching ? 1 : 0;
    if (!touching && w.velocity(0).z() > 0) break;  // rebounded
  }
  return c;
}

TEST(StructuralEffectsDem, StiffnessScaleSetsTheHertzContactTime) {
  // The damped Hertz impact is self-similar: t_c ∝ (m² / (R E*² v))^(1/5) times a function of e
  // alone (the EDEM damper scales with √(m S_n)), so t_c(s₁) / t_c(s₂) = (E*(s₁) / E*(s₂))^(−2/5)
  // with E* from the seed (modulus × s) and the aluminium plate (unscaled). Tolerance: one step
  // in either count (dt = 0.01 T_R: a contact lasts a few hundred steps).
  constexpr double kV = 0.3;  // (unit: m/s)
  const double s2 = 4.0 * kStiffness;
  const io::SimulateJob soft = job_with("S-Al"), stiffer = job_with("S-Al", {{"stiffness_scale", s2}});
  auto world = [](const io::SimulateJob& job) { return bare_world(job, true, dem::Vec3::Zero(), 0.01); };
  auto E_star = [&](const io::SimulateJob& job) {
    const dem::WorldDef w = world(job);
    return dem::effective_youngs_modulus(w.materials[job.species[0].material], w.materials[job.def.plate_material]);
  };
  const double G = paper().raw["materials"]["maize"]["shear_modulus_pa"].get<double>();
  EXPECT_DOUBLE_EQ(world(stiffer).materials[stiffer.species[0].material].shear_modulus, s2 * G);
  EXPECT_EQ(world(stiffer).materials[stiffer.def.plate_material].shear_modulus,
            world(soft).materials[soft.def.plate_material].shear_modulus);  // walls keep theirs
  const Contact c_soft = plate_contact(soft, kV), c_stiff = plate_contact(stiffer, kV);
  const double expected = std::pow(E_star(stiffer) / E_star(soft), -0.4);
  const double ratio = (c_stiff.steps * c_stiff.dt) / (c_soft.steps * c_soft.dt);
  EXPECT_NEAR(ratio, expected, (1.0 / c_soft.steps + 1.0 / c_stiff.steps) * expected);
}

TEST(StructuralEffects, ClumpTemplatesKeepTheMeasuredDimensions) {
  // The union's bounding box (principal frame, sorted) against the solid's: H × W2 × T for the
  // horse-tooth, H × D2 × D2 for the spherical cone, within the 1 % the effect states, at both
  // ends of its range and at the paper's count.
  constexpr double kTol = 0.01;
  const io::SimulateJob job = job_with("MIX-Al");
  for (const io::SpeciesSpec& sp : job.species) {
    if (sp.shape.type == "sphere") continue;
    const Effect e = effect("clump_spheres:" + sp.shape.type);
    std::vector<double> dims;
    if (sp.shape.type == "horse_tooth") {
      dims = {sp.shape.horse_tooth.T, sp.shape.horse_tooth.W2, sp.shape.horse_tooth.H};
    } else {
      dims = {sp.shape.spherical_cone.D2, sp.shape.spherical_cone.D2, sp.shape.spherical_cone.H};
    }
    for (double n : {e.lo, e.off, e.hi}) {
      const io::SimulateJob on = job_with("MIX-Al", {{e.name, n}});
      const io::SpeciesSpec& s2 = on.species[&sp - job.species.data()];
      const dem::GeneratedShape g = s2.shape.type == "horse_tooth"
                                        ? dem::horse_tooth_shape(s2.shape.horse_tooth, s2.shape.n_spheres)
                                        : dem::spherical_cone_shape(s2.shape.spherical_cone, s2.shape.n_spheres);
      EXPECT_EQ(g.report.n_spheres, static_cast<int>(n)) << e.name;
      std::vector<double> ext = {g.report.extent.x(), g.report.extent.y(), g.report.extent.z()};
      std::sort(ext.begin(), ext.end());
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(ext[k], dims[k], kTol * dims[k]) << e.name << " n = " << n << " axis " << k;
    }
  }
}

TEST(StructuralEffectsDem, AFlatHorseToothTouchesThePlateWithEverySubSphere) {
  // The horse-tooth's sub-spheres (radius T/2) lie in its mid-plane: laid flat on the plate, the
  // clump rests on all of them, so the count sets how many points carry it (the surface's
  // smoothness against a flat wall).
  for (double n : {8.0, 11.0, 22.0}) {
    const io::SimulateJob job = job_with("HT-Al", {{"clump_spheres:horse_tooth", n}});
    const io::SpeciesSpec& sp = job.species[0];
    const dem::ParticleTemplate t = io::make_template(sp.shape);
    int flat = 0;  // the principal axis along which no sub-sphere centre is off the mid-plane
    for (int k = 1; k < 3; ++k) {
      double worst_k = 0, worst_flat = 0;
      for (const dem::Vec3& o : t.offsets) worst_k = std::max(worst_k, std::abs(o[k])), worst_flat = std::max(worst_flat, std::abs(o[flat]));
      if (worst_k < worst_flat) flat = k;
    }
    dem::World w(bare_world(job, true, dem::Vec3(0, 0, -kG), 0.2));
    const double density = w.def().materials[sp.material].density;
    const dem::Quat q = dem::Quat::FromTwoVectors(dem::Vec3::Unit(flat), dem::Vec3::UnitZ());
    w.add_body(dem::make_body(t, 0, 1.0, density, dem::Vec3(0, 0, 0.5 * sp.shape.horse_tooth.T), q));
    w.finalize();
    w.run(0.2);
    int touching = 0;
    for (int s = 0; s < w.n_subs(); ++s) touching += w.sub_wall_force(s).norm() > 0 ? 1 : 0;
    EXPECT_EQ(touching, static_cast<int>(n));
    EXPECT_LT(w.velocity(0).norm(), 1e-3);  // at rest
  }
}

}  // namespace
}  // namespace demcal::calib
