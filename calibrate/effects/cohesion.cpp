// Cohesion from moisture: the simplified JKR law (dem/contact/cohesion_sjkr.h), as separate
// effects between seeds (liquid bridges between kernels: `cohesion`) and between seeds and each
// container material (`wall_cohesion:<material>`, walls and plate), so that the diagnosis can tell
// a sticky pile from seeds that cling to the tube. The Coulomb limit follows the job's
// cohesion_tangential_reduce (0 unless the job says otherwise: the cohesive force adds to the
// friction a contact holds).
//
// Range of k, 0–1e5 J/m³: the attraction k A ≈ k 2π R* δ, at the overlap δ ∝ E*^(−2/3) that a
// seed's weight makes, is 0 at the declared (dry) model and about 3 seed weights per contact at
// 1e5 J/m³ on the runs' G/100 — already a pile that stands far steeper than the paper's seeds
// (13.2 % moisture, adhesion neglected). At full stiffness the same k pulls about 20× less
// (docs/contact_models.md, "Stiffness scaling").
#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> cohesion_effects(const EffectContext& context) {
  Effect pattern;
  pattern.name = "cohesion";
  pattern.description = "cohesion between seeds (simplified JKR, cohesion energy density)";
  pattern.parameter = "cohesion_energy_density_j_m3";
  pattern.unit = "J/m^3";
  pattern.lo = 0;
  pattern.hi = 1e5;
  pattern.step = 1e4;
  pattern.verification = "cohesion";
  std::vector<Effect> out{seed_pair_effect(context.data, "cohesion_energy_density_j_m3", "cohesion.k", 0.0, pattern)};
  pattern.name = "wall_cohesion";
  for (Effect& e : per_wall_material(context.data, "cohesion_energy_density_j_m3", "cohesion.k", 0.0, pattern,
                                     "cohesion (simplified JKR) of seeds on ")) {
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace demcal::calib
