// The measured-data reader on the paper's file and on malformed variants.
#include <gtest/gtest.h>

#include <fstream>

#include "calibrate/data/measured.h"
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

}  // namespace
}  // namespace demcal::calib
