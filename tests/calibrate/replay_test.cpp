// The paper's arithmetic replayed from its own tables (examples/paper/paper-maize-2020.json):
// the linear surrogate on each table's points must give the paper's roots, the printed Eq. 23
// intercept must show up as inconsistent with Table 6, and HT-S must come out undetermined.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "calibrate/calibration.h"
#include "calibrate/simulators/replay_simulator.h"
#include "dem/errors.h"

namespace demcal::calib {
namespace {

using nlohmann::json;

json paper_document() {
  namespace fs = std::filesystem;
  fs::path dir = fs::current_path();
  for (int up = 0; up < 6; ++up, dir = dir.parent_path()) {
    const fs::path p = dir / "examples/paper/paper-maize-2020.json";
    if (fs::exists(p)) {
      std::ifstream in(p);
      return json::parse(in);
    }
  }
  throw std::runtime_error("examples/paper/paper-maize-2020.json not found above the working directory");
}

Observable from_replicates(const std::vector<double>& v) {
  Observable o;
  o.replicates = v;
  o.n = static_cast<int>(v.size());
  for (double x : v) o.mean += x / o.n;
  double ss = 0;
  for (double x : v) ss += (x - o.mean) * (x - o.mean);
  o.std = o.n > 1 ? std::sqrt(ss / (o.n - 1)) : 0;
  return o;
}

// The data set built by hand (the loader's rules, without depending on it): angle from the
// replicates, or the per-replicate mean of x and y, or a bare mean with n = 1.
MeasuredDataSet paper_data() {
  MeasuredDataSet d;
  d.source = "paper-maize-2020.json";
  d.raw = paper_document();
  const std::map<std::string, std::string> code = {{"horse_tooth", "HT"}, {"spherical_cone", "SC"}, {"spherical", "S"}};
  for (const json& m : d.raw["measured"]) {
    Experiment e;
    e.id = m["id"];
    e.container = m["container"];
    e.role = m.value("role", "calibration");
    for (auto it = m["composition"].begin(); it != m["composition"].end(); ++it) e.composition[code.at(it.key())] = it.value();
    if (m.contains("angle_deg_replicates")) {
      e.observed["angle"] = from_replicates(m["angle_deg_replicates"].get<std::vector<double>>());
    } else if (m.contains("angle_x_deg_replicates")) {
      const auto x = m["angle_x_deg_replicates"].get<std::vector<double>>();
      const auto y = m["angle_y_deg_replicates"].get<std::vector<double>>();
      std::vector<double> xy;
      for (std::size_t i = 0; i < x.size(); ++i) xy.push_back(0.5 * (x[i] + y[i]));
      e.observed["angle"] = from_replicates(xy);
      e.observed["angle_x"] = from_replicates(x);
      e.observed["angle_y"] = from_replicates(y);
    } else {
      Observable o;
      o.mean = m["mean_deg"];
      o.n = 1;
      e.observed["angle"] = o;
    }
    d.experiments.push_back(e);
  }
  return d;
}

CalibrationSettings replay_settings(const ReplaySimulator& sim) {
  CalibrationSettings s;
  s.replicates = 1;
  s.fit = "linear";
  for (const auto& [id, tab] : sim.tables()) s.sweeps[tab.free_pair] = tab.rolling;
  return s;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Replay, TablesInterpolateAndRefuseWhatTheyDoNotHold) {
  const MeasuredDataSet d = paper_data();
  ReplaySimulator sim(d);
  EXPECT_EQ(sim.tables().size(), 7u);
  ParamValues p = {{"HT-HT", 0.023}, {"SC-SC", 0.062}, {"S-S", 0.13}, {"HT-S", 0.05}, {"SC-S", 0.17}, {"HT-SC", 0.05}};
  auto obs = sim.evaluate({{"HT+SC-Al", p, 0, {}}, {"HT+SC-Al", p, 3, {}}});
  ASSERT_TRUE(obs[0].ok);
  EXPECT_DOUBLE_EQ(obs[0].angle, 23.61);
  EXPECT_DOUBLE_EQ(obs[0].angle_x, 23.58);
  EXPECT_DOUBLE_EQ(obs[1].angle, obs[0].angle);  // no replicate noise
  p["HT-SC"] = 0.2;                               // past the table: the end segment continued
  EXPECT_NEAR(sim.evaluate({{"HT+SC-Al", p, 0, {}}})[0].angle, 24.07 + 0.05 / 0.05 * (24.07 - 23.89), 1e-12);
  p["HT-HT"] = 0.03;
  EXPECT_NEAR(sim.evaluate({{"HT-Al", p, 0, {}}})[0].angle, 78.65 * 0.03 + 18.16, 1e-12);  // Eq. 19
  EXPECT_FALSE(sim.evaluate({{"MIX-Al", p, 0, {}}})[0].ok);                                  // pairs differ
  EXPECT_FALSE(sim.evaluate({{"MIX-Glass", p, 0, {}}})[0].ok);                               // no table
  ParamValues all;
  for (const std::string& q : pair_names()) all[q] = 0.07;
  EXPECT_NEAR(sim.evaluate({{"MIX-Al", all, 0, {}}})[0].angle, 0.5 * (24.31 + 27.23), 1e-12);
  EXPECT_EQ(sim.simulations_run(), 0);
  EXPECT_EQ(sim.requests(), 7);
}

TEST(Replay, DetailedMethodReproducesThePapersArithmetic) {
  const MeasuredDataSet d = paper_data();
  ReplaySimulator sim(d);
  CalibrationSettings s;  // no sweep given: each table's own values
  s.replicates = 1;
  const CalibrationResult r = run_calibration(s, d, sim);
  ASSERT_EQ(r.steps.size(), 6u);
  EXPECT_TRUE(has(r.step("HT-SC").note, "sweep = the replayed table's own values (Table 8)"));
  EXPECT_EQ(r.step("HT-SC").sweep.size(), 4u);
  EXPECT_DOUBLE_EQ(r.step("HT-SC").sweep[3].mu, 0.15);
  // Self pairs: roots of Eqs. 19–21 at the measured angles (the paper then used those at 20°).
  EXPECT_NEAR(r.step("HT-HT").value, 0.018, 0.001);
  EXPECT_NEAR(r.step("SC-SC").value, 0.051, 0.001);
  EXPECT_NEAR(r.step("S-S").value, 0.105, 0.001);
  EXPECT_TRUE(has(r.step("HT-HT").note, "roots at 20 deg"));
  EXPECT_TRUE(r.step("HT-HT").identifiable);
  // HT-S: 18.11° lies below every simulated value of Table 4, the slope is within noise.
  const CoefficientResult& hts = r.step("HT-S");
  EXPECT_FALSE(hts.identifiable);
  EXPECT_NEAR(hts.slope, 1.85, 0.01);
  EXPECT_TRUE(has(hts.note, "not determined"));
  EXPECT_TRUE(has(hts.note, "below every simulated value"));
  EXPECT_DOUBLE_EQ(hts.lo, 0.005);  // only the low end is (marginally) compatible
  EXPECT_NEAR(r.coefficients.at("HT-S"), 0.5 * (hts.lo + hts.hi), 1e-12);
  // SC-S: the least-squares line of Table 6, not the printed Eq. 23.
  const CoefficientResult& scs = r.step("SC-S");
  EXPECT_NEAR(scs.value, 0.1695, 0.001);
  EXPECT_NEAR(scs.fit_coefficients[0], 13.835, 1e-3);
  EXPECT_NEAR(scs.fit_coefficients[1], 36.72, 1e-3);
  EXPECT_TRUE(scs.identifiable);
  EXPECT_TRUE(has(scs.note, "14.84"));
  EXPECT_TRUE(has(scs.note, "13.835"));
  EXPECT_TRUE(has(scs.note, "0.142"));
  EXPECT_TRUE(has(scs.note, "intercept disagrees"));
  // HT-SC: Eq. 24 at 23.67°.
  const CoefficientResult& htsc = r.step("HT-SC");
  EXPECT_NEAR(htsc.value, 0.0683, 0.001);
  EXPECT_NEAR(htsc.fit_coefficients[1], 5.4086, 1e-3);
  EXPECT_NEAR(htsc.fit_coefficients[0], 23.301, 1e-3);
  for (const CoefficientResult& c : r.steps) {
    EXPECT_EQ(c.simulations, 0);
    EXPECT_GE(c.sim_std, 0.1);  // from the residuals, floored
  }
  // The replay's own caveats travel with the result.
  bool reconstructed = false, fixed_differs = false;
  for (const std::string& n : r.notes) {
    reconstructed = reconstructed || has(n, "reconstructed");
    fixed_differs = fixed_differs || has(n, "get the table's angles unchanged");
  }
  EXPECT_TRUE(reconstructed);
  EXPECT_TRUE(fixed_differs);
  EXPECT_EQ(r.simulations, 0);
}

TEST(Replay, UnifiedMethodReproducesEq25) {
  const MeasuredDataSet d = paper_data();
  ReplaySimulator sim(d);
  CalibrationSettings s = replay_settings(sim);  // the same sweeps, given explicitly
  s.method = "unified";
  const CalibrationResult r = run_calibration(s, d, sim);
  ASSERT_EQ(r.steps.size(), 1u);
  const CoefficientResult& u = r.steps[0];
  EXPECT_EQ(u.pair, "all");
  EXPECT_EQ(u.experiment, "MIX-Al");
  EXPECT_NEAR(u.value, 0.0926, 0.001);
  EXPECT_NEAR(u.fit_coefficients[1], 71.875, 1e-3);
  EXPECT_TRUE(u.identifiable);
  EXPECT_LT(u.lo, 0.0926);
  EXPECT_GT(u.hi, 0.0926);
  for (const std::string& p : pair_names()) EXPECT_DOUBLE_EQ(r.coefficients.at(p), u.value);
  // MIX-Al is predicted (and flagged as fitted on); MIX-Glass has no table.
  ASSERT_EQ(r.validation.size(), 1u);
  EXPECT_EQ(r.validation[0].experiment, "MIX-Al");
  bool fitted_on = false, glass = false;
  for (const std::string& n : r.notes) {
    fitted_on = fitted_on || has(n, "no held-out check");
    glass = glass || has(n, "MIX-Glass could not be predicted");
  }
  EXPECT_TRUE(fitted_on);
  EXPECT_TRUE(glass);
}

TEST(Replay, MissingPaperSimulationsIsAnInputError) {
  MeasuredDataSet d = paper_data();
  d.raw.erase("paper_simulations");
  try {
    ReplaySimulator sim(d);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "paper_simulations");
  }
}

}  // namespace
}  // namespace demcal::calib
