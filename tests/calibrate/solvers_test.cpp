// Surrogate fits, roots, inverse-prediction intervals, identifiability and the NLopt root
// solver, each against answers computed in the test from closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/simulators/analytic_simulator.h"
#include "calibrate/solvers/identifiability.h"
#include "calibrate/solvers/root_nlopt.h"
#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/distributions.h"
#include "dem/errors.h"

namespace demcal::calib {
namespace {

std::vector<Sample> samples_of(const std::vector<double>& mus, double (*f)(double)) {
  std::vector<Sample> s;
  for (double mu : mus) s.push_back({mu, f(mu)});
  return s;
}

double line(double mu) { return 18 + 80 * mu; }
double parabola(double mu) { return 10 + 50 * mu + 200 * mu * mu; }
double saturating(double mu) { return 15 + 60 * 0.08 * (1 - std::exp(-mu / 0.08)); }

TEST(Surrogate, NoiseFreeLinearDataGiveTheExactRoot) {
  const SurrogateFit f = fit_surrogate("linear", samples_of({0.01, 0.03, 0.05, 0.07}, line), 0);
  EXPECT_NEAR(f.coefficients[0], 18, 1e-10);
  EXPECT_NEAR(f.coefficients[1], 80, 1e-9);
  EXPECT_NEAR(f.derivative(0.1), 80, 1e-9);
  EXPECT_NEAR(f.std_error(0.04), 0, 1e-9);  // zero residuals, zero noise
  const RootResult r = find_root(f, 20, 0.005, 0.18);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.mu, 0.025, 1e-12);
  // With no fit variance the interval is the target's own band, ±z·se/slope.
  const double z = z_from_confidence(0.95), se = 0.2;
  const Interval iv = inverse_prediction_interval(f, 20, se, 0.005, 0.18, z);
  ASSERT_FALSE(iv.empty);
  EXPECT_NEAR(iv.lo, 0.025 - z * se / 80, 1e-9);
  EXPECT_NEAR(iv.hi, 0.025 + z * se / 80, 1e-9);
  EXPECT_FALSE(iv.covers_range);
}

TEST(Surrogate, QuadraticFitFindsTheQuadraticRoot) {
  const SurrogateFit f = fit_surrogate("quadratic", samples_of({0.0, 0.05, 0.1, 0.15, 0.2}, parabola), 0);
  EXPECT_NEAR(f.coefficients[2], 200, 1e-6);
  const double target = 16;  // 200 mu² + 50 mu − 6 = 0
  const double exact = (-50 + std::sqrt(2500 + 4 * 200 * 6)) / 400;
  const RootResult r = find_root(f, target, 0.005, 0.18);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.mu, exact, 1e-10);
  EXPECT_NEAR(f.derivative(exact), 50 + 400 * exact, 1e-6);
}

TEST(Surrogate, GaussianProcessFollowsACurvedResponse) {
  std::vector<Sample> s;
  for (int i = 0; i <= 8; ++i) {
    const double mu = 0.005 + 0.175 * i / 8;
    for (int k = 0; k < 2; ++k) s.push_back({mu, saturating(mu) + 0.05 * pseudo_normal("gp", 10 * i + k)});
  }
  const SurrogateFit gp = fit_surrogate("gp", s, 0.05 * 0.05);
  const double target = saturating(0.06);
  const RootResult r = find_root(gp, target, 0.005, 0.18);
  ASSERT_TRUE(r.found);
  const double slope = 60 * std::exp(-0.06 / 0.08);
  EXPECT_NEAR(r.mu, 0.06, 3 * 0.05 / slope);
  EXPECT_NEAR(gp.derivative(0.06), slope, 0.25 * slope);
  EXPECT_GT(gp.std_error(0.06), 0);
  // The straight line cannot follow the curve: its root is further off than the gp's.
  const SurrogateFit lin = fit_surrogate("linear", s, 0.05 * 0.05);
  EXPECT_GT(std::abs(find_root(lin, target, 0.005, 0.18).mu - 0.06), std::abs(r.mu - 0.06));
}

TEST(Surrogate, GaussianProcessOnNoiseFreeLinearDataIsTheLine) {
  const SurrogateFit gp = fit_surrogate("gp", samples_of({0.01, 0.03, 0.05, 0.07}, line), 0);
  EXPECT_NEAR(find_root(gp, 20, 0.005, 0.18).mu, 0.025, 1e-6);
}

TEST(Surrogate, NoRootInBoundsNamesTheNearestBound) {
  const SurrogateFit f = fit_surrogate("linear", samples_of({0.01, 0.05, 0.1, 0.15}, line), 0);
  const RootResult r = find_root(f, 10, 0.005, 0.18);
  EXPECT_FALSE(r.found);
  EXPECT_DOUBLE_EQ(r.mu, 0.005);
  EXPECT_NE(r.note.find("no root in bounds"), std::string::npos);
  EXPECT_NE(r.note.find("lower bound"), std::string::npos);
}

TEST(Surrogate, SplitCompatibleSetIsReportedByItsHull) {
  // (mu − 0.1)² with a target just above its minimum: two narrow bands around 0.09 and 0.11.
  std::vector<Sample> s;
  for (double mu : {0.0, 0.05, 0.1, 0.15, 0.2}) s.push_back({mu, (mu - 0.1) * (mu - 0.1)});
  const SurrogateFit f = fit_surrogate("quadratic", s, 0);
  const Interval iv = inverse_prediction_interval(f, 1e-4, 1e-6, 0.0, 0.2, 1.96);
  ASSERT_FALSE(iv.empty);
  EXPECT_TRUE(iv.hull);
  EXPECT_NEAR(iv.lo, 0.09, 1e-4);
  EXPECT_NEAR(iv.hi, 0.11, 1e-4);
  EXPECT_NE(iv.note.find("hull"), std::string::npos);
  const RootResult r = find_root(f, 1e-4, 0.0, 0.2);
  EXPECT_EQ(r.roots.size(), 2u);
}

TEST(Surrogate, UnknownKindAndTooFewPointsAreInputErrors) {
  EXPECT_THROW(fit_surrogate("cubic", samples_of({0.0, 0.1}, line), 0), InputError);
  EXPECT_THROW(fit_surrogate("quadratic", samples_of({0.0, 0.1}, line), 0), InputError);
  EXPECT_NEAR(z_from_confidence(0.95), 1.959964, 1e-6);
  EXPECT_NEAR(z_from_confidence(0.6827), 1.0, 1e-3);
}

TEST(Identifiability, FlatResponseIsNotDetermined) {
  const SurrogateFit f = fit_surrogate("linear", {{0.01, 18.5}, {0.05, 18.52}, {0.1, 18.49}, {0.15, 18.53}}, 0.01);
  IdentifiabilityInput in;
  in.fit_lo = f.predict(0.005);
  in.fit_hi = f.predict(0.18);
  in.lo = 0.005;
  in.hi = 0.18;
  in.target = 18.1;
  in.target_se = 0.14;
  in.sim_std = 0.1;
  in.interval = inverse_prediction_interval(f, in.target, in.target_se, in.lo, in.hi, in.z);
  in.mus = {0.01, 0.05, 0.1, 0.15};
  in.values = {18.5, 18.52, 18.49, 18.53};
  const Identifiability r = assess_identifiability(in);
  EXPECT_FALSE(r.identifiable);
  EXPECT_NE(r.note.find("not determined"), std::string::npos);
  EXPECT_NE(r.note.find("below every simulated value"), std::string::npos);
  EXPECT_NE(r.note.find("18.49"), std::string::npos);  // the nearest simulated value
  EXPECT_DOUBLE_EQ(r.lo, 0.005);                        // nothing compatible: the whole range
  EXPECT_DOUBLE_EQ(r.hi, 0.18);
}

TEST(Identifiability, SteepResponseIsDeterminedAndWideNoiseIsNot) {
  const SurrogateFit f = fit_surrogate("linear", samples_of({0.01, 0.03, 0.05, 0.07}, line), 0.01);
  IdentifiabilityInput in;
  in.fit_lo = f.predict(0.005);
  in.fit_hi = f.predict(0.18);
  in.lo = 0.005;
  in.hi = 0.18;
  in.target = 20;
  in.target_se = 0.2;
  in.sim_std = 0.1;
  in.interval = inverse_prediction_interval(f, 20, 0.2, 0.005, 0.18, in.z);
  EXPECT_TRUE(assess_identifiability(in).identifiable);
  in.target_se = 20;  // a measurement so uncertain that every value fits
  in.interval = inverse_prediction_interval(f, 20, 20, 0.005, 0.18, in.z);
  EXPECT_TRUE(in.interval.covers_range);
  EXPECT_FALSE(assess_identifiability(in).identifiable);
}

// The NLopt solver on the analytic simulator: root within the noise, common random numbers,
// cancellation passing through NLopt unchanged.
struct NloptFixture {
  AnalyticSimulator sim{{{"HT-Al", {18, {{"HT-HT", 80}}, 0, 0.3, 0, 0.2, {}, {}}}}};
  int batches = 0;
  std::vector<std::vector<double>> observe(const std::vector<double>& mus, int replicates) {
    std::vector<EvalRequest> batch;
    for (double mu : mus)
      for (int k = 0; k < replicates; ++k) batch.push_back({"HT-Al", {{"HT-HT", mu}}, k, {}});
    const auto obs = sim.evaluate(batch);
    ++batches;
    std::vector<std::vector<double>> v(mus.size());
    for (std::size_t i = 0; i < mus.size(); ++i)
      for (int k = 0; k < replicates; ++k) v[i].push_back(obs[i * replicates + k].angle);
    return v;
  }
};

TEST(NloptRoot, FindsTheAnalyticRootWithinNoise) {
  NloptFixture fx;
  NloptRootProblem p;
  p.target = 20;
  p.target_se = 0.1;
  p.replicates = 4;
  p.max_evaluations = 20;
  const NloptRootResult r = nlopt_root(p, [&](const std::vector<double>& m) { return fx.observe(m, 4); });
  // Common random numbers: the noise is one offset, the mean of 4 replicates' draws.
  double offset = 0;
  for (int k = 0; k < 4; ++k) offset += 0.3 * pseudo_normal("HT-Al", k) / 4;
  const double exact = (20 - 18 - offset) / 80;
  EXPECT_TRUE(r.converged) << r.stop;
  EXPECT_NEAR(r.value, exact, r.tolerance / 80 + 1e-6);
  EXPECT_NEAR(r.value, 0.025, 3 * 0.3 / 80 / 2);
  EXPECT_LE(r.evaluations, 20);
  EXPECT_NEAR(r.local_fit.coefficients[1], 80, 1e-6);  // CRN: the slope is noise-free here
  EXPECT_LE(r.interval.lo, 0.025);
  EXPECT_GE(r.interval.hi, 0.025);
  EXPECT_GT(r.sim_std, 0.1);
}

TEST(NloptRoot, CancelledPropagatesThroughNlopt) {
  NloptFixture fx;
  fx.sim.cancel_after(6);
  NloptRootProblem p;
  p.target = 20;
  p.replicates = 2;
  EXPECT_THROW(nlopt_root(p, [&](const std::vector<double>& m) { return fx.observe(m, 2); }), Cancelled);
}

TEST(NloptRoot, AlgorithmNamesAreChecked) {
  EXPECT_NO_THROW(check_nlopt_algorithm("LN_BOBYQA", 1, "calibration.algorithm"));
  EXPECT_NO_THROW(check_nlopt_algorithm("LN_SBPLX", 1, "calibration.algorithm"));
  EXPECT_THROW(check_nlopt_algorithm("LD_LBFGS", 1, "calibration.algorithm"), InputError);
  EXPECT_THROW(check_nlopt_algorithm("NOT_AN_ALGORITHM", 1, "calibration.algorithm"), InputError);
  try {
    check_nlopt_algorithm("LN_NEWUOA_BOUND", 1, "calibration.algorithm");
    ADD_FAILURE() << "NEWUOA needs two parameters";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "calibration.algorithm");
  }
}

}  // namespace
}  // namespace demcal::calib
