// The simulate job codec: example files parse; every malformed input names its field.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "calibrate/io/json_reader.h"
#include "calibrate/io/simulate_job.h"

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
  EXPECT_DOUBLE_EQ(job.def.tube_inner_diameter, 0.054);
  EXPECT_DOUBLE_EQ(job.def.lift_speed, 0.020);
  ASSERT_EQ(job.def.population.size(), 1u);
  EXPECT_EQ(job.def.population[0].count, 845);
  EXPECT_NEAR(job.def.population[0].shape.equivalent_diameter(), 7.02e-3, 1e-15);
}

TEST(SimulateJob, StiffnessScaleTouchesParticlesOnly) {
  json doc = sphere_job();
  apply_override(doc, "time.stiffness_scale=0.01");
  const SimulateJob job = parse_simulate_job(doc);
  for (const auto& m : job.def.world.materials) {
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
  const auto& names = job.species_names;
  const int s = static_cast<int>(std::find(names.begin(), names.end(), "S") - names.begin());
  ASSERT_LT(s, static_cast<int>(names.size()));
  const auto& inter = job.def.world.interactions;
  EXPECT_EQ(inter.get_pair(s, s).cohesion_energy_density, 5e4);  // J/m³ taken as is
  int aluminum = -1;
  for (size_t m = 0; m < job.def.world.materials.size(); ++m) {
    if (job.def.world.materials[m].name == "aluminum") aluminum = static_cast<int>(m);
  }
  ASSERT_GE(aluminum, 0);
  EXPECT_EQ(inter.get_wall(s, aluminum).cohesion_energy_density, 2e4);
  for (const auto& p : parse_simulate_job(sphere_job()).def.world.interactions.pair) {
    EXPECT_EQ(p.cohesion_energy_density, 0.0);  // absent: no cohesion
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

TEST(SimulateJob, OverridesParseJsonValues) {
  json d = sphere_job();
  apply_override(d, "seed=7");
  apply_override(d, "name=pile seven");
  EXPECT_EQ(d["seed"], 7);
  EXPECT_EQ(d["name"], "pile seven");
  EXPECT_THROW(apply_override(d, "novalue"), InputError);
  EXPECT_THROW(apply_override(d, "seed.x=1"), InputError);
}

}  // namespace
}  // namespace demcal::io
