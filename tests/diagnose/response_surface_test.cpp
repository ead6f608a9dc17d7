// The closing loop's response surfaces (calibrate/diagnose/response_surface.h): least squares
// through points of an exact plane and of an exact profile surface gives back their coefficients,
// and an observable a parameter does not reach gets no term in it, only its least-squares line
// in the others (Frisch–Waugh gives what a free fit would hand to that parameter instead).
#include <gtest/gtest.h>

#include <vector>

#include "calibrate/diagnose/response_surface.h"

namespace demcal::calib {
namespace {

/// Points that move the coefficient and the parameter together, as the loop's refinement does
/// (mu falls as q rises), and an observable curved in mu that q does not reach.
const std::vector<double> kRidgeMu = {0.05, 0.1, 0.09, 0.07, 0.06, 0.04};
const std::vector<double> kRidgeQ = {0.0, 0.0, 0.1, 0.2, 0.25, 0.35};
double curved_in_mu(double mu) { return 10 + 500 * mu * mu; }

/// The least-squares line y = a + b x (b = Sxy / Sxx).
struct Line {
  double a = 0, b = 0;
};
Line least_squares_line(const std::vector<double>& x, const std::vector<double>& y) {
  double xm = 0, ym = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    xm += x[i] / static_cast<double>(x.size());
    ym += y[i] / static_cast<double>(x.size());
  }
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - xm) * (y[i] - ym);
    sxx += (x[i] - xm) * (x[i] - xm);
  }
  return {ym - sxy / sxx * xm, sxy / sxx};
}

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

TEST(ResponseSurface, AffineFitGivesAnObservableAParameterDoesNotReachNoSlopeInIt) {
  // Observable 0 = 5 + 20 mu + 1.5 q (reached by both), observable 1 = 10 + 500 mu² (q does not
  // reach it), on the ridge points.
  const auto n = static_cast<Eigen::Index>(kRidgeMu.size());
  Eigen::MatrixXd X(n, 2), Y(n, 2);
  std::vector<double> y1;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double mu = kRidgeMu[static_cast<size_t>(i)], q = kRidgeQ[static_cast<size_t>(i)];
    X.row(i) << mu, q;
    Y.row(i) << 5 + 20 * mu + 1.5 * q, curved_in_mu(mu);
    y1.push_back(curved_in_mu(mu));
  }
  Reach reach = Reach::Constant(2, 2, true);
  reach(1, 1) = false;
  const AffineSurface f = fit_affine(X, Y, reach);
  EXPECT_NEAR(f.a[0], 5.0, 1e-9);
  EXPECT_NEAR(f.J(0, 0), 20.0, 1e-8);
  EXPECT_NEAR(f.J(0, 1), 1.5, 1e-8);
  const Line line = least_squares_line(kRidgeMu, y1);
  EXPECT_EQ(f.J(1, 1), 0.0);
  EXPECT_NEAR(f.J(1, 0), line.b, 1e-9 * std::abs(line.b));
  EXPECT_NEAR(f.a[1], line.a, 1e-9 * std::abs(line.a));
  // A free fit hands the curvature's residual from that line to q: by Frisch–Waugh its slope is
  // Σ rq ry / Σ rq², rq and ry the residuals of q and of the observable from their lines in mu.
  const Line qline = least_squares_line(kRidgeMu, kRidgeQ);
  double num = 0, den = 0;
  for (size_t i = 0; i < kRidgeMu.size(); ++i) {
    const double rq = kRidgeQ[i] - qline.a - qline.b * kRidgeMu[i], ry = y1[i] - line.a - line.b * kRidgeMu[i];
    num += rq * ry;
    den += rq * rq;
  }
  const AffineSurface free = fit_affine(X, Y);
  EXPECT_NEAR(free.J(1, 1), num / den, 1e-8 * std::abs(num / den));
  EXPECT_GT(std::abs(free.J(1, 1)), 0.0);
}

TEST(ResponseSurface, ProfileSurfaceGivesAnObservableTheParameterDoesNotReachItsLineInMu) {
  // Observable 0 = 10 + 40 mu − 3 q + 8 q² (exact), observable 1 = 10 + 500 mu², not reached.
  const auto n = static_cast<Eigen::Index>(kRidgeMu.size());
  Eigen::VectorXd mu(n), q(n);
  Eigen::MatrixXd Y(n, 2);
  std::vector<double> y1;
  for (Eigen::Index i = 0; i < n; ++i) {
    mu[i] = kRidgeMu[static_cast<size_t>(i)];
    q[i] = kRidgeQ[static_cast<size_t>(i)];
    Y.row(i) << 10 + 40 * mu[i] - 3 * q[i] + 8 * q[i] * q[i], curved_in_mu(mu[i]);
    y1.push_back(curved_in_mu(mu[i]));
  }
  const ProfileSurface s = fit_profile_surface(mu, q, Y, {true, false});
  const Eigen::Vector4d exact(10, 40, -3, 8);
  for (Eigen::Index t = 0; t < 4; ++t) EXPECT_NEAR(s.B(t, 0), exact[t], 1e-7 * (1 + std::abs(exact[t])));
  const Line line = least_squares_line(kRidgeMu, y1);
  EXPECT_NEAR(s.B(0, 1), line.a, 1e-9 * std::abs(line.a));
  EXPECT_NEAR(s.B(1, 1), line.b, 1e-9 * std::abs(line.b));
  EXPECT_EQ(s.B(2, 1), 0.0);
  EXPECT_EQ(s.B(3, 1), 0.0);
  // With every observable reached the fit is the unrestricted one.
  const ProfileSurface all = fit_profile_surface(mu, q, Y, {true, true});
  EXPECT_EQ(all.B, fit_profile_surface(mu, q, Y).B);
}

}  // namespace
}  // namespace demcal::calib
