// The closing loop's profile interval (calibrate/diagnose/profile_interval.h) on surfaces whose
// profiled χ² has a closed form: linear and quadratic in the parameter, with the coefficient
// refitted (the interval widens by √2 when the coefficient can take up half of the misfit), the
// threshold inflated by χ²_min/dof, a clamped coefficient, a side left open by the points, and an
// observable the parameter does not reach, curved in the coefficient, on the loop's ridge of points.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "calibrate/diagnose/profile_interval.h"
#include "calibrate/stats/distributions.h"

namespace demcal::calib {
namespace {

const double kZ = z_from_confidence(0.95);

/// Rows of F = B(0) + B(1) mu + B(2) q + B(3) q², one column per row of the problem.
struct Problem {
  ProfileSurface surface;
  Eigen::VectorXd y;
  RowWeights w;
};

Problem problem(const std::vector<std::array<double, 6>>& rows) {  // c0, c1, c2, c3, y, sigma
  Problem p;
  const auto n = static_cast<Eigen::Index>(rows.size());
  p.surface.B.resize(4, n);
  p.y.resize(n);
  p.w.sigma.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& r = rows[static_cast<size_t>(k)];
    p.surface.B.col(k) << r[0], r[1], r[2], r[3];
    p.y[k] = r[4];
    p.w.sigma[k] = r[5];
    p.w.use.push_back(true);
  }
  return p;
}

ProfileSpec spec(double q_min, double q_max, double q_lo, double q_hi, int dof) {
  ProfileSpec s;
  s.q_min = q_min;
  s.q_max = q_max;
  s.q_lo = q_lo;
  s.q_hi = q_hi;
  s.mu_lo = -10;
  s.mu_hi = 10;
  s.chi2_quantile = kZ * kZ;
  s.dof = dof;
  return s;
}

TEST(ProfileInterval, LinearResponseGivesTheNormalInterval) {
  // Row 0 sets mu (F = mu, y = 0.07), row 1 measures q directly (F = q, y = 5, σ = 0.5):
  // χ²(q) = ((5 − q) / 0.5)², χ²_min = 0, interval 5 ± z·0.5. Grid step 10/400.
  const Problem p = problem({{0, 1, 0, 0, 0.07, 0.01}, {0, 0, 1, 0, 5.0, 0.5}});
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, spec(0, 10, 0, 20, 10));
  const double cell = 10.0 / 400;
  EXPECT_NEAR(iv.lo, 5 - kZ * 0.5, cell);
  EXPECT_NEAR(iv.hi, 5 + kZ * 0.5, cell);
  EXPECT_NEAR(iv.q_best, 5.0, 1e-12);
  EXPECT_NEAR(iv.chi2_min, 0.0, 1e-20);
  EXPECT_FALSE(iv.open_lo);
  EXPECT_FALSE(iv.open_hi);
}

TEST(ProfileInterval, QuadraticResponseGivesTheSquareRootInterval) {
  // F = q², y = 16, σ = 1: (16 − q²)² ≤ z² ⇔ q ∈ [√(16 − z), √(16 + z)] for q > 0.
  const Problem p = problem({{0, 1, 0, 0, 0.07, 0.01}, {0, 0, 0, 1, 16.0, 1.0}});
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, spec(0, 10, 0, 20, 10));
  const double cell = 10.0 / 400;
  EXPECT_NEAR(iv.lo, std::sqrt(16 - kZ), cell);
  EXPECT_NEAR(iv.hi, std::sqrt(16 + kZ), cell);
}

TEST(ProfileInterval, TheCoefficientIsRefittedAtEveryValue) {
  // F0 = mu (y 0), F1 = mu + q (y 0), unit σ: min over mu of mu² + (mu + q)² = q²/2, so the
  // interval is ±z√2 (it would be ±z with mu held at 0).
  const Problem p = problem({{0, 1, 0, 0, 0.0, 1.0}, {0, 1, 1, 0, 0.0, 1.0}});
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, spec(-5, 5, -5, 5, 10));
  const double cell = 10.0 / 400;
  EXPECT_NEAR(iv.lo, -kZ * std::sqrt(2.0), cell);
  EXPECT_NEAR(iv.hi, kZ * std::sqrt(2.0), cell);
}

TEST(ProfileInterval, ThresholdIsInflatedWhenTheBestFitExceedsItsDof) {
  // A third row misfit by 5σ whatever q: χ²_min = 25 with dof 10, threshold 25 + z² · 2.5, so
  // the half-width grows by √2.5.
  const Problem p = problem({{0, 1, 0, 0, 0.07, 0.01}, {0, 0, 1, 0, 5.0, 0.5}, {0, 0, 0, 0, 5.0, 1.0}});
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, spec(0, 10, 0, 20, 10));
  const double cell = 10.0 / 400, half = kZ * 0.5 * std::sqrt(2.5);
  EXPECT_NEAR(iv.chi2_min, 25.0, 1e-9);
  EXPECT_NEAR(iv.lo, 5 - half, cell);
  EXPECT_NEAR(iv.hi, 5 + half, cell);
}

TEST(ProfileInterval, ClampedCoefficientAddsItsMisfitToEveryValue) {
  // Row 0 asks mu = 0.07 but mu <= 0.05: a constant ((0.07 − 0.05)/0.01)² = 4 at every q,
  // below dof = 10, so the interval is the unclamped one.
  const Problem p = problem({{0, 1, 0, 0, 0.07, 0.01}, {0, 0, 1, 0, 5.0, 0.5}});
  ProfileSpec s = spec(0, 10, 0, 20, 10);
  s.mu_lo = 0;
  s.mu_hi = 0.05;
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, s);
  EXPECT_NEAR(iv.chi2_min, 4.0, 1e-9);
  EXPECT_NEAR(iv.hi, 5 + kZ * 0.5, 10.0 / 400);
}

TEST(ProfileInterval, SideNotClosedByTheEvaluatedPointsRunsToTheBound) {
  // Points only up to q = 5.5 < 5 + z·0.5: the upper side is open and runs to the bound 8.
  const Problem p = problem({{0, 1, 0, 0, 0.07, 0.01}, {0, 0, 1, 0, 5.0, 0.5}});
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, spec(0, 5.5, 0, 8, 10));
  EXPECT_TRUE(iv.open_hi);
  EXPECT_FALSE(iv.open_lo);
  EXPECT_EQ(iv.hi, 8.0);
  EXPECT_NEAR(iv.lo, 5 - kZ * 0.5, 5.5 / 400);
}

TEST(ProfileInterval, HeldOutRowsDoNotCount) {
  Problem p = problem({{0, 1, 0, 0, 0.07, 0.01}, {0, 0, 1, 0, 5.0, 0.5}, {0, 0, 1, 0, 9.0, 0.01}});
  p.w.use[2] = false;
  const ProfileInterval iv = profile_interval(p.surface, p.y, p.w, spec(0, 10, 0, 20, 10));
  EXPECT_NEAR(iv.q_best, 5.0, 1e-12);
  EXPECT_NEAR(iv.hi, 5 + kZ * 0.5, 10.0 / 400);
}

TEST(ProfileInterval, CurvatureOfAnObservableTheParameterDoesNotReachLeavesTheTruthInside) {
  // The points of a refinement (mu falls as q rises, the last interval point far down in mu).
  // Observable U = 10 + 100 mu − 500 mu² (σ 0.2) belongs to an experiment q does not reach;
  // R = 5 + 20 mu + 10 q (σ 0.1) to one it does. Measured: both at the truth mu = 0.1, q = 0.35.
  const std::vector<double> mus = {0.05, 0.1, 0.1166, 0.0949, 0.0866, 0.0866, 0.0682, 0.063, 0.0595, 0.097, 0.0377};
  const std::vector<double> qs = {0.093, 0.093, 0.093, 0.093, 0.093, 0.193, 0.2255, 0.2529, 0.2618, 0.1529, 0.3529};
  auto U = [](double mu) { return 10 + 100 * mu - 500 * mu * mu; };
  auto R = [](double mu, double q) { return 5 + 20 * mu + 10 * q; };
  const double mu_true = 0.1, q_true = 0.35, sU = 0.2, sR = 0.1;
  const auto n = static_cast<Eigen::Index>(mus.size());
  Eigen::VectorXd mu(n), q(n);
  Eigen::MatrixXd Y(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    mu[i] = mus[static_cast<size_t>(i)];
    q[i] = qs[static_cast<size_t>(i)];
    Y.row(i) << U(mu[i]), R(mu[i], q[i]);
  }
  const Eigen::Vector2d y(U(mu_true), R(mu_true, q_true));
  RowWeights w;
  w.sigma = Eigen::Vector2d(sU, sR);
  w.use = {true, true};
  ProfileSpec sp = spec(q.minCoeff(), q.maxCoeff(), 0.0, 0.6, 10);
  sp.mu_lo = 0.005;
  sp.mu_hi = 0.2;
  // U is fitted by its line a + b mu: mu is set where the line meets U's measurement,
  // q̂ = (y_R − 5 − 20 mû) / 10, and with mu refitted χ²(q) = (10 (q − q̂))² / (σ_R² + (20 σ_U / b)²).
  const ProfileSurface reached = fit_profile_surface(mu, q, Y, {false, true});
  const double a = reached.B(0, 0), b = reached.B(1, 0);
  const double mu_hat = (y[0] - a) / b, q_hat = (y[1] - 5 - 20 * mu_hat) / 10;
  const double half = kZ * std::sqrt(sR * sR + std::pow(20 * sU / b, 2)) / 10;
  ASSERT_LT(q_hat - half, q_true);
  ASSERT_GT(q_hat + half, q.maxCoeff());  // the evaluated points do not close the upper side
  const ProfileInterval iv = profile_interval(reached, y, w, sp);
  const double cell = (q.maxCoeff() - q.minCoeff()) / sp.grid;
  EXPECT_NEAR(iv.lo, q_hat - half, cell);
  EXPECT_TRUE(iv.open_hi);
  EXPECT_EQ(iv.hi, 0.6);
  EXPECT_LE(iv.lo, q_true);
  // Fitted freely, U's curvature in mu is handed to q along the ridge, and the interval closes
  // below the truth.
  const ProfileInterval free = profile_interval(fit_profile_surface(mu, q, Y), y, w, sp);
  EXPECT_LT(free.hi, q_true);
}

}  // namespace
}  // namespace demcal::calib
