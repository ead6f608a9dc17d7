// The contact law: a fixed sequence of sub-models, composed in one place.
//
// Order (STYLE.md rule 3): normal (Hertz) → normal damping (EDEM) → cohesion (sjkr, off at
// k = 0) → Coulomb limit input (the elastic normal force, paper Eq. 3) → tangential (Mindlin
// with history) → rolling (cdt | epsd | none). Twisting resistance is not modelled (none of
// the paper's models has it). Every kernel is a stateless inline function over plain structs,
// so the verification checks call exactly what the world calls. docs/contact_models.md lists
// the equations and how to add a sub-model: a kernel header, one enum value in material.h, one
// case below, one check in demcal verify.
#pragma once

#include "dem/contact/cohesion_sjkr.h"
#include "dem/contact/damping_edem.h"
#include "dem/contact/geometry.h"
#include "dem/contact/normal_hertz.h"
#include "dem/contact/rolling_cdt.h"
#include "dem/contact/rolling_epsd.h"
#include "dem/contact/tangential_mindlin.h"
#include "dem/material.h"

namespace demcal::dem {

inline ContactResult compute_contact(const ContactConstants& c, const ContactGeometry& g,
                                     ContactHistory& h, double dt) {
  const HertzNormal hn = hertz_normal(c.E_star, g.R_star, g.delta);
  const double v_n = g.v_rel.dot(g.n);  // > 0 separating
  const double gamma_n = edem_damping_coefficient(c.beta, hn.S_n, g.m_star);
  double F_n = hn.F - gamma_n * v_n;  // unclipped, see damping_edem.h
  // Skipped, not multiplied by zero, at k = 0: the result stays bit-identical to no cohesion.
  if (c.k_coh > 0.0) F_n -= cohesion_sjkr(c.k_coh, g.r_i, g.r_j, g.delta);

  const Vec3 F_t = tangential_mindlin(c.G_star, c.beta, c.mu_s, hn.F, g, h.delta_t, dt);

  RollingTorques roll;
  switch (c.rolling_model) {
    case RollingModel::kCdt:
      roll = rolling_cdt(c.mu_r, hn.F, g, dt);
      break;
    case RollingModel::kEpsd:
      roll = rolling_epsd(c.mu_r, c.eta_r, hn.F, hn.S_n, g, h.m_roll, dt);
      break;
    case RollingModel::kNone:
      break;
  }
  return {F_n * g.n + F_t, roll.on_i, roll.on_j, hn.F};
}

}  // namespace demcal::dem
