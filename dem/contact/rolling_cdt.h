// Constant directional torque rolling resistance, "cdt" (paper Eq. 6; Ai et al. 2011 model A):
//   M_r,i = −μ_r F_n^s r_con,i ω̂_rel,   M_r,j = +μ_r F_n^s r_con,j ω̂_rel,
// with ω_rel = ω_i − ω_j taken in the tangent plane (rolling, not twisting: neither the paper
// nor EDEM's standard model resists twist). r_con is the distance from the contact point to the
// body's centre of mass (the paper's reading) or the sub-sphere radius, chosen per world.
//
// No-reversal guard: a constant torque would flip the sign of a small ω_rel every step (the
// chatter known from the literature). The magnitude is therefore limited so that, acting alone
// for one step, it at most brings the rolling part of ω_rel to zero:
//   μ_r F_n dt (r_i/I_i + r_j/I_j) ≤ |ω_rel|,
// using each body's smallest principal inertia, which makes the bound conservative for clumps.
#pragma once

#include <algorithm>

#include "dem/contact/geometry.h"

namespace demcal::dem {

struct RollingTorques {
  Vec3 on_i = Vec3::Zero();  ///< (unit: N m)
  Vec3 on_j = Vec3::Zero();  ///< (unit: N m)
};

inline RollingTorques rolling_cdt(double mu_r, double F_n_elastic, const ContactGeometry& g,
                                  double dt) {
  const Vec3 w_roll = g.w_rel - g.w_rel.dot(g.n) * g.n;
  const double w_mag = w_roll.norm();
  if (w_mag <= 0.0) return {};
  const double rate = dt * (g.lever_i * g.inv_I_i + g.lever_j * g.inv_I_j);  // Δ|ω_rel| per unit M/r
  double M = mu_r * F_n_elastic;  // torque per unit lever arm (unit: N)
  if (rate > 0.0) M = std::min(M, w_mag / rate);
  const Vec3 w_hat = w_roll / w_mag;
  return {-M * g.lever_i * w_hat, M * g.lever_j * w_hat};
}

}  // namespace demcal::dem
