// The contact law: one fixed sequence of kinds, each kind's sub-model taken from the table
// (dem/contact/table.h), composed in one place.
//
// Order: normal (Hertz) → normal damping (EDEM) → cohesion (sjkr; skipped when off) → Coulomb
// limit input (the elastic normal force, paper Eq. 3, less the cohesive force where the cohesion
// row's tangential_reduce asks for it) → tangential (Mindlin with history, damped
// with the damping kind's β) → rolling (the interaction's row: cdt, epsd, …; skipped when off).
// Twisting resistance is not modelled (none of the paper's models has it). Every kernel is a
// stateless inline function over plain structs, so the verification checks call exactly what
// the world calls; with one row in a kind no test is made, with several the dispatch is a
// compare chain on the row index stored in the pair's constants.
#pragma once

#include "dem/contact/geometry.h"
#include "dem/contact/table.h"

namespace demcal::dem {

inline ContactResult compute_contact(const ContactConstants& c, const ContactGeometry& g,
                                     ContactHistory& h, double dt) {
  HertzNormal hn;
  visit_model<NormalModels>(c[Kind::kNormal].model,
                            [&](auto row) { hn = decltype(row)::force(c[Kind::kNormal], g); });
  const double v_n = g.v_rel.dot(g.n);  // > 0 separating
  double gamma_n = 0;
  visit_model<DampingModels>(c[Kind::kDamping].model, [&](auto row) {
    gamma_n = decltype(row)::coefficient(c[Kind::kDamping], hn.S_n, g.m_star);
  });
  double F_n = hn.F - gamma_n * v_n;  // unclipped, see damping_edem.h
  double F_coulomb = hn.F;            // the Coulomb limit's normal force (paper Eq. 3)
  // Skipped, not multiplied by zero, when off: the result stays bit-identical to no cohesion.
  visit_model<CohesionModels>(c[Kind::kCohesion].model, [&](auto row) {
    const double F_coh = decltype(row)::force(c[Kind::kCohesion], g);
    F_n -= F_coh;
    F_coulomb = decltype(row)::coulomb_input(c[Kind::kCohesion], hn.F, F_coh);
  });

  Vec3 F_t = Vec3::Zero();
  visit_model<TangentialModels>(c[Kind::kTangential].model, [&](auto row) {
    F_t = decltype(row)::force(c[Kind::kTangential], c[Kind::kDamping].k[0], F_coulomb, g, h.delta_t, dt);
  });

  RollingTorques roll;
  visit_model<RollingModels>(c[Kind::kRolling].model,
                             [&](auto row) { roll = decltype(row)::torque(c[Kind::kRolling], hn, g, h, dt); });
  return {F_n * g.n + F_t, roll.on_i, roll.on_j, hn.F};
}

/// Energy stored in a contact of overlap δ: the normal kind's elastic energy and the cohesion
/// kind's potential (≤ 0), for the energy report (unit: J).
struct ContactEnergy {
  double elastic = 0, cohesion = 0;
};
inline ContactEnergy contact_energy(const ContactConstants& c, double r_i, double r_j, double delta) {
  ContactEnergy e;
  const double R_star = r_j > 0.0 ? r_i * r_j / (r_i + r_j) : r_i;
  visit_model<NormalModels>(c[Kind::kNormal].model,
                            [&](auto row) { e.elastic = decltype(row)::energy(c[Kind::kNormal], R_star, delta); });
  visit_model<CohesionModels>(c[Kind::kCohesion].model, [&](auto row) {
    e.cohesion = decltype(row)::energy(c[Kind::kCohesion], r_i, r_j, delta);
  });
  return e;
}

}  // namespace demcal::dem
