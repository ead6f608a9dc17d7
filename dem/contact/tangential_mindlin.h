// Mindlin no-slip tangential spring with history and EDEM damping, capped by Coulomb
// (paper Eqs. 3, 12, 13, 15):
//   S_t = 8 G* sqrt(R* δ),  F_t = −S_t δ_t − γ_t v_t,  |F_t| ≤ μ_s F_n^s.
// The spring elongation δ_t is the time integral of the tangential contact-point velocity; each
// step it is first turned into the current tangent plane (keeping its length), so that a
// rolling or rotating pair does not load the spring spuriously. The Coulomb cap acts on the
// total (spring + damper) force, as paper Eq. 3 writes it; on sliding the spring is reset to the
// length that gives the capped force with the damper part removed (as LAMMPS granular's
// mindlin does), so that the next step starts on the cone.
#pragma once

#include <cmath>

#include "dem/contact/damping_edem.h"
#include "dem/contact/geometry.h"
#include "dem/contact/submodel.h"

namespace demcal::dem {

DEMCAL_KERNEL Vec3 tangential_mindlin(double G_star, double beta, double mu_s, double F_n_elastic,
                               const ContactGeometry& g, Vec3& delta_t, double dt) {
  // Read before delta_t is written: the compiler cannot tell delta_t from g's members, so
  // here it reuses the normal kernel's sqrt(R* δ) instead of taking the root again.
  const double S_t = 8.0 * G_star * std::sqrt(g.R_star * g.delta);  // paper Eq. 13
  const Vec3 v_t = g.v_rel - g.v_rel.dot(g.n) * g.n;
  // Turn the stored elongation into the current tangent plane, keeping its length.
  const double len0 = delta_t.norm();
  if (len0 > 0.0) {
    delta_t -= delta_t.dot(g.n) * g.n;
    const double len1 = delta_t.norm();
    delta_t *= len1 > 0.0 ? len0 / len1 : 0.0;
  }
  delta_t += v_t * dt;

  const double gamma_t = edem_damping_coefficient(beta, S_t, g.m_star);
  const Vec3 F_damp = -gamma_t * v_t;
  Vec3 F_t = -S_t * delta_t + F_damp;

  const double F_max = mu_s * F_n_elastic;  // paper Eq. 3
  const double F_mag = F_t.norm();
  if (F_mag > F_max) {
    F_t *= F_max / F_mag;
    if (S_t > 0.0) {
      delta_t = (F_damp - F_t) * (1.0 / S_t);
    } else {
      delta_t.setZero();
    }
  }
  return F_t;
}

/// 1/G* = (2−ν₁)/G₁ + (2−ν₂)/G₂ (paper Eq. 13); a rigid material adds nothing (unit: Pa).
double effective_shear_modulus(const MaterialDef& a, const MaterialDef& b);

/// Table row: parameter mu_s; constants k[0] = G*, k[1] = μ_s. The damper's β comes from the
/// damping kind (EDEM damps both directions with one β).
struct TangentialMindlin {
  static constexpr SubModelInfo kInfo{
      "mindlin", Kind::kTangential, 1,
      {{{"mu_s", "static_friction", "", 0.0, 10.0, 0.5, "static (sliding) friction coefficient", true}}},
      "S_t = 8 G* sqrt(R* delta), F_t = -S_t delta_t - gamma_t v_t, |F_t| <= mu_s F_n", "oblique"};
  static constexpr bool kAlwaysOn = true;
  static bool active(const ParamValues&) { return true; }
  static void build(const ParamValues& p, const MaterialDef& a, const MaterialDef& b, KindConstants& c) {
    c.k[0] = effective_shear_modulus(a, b);
    c.k[1] = p("mu_s");
  }
  [[gnu::always_inline]] static Vec3 force(const KindConstants& c, double beta, double F_n_elastic, const ContactGeometry& g,
                    Vec3& delta_t, double dt) {
    return tangential_mindlin(c.k[0], beta, c.k[1], F_n_elastic, g, delta_t, dt);
  }
};

}  // namespace demcal::dem
