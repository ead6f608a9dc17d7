// Simplified JKR cohesion, as LIGGGHTS' `cohesion sjkr` (gran_cohesion_sjkr docs and
// cohesion_model_sjkr.h of CFDEMproject/LIGGGHTS-PUBLIC): while two surfaces overlap, an
// attractive normal force
//   F_coh = k A,
// with k the cohesion energy density (unit: J/m^3 = N/m^2) and A the contact area (unit: m^2).
// Outside contact (δ ≤ 0) there is no force: the pull-off is at δ = 0, with no tail.
//
// Contact area A. LIGGGHTS takes the circle in which the two undeformed sphere surfaces
// intersect (Weisstein, MathWorld "Sphere-Sphere Intersection"), of radius a with
//   a² = (d − r_i − r_j)(d + r_i − r_j)(d − r_i + r_j)(d + r_i + r_j) / (−4 d²),
// d = r_i + r_j − δ the centre distance; written with δ (same value, no cancellation near δ = 0):
//   A_pair = π a² = π δ (2r_i − δ)(2r_j − δ)(2(r_i + r_j) − δ) / (4 (r_i + r_j − δ)²).
// Against a wall LIGGGHTS uses π (r² − h²), h = r − δ the centre's distance to the plane, i.e.
// the circle of a sphere cut by a plane:
//   A_wall = π (2 r δ − δ²),
// which is also the limit r_j → ∞ of A_pair. To first order both are 2π R* δ, twice the Hertz
// contact circle π R* δ (the overlap is shared by two surfaces), and half of `sjkr2`'s 4π R* δ.
// Why this area: it is the one `cohesion sjkr` uses, so k carries over from LIGGGHTS decks.
//
// Work of the force (for the energy report): U_coh(δ) = −k ∫₀^δ A dδ' ≤ 0 with
//   ∫₀^δ A_pair = π δ² (12 r_i r_j − 4 (r_i + r_j) δ + δ²) / (12 (r_i + r_j − δ)),
//   ∫₀^δ A_wall = π (r δ² − δ³/3).
//
// The Coulomb limit, switch `tangential_reduce` (LIGGGHTS' keyword of the same name; its source
// does `if(tangentialReduce_) sidata.Fn += Fn_coh;` in cohesion_model_sjkr.h before the
// tangential model caps at xmu·|Fn|):
//   0 (default, LIGGGHTS' default `off`): the limit is μ_s F_n^s, the elastic Hertz force. At
//     rest F_n^s balances load plus cohesion, so the contact holds μ_s (N + F_coh): cohesion
//     raises the friction it can hold, as adhesion does in JKR-based models.
//   1 (`on`): the limit is μ_s max(0, F_n^s − F_coh); at rest that is μ_s N, the friction of the
//     load alone. (LIGGGHTS' one-line description of the keyword reads the other way round; the
//     source line above is what runs.)
// The rolling limits take F_n^s in both cases, as LIGGGHTS' cdt (kn δ) does.
//
// Departures from LIGGGHTS: none in the force. The reduced limit starts from the elastic force,
// as demcal's Coulomb limit does everywhere (paper Eq. 3), where LIGGGHTS starts from the damped
// one, and a net pull leaves no friction (max(0, ·)) where LIGGGHTS' |Fn| lets it grow with the
// pull.
#pragma once

#include <algorithm>

#include "dem/contact/geometry.h"
#include "dem/contact/submodel.h"
#include "dem/math.h"

namespace demcal::dem {

/// Contact area of two overlapping spheres (r_j > 0) or of a sphere on a wall (r_j = 0), for
/// radii r_i, r_j and overlap δ > 0 (unit: m^2).
DEMCAL_KERNEL double sjkr_contact_area(double r_i, double r_j, double delta) {
  if (r_j == 0.0) return kPi * delta * (2.0 * r_i - delta);  // sphere cut by a plane
  const double d = r_i + r_j - delta;                        // centre distance
  return kPi * delta * (2.0 * r_i - delta) * (2.0 * r_j - delta) * (2.0 * (r_i + r_j) - delta) /
         (4.0 * d * d);
}

/// Magnitude of the attractive sjkr force k A (unit: N); it acts along −n on body i.
DEMCAL_KERNEL double cohesion_sjkr(double k, double r_i, double r_j, double delta) {
  return k * sjkr_contact_area(r_i, r_j, delta);
}

/// Potential of the sjkr force, −k ∫₀^δ A dδ' ≤ 0 (unit: J).
inline double cohesion_sjkr_energy(double k, double r_i, double r_j, double delta) {
  if (r_j == 0.0) return -k * kPi * delta * delta * (r_i - delta / 3.0);
  const double s = r_i + r_j;
  return -k * kPi * delta * delta * (12.0 * r_i * r_j - 4.0 * s * delta + delta * delta) /
         (12.0 * (s - delta));
}

/// The normal force the Coulomb limit of the tangential force takes, from the elastic Hertz
/// force F_s and the cohesive force F_coh: F_s when `reduce` is 0, max(0, F_s − F_coh) when it
/// is 1 (unit: N). Branch-free; with reduce = 0 it returns F_s bit for bit (F_s ≥ 0).
DEMCAL_KERNEL double sjkr_coulomb_input(double reduce, double F_s, double F_coh) {
  return std::max(0.0, F_s - reduce * F_coh);
}

/// Table row: parameters k and tangential_reduce (a switch); constants k[0] = k, k[1] = the
/// switch (0 or 1). Off at k = 0 (skipped, so the result stays bit-identical to a law without
/// cohesion, whatever the switch says).
struct CohesionSjkr {
  static constexpr SubModelInfo kInfo{
      "sjkr", Kind::kCohesion, 2,
      {{{"k", "cohesion_energy_density_j_m3", "J/m^3", 0.0, 1e9, 0.0, "cohesion energy density"},
        {"tangential_reduce", "cohesion_tangential_reduce", "", 0.0, 1.0, 0.0,
         "1: Coulomb limit mu_s (F_n - F_coh) (LIGGGHTS tangential_reduce on); 0: mu_s F_n", false, true}}},
      "F_coh = k A while in contact, A the intersection area of the two sphere surfaces", "cohesion"};
  static constexpr bool kAlwaysOn = false;
  static bool active(const ParamValues& p) { return p("k") > 0.0; }
  static void build(const ParamValues& p, const MaterialDef&, const MaterialDef&, KindConstants& c) {
    c.k[0] = p("k");
    c.k[1] = p("tangential_reduce");
  }
  [[gnu::always_inline]] static double force(const KindConstants& c, const ContactGeometry& g) {
    return cohesion_sjkr(c.k[0], g.r_i, g.r_j, g.delta);
  }
  /// The Coulomb limit's normal force from the elastic force F_s and this row's F_coh (unit: N).
  [[gnu::always_inline]] static double coulomb_input(const KindConstants& c, double F_s, double F_coh) {
    return sjkr_coulomb_input(c.k[1], F_s, F_coh);
  }
  static double energy(const KindConstants& c, double r_i, double r_j, double delta) {
    return cohesion_sjkr_energy(c.k[0], r_i, r_j, delta);
  }
};

}  // namespace demcal::dem
