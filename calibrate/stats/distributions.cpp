// See calibrate/stats/distributions.h.
#include "calibrate/stats/distributions.h"

#include <cmath>
#include <numbers>
#include <limits>

namespace demcal::calib {

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }  // Φ(z) = erfc(−z/√2)/2

double z_from_confidence(double confidence) {
  const double p = 0.5 * (1 + confidence);  // Φ(z) = p
  double a = 0, b = 40;
  for (int k = 0; k < 200; ++k) {
    const double m = 0.5 * (a + b);
    (normal_cdf(m) < p ? a : b) = m;
  }
  return 0.5 * (a + b);
}

double t_from_confidence(double confidence, int dof) {
  // P(|T| <= √dof·tan θ) as a function of θ in [0, π/2).
  auto central = [dof](double theta) {
    const double s = std::sin(theta), c2 = std::cos(theta) * std::cos(theta);
    if (dof % 2 == 0) {  // sin θ (1 + ½cos²θ + (1·3)/(2·4)cos⁴θ + … up to cos^(dof−2)θ)
      double term = 1, sum = 1;
      for (int k = 2; k <= dof - 2; k += 2) sum += term *= c2 * (k - 1) / k;
      return s * sum;
    }
    // (2/π)(θ + sin θ (cos θ + (2/3)cos³θ + … up to cos^(dof−2)θ)); dof = 1: 2θ/π
    double term = std::cos(theta), sum = dof > 1 ? term : 0;
    for (int k = 3; k <= dof - 2; k += 2) sum += term *= c2 * (k - 1) / k;
    return 2 / std::numbers::pi * (theta + s * sum);
  };
  double a = 0, b = 0.5 * std::numbers::pi;
  for (int k = 0; k < 200; ++k) {
    const double m = 0.5 * (a + b);
    (central(m) < confidence ? a : b) = m;
  }
  return std::sqrt(static_cast<double>(dof)) * std::tan(0.5 * (a + b));
}

double normal_two_sided(double alpha) { return z_from_confidence(1.0 - alpha); }

double chi2_survival(double x, double dof) {
  // Q(a, x/2) with a = dof/2: series for x < a + 1, continued fraction otherwise
  // (Numerical Recipes, 3rd ed., §6.2).
  const double a = 0.5 * dof, z = 0.5 * x;
  if (z <= 0) return 1.0;
  const double gln = std::lgamma(a);
  if (z < a + 1) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 1000; ++n) {
      ap += 1;
      del *= z / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-z + a * std::log(z) - gln);
  }
  const double tiny = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  double b = z + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-z + a * std::log(z) - gln) * h;
}

}  // namespace demcal::calib
