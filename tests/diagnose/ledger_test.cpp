// The closing loop's evaluation ledger (calibrate/diagnose/ledger.h): what it records per point,
// how it finds points by model and coordinates, the pooled noise and combined σ it gives, each
// computed here from the recorded replicates, and which keys two points' runs differ in.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/diagnose/ledger.h"

namespace demcal::calib {
namespace {

Observation obs(double angle, double height) {
  Observation o;
  o.ok = true;
  o.angle = o.angle_x = o.angle_y = angle;
  o.pile_height = height;
  return o;
}

/// Two experiments: A fitted (angle, height), B held out (angle).
EvaluationLedger two_experiments(int replicates) {
  return EvaluationLedger({{"A", "angle", true, 20.0, 0.3}, {"A", "pile_height", true, 12.0, 0.2}, {"B", "angle", false, 25.0, 0.4}},
                          {{"angle", 0.1}, {"pile_height", 0.5}}, replicates);
}

TEST(Ledger, RecordsReplicatesAndMeansPerKey) {
  EvaluationLedger ledger = two_experiments(2);
  EXPECT_EQ(ledger.n_fitted(), 2);
  EXPECT_EQ(ledger.n_held_out(), 1);
  // The replicates may come in any order of experiments; each goes to its own keys.
  const LedgerPoint& p = ledger.record("", 0.05, 0, {"A", "B", "A", "B"},
                                       {obs(19, 11), obs(24, 0), obs(21, 13), obs(26, 0)});
  EXPECT_EQ(p.model, "");
  EXPECT_EQ(p.reps[0], (std::vector<double>{19, 21}));
  EXPECT_EQ(p.reps[1], (std::vector<double>{11, 13}));
  EXPECT_EQ(p.reps[2], (std::vector<double>{24, 26}));
  EXPECT_DOUBLE_EQ(p.mean[0], 20.0);
  EXPECT_DOUBLE_EQ(p.mean[1], 12.0);
  EXPECT_DOUBLE_EQ(p.mean[2], 25.0);
  EXPECT_EQ(ledger.measured(), Eigen::Vector3d(20.0, 12.0, 25.0));
}

TEST(Ledger, FindsPointsByModelAndCoordinates) {
  EvaluationLedger ledger = two_experiments(2);
  const std::vector<std::string> ex = {"A", "A", "B", "B"};
  const std::vector<Observation> o = {obs(19, 11), obs(21, 13), obs(24, 0), obs(26, 0)};
  ledger.record("", 0.05, 0, ex, o);
  ledger.record("", 0.09, 0, ex, o);
  ledger.record("cohesion", 0.05, 1e4, ex, o);
  ledger.record("cohesion", 0.06, 2e4, ex, o);
  ASSERT_NE(ledger.find("", 0.09, 0), nullptr);
  EXPECT_EQ(ledger.find("", 0.09, 0)->mu, 0.09);
  EXPECT_EQ(ledger.find("cohesion", 0.06, 2e4)->q, 2e4);
  EXPECT_EQ(ledger.find("cohesion", 0.09, 0), nullptr);  // that point is the declared model's
  EXPECT_EQ(ledger.find("size_width", 0.05, 1e4), nullptr);
  EXPECT_EQ(ledger.points().size(), 4u);
  const std::vector<LedgerPoint> c = ledger.points_of("cohesion");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].q, 1e4);
  EXPECT_EQ(c[1].q, 2e4);
  EXPECT_EQ(ledger.points_of("").size(), 2u);
}

TEST(Ledger, PoolsTheNoiseOverEveryPointAndCombinesItWithTheMeasurement) {
  EvaluationLedger ledger = two_experiments(2);
  // Angle of A: {19, 21} and {18, 24}: Σ squares 2 + 18 = 20 over dof 2, s = √10.
  // Height of A: {12, 12.1} and {13, 13.1}: 2·0.0025·2 = 0.01 over dof 2, s = 0.0707 < floor 0.5.
  // Angle of B: {24, 24} twice: s = 0, the floor 0.1.
  ledger.record("", 0.05, 0, {"A", "A", "B", "B"}, {obs(19, 12), obs(21, 12.1), obs(24, 0), obs(24, 0)});
  ledger.record("x", 0.05, 1, {"A", "A", "B", "B"}, {obs(18, 13), obs(24, 13.1), obs(24, 0), obs(24, 0)});
  const Eigen::VectorXd s = ledger.sim_std();
  EXPECT_NEAR(s[0], std::sqrt(10.0), 1e-12);
  EXPECT_EQ(s[1], 0.5);
  EXPECT_EQ(s[2], 0.1);
  // σ² = SE² + s² / R with R = 2.
  const Eigen::VectorXd sig = ledger.sigma();
  EXPECT_NEAR(sig[0], std::sqrt(0.09 + 10.0 / 2), 1e-12);
  EXPECT_NEAR(sig[1], std::sqrt(0.04 + 0.25 / 2), 1e-12);
  EXPECT_NEAR(sig[2], std::sqrt(0.16 + 0.01 / 2), 1e-12);
  const RowWeights w = ledger.weights();
  EXPECT_EQ(w.use, (std::vector<bool>{true, true, false}));
  EXPECT_EQ(w.sigma, sig);
  // Fitted χ² counts the fitted keys only.
  const Eigen::Vector3d pred(21.0, 11.0, 0.0);
  EXPECT_NEAR(ledger.fitted_chi2(pred), std::pow(1.0 / sig[0], 2) + std::pow(1.0 / sig[1], 2), 1e-12);
}

TEST(Ledger, KeysOfAnExperimentAnEffectDoesNotReachDoNotDiffer) {
  // An effect point at the declared point's coefficients: A's runs change, B's are the same
  // runs (the effect does not reach B), so only A's keys differ.
  EvaluationLedger ledger = two_experiments(2);
  const std::vector<std::string> ex = {"A", "A", "B", "B"};
  const LedgerPoint d = ledger.record("", 0.05, 0, ex, {obs(19, 11), obs(21, 13), obs(24, 0), obs(26, 0)});
  const LedgerPoint e = ledger.record("x", 0.05, 1, ex, {obs(19, 11.5), obs(21, 13), obs(24, 0), obs(26, 0)});
  EXPECT_EQ(ledger.differing_keys(d, e), (std::vector<bool>{false, true, false}));
  EXPECT_EQ(ledger.differing_keys(d, d), (std::vector<bool>{false, false, false}));
  // One replicate is enough to differ.
  const LedgerPoint f = ledger.record("x", 0.05, 2, ex, {obs(19, 11), obs(21, 13), obs(24, 0), obs(26.5, 0)});
  EXPECT_EQ(ledger.differing_keys(d, f), (std::vector<bool>{false, false, true}));
}

TEST(Ledger, UnlistedObservableGetsTheDefaultFloor) {
  const EvaluationLedger ledger({{"A", "pile_diameter", true, 100.0, 1.0}}, {{"angle", 0.1}}, 3, 0.25);
  EXPECT_EQ(ledger.floor_of("pile_diameter"), 0.25);
  EXPECT_EQ(ledger.floor_of("angle"), 0.1);
  EXPECT_EQ(ledger.replicates(), 3);
  // No point yet: one run's std is the floor.
  EXPECT_EQ(ledger.sim_std()[0], 0.25);
}

}  // namespace
}  // namespace demcal::calib
