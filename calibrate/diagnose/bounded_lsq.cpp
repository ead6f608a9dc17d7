// See calibrate/diagnose/bounded_lsq.h.
#include "calibrate/diagnose/bounded_lsq.h"

#include "dem/errors.h"

namespace demcal::calib {

Eigen::VectorXd bounded_least_squares(const Eigen::MatrixXd& J, const Eigen::VectorXd& residual, const RowWeights& w,
                                      const Eigen::VectorXd& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  DEMCAL_ASSERT(J.rows() == w.sigma.size() && w.use.size() == static_cast<size_t>(w.sigma.size()),
                "bounded_least_squares: one weight per row");
  const Eigen::Index n = J.cols();
  Eigen::Index used = 0;
  for (bool u : w.use) used += u ? 1 : 0;
  std::vector<bool> fixed(static_cast<size_t>(n), false);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
  for (int pass = 0; pass <= n; ++pass) {
    std::vector<Eigen::Index> free;
    for (Eigen::Index c = 0; c < n; ++c) if (!fixed[static_cast<size_t>(c)]) free.push_back(c);
    Eigen::VectorXd r = residual;
    for (Eigen::Index c = 0; c < n; ++c) if (fixed[static_cast<size_t>(c)]) r -= J.col(c) * dx[c];
    if (!free.empty()) {
      Eigen::MatrixXd A(used, static_cast<Eigen::Index>(free.size()));
      Eigen::VectorXd b(used);
      Eigen::Index row = 0;
      for (Eigen::Index e = 0; e < J.rows(); ++e) {
        if (!w.use[static_cast<size_t>(e)]) continue;
        for (size_t c = 0; c < free.size(); ++c) A(row, static_cast<Eigen::Index>(c)) = J(e, free[c]) / w.sigma[e];
        b[row] = r[e] / w.sigma[e];
        ++row;
      }
      const Eigen::VectorXd sol = A.completeOrthogonalDecomposition().solve(b);
      for (size_t c = 0; c < free.size(); ++c) dx[free[c]] = sol[static_cast<Eigen::Index>(c)];
    }
    bool changed = false;
    for (Eigen::Index c = 0; c < n; ++c) {
      if (fixed[static_cast<size_t>(c)]) continue;
      if (x[c] + dx[c] < lo[c]) { dx[c] = lo[c] - x[c]; fixed[static_cast<size_t>(c)] = true; changed = true; }
      else if (x[c] + dx[c] > hi[c]) { dx[c] = hi[c] - x[c]; fixed[static_cast<size_t>(c)] = true; changed = true; }
    }
    if (!changed) break;
  }
  return dx;
}

Eigen::MatrixXd least_squares_covariance(const Eigen::MatrixXd& J, const RowWeights& w) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(J.cols(), J.cols());
  for (Eigen::Index e = 0; e < J.rows(); ++e) {
    if (!w.use[static_cast<size_t>(e)]) continue;
    F += J.row(e).transpose() * J.row(e) / (w.sigma[e] * w.sigma[e]);
  }
  return F.completeOrthogonalDecomposition().pseudoInverse();
}

}  // namespace demcal::calib
