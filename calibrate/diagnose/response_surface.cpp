// See calibrate/diagnose/response_surface.h.
#include "calibrate/diagnose/response_surface.h"

#include "dem/errors.h"

namespace demcal::calib {

namespace {

/// Least-squares coefficients of Y on the columns of the design D (points × terms), one
/// column of the result per observable. `used` (terms × observables, empty: all) names the
/// terms each observable is fitted with; the others are 0 in its column.
Eigen::MatrixXd solve_design(const Eigen::MatrixXd& D, const Eigen::MatrixXd& Y, const Reach& used) {
  if (used.size() == 0 || used.all()) return D.completeOrthogonalDecomposition().solve(Y);
  DEMCAL_ASSERT(used.rows() == D.cols() && used.cols() == Y.cols(), "solve_design: one row of used per term");
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(D.cols(), Y.cols());
  for (Eigen::Index k = 0; k < Y.cols(); ++k) {
    std::vector<Eigen::Index> terms;
    for (Eigen::Index t = 0; t < D.cols(); ++t) {
      if (used(t, k)) terms.push_back(t);
    }
    Eigen::MatrixXd Dk(D.rows(), static_cast<Eigen::Index>(terms.size()));
    for (size_t j = 0; j < terms.size(); ++j) Dk.col(static_cast<Eigen::Index>(j)) = D.col(terms[j]);
    const Eigen::VectorXd b = Dk.completeOrthogonalDecomposition().solve(Y.col(k));
    for (size_t j = 0; j < terms.size(); ++j) B(terms[j], k) = b[static_cast<Eigen::Index>(j)];
  }
  return B;
}

}  // namespace

AffineSurface fit_affine(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Reach& reach) {
  DEMCAL_ASSERT(X.rows() == Y.rows() && X.rows() > 0, "fit_affine: one row of Y per point");
  const Eigen::Index n = X.rows(), dims = X.cols();
  Eigen::MatrixXd D(n, dims + 1);
  D.col(0).setOnes();
  D.rightCols(dims) = X;
  Reach used;
  if (reach.size() > 0) {
    DEMCAL_ASSERT(reach.rows() == Y.cols() && reach.cols() == dims, "fit_affine: reach is observables × parameters");
    used.resize(dims + 1, Y.cols());
    used.row(0).setConstant(true);  // the intercept
    used.bottomRows(dims) = reach.transpose();
  }
  const Eigen::MatrixXd B = solve_design(D, Y, used);  // (dims + 1) × observables
  AffineSurface f;
  f.a = B.row(0).transpose();
  f.J = B.bottomRows(dims).transpose();
  return f;
}

Eigen::VectorXd ProfileSurface::at(double mu, double q) const {
  Eigen::VectorXd f(B.cols());
  for (Eigen::Index k = 0; k < B.cols(); ++k) f[k] = B(0, k) + B(1, k) * mu + B(2, k) * q + B(3, k) * q * q;
  return f;
}

ProfileSurface fit_profile_surface(const Eigen::VectorXd& mu, const Eigen::VectorXd& q, const Eigen::MatrixXd& Y,
                                   const std::vector<bool>& q_reach) {
  DEMCAL_ASSERT(mu.size() == q.size() && mu.size() == Y.rows(), "fit_profile_surface: one row of Y per point");
  Eigen::MatrixXd X(mu.size(), 4);
  for (Eigen::Index i = 0; i < mu.size(); ++i) X.row(i) << 1.0, mu[i], q[i], q[i] * q[i];
  Reach used;
  if (!q_reach.empty()) {
    DEMCAL_ASSERT(static_cast<Eigen::Index>(q_reach.size()) == Y.cols(), "fit_profile_surface: one q_reach per observable");
    used.setConstant(4, Y.cols(), true);
    for (Eigen::Index k = 0; k < Y.cols(); ++k) used(2, k) = used(3, k) = q_reach[static_cast<size_t>(k)];
  }
  return {solve_design(X, Y, used)};
}

}  // namespace demcal::calib
