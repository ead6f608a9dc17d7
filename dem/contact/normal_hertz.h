// Hertz normal contact (paper Eqs. 10–11; Johnson 1985, ch. 4):
//   F_n^s = (4/3) E* sqrt(R*) δ^{3/2},   S_n = dF/dδ = 2 E* sqrt(R* δ).
#pragma once

#include <cmath>

namespace demcal::dem {

struct HertzNormal {
  double F = 0;    ///< elastic normal force (unit: N)
  double S_n = 0;  ///< tangent normal stiffness (unit: N/m)
};

inline HertzNormal hertz_normal(double E_star, double R_star, double delta) {
  const double root = std::sqrt(R_star * delta);           // sqrt(R* δ)
  const double S_n = 2.0 * E_star * root;                  // paper Eq. 11
  return {S_n * delta * (2.0 / 3.0), S_n};                 // (4/3) E* sqrt(R*) δ^{3/2} = (2/3) S_n δ
}

/// Elastic energy stored in a Hertz contact: (8/15) E* sqrt(R*) δ^{5/2} (unit: J).
inline double hertz_energy(double E_star, double R_star, double delta) {
  return (8.0 / 15.0) * E_star * std::sqrt(R_star) * std::pow(delta, 2.5);
}

}  // namespace demcal::dem
