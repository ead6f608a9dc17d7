// The closing loop's response surfaces (calibrate/diagnose/response_surface.h): least squares
// through points of an exact plane and of an exact profile surface gives back their coefficients.
#include <gtest/gtest.h>

#include "calibrate/diagnose/response_surface.h"

namespace demcal::calib {
namespace {

TEST(ResponseSurface, AffineFitReproducesAnExactPlane) {
  // Three observables, F(x) = a + J x, sampled at five points of two parameters.
  const Eigen::Vector3d a(20.0, 13.0, -4.0);
  Eigen::MatrixXd J(3, 2);
  J << 35.0, 2e-4, -12.0, 0.0, 3.5, -1e-5;
  Eigen::MatrixXd X(5, 2);
  X << 0.05, 0, 0.1, 0, 0.05, 1e4, 0.08, 3e4, 0.02, 2e4;
  Eigen::MatrixXd Y(5, 3);
  for (Eigen::Index i = 0; i < 5; ++i) Y.row(i) = (a + J * X.row(i).transpose()).transpose();
  const AffineSurface f = fit_affine(X, Y);
  for (Eigen::Index k = 0; k < 3; ++k) {
    EXPECT_NEAR(f.a[k], a[k], 1e-9 * (1 + std::abs(a[k])));
    for (Eigen::Index c = 0; c < 2; ++c) EXPECT_NEAR(f.J(k, c), J(k, c), 1e-9 * (1 + std::abs(J(k, c))));
  }
  const Eigen::Vector2d x(0.07, 1.5e4);
  EXPECT_NEAR((f.at(x) - (a + J * x)).norm(), 0.0, 1e-9);
}

TEST(ResponseSurface, AffineFitInOneParameterIsTheLeastSquaresLine) {
  // Two points on y = 3 + 80 mu and one off it: the line of the three, slope Sxy/Sxx.
  Eigen::MatrixXd X(3, 1), Y(3, 1);
  X << 0.0, 0.1, 0.2;
  Y << 3.0, 11.0 + 0.6, 19.0;
  const AffineSurface f = fit_affine(X, Y);
  EXPECT_NEAR(f.J(0, 0), (19.0 - 3.0) / 0.2, 1e-10);     // the middle point does not tilt a symmetric design
  EXPECT_NEAR(f.a[0], 3.0 + 0.6 / 3, 1e-10);              // but lifts the line by its mean offset
}

TEST(ResponseSurface, ProfileSurfaceReproducesAnExactQuadratic) {
  // F = c0 + c1 mu + c2 q + c3 q² for two observables at six points.
  Eigen::MatrixXd B(4, 2);
  B << 10.0, 40.0, 30.0, -5.0, 1e-4, 2e-3, -1e-9, 3e-8;
  Eigen::VectorXd mu(6), q(6);
  mu << 0.05, 0.1, 0.05, 0.07, 0.09, 0.06;
  q << 0, 0, 1e4, 2e4, 3e4, 4e4;
  Eigen::MatrixXd Y(6, 2);
  for (Eigen::Index i = 0; i < 6; ++i) {
    for (Eigen::Index k = 0; k < 2; ++k) Y(i, k) = B(0, k) + B(1, k) * mu[i] + B(2, k) * q[i] + B(3, k) * q[i] * q[i];
  }
  const ProfileSurface s = fit_profile_surface(mu, q, Y);
  for (Eigen::Index k = 0; k < 2; ++k) {
    const Eigen::VectorXd at = s.at(0.08, 2.5e4);
    const double exact = B(0, k) + B(1, k) * 0.08 + B(2, k) * 2.5e4 + B(3, k) * 2.5e4 * 2.5e4;
    EXPECT_NEAR(at[k], exact, 1e-8 * std::abs(exact));
    EXPECT_NEAR(s.B(3, k), B(3, k), 1e-6 * std::abs(B(3, k)));
  }
}

}  // namespace
}  // namespace demcal::calib
