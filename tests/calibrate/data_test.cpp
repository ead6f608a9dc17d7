// The measured-data reader on the paper's file and on malformed variants.
#include <gtest/gtest.h>

#include <fstream>

#include "calibrate/data/measured.h"
#include "calibrate/data/protocol.h"
#include "dem/scenarios/repose_test.h"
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

}  // namespace
}  // namespace demcal::calib
