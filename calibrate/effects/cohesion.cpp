// Cohesion from moisture: the simplified JKR law (dem/contact/cohesion_sjkr.h) between seeds
// (liquid bridges between kernels); seed-wall contacts keep the declared, cohesion-free law, so
// that a cohesive pile is not carried up by the lifted tube.
#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> cohesion_effects(const EffectContext&) {
  Effect e;
  e.name = "cohesion";
  e.description = "cohesion between seeds (simplified JKR, cohesion energy density)";
  e.parameter = "cohesion_energy_density_j_m3";
  e.unit = "J/m^3";
  e.off = 0;
  e.lo = 0;
  e.hi = 1e5;
  e.step = 1e4;
  e.verification = "cohesion";
  e.apply = [](io::SimulateJob& job, double k) { set_on_seed_pairs(job, "cohesion.k", k); };
  return {e};
}

}  // namespace demcal::calib
