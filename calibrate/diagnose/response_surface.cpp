// See calibrate/diagnose/response_surface.h.
#include "calibrate/diagnose/response_surface.h"

#include "dem/errors.h"

namespace demcal::calib {

AffineSurface fit_affine(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  DEMCAL_ASSERT(X.rows() == Y.rows() && X.rows() > 0, "fit_affine: one row of Y per point");
  const Eigen::Index n = X.rows(), dims = X.cols();
  Eigen::MatrixXd D(n, dims + 1);
  D.col(0).setOnes();
  D.rightCols(dims) = X;
  const Eigen::MatrixXd B = D.completeOrthogonalDecomposition().solve(Y);  // (dims + 1) × observables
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

ProfileSurface fit_profile_surface(const Eigen::VectorXd& mu, const Eigen::VectorXd& q, const Eigen::MatrixXd& Y) {
  DEMCAL_ASSERT(mu.size() == q.size() && mu.size() == Y.rows(), "fit_profile_surface: one row of Y per point");
  Eigen::MatrixXd X(mu.size(), 4);
  for (Eigen::Index i = 0; i < mu.size(); ++i) X.row(i) << 1.0, mu[i], q[i], q[i] * q[i];
  return {X.completeOrthogonalDecomposition().solve(Y)};
}

}  // namespace demcal::calib
