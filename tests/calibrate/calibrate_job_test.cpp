// The calibrate job's multi-fidelity and confirm fields: what a good document sets, and every
// bad one refused with an InputError that names its field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "calibrate/io/calibrate_job.h"
#include "dem/errors.h"

namespace demcal::io {
namespace {

using nlohmann::json;

json job(json fidelity) {
  return {{"kind", "calibrate"}, {"data", "data.json"}, {"method", "unified"}, {"replicates", 4},
          {"dem", {{"stiffness_scale", 0.01}}}, {"fidelity", std::move(fidelity)}};
}

std::string refused_field(const json& doc) {
  try {
    parse_calibrate_job(doc);
  } catch (const InputError& e) {
    return e.field;
  }
  return "(accepted)";
}

TEST(CalibrateJob, FidelityFieldsParse) {
  const CalibrateJob j = parse_calibrate_job(job({{"stiffness_scale", 0.001}, {"reference_replicates", 2}}));
  EXPECT_TRUE(j.settings.fidelity.enabled());
  EXPECT_DOUBLE_EQ(j.settings.fidelity.stiffness_scale, 0.001);
  EXPECT_EQ(j.settings.fidelity.reference_replicates, 2);
  EXPECT_EQ(parse_calibrate_job(job({{"stiffness_scale", 0.001}})).settings.fidelity.reference_replicates, 4)
      << "reference packings default to replicates";
  json none = job({});
  none.erase("fidelity");
  EXPECT_FALSE(parse_calibrate_job(none).settings.fidelity.enabled());
}

TEST(CalibrateJob, BadFidelityNamesItsField) {
  EXPECT_EQ(refused_field(job({{"stiffness_scale", 0.05}})), "fidelity.stiffness_scale") << "not cheaper than dem's 0.01";
  EXPECT_EQ(refused_field(job({{"stiffness_scale", 0.01}})), "fidelity.stiffness_scale") << "equal is not cheaper";
  EXPECT_EQ(refused_field(job({{"stiffness_scale", -1}})), "fidelity.stiffness_scale");
  EXPECT_EQ(refused_field(job({{"stiffness_scale", "soft"}})), "fidelity.stiffness_scale");
  EXPECT_EQ(refused_field(job(json::object())), "fidelity.stiffness_scale") << "required";
  EXPECT_EQ(refused_field(job({{"stiffness_scale", 0.001}, {"reference_replicates", 5}})), "fidelity.reference_replicates");
  EXPECT_EQ(refused_field(job({{"stiffness_scale", 0.001}, {"reference_replicates", 0}})), "fidelity.reference_replicates");
  EXPECT_EQ(refused_field(job({{"stiffness_scale", 0.001}, {"speed", 2}})), "fidelity.speed") << "unknown key";
  EXPECT_EQ(refused_field(job(7)), "fidelity");
  json joint = job({{"stiffness_scale", 0.001}});
  joint["method"] = "joint";
  EXPECT_EQ(refused_field(joint), "fidelity");
  json nlopt = job({{"stiffness_scale", 0.001}});
  nlopt["solver"] = {{"name", "nlopt"}};
  EXPECT_EQ(refused_field(nlopt), "fidelity");
  json replay = job({{"stiffness_scale", 0.001}});
  replay["simulator"] = "replay";
  EXPECT_EQ(refused_field(replay), "fidelity");
}

TEST(CalibrateJob, ConfirmField) {
  json doc = job({});
  doc.erase("fidelity");
  EXPECT_FALSE(parse_calibrate_job(doc).settings.confirm_always) << "default: only determined steps";
  doc["confirm"] = "determined";
  EXPECT_FALSE(parse_calibrate_job(doc).settings.confirm_always);
  doc["confirm"] = "always";
  EXPECT_TRUE(parse_calibrate_job(doc).settings.confirm_always);
  doc["confirm"] = "sometimes";
  EXPECT_EQ(refused_field(doc), "confirm");
  doc["confirm"] = true;
  EXPECT_EQ(refused_field(doc), "confirm");
}

}  // namespace
}  // namespace demcal::io
