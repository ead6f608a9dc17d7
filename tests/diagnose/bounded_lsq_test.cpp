// The closing loop's bounded weighted least squares (calibrate/diagnose/bounded_lsq.h) on
// problems whose exact solution is known: a consistent system (every bound inactive), one whose
// unconstrained minimum leaves a bound (the bound active, the other parameter refitted in closed
// form), a pinned parameter, and the covariance of a weighted mean.
#include <gtest/gtest.h>

#include "calibrate/diagnose/bounded_lsq.h"

namespace demcal::calib {
namespace {

RowWeights weights(std::vector<double> sigma, std::vector<bool> use) {
  RowWeights w;
  w.sigma = Eigen::Map<Eigen::VectorXd>(sigma.data(), static_cast<Eigen::Index>(sigma.size()));
  w.use = std::move(use);
  return w;
}

TEST(BoundedLeastSquares, ConsistentSystemGivesTheExactStepWhateverTheWeights) {
  Eigen::MatrixXd J(5, 2);
  J << 1, 0.5, -2, 1, 0.3, 3, 4, -1, 7, 7;
  const Eigen::Vector2d x(0.1, 2.0), x_true(0.4, 1.7);
  Eigen::VectorXd r = J * (x_true - x);
  r[4] = 1e3;  // a held-out row: never fitted
  const RowWeights w = weights({0.1, 2.0, 0.5, 1.0, 1e-3}, {true, true, true, true, false});
  const Eigen::VectorXd dx = bounded_least_squares(J, r, w, x, Eigen::Vector2d(-10, -10), Eigen::Vector2d(10, 10));
  EXPECT_NEAR(x[0] + dx[0], x_true[0], 1e-12);
  EXPECT_NEAR(x[1] + dx[1], x_true[1], 1e-12);
}

TEST(BoundedLeastSquares, ActiveBoundFixesTheParameterAndRefitsTheOther) {
  // J = [[1, 0], [1, 1], [0, 1]], r = (2, 2, 0), unit weights: the free minimum is dx = (2, 0);
  // with x0 + dx0 <= 0.6 from x0 = 0.1, dx0 = 0.5 and dx1 minimises (1.5 − dx1)² + dx1²: 0.75.
  Eigen::MatrixXd J(3, 2);
  J << 1, 0, 1, 1, 0, 1;
  const Eigen::Vector3d r(2, 2, 0);
  const RowWeights w = weights({1, 1, 1}, {true, true, true});
  const Eigen::Vector2d x(0.1, 0.0);
  const Eigen::VectorXd free = bounded_least_squares(J, r, w, x, Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5));
  EXPECT_NEAR(free[0], 2.0, 1e-12);
  EXPECT_NEAR(free[1], 0.0, 1e-12);
  const Eigen::VectorXd dx = bounded_least_squares(J, r, w, x, Eigen::Vector2d(-5, -5), Eigen::Vector2d(0.6, 5));
  EXPECT_NEAR(dx[0], 0.5, 1e-12);
  EXPECT_NEAR(dx[1], 0.75, 1e-12);
  // The bound is truly active: the objective still falls towards larger dx0 there (KKT).
  const Eigen::Vector3d res = r - J * dx;
  EXPECT_GT(J.col(0).dot(res), 0.0);
  EXPECT_NEAR(J.col(1).dot(res), 0.0, 1e-12);
  // The same bound from below: lo = 0.1 + 3 keeps the first parameter at lo.
  const Eigen::VectorXd up = bounded_least_squares(J, r, w, x, Eigen::Vector2d(3.1, -5), Eigen::Vector2d(5, 5));
  EXPECT_NEAR(up[0], 3.0, 1e-12);
  EXPECT_NEAR(up[1], (2 - 3.0 + 0) / 2, 1e-12);  // minimises (−1 − dx1)² + dx1²
}

TEST(BoundedLeastSquares, PinnedParameterStaysAtItsValue) {
  Eigen::MatrixXd J(3, 2);
  J << 1, 2, 1, -1, 2, 0.5;
  const Eigen::Vector2d x(0.2, 0.3);
  const Eigen::Vector3d r = J * Eigen::Vector2d(1.0, -0.5);
  const RowWeights w = weights({1, 1, 1}, {true, true, true});
  // The second parameter pinned at 0.3 (lo = hi): the free solve moves it (by −0.5), it is
  // fixed at its bound, and the first becomes the least-squares fit of r on column 0 alone,
  // (J0·r) / (J0·J0).
  const Eigen::VectorXd dx = bounded_least_squares(J, r, w, x, Eigen::Vector2d(-5, 0.3), Eigen::Vector2d(5, 0.3));
  EXPECT_NEAR(dx[1], 0.0, 1e-12);
  EXPECT_NEAR(dx[0], J.col(0).dot(r) / J.col(0).squaredNorm(), 1e-12);
}

TEST(BoundedLeastSquares, CovarianceOfAWeightedMean) {
  // One parameter, every row measuring it directly: var = 1 / Σ 1/σ², over the used rows.
  const Eigen::MatrixXd J = Eigen::MatrixXd::Ones(4, 1);
  const RowWeights w = weights({1.0, 2.0, 0.5, 0.1}, {true, true, true, false});
  const Eigen::MatrixXd cov = least_squares_covariance(J, w);
  EXPECT_NEAR(cov(0, 0), 1.0 / (1.0 + 0.25 + 4.0), 1e-14);
  // Two parameters: the inverse of Jᵀ W J.
  Eigen::MatrixXd J2(3, 2);
  J2 << 1, 0, 1, 1, 0, 2;
  const RowWeights w2 = weights({1.0, 0.5, 2.0}, {true, true, true});
  Eigen::Matrix2d F;
  F << 1 + 4, 4, 4, 4 + 1;  // Σ J_i J_iᵀ / σ_i²
  const Eigen::MatrixXd cov2 = least_squares_covariance(J2, w2);
  EXPECT_NEAR((cov2 - F.inverse()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace demcal::calib
