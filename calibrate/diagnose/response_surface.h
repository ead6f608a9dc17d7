// Local response surfaces of the closing loop: every observable as a low-order polynomial of
// the parameters, fitted by least squares to the means of the evaluated DEM points. Common
// random numbers (the same packing seeds at every point) make the differences between points
// far less noisy than the points themselves, so a surface through a handful of points gives
// usable slopes (calibrate/diagnose/diagnose.h, steps 1, 3 and 4).
//  * affine: F(x) ≈ a + J x, x = (coefficient) or (coefficient, effect parameter, …); the
//    Gauss–Newton steps and the linearised refits use it;
//  * profile: F(mu, q) ≈ c0 + c1 mu + c2 q + c3 q², linear in the coefficient and quadratic in
//    the effect's parameter; the profile interval (profile_interval.h) uses it, because an
//    effect's response may bend or saturate over the range the interval explores.
// Both are fitted with a complete orthogonal decomposition: with fewer distinct points than
// terms the minimum-norm coefficients come back instead of a failure.
#pragma once

#include <Eigen/Dense>

namespace demcal::calib {

struct AffineSurface {
  Eigen::VectorXd a;  ///< value at x = 0, per observable (unit: the observable's)
  Eigen::MatrixXd J;  ///< observables × parameters: d F / d x (unit: the observable's per the parameter's)
  Eigen::VectorXd at(const Eigen::VectorXd& x) const { return a + J * x; }
};

/// Least-squares affine fit: X holds one point's parameters per row (points × parameters),
/// Y the observables' means at those points (points × observables).
AffineSurface fit_affine(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y);

struct ProfileSurface {
  /// 4 × observables: rows c0, c1 (per unit of mu), c2 (per unit of q), c3 (per unit of q²).
  Eigen::MatrixXd B;
  Eigen::VectorXd at(double mu, double q) const;
};

/// Least-squares fit of c0 + c1 mu + c2 q + c3 q² to the points (mu_i, q_i) → row i of Y.
ProfileSurface fit_profile_surface(const Eigen::VectorXd& mu, const Eigen::VectorXd& q, const Eigen::MatrixXd& Y);

}  // namespace demcal::calib
