// Weighted linear least squares with box bounds: the linearised refit of the closing loop
// (calibrate/diagnose/diagnose.h). Rows are observables, columns parameters; each row counts
// with weight 1/σ_i² when it is used (the fitted experiments' rows), and is ignored otherwise
// (the held-out rows, which are predicted, never fitted).
//
// The bounds are kept by an active-set rule: solve for the free parameters, fix every parameter
// whose step leaves its box at the bound it crossed, solve again for the rest, until no bound is
// crossed (at most one pass per parameter). A parameter once fixed stays fixed: for the loop's
// one or two well-separated parameters that is the bounded minimum whenever the fixed bound is
// truly active (the usual case: an effect pushed to the edge of its range); it is not a general
// bounded solver (no release of a bound whose multiplier has the wrong sign).
#pragma once

#include <vector>

#include <Eigen/Dense>

namespace demcal::calib {

/// The rows of a weighted least-squares problem.
struct RowWeights {
  Eigen::VectorXd sigma;  ///< standard deviation of each row's residual (unit: the row's)
  std::vector<bool> use;  ///< rows that enter the sum (the same length as sigma)
};

/// The step dx that minimises Σ_used ((residual_i − (J dx)_i) / σ_i)² with lo ≤ x + dx ≤ hi
/// (by the active-set rule above; a parameter with lo = hi is pinned). J has one row per
/// entry of `w` and one column per parameter; rank-deficient columns get the minimum-norm step.
Eigen::VectorXd bounded_least_squares(const Eigen::MatrixXd& J, const Eigen::VectorXd& residual, const RowWeights& w,
                                      const Eigen::VectorXd& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

/// Covariance of the fitted parameters, (Jᵀ W J)⁺ over the used rows (W = diag 1/σ²): the
/// pseudo-inverse, so an unresolved parameter gets a zero variance rather than a failure.
Eigen::MatrixXd least_squares_covariance(const Eigen::MatrixXd& J, const RowWeights& w);

}  // namespace demcal::calib
