// The shared distribution functions (calibrate/stats/distributions.h) against tabulated values
// of the χ² and normal distributions and against their closed forms for one and two degrees of
// freedom.
#include <gtest/gtest.h>

#include <cmath>

#include "calibrate/stats/distributions.h"

namespace demcal::calib {
namespace {

TEST(Distributions, Chi2SurvivalMatchesTabulatedCriticalValues) {
  // Upper 5 % and 1 % points of χ² (e.g. Abramowitz & Stegun, Table 26.8).
  EXPECT_NEAR(chi2_survival(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(chi2_survival(18.307038, 10), 0.05, 1e-6);
  EXPECT_NEAR(chi2_survival(6.634897, 1), 0.01, 1e-6);
  EXPECT_NEAR(chi2_survival(23.209251, 10), 0.01, 1e-6);
  EXPECT_NEAR(chi2_survival(19.675138, 11), 0.05, 1e-6);
  EXPECT_NEAR(chi2_survival(124.342113, 100), 0.05, 1e-6);  // the continued-fraction branch
}

TEST(Distributions, Chi2SurvivalFollowsItsClosedForms) {
  // dof 1: P(X > x) = erfc(sqrt(x/2)); even dof 2m: P(X > x) = exp(−x/2) Σ_{k<m} (x/2)^k / k!.
  for (double x : {0.01, 0.5, 1.0, 2.9, 3.1, 10.0, 40.0}) {
    EXPECT_NEAR(chi2_survival(x, 1), std::erfc(std::sqrt(x / 2)), 1e-12) << x;
    for (int m : {1, 5, 20}) {
      double sum = 0, term = 1;
      for (int k = 0; k < m; ++k) {
        sum += term;
        term *= (x / 2) / (k + 1);
      }
      const double exact = std::exp(-x / 2) * sum;
      EXPECT_NEAR(chi2_survival(x, 2 * m), exact, 1e-12 * std::max(exact, 1e-3)) << x << " dof " << 2 * m;
    }
  }
  EXPECT_EQ(chi2_survival(0, 3), 1.0);
  EXPECT_EQ(chi2_survival(-1, 3), 1.0);
}

TEST(Distributions, NormalQuantilesMatchTabulatedValues) {
  EXPECT_NEAR(normal_two_sided(0.05), 1.959964, 1e-6);
  EXPECT_NEAR(normal_two_sided(0.01), 2.575829, 1e-6);
  EXPECT_NEAR(normal_two_sided(0.05 / 12), 2.865260, 1e-6);  // the loop's Bonferroni bound for 12 observables
  EXPECT_NEAR(z_from_confidence(0.95), 1.959964, 1e-6);
  EXPECT_NEAR(z_from_confidence(0.99), 2.575829, 1e-6);
  EXPECT_NEAR(z_from_confidence(0.682689492), 1.0, 1e-8);  // P(|Z| ≤ 1)
  EXPECT_EQ(z_from_confidence(0.9), normal_two_sided(0.1));
}

TEST(Distributions, StudentQuantilesMatchTabulatedValues) {
  // Two-sided 95 % and 99 % points of Student's t (e.g. Abramowitz & Stegun, Table 26.10).
  EXPECT_NEAR(t_from_confidence(0.95, 1), 12.706205, 1e-5);
  EXPECT_NEAR(t_from_confidence(0.95, 2), 4.302653, 1e-6);
  EXPECT_NEAR(t_from_confidence(0.95, 3), 3.182446, 1e-6);
  EXPECT_NEAR(t_from_confidence(0.95, 6), 2.446912, 1e-6);
  EXPECT_NEAR(t_from_confidence(0.95, 10), 2.228139, 1e-6);
  EXPECT_NEAR(t_from_confidence(0.99, 5), 4.032143, 1e-6);
  // dof = 2 in closed form: P(|T| <= t) = t / sqrt(2 + t²); large dof tends to the normal.
  const double t = t_from_confidence(0.9, 2);
  EXPECT_NEAR(t / std::sqrt(2 + t * t), 0.9, 1e-12);
  // Large dof: t − z → (z³ + z) / (4 dof) (Cornish–Fisher; the next term is ~1e-6 at 2000).
  const double z = z_from_confidence(0.95);
  EXPECT_NEAR(t_from_confidence(0.95, 2000) - z, (z * z * z + z) / (4 * 2000.0), 1e-5);
}

TEST(Distributions, NormalCdfInvertsTheQuantile) {
  EXPECT_NEAR(normal_cdf(0), 0.5, 1e-15);
  EXPECT_NEAR(normal_cdf(1.959964), 0.975, 1e-7);
  EXPECT_NEAR(normal_cdf(-1.959964), 0.025, 1e-7);
  for (double c : {0.5, 0.8, 0.95, 0.999}) EXPECT_NEAR(normal_cdf(z_from_confidence(c)), 0.5 * (1 + c), 1e-14) << c;
}

}  // namespace
}  // namespace demcal::calib
