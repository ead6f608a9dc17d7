// Seed-seed sliding friction: the seeds' static friction coefficient among themselves differs
// from the declared one (the paper takes 0.2 from the literature and never measures it).
//
// Range 0.1–0.6: kernel-kernel friction coefficients used for maize in DEM studies lie roughly
// there, the spread coming from moisture and from which face touches (the flat sides against the
// rounded crown); above 0.6 a pile's angle no longer responds to it (rolling, not sliding, then
// limits the slope), below 0.1 the seeds behave like lubricated glass beads.
#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> seed_friction_effects(const EffectContext& context) {
  Effect pattern;
  pattern.name = "seed_friction";
  pattern.description = "sliding friction between seeds (static friction coefficient)";
  pattern.lo = 0.1;
  pattern.hi = 0.6;
  pattern.step = 0.1;
  pattern.verification = "oblique";  // the Mindlin row's Coulomb impulse checks (Chung & Ooi test 4)
  return {seed_pair_effect(context.data, "static_friction", "tangential.mu_s", 0.5, pattern)};
}

}  // namespace demcal::calib
