// The measured-data reader on the paper's file and on malformed variants.
#include <gtest/gtest.h>

#include <fstream>

#include "calibrate/data/measured.h"
#include "calibrate/data/protocol.h"
#include "dem/scenarios/repose_test.h"
#include "calibrate/effects/effect.h"
#include "calibrate/simulators/dem_simulator.h"
#include "dem/errors.h"

namespace demcal::calib {
namespace {

using nlohmann::json;

json paper() {
  std::ifstream in("examples/paper/paper-maize-2020.json");
  return json::parse(in);
}

std::string field_of(const json& doc) {
  try {
    parse_measured_data(doc, "test");
  } catch (const InputError& e) {
    return e.field;
  }
  return "(accepted)";
}

TEST(MeasuredData, PaperFileLoads) {
  const json doc = paper();
  const MeasuredDataSet ds = parse_measured_data(doc, "paper");
  ASSERT_EQ(ds.experiments.size(), doc["measured"].size());
  for (const json& m : doc["measured"]) {
    const Experiment& e = ds.experiment(m["id"].get<std::string>());
    // The mean of the replicates agrees with the mean the paper prints, to its rounding; the
    // paper's two-shape means are rounded from rounded x/y means and differ from their own
    // replicates by up to 0.016 deg (HT+S-Al x: replicates 18.264, printed 18.28).
    EXPECT_NEAR(e.observed.at("angle").mean, m["mean_deg"].get<double>(), 0.02) << e.id;
    if (m.contains("std_deg")) {
      EXPECT_NEAR(e.observed.at("angle").std, m["std_deg"].get<double>(), 0.006) << e.id;
    }
  }
  EXPECT_EQ(ds.experiment("MIX-Al").role, "validation");
  EXPECT_EQ(ds.experiment("HT+S-Al").composition.at("HT"), 200);
  EXPECT_EQ(ds.experiment("MIX-Al").observed.at("pile_height").mean, 40);
  EXPECT_EQ(ds.experiment("HT+SC-Al").observed.at("angle").n, 5);
}

TEST(MeasuredData, MalformedInputNamesTheField) {
  json d = paper();
  d["measured"][3]["angle_x_deg_replicates"][2] = "x";
  EXPECT_EQ(field_of(d), "measured[3].angle_x_deg_replicates[2]");
  d = paper();
  d["measured"][0].erase("id");
  EXPECT_EQ(field_of(d), "measured[0].id");
  d = paper();
  d["measured"][1]["composition"]["oblate"] = 10;
  EXPECT_EQ(field_of(d), "measured[1].composition.oblate");
  d = paper();
  d["measured"][2]["container"] = "steel_drum";
  EXPECT_EQ(field_of(d), "measured[2].container");
  d = paper();
  d["measured"][4]["id"] = "HT-Al";
  EXPECT_EQ(field_of(d), "measured[4].id");
  d = paper();
  d["measured"][0]["role"] = "training";
  EXPECT_EQ(field_of(d), "measured[0].role");
  d = paper();
  d["measured"] = json::array();
  EXPECT_EQ(field_of(d), "measured");
}

// The protocol a data set states is what the scenario follows, in SI, field by field; what it
// leaves out keeps the scenario's default, and the description says which is which.
TEST(MeasuredData, ProtocolFieldsSetTheScenario) {
  json d = paper();
  d["containers"]["aluminum_cylinder"]["protocol"] = {
      {"settle_s", 0.8}, {"lift_speed_mm_s", 35}, {"lift_end_mm", 120}, {"rest_s", 2.5}};
  parse_measured_data(d, "test");
  const Protocol p = read_protocol(d["containers"], "aluminum_cylinder");
  dem::ReposeTestDef def;
  const dem::ReposeTestDef defaults = def;
  apply_protocol(p, def);
  EXPECT_EQ(def.settle_min_s, 0.8);
  EXPECT_EQ(def.settle_max_s, 0.8);
  EXPECT_DOUBLE_EQ(def.lift_speed, 0.035);
  EXPECT_DOUBLE_EQ(def.lift_end_height, 0.120);
  EXPECT_EQ(def.rest_time_s, 2.5);
  EXPECT_EQ(def.rest_speed, defaults.rest_speed);
  const json described = describe_protocol(p, def);
  EXPECT_EQ(described["lift_end"]["source"], "data set");
  EXPECT_EQ(described["rest"]["rule"], "fixed wait");

  // The paper's file states the lift speed and "at rest", not the thresholds or the end height.
  const json paper_doc = paper();
  const Protocol q = read_protocol(paper_doc["containers"], "aluminum_cylinder");
  dem::ReposeTestDef def2;
  apply_protocol(q, def2);
  const json e = describe_protocol(q, def2);
  EXPECT_EQ(e["lift_speed_mm_s"]["source"], "data set");
  EXPECT_DOUBLE_EQ(e["lift_speed_mm_s"]["value"].get<double>(), 20.0);
  EXPECT_EQ(e["rest"]["source"], "data set");
  EXPECT_EQ(e["rest"]["thresholds"], "default");
  EXPECT_EQ(e["lift_end"]["source"], "default");
  EXPECT_EQ(e["settle"]["source"], "default");
  EXPECT_EQ(def2.lift_end_height, 0.0);
  EXPECT_NE(protocol_line(e).find("[default]"), std::string::npos);
}

TEST(MeasuredData, BadProtocolNamesTheField) {
  json d = paper();
  d["containers"]["aluminum_cylinder"]["protocol"] = {{"lift_speed_mm_s", -1}};
  EXPECT_EQ(field_of(d), "containers.aluminum_cylinder.protocol.lift_speed_mm_s");
  d["containers"]["aluminum_cylinder"]["protocol"] = {{"rest_s", 1}, {"rest_until", json::object()}};
  EXPECT_EQ(field_of(d), "containers.aluminum_cylinder.protocol.rest_until");
  d["containers"]["aluminum_cylinder"]["protocol"] = {{"lift_sped_mm_s", 20}};
  EXPECT_EQ(field_of(d).rfind("containers.aluminum_cylinder.protocol", 0), 0u) << field_of(d);
  d["containers"]["aluminum_cylinder"]["protocol"] = {{"rest_until", {{"speed_mm_s", "slow"}}}};
  EXPECT_EQ(field_of(d), "containers.aluminum_cylinder.protocol.rest_until.speed_mm_s");
}

/// The paper's file with its seed material renamed to `material` in `materials` and every
/// interaction key, and its shape "spherical" renamed to `shape` with its own code and builder.
json renamed(const std::string& material, const std::string& shape, const std::string& code) {
  json d = paper();
  std::string old_material;
  for (const auto& [k, v] : d["interactions"].items()) {
    const size_t dash = k.find('-');
    if (dash != std::string::npos && k.substr(0, dash) == k.substr(dash + 1)) old_material = k.substr(0, dash);
  }
  d["materials"][material] = d["materials"][old_material];
  d["materials"].erase(old_material);
  json inter = json::object();
  for (const auto& [k, v] : d["interactions"].items()) {
    std::string key = k;
    for (size_t at; (at = key.find(old_material)) != std::string::npos;) key.replace(at, old_material.size(), material);
    inter[key] = v;
  }
  d["interactions"] = inter;
  d["shapes"][shape] = d["shapes"]["spherical"];
  d["shapes"][shape]["code"] = code;
  d["shapes"][shape]["template"] = "sphere";
  d["shapes"].erase("spherical");
  for (json& m : d["measured"]) {
    if (m["composition"].contains("spherical")) {
      m["composition"][shape] = m["composition"]["spherical"];
      m["composition"].erase("spherical");
    }
  }
  return d;
}

TEST(MeasuredData, SpeciesComeFromTheDataSet) {
  const json doc = paper();
  const MeasuredDataSet ds = parse_measured_data(doc, "paper");
  ASSERT_EQ(ds.species.size(), doc["shapes"].size());
  for (const Species& sp : ds.species) {
    EXPECT_TRUE(doc["shapes"].contains(sp.shape)) << sp.shape;
    // The seeds' material is the one that interacts with itself in the data set.
    EXPECT_TRUE(doc["interactions"].contains(sp.material + "-" + sp.material)) << sp.material;
    EXPECT_FALSE(sp.builder.empty()) << sp.shape;
  }
  // Today's codes and pair names are the default table's: six pairs, the interchange order.
  EXPECT_EQ(ds.pair_names(), pair_names());
  EXPECT_EQ(ds.canonical_pair("S", "HT"), "HT-S");
  EXPECT_THROW(ds.canonical_pair("HT", "X"), InputError);
}

TEST(MeasuredData, RenamedSpeciesAndMaterialsAreTakenFromTheData) {
  const json doc = renamed("grain", "pea", "P");
  const MeasuredDataSet ds = parse_measured_data(doc, "renamed");
  const Species& p = ds.species_by_code("P");
  EXPECT_EQ(p.shape, "pea");
  EXPECT_EQ(p.builder, "sphere");
  EXPECT_EQ(p.material, "grain");
  // A species the default table lacks comes after the table's, so it is written second.
  EXPECT_EQ(ds.canonical_pair("P", "HT"), "HT-P");
  const std::vector<std::string> pairs = ds.pair_names();
  EXPECT_EQ(pairs.size(), 6u);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), "P-P"), pairs.end());
  EXPECT_EQ(ds.experiment("S-Al").composition.at("P"), doc["measured"][2]["composition"]["pea"].get<int>());
  // Codes are unique across the data set's shapes.
  json d = renamed("grain", "pea", "P");
  d["shapes"]["pea"]["code"] = "HT";
  EXPECT_EQ(field_of(d), "shapes.pea.code");  // repeats horse_tooth's code
}

TEST(MeasuredData, TheDemJobOfARenamedDataSetUsesItsNames) {
  const MeasuredDataSet ds = parse_measured_data(renamed("grain", "pea", "P"), "renamed");
  DemSettings st;
  const DemSimulator sim(ds, st, nullptr);
  EvalRequest r;
  r.experiment = "S-Al";
  r.params["P-P"] = 0.07;
  const io::SimulateJob job = sim.job_for(r);
  ASSERT_EQ(job.species.size(), 1u);
  EXPECT_EQ(job.species[0].name, "P");
  EXPECT_EQ(job.species[0].shape.type, "sphere");
  EXPECT_EQ(job.def.world.materials[static_cast<size_t>(job.species[0].material)].name, "grain");
  const json& inter = ds.raw["interactions"];
  const auto& w = job.def.world.interactions;
  EXPECT_EQ(w.get_pair(0, 0).get("damping.restitution"), inter["grain-grain"]["restitution"].get<double>());
  EXPECT_EQ(w.get_pair(0, 0).get("rolling.mu_r"), 0.07);
  EXPECT_EQ(w.get_wall(0, job.def.container_material).get("tangential.mu_s"),
            inter["grain-aluminum"]["static_friction"].get<double>());
  // The wall effects read the declared seed–wall values under the renamed material.
  const Effect e = find_effect(ds.raw, "wall_friction:aluminum");
  EXPECT_EQ(e.off, inter["grain-aluminum"]["static_friction"].get<double>());
  // A data set whose seeds' material cannot be told names the field.
  json d = renamed("grain", "pea", "P");
  d["interactions"]["aluminum-aluminum"] = d["interactions"]["grain-grain"];  // two self-interactions
  const MeasuredDataSet ambiguous = parse_measured_data(d, "ambiguous");
  try {
    DemSimulator bad(ambiguous, st, nullptr);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& err) {
    EXPECT_EQ(err.field.rfind("shapes.", 0), 0u) << err.field;
  }
  d["shapes"]["pea"]["material"] = "grain";
  d["shapes"]["horse_tooth"]["material"] = "grain";
  d["shapes"]["spherical_cone"]["material"] = "grain";
  EXPECT_NO_THROW(DemSimulator(parse_measured_data(d, "explicit"), st, nullptr));
}

}  // namespace
}  // namespace demcal::calib
