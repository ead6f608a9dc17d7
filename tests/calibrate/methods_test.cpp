// The detailed, unified and joint methods on the analytic simulator, whose roots are known:
// recovered values within a tolerance computed from the noise and the slopes, intervals that
// cover the truth, the non-identifiable pair reported so, whole sweeps sent as one batch,
// cancellation, and input errors that name their field.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "calibrate/calibration.h"
#include "calibrate/methods/method.h"
#include "calibrate/simulators/analytic_simulator.h"
#include "dem/errors.h"

namespace demcal::calib {
namespace {

constexpr double kNoise = 0.3;    // simulation std per replicate (unit: deg)
constexpr double kMeasStd = 0.3;  // measurement std, n = 6 (unit: deg)

// Paper-like responses: self pairs steep on their own experiment, cross pairs on the mixtures,
// HT-S almost without effect (the paper's Eq. 22 case).
std::map<std::string, AnalyticResponse> responses(double saturation = 0) {
  auto r = [&](double base, std::map<std::string, double> slopes) {
    AnalyticResponse a;
    a.base = base;
    a.slopes = std::move(slopes);
    a.saturation = saturation;
    a.noise_std = kNoise;
    return a;
  };
  return {{"HT-Al", r(18, {{"HT-HT", 80}})},
          {"SC-Al", r(13, {{"SC-SC", 110}})},
          {"S-Al", r(5, {{"S-S", 110}})},
          {"HT+S-Al", r(10, {{"HT-HT", 40}, {"S-S", 30}, {"HT-S", 0.5}})},
          {"SC+S-Al", r(8, {{"SC-SC", 30}, {"S-S", 40}, {"SC-S", 35}})},
          {"HT+SC-Al", r(12, {{"HT-HT", 50}, {"SC-SC", 40}, {"HT-SC", 20}})},
          {"MIX-Al", r(20, {{"HT-HT", 12}, {"SC-SC", 12}, {"S-S", 12}, {"HT-S", 12}, {"SC-S", 12}, {"HT-SC", 12}})},
          {"MIX-Glass", r(22, {{"HT-HT", 12}, {"SC-SC", 12}, {"S-S", 12}, {"HT-S", 12}, {"SC-S", 12}, {"HT-SC", 12}})}};
}

const ParamValues kTruth = {{"HT-HT", 0.025}, {"SC-SC", 0.06}, {"S-S", 0.12},
                            {"HT-S", 0.05},   {"SC-S", 0.15},  {"HT-SC", 0.07}};

// Measured targets are the noise-free responses at the truth.
MeasuredDataSet data_for(const AnalyticSimulator& sim, const ParamValues& truth = kTruth) {
  MeasuredDataSet d;
  d.source = "analytic";
  auto add = [&](const std::string& id, std::map<std::string, int> comp, const std::string& role,
                 const std::string& container = "aluminum_cylinder") {
    Experiment e;
    e.id = id;
    e.container = container;
    e.composition = std::move(comp);
    e.role = role;
    Observable o;
    o.mean = sim.expected(id, truth);
    o.std = kMeasStd;
    o.n = 6;
    e.observed["angle"] = o;
    d.experiments.push_back(e);
  };
  add("HT-Al", {{"HT", 845}}, "calibration");
  add("SC-Al", {{"SC", 845}}, "calibration");
  add("S-Al", {{"S", 845}}, "calibration");
  add("HT+S-Al", {{"HT", 200}, {"S", 200}}, "calibration");
  add("SC+S-Al", {{"SC", 200}, {"S", 200}}, "calibration");
  add("HT+SC-Al", {{"HT", 200}, {"SC", 200}}, "calibration");
  add("MIX-Al", {{"HT", 366}, {"SC", 394}, {"S", 85}}, "validation");
  add("MIX-Glass", {{"HT", 366}, {"SC", 394}, {"S", 85}}, "validation", "organic_glass_box");
  return d;
}

// The root of a linear response in `pair` with the other pairs at `table`: what a step that
// holds them fixed aims at, and what its (conditional) interval must cover.
double conditional_root(const AnalyticSimulator& sim, const CoefficientResult& c, ParamValues table) {
  table[c.pair] = 0;
  const double f0 = sim.expected(c.experiment, table);
  table[c.pair] = 1;
  return (c.target - f0) / (sim.expected(c.experiment, table) - f0);
}

// Root error budget of the detailed method: with common random numbers the packing noise
// shifts a whole sweep by the mean of its replicates' draws (std σ/√R), giving a root error of
// that over the slope; a cross pair also inherits the self errors through their slopes.
struct Tolerances {
  std::map<std::string, double> tol;
  explicit Tolerances(int R) {
    const double shift = 3 * kNoise / std::sqrt(R);
    tol["HT-HT"] = shift / 80;
    tol["SC-SC"] = shift / 110;
    tol["S-S"] = shift / 110;
    tol["SC-S"] = (shift + 30 * tol["SC-SC"] + 40 * tol["S-S"]) / 35;
    tol["HT-SC"] = (shift + 50 * tol["HT-HT"] + 40 * tol["SC-SC"]) / 20;
  }
};

TEST(Methods, DetailedRecoversKnownRootsWithEveryFit) {
  for (const std::string fit : {"linear", "quadratic", "gp"}) {
    AnalyticSimulator sim(responses());
    const MeasuredDataSet d = data_for(sim);
    CalibrationSettings s;
    s.fit = fit;
    s.replicates = 3;
    s.sweep = {0.005, 0.05, 0.1, 0.14, 0.18};
    std::vector<CalibrationProgress> seen;
    const CalibrationResult r = run_calibration(s, d, sim, [&](const CalibrationProgress& p) { seen.push_back(p); });
    const Tolerances t(s.replicates);
    for (const auto& [pair, tol] : t.tol) {
      const CoefficientResult& c = r.step(pair);
      EXPECT_NEAR(c.value, kTruth.at(pair), tol) << fit << " " << pair;
      EXPECT_TRUE(c.identifiable) << fit << " " << pair << ": " << c.note;
      const double aim = conditional_root(sim, c, r.coefficients);
      EXPECT_LE(c.lo, aim) << fit << " " << pair;
      EXPECT_GE(c.hi, aim) << fit << " " << pair;
      EXPECT_DOUBLE_EQ(r.coefficients.at(pair), c.value);
      EXPECT_NEAR(c.sim_std, kNoise, 0.3) << "pooled over replicates";
    }
    // HT-S barely moves its angle: not determined, the table keeps the middle of the range.
    const CoefficientResult& hts = r.step("HT-S");
    EXPECT_FALSE(hts.identifiable) << fit;
    EXPECT_NE(hts.note.find("not determined"), std::string::npos);
    EXPECT_NEAR(r.coefficients.at("HT-S"), 0.5 * (hts.lo + hts.hi), 1e-12);
    // Its value is no root, so no confirming run is made for it.
    EXPECT_FALSE(hts.confirmed);
    EXPECT_EQ(hts.requests, 5 * 3);
    // One batch per sweep, one per confirming run of the five determined pairs, one for the
    // validation set.
    EXPECT_EQ(sim.batches(), 6 + 5 + 1) << fit;
    EXPECT_EQ(r.requests, 6 * 5 * 3 + 5 * 3 + 2 * 3);
    ASSERT_EQ(r.validation.size(), 2u);
    EXPECT_LT(r.validation[0].relative_error, 0.05);
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.back().done, r.requests);
    EXPECT_EQ(seen.back().planned, r.requests);
    EXPECT_EQ(seen.back().phase, "done");
    EXPECT_EQ(seen[seen.size() - 2].phase, "validation");
    for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].done, seen[i - 1].done);
  }
}

TEST(Methods, ConfirmAlwaysAlsoRunsTheUndeterminedPair) {
  // The HT-S step of the test above with "confirm": "always": the same sweep, value and
  // verdict, and its confirming run at that value on the same packings.
  for (const bool always : {false, true}) {
    AnalyticSimulator sim(responses());
    const MeasuredDataSet d = data_for(sim);
    CalibrationSettings s;
    s.replicates = 3;
    s.sweep = {0.005, 0.05, 0.1, 0.14, 0.18};
    s.confirm_always = always;
    std::vector<CalibrationProgress> seen;
    const CalibrationResult r = run_calibration(s, d, sim, [&](const CalibrationProgress& p) { seen.push_back(p); });
    const CoefficientResult& hts = r.step("HT-S");
    EXPECT_FALSE(hts.identifiable);
    EXPECT_EQ(hts.confirmed, always);
    EXPECT_EQ(hts.requests, (5 + (always ? 1 : 0)) * 3);
    if (always) {
      ParamValues at = r.coefficients;
      EXPECT_NEAR(hts.confirm, sim.expected(hts.experiment, at), 4 * kNoise / std::sqrt(3.0));
    }
    for (const CoefficientResult& c : r.steps) EXPECT_EQ(c.confirmed, always || c.identifiable) << c.pair;
    // The runs left out were taken off the plan: before "done" the plan is what was run.
    ASSERT_GE(seen.size(), 2u);
    EXPECT_EQ(seen[seen.size() - 2].phase, "validation");
    EXPECT_EQ(seen[seen.size() - 2].planned, r.requests);
  }
}

TEST(Methods, IntervalsCoverAtAboutTheirLevel) {
  // 40 packings (seeds) × 5 identifiable pairs: a 95 % interval should miss about 10 times.
  int covered = 0, total = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    AnalyticSimulator sim(responses(), 1000 * seed);
    CalibrationSettings s;
    s.replicates = 3;
    const CalibrationResult r = run_calibration(s, data_for(sim), sim);
    for (const CoefficientResult& c : r.steps) {
      if (c.pair == "HT-S") {
        EXPECT_FALSE(c.identifiable) << "seed " << seed;
        continue;
      }
      const double aim = conditional_root(sim, c, r.coefficients);
      covered += c.lo <= aim && aim <= c.hi;
      ++total;
    }
  }
  EXPECT_EQ(total, 200);
  EXPECT_GE(covered, 0.88 * total);
}

TEST(Methods, NoiseFreeLinearResponsesGiveExactRoots) {
  auto resp = responses();
  for (auto& [id, a] : resp) a.noise_std = 0;
  AnalyticSimulator sim(resp);
  CalibrationSettings s;
  s.replicates = 1;
  s.sim_std_floor = 0;
  const CalibrationResult r = run_calibration(s, data_for(sim), sim);
  for (const std::string p : {"HT-HT", "SC-SC", "S-S", "SC-S", "HT-SC"}) EXPECT_NEAR(r.step(p).value, kTruth.at(p), 1e-9) << p;
}

// Replicates until determined. The interval of a self pair is about
// 2 z sqrt(se² + σ²/R + var_fit) / slope wide: its floor, R → ∞, is 2 z se / slope, the measured
// mean's own error. With a tolerance above the floor the design must add packings until the
// interval is narrower than the tolerance; below the floor it must stop at once and say why;
// with the measured value beyond what the bounds reach it must say that, not add runs forever.
TEST(Methods, ReplicatesUntilDetermined) {
  AnalyticSimulator sim(responses());
  const MeasuredDataSet d = data_for(sim);
  CalibrationSettings s;
  s.replicates = 2;
  s.max_replicates = 64;
  const double se = kMeasStd / std::sqrt(6.0);
  const double z = 1.959963984540054;
  const double floor_ht = 2 * z * se / 80;  // HT-HT: slope 80 deg per unit
  s.interval_tolerance = 1.6 * floor_ht;    // reachable: the R → ∞ width is 2 z sqrt(se² + σ²/64)/80 < this
  ASSERT_LT(2 * z * std::sqrt(se * se + kNoise * kNoise / 64) / 80, s.interval_tolerance);
  std::vector<CalibrationProgress> seen;
  const CalibrationResult r = run_calibration(s, d, sim, [&](const CalibrationProgress& p) { seen.push_back(p); });
  for (const std::string pair : {"HT-HT", "SC-SC", "S-S"}) {
    const CoefficientResult& c = r.step(pair);
    EXPECT_EQ(c.design, "determined") << pair << ": " << c.note;
    EXPECT_LE(c.hi - c.lo, s.interval_tolerance) << pair;
    EXPECT_TRUE(c.identifiable) << pair;
    const double aim = conditional_root(sim, c, r.coefficients);
    EXPECT_LE(c.lo, aim) << pair;
    EXPECT_GE(c.hi, aim) << pair;
    for (const SweepPoint& p : c.sweep) EXPECT_EQ(static_cast<int>(p.values.size()), c.replicates) << pair;
    EXPECT_EQ(c.requests, 4 * c.replicates + c.replicates) << pair << ": sweep and confirming run at the final count";
  }
  // Two packings do not get HT-HT there (2 z sqrt(se² + σ²/2)/80 > the tolerance): it took more.
  ASSERT_GT(2 * z * std::sqrt(se * se + kNoise * kNoise / 2) / 80, s.interval_tolerance);
  EXPECT_GT(r.step("HT-HT").replicates, 2);
  EXPECT_EQ(seen.back().planned, r.requests);  // the added runs are planned before they run

  // Below the floor: no number of packings helps, and none is added.
  CalibrationSettings tight = s;
  tight.interval_tolerance = 0.6 * floor_ht;
  AnalyticSimulator sim2(responses());
  const CoefficientResult ht = run_calibration(tight, data_for(sim2), sim2).step("HT-HT");
  EXPECT_EQ(ht.design, "measurement-limited") << ht.note;
  EXPECT_EQ(ht.replicates, 2);
  EXPECT_NE(ht.note.find("measurement-limited"), std::string::npos);

  // Out of reach: HT-Al measured at the response of mu = 0.5, far beyond the bounds' 0.18.
  ParamValues far = kTruth;
  far["HT-HT"] = 0.5;
  AnalyticSimulator sim3(responses());
  const CoefficientResult out = run_calibration(s, data_for(sim3, far), sim3).step("HT-HT");
  EXPECT_EQ(out.design, "out of reach") << out.note;
  EXPECT_FALSE(out.identifiable);
  EXPECT_EQ(out.replicates, 2);
}

// A target just beyond what the bounds reach but within the noise band (noise-free responses,
// the simulation std at its floor 0.1°: band z·sqrt(se² + 0.1²/2) = 0.28° against HT-HT's
// 80°/unit × 0.003 = 0.24° past the upper bound) has no root in bounds and an interval that
// ends at the bound: the coefficient is bounded on one side only, and says so.
TEST(Methods, NoRootAndAnIntervalAtTheBoundIsOneSided) {
  auto resp = responses();
  for (auto& [id, a] : resp) a.noise_std = 0;
  AnalyticSimulator sim(resp);
  CalibrationSettings s;
  ParamValues beyond = kTruth;
  beyond["HT-HT"] = s.default_bounds.hi + 0.003;
  const double se = kMeasStd / std::sqrt(6.0), z = 1.959963984540054;
  ASSERT_LT(80 * 0.003, z * std::sqrt(se * se + 0.1 * 0.1 / 2));
  const CoefficientResult c = run_calibration(s, data_for(sim, beyond), sim).step("HT-HT");
  EXPECT_TRUE(c.identifiable) << c.note;
  EXPECT_TRUE(c.one_sided) << c.note;
  EXPECT_EQ(c.status(), "bounded on one side only");
  EXPECT_DOUBLE_EQ(c.hi, s.default_bounds.hi);
  EXPECT_GT(c.lo, s.default_bounds.lo);
  EXPECT_NE(c.note.find("the data say only mu >= "), std::string::npos) << c.note;
  // Inside the bounds the same step has its root and is determined.
  AnalyticSimulator sim2(resp);
  const CoefficientResult in = run_calibration(s, data_for(sim2), sim2).step("HT-HT");
  EXPECT_FALSE(in.one_sided);
  EXPECT_EQ(in.status(), "determined");
}

// Multi-fidelity. The cheap fidelity (stiffness_scale 0.001 as an effect on each request) lowers
// every angle by 2° (slope −2000 per unit of scale) on the same packings: reference − cheap =
// +2 exactly, up to the jitter that common packings do not remove. Over 60 packing seeds × the
// three self pairs the test of constancy is a 95 % test of a true hypothesis: it must call the
// shift constant in at least 90 % of the steps (binomial: 95 % ± 1.6 %), and where it does, the
// shift must lie within 4 of its true standard deviations of 2 and the interval cover the root
// as often as the single-fidelity coverage test requires. The runs at each fidelity are counted.
TEST(Methods, MultiFidelityCorrectsAConstantShift) {
  auto resp = responses();
  constexpr double kJitter = 0.15, kCheap = 0.001, kShift = 2.0;
  for (auto& [id, a] : resp) {
    a.jitter_std = kJitter;
    a.effect_slopes["stiffness_scale"] = -kShift / kCheap;
  }
  CalibrationSettings s;
  s.replicates = 4;
  s.fidelity.stiffness_scale = kCheap;
  s.fidelity.reference_replicates = 2;
  int steps = 0, constant = 0, covered = 0;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    AnalyticSimulator sim(resp, 1000 * seed);
    const CalibrationResult r = run_calibration(s, data_for(sim), sim);
    for (const std::string pair : {"HT-HT", "SC-SC", "S-S"}) {
      const CoefficientResult& c = r.step(pair);
      const FidelityRecord& f = c.fidelity;
      ASSERT_TRUE(f.used) << pair;
      ASSERT_EQ(f.points.size(), 2u);
      EXPECT_NEAR(f.threshold, 4.302653, 1e-5) << "Student's t, 95 %, dof 2(2 − 1)";
      ++steps;
      if (!f.constant) {
        EXPECT_EQ(f.reference_runs, 4 * 4 + 4) << "the sweep rerun at the reference, and the confirming run";
        continue;
      }
      ++constant;
      EXPECT_EQ(f.verdict, "constant shift");
      for (const FidelityShift& p : f.points) EXPECT_EQ(p.reference.size(), 2u);
      // The shift is the mean of 2 ends × 2 packings of jitter differences, var 2 j² each:
      // its std is j/√2 (the estimated se, from 2 dof, is too rough to be a tolerance).
      EXPECT_NEAR(f.shift, kShift, 4 * kJitter / std::sqrt(2.0)) << pair << " seed " << seed;
      EXPECT_EQ(f.low_runs, 4 * 4) << pair << ": the sweep, 4 values × 4 packings, at the cheap fidelity";
      EXPECT_EQ(f.reference_runs, 2 * 2 + 2) << pair << ": 2 ends × 2 packings and the confirming run on the same 2";
      EXPECT_EQ(c.requests, f.low_runs + f.reference_runs) << pair;
      const double aim = conditional_root(sim, c, r.coefficients);
      covered += c.lo <= aim && aim <= c.hi ? 1 : 0;
    }
  }
  EXPECT_EQ(steps, 180);
  EXPECT_GE(constant, 0.90 * steps);
  EXPECT_GE(covered, 0.88 * constant);
}

// A shift that changes along the sweep (the cheap runs' slope halved: −40·mu per unit of the
// effect, on HT-HT's slope of 80, is 7° across the sweep against a noise of tenths) must be
// called not constant, and the sweep rerun at the reference fidelity: the step is then the
// single-fidelity one, root and interval included.
TEST(Methods, MultiFidelityFallsBackWhenTheShiftIsNotConstant) {
  auto resp = responses();
  constexpr double kCheap = 0.001;
  for (auto& [id, a] : resp) {
    a.jitter_std = 0.15;
    a.effect_slopes["stiffness_scale"] = -2.0 / kCheap;
    a.effect_mu_slopes["stiffness_scale"] = -40.0 / kCheap;
  }
  AnalyticSimulator sim(resp);
  CalibrationSettings s;
  s.replicates = 2;
  s.fidelity.stiffness_scale = kCheap;
  const CalibrationResult r = run_calibration(s, data_for(sim), sim);
  const CoefficientResult& c = r.step("HT-HT");
  EXPECT_FALSE(c.fidelity.constant) << c.note;
  EXPECT_NE(c.fidelity.verdict.find("not constant"), std::string::npos);
  EXPECT_EQ(c.fidelity.shift, 0);
  EXPECT_NEAR(c.fidelity.difference, 40.0 * (c.fidelity.points[1].mu - c.fidelity.points[0].mu),
              4 * c.fidelity.difference_se);
  for (const SweepPoint& p : c.sweep) EXPECT_EQ(p.values.size(), 2u);
  EXPECT_EQ(c.fidelity.reference_runs, 4 * 2 + 2) << "the whole sweep and the confirming run at the reference";
  const double aim = conditional_root(sim, c, r.coefficients);
  EXPECT_LE(c.lo, aim) << c.note;
  EXPECT_GE(c.hi, aim);
  // The reference sweep is the single-fidelity one: the same root as without fidelity.
  AnalyticSimulator plain_sim(resp);
  CalibrationSettings plain = s;
  plain.fidelity = {};
  const CoefficientResult p = run_calibration(plain, data_for(plain_sim), plain_sim).step("HT-HT");
  EXPECT_DOUBLE_EQ(c.value, p.value);
}

TEST(Methods, DetailedWithNloptFindsTheRoots) {
  AnalyticSimulator sim(responses());
  CalibrationSettings s;
  s.solver = "nlopt";
  s.replicates = 4;
  s.max_evaluations = 15;
  const CalibrationResult r = run_calibration(s, data_for(sim), sim);
  const Tolerances t(s.replicates);
  for (const auto& [pair, tol] : t.tol) {
    const CoefficientResult& c = r.step(pair);
    // The optimiser stops within a quarter of the noise band of the target: add that.
    const double stop = 0.25 * std::sqrt(c.target_std_error * c.target_std_error + c.sim_std * c.sim_std / 4) / std::abs(c.slope);
    EXPECT_NEAR(c.value, kTruth.at(pair), tol + stop) << pair << ": " << c.note;
    const double aim = conditional_root(sim, c, r.coefficients);
    EXPECT_LE(c.lo, aim) << pair;
    EXPECT_GE(c.hi, aim) << pair;
  }
  EXPECT_FALSE(r.step("HT-S").identifiable);
}

TEST(Methods, UnifiedRecoversTheCommonValue) {
  AnalyticSimulator sim(responses());
  // Measured MIX-Al made with one value for every pair.
  ParamValues common;
  for (const std::string& p : pair_names()) common[p] = 0.09;
  const MeasuredDataSet d = data_for(sim, common);
  CalibrationSettings s;
  s.method = "unified";
  s.replicates = 4;
  const CalibrationResult r = run_calibration(s, d, sim);
  ASSERT_EQ(r.steps.size(), 1u);
  const CoefficientResult& u = r.steps[0];
  EXPECT_EQ(u.experiment, "MIX-Al");
  EXPECT_NEAR(u.value, 0.09, 3 * kNoise / std::sqrt(4.0) / 72);
  EXPECT_NEAR(u.slope, 72, 1e-6);
  EXPECT_LE(u.lo, 0.09);
  EXPECT_GE(u.hi, 0.09);
  for (const std::string& p : pair_names()) EXPECT_DOUBLE_EQ(r.coefficients.at(p), u.value);
  ASSERT_EQ(r.validation.size(), 2u);  // MIX-Al (flagged as fitted on) and MIX-Glass
  EXPECT_NEAR(r.validation[1].simulated, sim.expected("MIX-Glass", common), 3 * kNoise / 2 + 72 * 0.01);
}

TEST(Methods, JointRecoversAllPairsAndFlagsTheFlatOne) {
  AnalyticSimulator sim(responses());
  CalibrationSettings s;
  s.method = "joint";
  s.replicates = 3;
  s.max_evaluations = 40;
  const CalibrationResult r = run_calibration(s, data_for(sim), sim);
  ASSERT_EQ(r.steps.size(), 6u);
  for (const CoefficientResult& c : r.steps) {
    if (c.pair == "HT-S") continue;
    EXPECT_TRUE(c.identifiable) << c.pair << ": " << c.note;
    EXPECT_LE(c.lo, kTruth.at(c.pair)) << c.pair;
    EXPECT_GE(c.hi, kTruth.at(c.pair)) << c.pair;
    EXPECT_LT(c.hi - c.lo, 0.08) << c.pair;
  }
  const Tolerances t(s.replicates);
  EXPECT_NEAR(r.step("HT-HT").value, 0.025, t.tol.at("HT-HT") + 0.002);
  EXPECT_NEAR(r.step("SC-S").slope, 35, 1e-6);  // the most sensitive experiment's column
  EXPECT_EQ(r.step("SC-S").experiment, "SC+S-Al");
  const CoefficientResult& hts = r.step("HT-S");
  EXPECT_FALSE(hts.identifiable);
  EXPECT_DOUBLE_EQ(hts.lo, s.default_bounds.lo);
  EXPECT_DOUBLE_EQ(hts.hi, s.default_bounds.hi);
}

TEST(Methods, JointWithOneExperimentFitsOnePair) {
  AnalyticSimulator sim(responses());
  MeasuredDataSet d = data_for(sim);
  std::erase_if(d.experiments, [](const Experiment& e) { return e.id != "HT-Al"; });
  CalibrationSettings s;
  s.method = "joint";
  s.replicates = 3;
  const CalibrationResult r = run_calibration(s, d, sim);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].pair, "HT-HT");
  EXPECT_NEAR(r.steps[0].value, 0.025, 3 * kNoise / std::sqrt(3.0) / 80 + 0.001);
  EXPECT_DOUBLE_EQ(r.coefficients.at("SC-S"), 0.05);  // involved nowhere: the fixed value
  int kept = 0;
  for (const std::string& n : r.notes) kept += n.find("no calibration experiment involves it") != std::string::npos;
  EXPECT_EQ(kept, 5);
}

TEST(Methods, MissingExperimentKeepsTheFixedValue) {
  AnalyticSimulator sim(responses());
  MeasuredDataSet d = data_for(sim);
  std::erase_if(d.experiments, [](const Experiment& e) { return e.id == "HT+S-Al"; });
  CalibrationSettings s;
  s.fixed["S-HT"] = 0.07;  // any spelling of the pair
  const CalibrationResult r = run_calibration(s, d, sim);
  EXPECT_EQ(r.steps.size(), 5u);
  EXPECT_DOUBLE_EQ(r.coefficients.at("HT-S"), 0.07);
  bool noted = false;
  for (const std::string& n : r.notes) noted = noted || n.find("HT-S: the data set has no calibration experiment") == 0;
  EXPECT_TRUE(noted);
}

TEST(Methods, CancellationStopsEverySolver) {
  for (const std::string method : {"detailed", "joint"})
    for (const std::string solver : {"surrogate", "nlopt"}) {
      AnalyticSimulator sim(responses());
      sim.cancel_after(20);
      CalibrationSettings s;
      s.method = method;
      s.solver = solver;
      EXPECT_THROW(run_calibration(s, data_for(sim), sim), Cancelled) << method << " " << solver;
    }
}

TEST(Methods, BadSettingsNameTheirField) {
  AnalyticSimulator sim(responses());
  const MeasuredDataSet d = data_for(sim);
  auto field_of = [&](const CalibrationSettings& s) {
    try {
      run_calibration(s, d, sim);
    } catch (const InputError& e) {
      return e.field;
    }
    return std::string("(no error)");
  };
  CalibrationSettings s;
  s.method = "bayesian";
  EXPECT_EQ(field_of(s), "calibration.method");
  s = {};
  s.fit = "spline";
  EXPECT_EQ(field_of(s), "calibration.fit");
  s = {};
  s.bounds["HT-S"] = {0.1, 0.05};
  EXPECT_EQ(field_of(s), "calibration.bounds.HT-S");
  s = {};
  s.fixed["HT-XX"] = 0.1;
  EXPECT_EQ(field_of(s), "calibration.fixed.HT-XX");
  s = {};
  s.solver = "nlopt";
  s.algorithm = "LD_MMA";
  EXPECT_EQ(field_of(s), "calibration.algorithm");
  s = {};
  s.validate = {"MIX-Steel"};
  EXPECT_EQ(field_of(s), "calibration.validate[0]");
  s = {};
  s.fit = "quadratic";
  s.sweep = {0.01, 0.1};
  EXPECT_EQ(field_of(s), "calibration.sweep");
  s = {};
  s.observable = "discharge_time";
  EXPECT_EQ(field_of(s), "calibration.observable");
  EXPECT_EQ(sim.requests(), 0);  // nothing simulated for a bad job
}

// The analytic simulator, keeping every request it is sent (and each batch's experiments);
// `parallel` says it runs a batch side by side, as the DEM simulator with a pool does.
class Recording : public Simulator {
 public:
  explicit Recording(AnalyticSimulator& inner, bool parallel = false) : inner_(inner), parallel_(parallel) {}
  std::string name() const override { return inner_.name(); }
  std::vector<Observation> evaluate(const std::vector<EvalRequest>& batch) override {
    seen.insert(seen.end(), batch.begin(), batch.end());
    std::set<std::string> experiments;
    for (const EvalRequest& q : batch) experiments.insert(q.experiment);
    batches.push_back(experiments);
    return inner_.evaluate(batch);
  }
  int simulations_run() const override { return inner_.simulations_run(); }
  int requests() const override { return inner_.requests(); }
  bool runs_batches_in_parallel() const override { return parallel_; }
  std::vector<EvalRequest> seen;
  std::vector<std::set<std::string>> batches;

 private:
  AnalyticSimulator& inner_;
  bool parallel_;
};

// With a simulator that runs batches in parallel, the detailed method's independent steps (the
// three self pairs, then the three cross pairs) send their batches merged — and every number
// of the result is the one the steps give one after the other.
TEST(Methods, DetailedStepsSideBySideGiveTheSameResult) {
  AnalyticSimulator alone_sim(responses()), side_sim(responses());
  const MeasuredDataSet d = data_for(alone_sim);
  CalibrationSettings s;
  s.replicates = 2;
  s.interval_tolerance = 0.02;  // the sequential design: steps that need different numbers of rounds
  s.max_replicates = 8;
  Recording alone(alone_sim, false), side(side_sim, true);
  const CalibrationResult a = run_calibration(s, d, alone);
  const CalibrationResult b = run_calibration(s, d, side);
  EXPECT_EQ(a.coefficients, b.coefficients);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    const CoefficientResult &x = a.steps[i], &y = b.steps[i];
    EXPECT_EQ(x.pair, y.pair);
    EXPECT_EQ(x.value, y.value) << x.pair;
    EXPECT_EQ(x.lo, y.lo) << x.pair;
    EXPECT_EQ(x.hi, y.hi) << x.pair;
    EXPECT_EQ(x.replicates, y.replicates) << x.pair;
    EXPECT_EQ(x.requests, y.requests) << x.pair;
    EXPECT_EQ(x.simulations, y.simulations) << x.pair;
    EXPECT_EQ(x.note, y.note) << x.pair;
  }
  EXPECT_EQ(alone_sim.requests(), side_sim.requests());
  // Merged: the first batch holds the three single-shape sweeps, no batch mixes a self step's
  // experiment with a cross step's, and there are fewer calls than one after the other.
  ASSERT_FALSE(side.batches.empty());
  EXPECT_EQ(side.batches.front(), (std::set<std::string>{"HT-Al", "SC-Al", "S-Al"}));
  for (const std::set<std::string>& e : side.batches) {
    const bool self = e.count("HT-Al") || e.count("SC-Al") || e.count("S-Al");
    const bool cross = e.count("HT+S-Al") || e.count("SC+S-Al") || e.count("HT+SC-Al");
    EXPECT_FALSE(self && cross);
  }
  EXPECT_LT(side.batches.size(), alone.batches.size());
}

// Jobs of different lengths side by side: one that ends after one batch, one that goes on alone
// after the others end, one that fails. Each gets what the simulator gives its batch alone,
// the merged calls hold exactly the jobs still running, and the failure comes out after all.
TEST(Methods, SideBySideJobsEndingAndFailing) {
  AnalyticSimulator analytic(responses());
  const MeasuredDataSet d = data_for(analytic);
  AnalyticSimulator reference_sim(responses());
  Recording side(analytic, true);
  CalibrationSettings s;
  const std::function<void(const CalibrationProgress&)> no_progress;  // RunContext keeps a reference
  detail::RunContext ctx(s, d, side, no_progress);
  auto batch = [&](const std::string& experiment, double mu) {
    ParamValues p = kTruth;
    for (auto& [pair, v] : p) v = mu;
    return std::vector<EvalRequest>{{experiment, p, 0, {}, "all"}, {experiment, p, 1, {}, "all"}};
  };
  std::vector<double> got_long, want_long;
  const std::vector<std::function<void()>> jobs = {
      [&] { ctx.evaluate(batch("HT-Al", 0.1), "short"); },
      [&] {
        for (int k = 0; k < 3; ++k)
          for (const Observation& o : ctx.evaluate(batch("SC-Al", 0.1 * k), "long")) got_long.push_back(o.angle);
        EXPECT_EQ(ctx.requests_made(), 6);
      },
      [&] {
        ctx.evaluate(batch("S-Al", 0.2), "failing");
        throw SimulationError("this step failed");
      }};
  EXPECT_THROW(ctx.side_by_side(jobs), SimulationError);
  for (int k = 0; k < 3; ++k)
    for (const Observation& o : reference_sim.evaluate(batch("SC-Al", 0.1 * k))) want_long.push_back(o.angle);
  EXPECT_EQ(got_long, want_long);
  ASSERT_EQ(side.batches.size(), 3u);
  EXPECT_EQ(side.batches[0], (std::set<std::string>{"HT-Al", "SC-Al", "S-Al"}));
  EXPECT_EQ(side.batches[1], (std::set<std::string>{"SC-Al"}));
  EXPECT_EQ(side.batches[2], (std::set<std::string>{"SC-Al"}));
  EXPECT_EQ(ctx.requests_made(), 10);  // after side_by_side: every job's requests (2 + 6 + 2)
}

TEST(Methods, CancellationStopsStepsSideBySide) {
  AnalyticSimulator analytic(responses());
  const MeasuredDataSet d = data_for(analytic);
  Recording side(analytic, true);
  analytic.cancel_after(10);
  CalibrationSettings s;
  s.replicates = 2;
  EXPECT_THROW(run_calibration(s, d, side), Cancelled);
}

// The evaluation records say what each request varies (the status page plots by it): the
// detailed method the pair of the step that runs the experiment, the unified method "all" with
// one value for every pair, the joint method the pair the experiment's own species form, and
// the validation at the final table nothing.
TEST(Methods, EveryRequestNamesWhatItVaries) {
  AnalyticSimulator analytic(responses());
  const MeasuredDataSet d = data_for(analytic);
  for (const std::string method : {"detailed", "unified", "joint"}) {
    Recording sim(analytic);
    CalibrationSettings s;
    s.method = method;
    s.replicates = 2;
    const CalibrationResult r = run_calibration(s, d, sim);
    std::map<std::string, std::string> pair_of;  // experiment → the pair its step fits
    for (const CoefficientResult& c : r.steps) pair_of[c.experiment] = c.pair;
    int validation = 0;
    for (const EvalRequest& q : sim.seen) {
      if (q.varied.empty()) {
        EXPECT_EQ(q.params, r.coefficients) << method << " " << q.experiment;  // the final table
        ++validation;
      } else if (method == "unified") {
        EXPECT_EQ(q.varied, "all");
        for (const auto& [pair, v] : q.params) EXPECT_EQ(v, q.params.begin()->second) << pair;
      } else if (method == "detailed") {
        EXPECT_EQ(q.varied, pair_of.at(q.experiment)) << q.experiment;
      } else {
        const std::map<std::string, int>& comp = d.experiment(q.experiment).composition;  // one or two species
        EXPECT_EQ(q.varied, canonical_pair(comp.begin()->first, comp.rbegin()->first)) << q.experiment;
      }
    }
    EXPECT_EQ(validation, static_cast<int>(r.validation.size()) * s.replicates) << method;
  }
}

}  // namespace
}  // namespace demcal::calib
