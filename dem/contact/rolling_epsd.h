// Elastic–plastic spring–dashpot rolling resistance, "epsd" (Ai, Chen, Rotter & Ooi 2011,
// Powder Technol. 206:269, model C; the LIGGGHTS gran_rolling_friction_epsd form):
//   spring: M_k ← M_k − k_r Δθ_r,  |M_k| ≤ M_m = μ_r R_r F_n^s,  k_r = 2.25 S_n μ_r² R_r²,
//   dashpot: M_d = −η_r C_crit ω_roll while the spring is below M_m, 0 at full mobilisation,
//            C_crit = 2 sqrt(I_r k_r),
// with Δθ_r = ω_roll dt the relative rolling rotation of the step, R_r = r_i r_j/(r_i + r_j) of
// the lever arms (r_i for a wall) and I_r the rolling inertia of the pair. The spring torque is
// the history (not θ_r), since S_n changes with δ; it is kept in the tangent plane.
#pragma once

#include <cmath>

#include "dem/contact/geometry.h"
#include "dem/contact/submodel.h"
#include "dem/contact/rolling_cdt.h"

namespace demcal::dem {

DEMCAL_KERNEL RollingTorques rolling_epsd(double mu_r, double eta_r, double F_n_elastic, double S_n,
                                   const ContactGeometry& g, Vec3& m_roll, double dt) {
  const Vec3 w_rel = g.w_rel();
  const Vec3 w_roll = w_rel - w_rel.dot(g.n) * g.n;
  const double R_r = g.lever_j > 0.0 ? g.lever_i * g.lever_j / (g.lever_i + g.lever_j) : g.lever_i;
  const double k_r = 2.25 * S_n * mu_r * mu_r * R_r * R_r;
  const double M_m = mu_r * R_r * F_n_elastic;

  m_roll -= m_roll.dot(g.n) * g.n;
  m_roll -= k_r * dt * w_roll;
  Vec3 M = m_roll;
  const double M_k = m_roll.norm();
  if (M_k >= M_m) {
    if (M_k > 0.0) m_roll *= M_m / M_k;
    M = m_roll;
  } else {
    const double C_crit = 2.0 * std::sqrt(g.I_roll * k_r);
    M -= eta_r * C_crit * w_roll;
  }
  return {M, -M};
}

/// Table row: parameters mu_r, eta_r; constants k[0] = μ_r, k[1] = η_r. Off at μ_r = 0.
struct RollingEpsd {
  static constexpr SubModelInfo kInfo{
      "epsd", Kind::kRolling, 2,
      {{kRollingFriction,
        {"eta_r", "epsd_damping", "", 0.0, 10.0, 0.3, "rolling dashpot, fraction of critical damping"}}},
      "M_k <- M_k - k_r w_roll dt, |M_k| <= mu_r R_r F_n, k_r = 2.25 S_n mu_r^2 R_r^2, plus dashpot",
      "rolling", true, true, true};
  static constexpr bool kAlwaysOn = false;
  static bool active(const ParamValues& p) { return p("mu_r") > 0.0; }
  static void build(const ParamValues& p, const MaterialDef&, const MaterialDef&, KindConstants& c) {
    c.k[0] = p("mu_r");
    c.k[1] = p("eta_r");
  }
  [[gnu::always_inline]] static RollingTorques torque(const KindConstants& c, const HertzNormal& hn, const ContactGeometry& g,
                               ContactHistory& h, double dt) {
    return rolling_epsd(c.k[0], c.k[1], hn.F, hn.S_n, g, h.m_roll, dt);
  }
};

}  // namespace demcal::dem
