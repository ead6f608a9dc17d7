// Sample summaries of replicate values: the one mean and standard deviation that sweep points,
// the joint method's Jacobian runs, the study's baselines and the validation rows all use. Sums
// run in the values' order, so a refit over the same values gives the same bits.
#pragma once

#include <cmath>
#include <vector>

namespace demcal::calib {

/// Arithmetic mean; 0 for no values.
inline double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

/// Sample standard deviation (n − 1) about `m`, the values' mean; 0 for fewer than two values.
inline double sample_std(const std::vector<double>& v, double m) {
  if (v.size() < 2) return 0.0;
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}
inline double sample_std(const std::vector<double>& v) { return sample_std(v, mean(v)); }

}  // namespace demcal::calib
