// The simulate job codec: example files parse; every malformed input names its field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "calibrate/io/json_reader.h"
#include "calibrate/io/simulate_job.h"
#include "dem/contact/table.h"

namespace demcal::io {
namespace {

using nlohmann::json;

json load(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

json sphere_job() { return load("examples/paper/S-Al.json"); }

std::string field_of(const json& doc) {
  try {
    parse_simulate_job(doc);
  } catch (const InputError& e) {
    return e.field;
  }
  return "(accepted)";
}

TEST(SimulateJob, EveryExampleParses) {
  int n = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator("examples")) {
    if (entry.path().extension() != ".json") continue;
    const json doc = load(entry.path().string());
    if (doc.value("kind", "") != "simulate") continue;
    EXPECT_NO_THROW(parse_simulate_job(doc)) << entry.path();
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(SimulateJob, UnitsConvertedAtTheEdge) {
  const SimulateJob job = parse_simulate_job(sphere_job());
  const dem::ReposeTestDef def = job.run_def();
  EXPECT_DOUBLE_EQ(def.tube_inner_diameter, 0.054);
  EXPECT_DOUBLE_EQ(def.lift_speed, 0.020);
  ASSERT_EQ(def.population.size(), 1u);
  EXPECT_EQ(def.population[0].count, 845);
  EXPECT_NEAR(def.population[0].shape.equivalent_diameter(), 7.02e-3, 1e-15);
}

TEST(SimulateJob, StiffnessScaleTouchesParticlesOnly) {
  json doc = sphere_job();
  apply_override(doc, "time.stiffness_scale=0.01");
  const SimulateJob job = parse_simulate_job(doc);
  for (const auto& m : job.run_def().world.materials) {
    if (m.name == "maize") {
      EXPECT_NEAR(m.shear_modulus, 1.37e6, 1e-15 * 1.37e6);  // × 0.01
    }
    if (m.name == "aluminum") {
      EXPECT_EQ(m.shear_modulus, 2.5e10);  // walls unchanged
    }
  }
}

TEST(SimulateJob, BadInputNamesTheField) {
  json d = sphere_job();
  d["interactions"]["pairs"][0]["rolling_frction"] = 0.1;
  EXPECT_EQ(field_of(d), "interactions.pairs[0].rolling_frction");

  d = sphere_job();
  d["interactions"]["pairs"][0]["restitution"] = 1.5;
  EXPECT_EQ(field_of(d), "interactions.pairs[0].restitution");

  d = sphere_job();
  d["species"]["S"]["material"] = "steel";
  EXPECT_EQ(field_of(d), "species.S.material");

  d = sphere_job();
  d["composition"]["XX"] = 10;
  EXPECT_EQ(field_of(d), "composition.XX");

  d = sphere_job();
  d["container"].erase("inner_diameter_mm");
  EXPECT_EQ(field_of(d), "container.inner_diameter_mm");

  d = sphere_job();
  d["time"]["rayleigh_fraction"] = "fast";
  EXPECT_EQ(field_of(d), "time.rayleigh_fraction");

  d = sphere_job();
  d["interactions"]["walls"] = json::array();
  EXPECT_EQ(field_of(d), "interactions.walls");

  d = sphere_job();
  d["scenario"] = "drum";
  EXPECT_EQ(field_of(d), "scenario");
}

TEST(SimulateJob, CohesionEnergyDensityIsOptionalAndNonNegative) {
  json d = sphere_job();
  d["interactions"]["pairs"][2]["cohesion_energy_density_j_m3"] = 5e4;  // S–S
  d["interactions"]["walls"][2]["cohesion_energy_density_j_m3"] = 2e4;  // S–aluminum
  const SimulateJob job = parse_simulate_job(d);
  const auto names = job.species_names();
  const int s = static_cast<int>(std::find(names.begin(), names.end(), "S") - names.begin());
  ASSERT_LT(s, static_cast<int>(names.size()));
  const auto& inter = job.def.world.interactions;
  EXPECT_EQ(inter.get_pair(s, s).get("cohesion.k"), 5e4);  // J/m³ taken as is
  int aluminum = -1;
  for (size_t m = 0; m < job.def.world.materials.size(); ++m) {
    if (job.def.world.materials[m].name == "aluminum") aluminum = static_cast<int>(m);
  }
  ASSERT_GE(aluminum, 0);
  EXPECT_EQ(inter.get_wall(s, aluminum).get("cohesion.k"), 2e4);
  for (const auto& p : parse_simulate_job(sphere_job()).def.world.interactions.pair) {
    EXPECT_EQ(p.get("cohesion.k"), 0.0);  // absent: no cohesion
  }

  d = sphere_job();
  d["interactions"]["pairs"][0]["cohesion_energy_density_j_m3"] = -1.0;
  EXPECT_EQ(field_of(d), "interactions.pairs[0].cohesion_energy_density_j_m3");
  d = sphere_job();
  d["interactions"]["walls"][1]["cohesion_energy_density_j_m3"] = -1e4;
  EXPECT_EQ(field_of(d), "interactions.walls[1].cohesion_energy_density_j_m3");
  d = sphere_job();
  d["interactions"]["walls"][1]["cohesion_energy_density_j_m3"] = "wet";
  EXPECT_EQ(field_of(d), "interactions.walls[1].cohesion_energy_density_j_m3");
}

TEST(SimulateJob, CohesionTangentialReduceIsASwitch) {
  // The sjkr row's switch (docs/contact_models.md, "Cohesion"): 0 by default, 1 taken, anything
  // else refused with the field and the rule, in a job file and through a parameter path.
  json d = sphere_job();
  d["interactions"]["pairs"][2]["cohesion_tangential_reduce"] = 1;  // S–S
  SimulateJob job = parse_simulate_job(d);
  EXPECT_EQ(get_parameter(job, "interactions.S-S.cohesion.tangential_reduce"), 1.0);
  EXPECT_EQ(get_parameter(job, "interactions.S-aluminum.cohesion.tangential_reduce"), 0.0);
  d["interactions"]["pairs"][2]["cohesion_tangential_reduce"] = 0.5;
  EXPECT_EQ(field_of(d), "interactions.pairs[2].cohesion_tangential_reduce");
  try {
    set_parameter(job, "interactions.S-aluminum.cohesion.tangential_reduce", 0.5);
    ADD_FAILURE() << "0.5 was accepted for a switch";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "interactions.S-aluminum.cohesion.tangential_reduce");
    EXPECT_EQ(e.rule, "must be 0 or 1");
  }
  EXPECT_EQ(set_parameter(job, "interactions.S-aluminum.cohesion.tangential_reduce", 1.0), 1);
  for (const json& w : encode_simulate_job(job)["interactions"]["walls"]) {
    if (w["species"] == "S" && w["material"] == "aluminum") {
      EXPECT_EQ(w["cohesion_tangential_reduce"], 1.0);
    }
  }
}

TEST(SimulateJob, OverridesParseJsonValues) {
  json d = sphere_job();
  apply_override(d, "seed=7");
  apply_override(d, "name=pile seven");
  EXPECT_EQ(d["seed"], 7);
  EXPECT_EQ(d["name"], "pile seven");
  EXPECT_THROW(apply_override(d, "novalue"), InputError);
  EXPECT_THROW(apply_override(d, "seed.x=1"), InputError);
}

int species_index(const SimulateJob& job, const std::string& name) {
  for (size_t s = 0; s < job.species.size(); ++s) {
    if (job.species[s].name == name) return static_cast<int>(s);
  }
  return -1;
}

int material_index(const SimulateJob& job, const std::string& name) {
  for (size_t m = 0; m < job.def.world.materials.size(); ++m) {
    if (job.def.world.materials[m].name == name) return static_cast<int>(m);
  }
  return -1;
}

TEST(ParameterPaths, SetAndGetThroughTheTable) {
  SimulateJob job = parse_simulate_job(sphere_job());
  const int S = species_index(job, "S"), al = material_index(job, "aluminum");
  ASSERT_GE(S, 0);
  ASSERT_GE(al, 0);
  EXPECT_EQ(set_parameter(job, "interactions.S-S.rolling.mu_r", "0.25"), 1);
  EXPECT_EQ(job.def.world.interactions.get_pair(S, S).get("rolling.mu_r"), 0.25);
  EXPECT_EQ(get_parameter(job, "interactions.S-S.rolling.mu_r"), 0.25);
  EXPECT_EQ(set_parameter(job, "interactions.S-aluminum.tangential.mu_s", 0.7), 1);
  EXPECT_EQ(job.def.world.interactions.get_wall(S, al).get("tangential.mu_s"), 0.7);
  // The pair is symmetric: either order names the same entry.
  const int HT = species_index(job, "HT");
  ASSERT_GE(HT, 0);
  set_parameter(job, "interactions.S-HT.damping.restitution", 0.31);
  EXPECT_EQ(job.def.world.interactions.get_pair(HT, S).get("damping.restitution"), 0.31);
  // Wildcards: every species against one material; every entry of the job.
  const int n_species = static_cast<int>(job.species.size());
  EXPECT_EQ(set_parameter(job, "interactions.*-aluminum.rolling.mu_r", 0.05), n_species);
  const int n_entries = set_parameter(job, "interactions.*-*.rolling.model", "epsd");
  EXPECT_EQ(n_entries, n_species * n_species + n_species * static_cast<int>(job.def.world.materials.size()));
  EXPECT_STREQ(job.def.world.interactions.get_wall(S, al).model_name(dem::Kind::kRolling), "epsd");
  EXPECT_STREQ(job.def.world.interactions.get_pair(HT, S).model_name(dem::Kind::kRolling), "epsd");
}

TEST(ParameterPaths, BadPathsAndValuesNameThePath) {
  SimulateJob job = parse_simulate_job(sphere_job());
  auto field = [&](const std::string& path, const std::string& value) {
    try {
      set_parameter(job, path, value);
    } catch (const InputError& e) {
      return e.field;
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field("interactions.S-S.rolling.mu_q", "0.1"), "interactions.S-S.rolling.mu_q");
  EXPECT_EQ(field("interactions.S-S.rolling.mu_r", "11"), "interactions.S-S.rolling.mu_r");  // table bound 10
  EXPECT_EQ(field("interactions.S-S.rolling.mu_r", "wet"), "interactions.S-S.rolling.mu_r");
  EXPECT_EQ(field("interactions.S-steel.rolling.mu_r", "0.1"), "interactions.S-steel.rolling.mu_r");
  EXPECT_EQ(field("interactions.S-S.rolling.model", "lse"), "interactions.S-S.rolling.model");
  EXPECT_EQ(field("interactions.S-S.friction.mu_s", "0.1"), "interactions.S-S.friction.mu_s");
  EXPECT_EQ(field("interactions.S-S.damping.restitution", "0"), "interactions.S-S.damping.restitution");
  EXPECT_TRUE(is_parameter_path("interactions.S-S.rolling.mu_r"));
  EXPECT_FALSE(is_parameter_path("interactions.lever_arm"));
  EXPECT_FALSE(is_parameter_path("time.stiffness_scale"));
}

/// Every number of `a` equals the one of `b` within `rel` (relative); same keys and strings.
void expect_same_document(const json& a, const json& b, double rel, const std::string& at) {
  ASSERT_EQ(a.type(), b.type()) << at;
  if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << at;
    for (auto it = a.begin(); it != a.end(); ++it) {
      ASSERT_TRUE(b.contains(it.key())) << at << "." << it.key();
      expect_same_document(it.value(), b[it.key()], rel, at + "." + it.key());
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << at;
    for (size_t k = 0; k < a.size(); ++k) expect_same_document(a[k], b[k], rel, at + "[" + std::to_string(k) + "]");
  } else if (a.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), rel * std::abs(x)) << at;
  } else {
    EXPECT_EQ(a, b) << at;
  }
}

TEST(SimulateJobEncoding, ParsesBackToTheSameJob) {
  int n = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator("examples")) {
    if (entry.path().extension() != ".json") continue;
    const json doc = load(entry.path().string());
    if (doc.value("kind", "") != "simulate" || doc.contains("initial_state")) continue;
    const SimulateJob job = parse_simulate_job(doc);
    const json once = encode_simulate_job(job);
    EXPECT_EQ(once.dump(), encode_simulate_job(job).dump()) << "the encoding is a function of the job";
    const json twice = encode_simulate_job(parse_simulate_job(once));
    // Lengths go m → mm → m: a few ulp at most.
    expect_same_document(once, twice, 1e-14, entry.path().string());
    ++n;
  }
  EXPECT_GE(n, 8);
}

TEST(SimulateJobEncoding, EveryPhysicsInputChangesTheKey) {
  const SimulateJob base = parse_simulate_job(sphere_job());
  const std::string key = encode_simulate_job(base).dump();
  std::vector<std::string> changed;
  auto differs = [&](const std::string& what, const std::function<void(SimulateJob&)>& change) {
    SimulateJob j = base;
    change(j);
    if (encode_simulate_job(j).dump() == key) changed.push_back(what);
  };
  // Every parameter of every kind of the table, on a pair and on a wall.
  for (int k = 0; k < dem::kKinds; ++k) {
    const auto kind = static_cast<dem::Kind>(k);
    for (const dem::ParamSpec& p : dem::kind_params(kind)) {
      for (const std::string entry : {"S-S", "S-aluminum"}) {
        const std::string path = "interactions." + entry + "." + dem::kind_name(kind) + "." + p.name;
        differs(path, [&](SimulateJob& j) {
          const double v = get_parameter(j, path);
          set_parameter(j, path, p.on_off ? 1.0 - v : v < p.hi ? std::min(p.hi, v + 0.5 * (p.hi - v)) : p.lo);
        });
      }
    }
    if (dem::rows(kind).size() > 1) {
      const std::string path = std::string("interactions.S-S.") + dem::kind_name(kind) + ".model";
      differs(path, [&](SimulateJob& j) {
        const int m = static_cast<int>(get_parameter(j, path));
        set_parameter(j, path, dem::rows(kind)[(m + 1) % dem::rows(kind).size()]->name);
      });
    }
  }
  differs("seed", [](SimulateJob& j) { j.def.seed += 1; });
  differs("stiffness", [](SimulateJob& j) { j.stiffness_scale *= 0.5; });
  differs("shear modulus", [](SimulateJob& j) { j.def.world.materials[0].shear_modulus *= 1.01; });
  differs("poisson", [](SimulateJob& j) { j.def.world.materials[0].poisson += 0.01; });
  differs("density", [](SimulateJob& j) { j.def.world.materials[0].density += 1; });
  differs("volume spread", [](SimulateJob& j) { j.species[0].volume_std_fraction += 0.01; });
  differs("count", [](SimulateJob& j) { j.species[0].count += 1; });
  differs("shape", [](SimulateJob& j) { j.species[0].shape.n_spheres += 1; });
  differs("lever arm", [](SimulateJob& j) { j.def.world.lever_arm = dem::LeverArm::kEffectiveRadius; });
  differs("tube", [](SimulateJob& j) { j.def.tube_inner_diameter *= 1.01; });
  differs("lift speed", [](SimulateJob& j) { j.def.lift_speed *= 1.01; });
  differs("rayleigh fraction", [](SimulateJob& j) { j.def.world.rayleigh_fraction *= 0.9; });
  differs("max time", [](SimulateJob& j) { j.def.max_time_s += 1; });
  differs("rest speed", [](SimulateJob& j) { j.def.rest_speed *= 2; });
  EXPECT_TRUE(changed.empty()) << "unchanged key for: " << ::testing::PrintToString(changed);
  // Threads are not physics: the same job on more threads has the same key.
  SimulateJob j = base;
  j.def.world.threads = 2;
  EXPECT_EQ(encode_simulate_job(j).dump(), key);
}

}  // namespace
}  // namespace demcal::io
