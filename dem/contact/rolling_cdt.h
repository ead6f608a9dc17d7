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
#include "dem/contact/normal_hertz.h"
#include "dem/contact/submodel.h"

namespace demcal::dem {

struct RollingTorques {
  Vec3 on_i = Vec3::Zero();  ///< (unit: N m)
  Vec3 on_j = Vec3::Zero();  ///< (unit: N m)
};

DEMCAL_KERNEL RollingTorques rolling_cdt(double mu_r, double F_n_elastic, const ContactGeometry& g,
                                  double dt) {
  const Vec3 w_rel = g.w_rel();
  const Vec3 w_roll = w_rel - w_rel.dot(g.n) * g.n;
  const double w_mag = w_roll.norm();
  if (w_mag <= 0.0) return {};
  const double rate = dt * (g.lever_i * g.inv_I_i + g.lever_j * g.inv_I_j);  // Δ|ω_rel| per unit M/r
  double M = mu_r * F_n_elastic;  // torque per unit lever arm (unit: N)
  if (rate > 0.0) M = std::min(M, w_mag / rate);
  const Vec3 w_hat = w_roll * (1.0 / w_mag);
  return {-M * g.lever_i * w_hat, M * g.lever_j * w_hat};
}

/// The rolling kind's parameter μ_r, as every rolling row declares it.
inline constexpr ParamSpec kRollingFriction{"mu_r", "rolling_friction", "", 0.0, 10.0, 0.0,
                                            "coefficient of rolling friction", true};

/// Table row: parameter mu_r; constants k[0] = μ_r. Off at μ_r = 0.
struct RollingCdt {
  static constexpr SubModelInfo kInfo{"cdt", Kind::kRolling, 1, {{kRollingFriction}},
                                      "M_r = -mu_r F_n r_con (w_i - w_j)^ in the tangent plane", "rolling"};
  static constexpr bool kAlwaysOn = false;
  static bool active(const ParamValues& p) { return p("mu_r") > 0.0; }
  static void build(const ParamValues& p, const MaterialDef&, const MaterialDef&, KindConstants& c) {
    c.k[0] = p("mu_r");
  }
  [[gnu::always_inline]] static RollingTorques torque(const KindConstants& c, const HertzNormal& hn, const ContactGeometry& g,
                               ContactHistory&, double dt) {
    return rolling_cdt(c.k[0], hn.F, g, dt);
  }
};

/// Table row: no rolling resistance.
struct RollingNone {
  static constexpr SubModelInfo kInfo{"none", Kind::kRolling, 0, {}, "no rolling resistance", "rolling"};
  static constexpr bool kAlwaysOn = false;
  static bool active(const ParamValues&) { return false; }
  static void build(const ParamValues&, const MaterialDef&, const MaterialDef&, KindConstants&) {}
  [[gnu::always_inline]] static RollingTorques torque(const KindConstants&, const HertzNormal&, const ContactGeometry&, ContactHistory&,
                               double) {
    return {};
  }
};

}  // namespace demcal::dem
