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
//
// An observable of an experiment that an effect does not reach (a wall effect of a container
// material the experiment does not use) does not depend on the effect's parameter: its runs
// are the declared model's, bit for bit. Both fits take that as a structural zero (`Reach`):
// such an observable is fitted with the other terms only, and its terms in the parameter are 0.
// Why: the loop's points move the coefficient and the parameter together (the refinement
// follows the valley where one makes up for the other), so a free fit would hand to the
// parameter whatever the coefficient's response does beyond the surface's terms in it (a pile
// that collapses at a low coefficient), and the profile would close on that artefact.
#pragma once

#include <vector>

#include <Eigen/Dense>

namespace demcal::calib {

/// Which parameters each observable responds to: observables × parameters, true where the
/// observable may depend on the parameter. An empty array means every observable responds to
/// every parameter.
using Reach = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

struct AffineSurface {
  Eigen::VectorXd a;  ///< value at x = 0, per observable (unit: the observable's)
  Eigen::MatrixXd J;  ///< observables × parameters: d F / d x (unit: the observable's per the parameter's)
  Eigen::VectorXd at(const Eigen::VectorXd& x) const { return a + J * x; }
};

/// Least-squares affine fit: X holds one point's parameters per row (points × parameters),
/// Y the observables' means at those points (points × observables). Where `reach` says an
/// observable does not respond to a parameter, its slope in it is 0 and the observable is
/// fitted on the other parameters alone.
AffineSurface fit_affine(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Reach& reach = Reach());

struct ProfileSurface {
  /// 4 × observables: rows c0, c1 (per unit of mu), c2 (per unit of q), c3 (per unit of q²).
  Eigen::MatrixXd B;
  Eigen::VectorXd at(double mu, double q) const;
};

/// Least-squares fit of c0 + c1 mu + c2 q + c3 q² to the points (mu_i, q_i) → row i of Y.
/// `q_reach` (one entry per observable, empty: all true): an observable that q does not reach
/// gets c2 = c3 = 0 and the line c0 + c1 mu.
ProfileSurface fit_profile_surface(const Eigen::VectorXd& mu, const Eigen::VectorXd& q, const Eigen::MatrixXd& Y,
                                   const std::vector<bool>& q_reach = {});

}  // namespace demcal::calib
