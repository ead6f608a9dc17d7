// The closing loop (calibrate/diagnose/diagnose.h) on the analytic simulator: effects with a
// known linear response (AnalyticResponse::effect_slopes), so a diagnosis has known answers.
// Measured values are the noise-free responses at the true parameters; the simulator's packing
// noise (common to every point) is the only noise, so tolerances follow from it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "calibrate/data/measured.h"
#include "calibrate/diagnose/diagnose.h"
#include "calibrate/effects/effect.h"
#include "calibrate/methods/method.h"
#include "calibrate/simulators/analytic_simulator.h"

namespace demcal::calib {
namespace {

constexpr const char* kPaper = "examples/paper/paper-maize-2020.json";
constexpr double kNoise = 0.3;  // simulator packing noise per replicate (unit: deg)
constexpr double kSe = 0.2;     // measured standard error of every angle (unit: deg)

struct Case {
  MeasuredDataSet data;
  std::map<std::string, AnalyticResponse> responses;
};

/// Six experiments of the paper's species; each angle responds to the pairs of its species
/// (slope 40 deg per unit; at zero and levelling off past `saturation` when that is > 0) and to
/// the effects `e0`, `e1` with per-experiment slopes; measured = the response at coefficient
/// `mu` (every pair) with the effects at `q0`, `q1`.
Case make_case(const std::string& e0, const std::string& e1, double q0, double q1,
               const std::map<std::string, double>& mu_of = {}, double saturation = 0) {
  Case c;
  c.data = load_measured_data(kPaper);
  c.data.experiments.clear();
  const std::vector<std::pair<std::string, std::map<std::string, int>>> exps = {
      {"A", {{"HT", 100}}}, {"B", {{"SC", 100}}}, {"C", {{"S", 100}}},
      {"D", {{"HT", 50}, {"S", 50}}}, {"E", {{"SC", 50}, {"S", 50}}}, {"F", {{"HT", 50}, {"SC", 50}}}};
  const std::vector<double> s0 = {3, 1, -2, 2, 0.5, -1}, s1 = {1, -2, 1, 3, 2, 0.5};  // deg per unit
  for (size_t i = 0; i < exps.size(); ++i) {
    Experiment e;
    e.id = exps[i].first;
    e.container = "Al";
    e.composition = exps[i].second;
    AnalyticResponse r;
    r.noise_std = kNoise;
    r.saturation = saturation;
    ParamValues at;
    for (const std::string& pair : c.data.pair_names()) {
      if (!detail::involves(e, pair)) continue;
      r.slopes[pair] = 40;
      at[pair] = mu_of.count(pair) ? mu_of.at(pair) : 0.05;
    }
    double truth = AnalyticSimulator({{e.id, r}}).expected(e.id, at);
    r.effect_slopes[e0] = s0[i];
    r.effect_slopes[e1] = s1[i];
    truth += s0[i] * q0 + s1[i] * q1;
    for (const char* o : {"angle", "angle_x", "angle_y"}) e.observed[o] = Observable{{}, truth, kSe * 2, 4};
    c.data.experiments.push_back(e);
    c.responses[e.id] = r;
  }
  return c;
}

/// The first two non-switch effects the registry offers for the paper's data set.
std::vector<std::string> two_effects(const MeasuredDataSet& data) {
  std::vector<std::string> out;
  for (const Effect& e : effects_for(data.raw)) {
    if (!e.is_switch() && out.size() < 2) out.push_back(e.name);
  }
  return out;
}

DiagnoseSettings settings_for(const std::vector<std::string>& candidates) {
  DiagnoseSettings s;
  s.observables = {"angle", "angle_x", "angle_y"};
  s.candidates = candidates;
  return s;
}

// One σ of a fitted angle: measurement and the mean of two replicates' packing noise (unit: deg).
const double kSigma = std::sqrt(kSe * kSe + kNoise * kNoise / 2);

TEST(Loop, HiddenSingleEffectIsAdded) {
  const std::vector<std::string> names = two_effects(load_measured_data(kPaper));
  ASSERT_EQ(names.size(), 2u);
  const Effect e0 = find_effect(load_measured_data(kPaper).raw, names[0]);
  const double q0 = e0.off + 0.5 * (e0.hi - e0.off);
  Case c = make_case(names[0], names[1], q0 - e0.off, 0.0);
  // The analytic effect responds to its value (absent at 0): shift the measurement so that the
  // loop, which switches the effect on at its value, sees the effect at q0.
  for (Experiment& e : c.data.experiments)
    for (auto& [o, obs] : e.observed) obs.mean += c.responses[e.id].effect_slopes[names[0]] * e0.off;
  AnalyticSimulator sim(c.responses, 1);
  const DiagnosisResult r = run_diagnosis(settings_for(names), c.data, sim);
  EXPECT_TRUE(r.misfit);
  EXPECT_EQ(r.added, names[0]);
  EXPECT_EQ(r.added_second, "");
  EXPECT_LE(r.after.lo, q0);
  EXPECT_GE(r.after.hi, q0);
  EXPECT_TRUE(r.within_noise_after);
  EXPECT_GE(r.after.p_fitted, 0.05);
}

TEST(Loop, EffectThatReachesSomeExperimentsIsRecoveredWhereTheOthersBend) {
  // The hidden effect moves only D, E and F; every angle saturates in the coefficient (scale
  // 0.05), so the surfaces' lines in it bend away from A, B and C along the refinement, where
  // the coefficient and the effect move together. A, B and C's runs are the declared ones at
  // every effect point: the loop must find that from the signature and still fit the effect
  // on D, E and F (were the reach turned round, the effect would have no slope anywhere).
  const std::vector<std::string> names = two_effects(load_measured_data(kPaper));
  ASSERT_EQ(names.size(), 2u);
  const MeasuredDataSet paper = load_measured_data(kPaper);
  const Effect e0 = find_effect(paper.raw, names[0]);
  const double q0 = e0.off + 0.7 * (e0.hi - e0.off), per_range = 1 / (e0.hi - e0.lo);
  Case c = make_case(names[0], names[1], 0.0, 0.0, {}, 0.05);
  const std::map<std::string, double> reach = {{"A", 0}, {"B", 0}, {"C", 0}, {"D", 6}, {"E", -4}, {"F", 3}};
  for (Experiment& e : c.data.experiments) {
    AnalyticResponse& r = c.responses[e.id];
    r.effect_slopes.clear();
    if (reach.at(e.id) != 0) r.effect_slopes[names[0]] = reach.at(e.id) * per_range;  // deg over the whole range
    for (auto& [o, obs] : e.observed) obs.mean += reach.at(e.id) * per_range * q0;
  }
  AnalyticSimulator sim(c.responses, 1);
  const DiagnosisResult r = run_diagnosis(settings_for({names[0]}), c.data, sim);
  EXPECT_TRUE(r.misfit);
  EXPECT_EQ(r.added, names[0]);
  EXPECT_LE(r.after.lo, q0);
  EXPECT_GE(r.after.hi, q0);
  EXPECT_TRUE(r.within_noise_after);
}

TEST(Loop, HiddenPairIsAdded) {
  const std::vector<std::string> names = two_effects(load_measured_data(kPaper));
  ASSERT_EQ(names.size(), 2u);
  const MeasuredDataSet paper = load_measured_data(kPaper);
  const Effect e0 = find_effect(paper.raw, names[0]), e1 = find_effect(paper.raw, names[1]);
  const double q0 = e0.off + 0.5 * (e0.hi - e0.off), q1 = e1.off + 0.5 * (e1.hi - e1.off);
  Case c = make_case(names[0], names[1], q0, q1);
  AnalyticSimulator sim(c.responses, 1);
  const DiagnosisResult r = run_diagnosis(settings_for(names), c.data, sim);
  EXPECT_TRUE(r.misfit);
  ASSERT_FALSE(r.ranking.empty());
  EXPECT_LT(r.ranking[0].predicted.p_fitted, 0.05);  // no single one explains it
  ASSERT_FALSE(r.pairs.empty());
  EXPECT_EQ((std::set<std::string>{r.added, r.added_second}), (std::set<std::string>{names[0], names[1]}));
  EXPECT_TRUE(r.within_noise_after);
}

TEST(Loop, DetailedRecoversEveryPair) {
  const MeasuredDataSet paper = load_measured_data(kPaper);
  const std::vector<std::string> names = two_effects(paper);
  std::map<std::string, double> truth;
  double v = 0.03;
  for (const std::string& p : paper.pair_names()) {
    truth[p] = v;
    v += 0.025;
  }
  Case c = make_case(names[0], names[1], 0.0, 0.0, truth);
  AnalyticSimulator sim(c.responses, 1);
  DiagnoseSettings s = settings_for(names);
  s.declared = "detailed";
  const DiagnosisResult r = run_diagnosis(s, c.data, sim);
  ASSERT_EQ(r.coefficient_pairs.size(), paper.pair_names().size());
  // A cross pair is the difference of three experiments' angles over the slope.
  const double tol = 4 * std::sqrt(3.0) * kSigma / 40;
  for (size_t k = 0; k < r.coefficient_pairs.size(); ++k) {
    EXPECT_NEAR(r.declared.coefficients[k], truth.at(r.coefficient_pairs[k]), tol) << r.coefficient_pairs[k];
  }
  EXPECT_FALSE(r.misfit);
  EXPECT_EQ(r.added, "");
}

TEST(Loop, NoHiddenEffectAddsNothing) {
  const std::vector<std::string> names = two_effects(load_measured_data(kPaper));
  Case c = make_case(names[0], names[1], 0.0, 0.0);
  AnalyticSimulator sim(c.responses, 1);
  const DiagnosisResult r = run_diagnosis(settings_for(names), c.data, sim);
  EXPECT_FALSE(r.misfit);
  EXPECT_EQ(r.added, "");
  EXPECT_EQ(r.added_second, "");
  EXPECT_NEAR(r.declared.mu, 0.05, 4 * kSigma / 40);
}

TEST(Loop, HeldOutPredictionCarriesTheCoefficientsUncertainty) {
  // Linear responses with the same packing noise at every coefficient: the affine slopes are
  // the analytic ones, and the unified coefficient's variance is 1 / Σ (slope_i / σ_i)² over the
  // fitted rows. A held-out row's prediction takes |slope_F| times its standard deviation.
  const std::vector<std::string> names = two_effects(load_measured_data(kPaper));
  Case c = make_case(names[0], names[1], 0.0, 0.0);
  AnalyticSimulator sim(c.responses, 1);
  DiagnoseSettings s = settings_for(names);
  s.fitted = {"A", "B", "C", "D", "E"};
  s.held_out = {"F"};
  const DiagnosisResult r = run_diagnosis(s, c.data, sim);
  auto slope = [&](const std::string& id) {
    double t = 0;
    for (const auto& [pair, v] : c.responses.at(id).slopes) t += v;
    return t;
  };
  double info = 0;
  int held = 0;
  for (const ResidualRow& row : r.declared.rows) {
    if (!row.fitted) continue;
    EXPECT_EQ(row.param_sd, 0.0) << row.experiment;
    info += std::pow(slope(row.experiment) / row.sigma, 2);
  }
  const double expected = std::abs(slope("F")) / std::sqrt(info);
  for (const ResidualRow& row : r.declared.rows) {
    if (row.fitted) continue;
    ++held;
    EXPECT_NEAR(row.param_sd, expected, 1e-6 * expected) << row.observable;
    const double sim_var = row.sim_std * row.sim_std / s.replicates;
    EXPECT_NEAR(row.sigma * row.sigma, row.measured_se * row.measured_se + sim_var + expected * expected,
                1e-9 * row.sigma * row.sigma);
  }
  EXPECT_EQ(held, 3);
}

}  // namespace
}  // namespace demcal::calib
