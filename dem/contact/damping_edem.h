// EDEM's viscous damping (paper Eqs. 14–15):
//   F^d = −2 sqrt(5/6) β sqrt(S m*) v,   β = |ln e| / sqrt(ln² e + π²)
// with S the tangent stiffness of the direction (S_n normal, S_t tangential). Written with |β|
// so that the force always opposes the relative velocity. With the normal force left
// unclipped (it may turn slightly attractive at the end of a damped impact) this reproduces the
// input restitution exactly (VERIFY.md, Test 3).
#pragma once

#include <cmath>

namespace demcal::dem {

constexpr double kTwoSqrtFiveSixths = 1.8257418583505538;  // 2 sqrt(5/6)

/// Damping coefficient γ of F^d = −γ v (unit: N s/m).
inline double edem_damping_coefficient(double beta, double S, double m_star) {
  return kTwoSqrtFiveSixths * beta * std::sqrt(S * m_star);
}

}  // namespace demcal::dem
