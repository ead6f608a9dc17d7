#include "dem/material.h"

#include <cmath>

#include "dem/math.h"

namespace demcal::dem {

double damping_beta(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double ln_e = std::log(restitution);
  return -ln_e / std::sqrt(ln_e * ln_e + kPi * kPi);
}

ContactConstants make_contact_constants(const MaterialDef& a, const MaterialDef& b,
                                        const InteractionDef& inter) {
  auto inv_E = [](const MaterialDef& m) {
    return m.rigid ? 0.0 : (1.0 - m.poisson * m.poisson) / m.youngs_modulus();
  };
  auto inv_G = [](const MaterialDef& m) {
    return m.rigid ? 0.0 : (2.0 - m.poisson) / m.shear_modulus;
  };
  ContactConstants c;
  c.E_star = 1.0 / (inv_E(a) + inv_E(b));
  c.G_star = 1.0 / (inv_G(a) + inv_G(b));
  c.beta = damping_beta(inter.restitution);
  c.mu_s = inter.static_friction;
  c.mu_r = inter.rolling_friction;
  c.rolling_model = inter.rolling_friction > 0.0 ? inter.rolling_model : RollingModel::kNone;
  c.eta_r = inter.epsd_damping;
  c.k_coh = inter.cohesion_energy_density;
  return c;
}

}  // namespace demcal::dem
