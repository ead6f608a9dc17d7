// See calibrate/diagnose/profile_interval.h.
#include "calibrate/diagnose/profile_interval.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace demcal::calib {

ProfileInterval profile_interval(const ProfileSurface& surface, const Eigen::VectorXd& y, const RowWeights& w,
                                 const ProfileSpec& spec) {
  const Eigen::MatrixXd& B = surface.B;
  auto chi2_at = [&](double q) {
    // The weighted least-squares mu at this q, clamped to its bounds.
    double num = 0, den = 0;
    for (Eigen::Index k = 0; k < y.size(); ++k) {
      if (!w.use[static_cast<size_t>(k)]) continue;
      const double r = y[k] - (B(0, k) + B(2, k) * q + B(3, k) * q * q), b = B(1, k), wk = 1 / (w.sigma[k] * w.sigma[k]);
      num += wk * b * r;
      den += wk * b * b;
    }
    const double mu = den > 0 ? std::clamp(num / den, spec.mu_lo, spec.mu_hi) : spec.mu_lo;
    double c = 0;
    for (Eigen::Index k = 0; k < y.size(); ++k) {
      if (!w.use[static_cast<size_t>(k)]) continue;
      c += std::pow((y[k] - (B(0, k) + B(1, k) * mu + B(2, k) * q + B(3, k) * q * q)) / w.sigma[k], 2);
    }
    return c;
  };
  const int grid = spec.grid;
  std::vector<double> qs(static_cast<size_t>(grid) + 1), cs(static_cast<size_t>(grid) + 1);
  size_t best = 0;
  for (int g = 0; g <= grid; ++g) {
    const auto i = static_cast<size_t>(g);
    qs[i] = spec.q_min + (spec.q_max - spec.q_min) * g / grid;
    cs[i] = chi2_at(qs[i]);
    if (cs[i] < cs[best]) best = i;
  }
  const double threshold = cs[best] + spec.chi2_quantile * std::max(1.0, cs[best] / spec.dof);
  size_t a = best, b = best;
  while (a > 0 && cs[a - 1] <= threshold) --a;
  while (b < qs.size() - 1 && cs[b + 1] <= threshold) ++b;
  ProfileInterval iv;
  iv.lo = qs[a];
  iv.hi = qs[b];
  iv.q_best = qs[best];
  iv.chi2_min = cs[best];
  iv.open_lo = a == 0;
  iv.open_hi = b == qs.size() - 1;
  if (iv.open_lo) iv.lo = spec.q_lo;
  if (iv.open_hi) iv.hi = spec.q_hi;
  return iv;
}

}  // namespace demcal::calib
