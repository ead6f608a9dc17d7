// Restitution: the energy a seed keeps in an impact differs from the declared one, between seeds
// (`seed_restitution`) or between seeds and one container material (`wall_restitution:<material>`,
// walls and plate). The EDEM damping (dem/contact/damping_edem.h) returns the input e exactly in a
// normal impact, so the parameter is e itself.
//
// Range 0.2–0.8: drop and collision tests of maize kernels report restitution coefficients from
// about 0.2 (moist kernels, kernel on kernel) to about 0.8 (dry kernels on hard plates) — the
// paper's declared 0.37, 0.729 (aluminium) and 0.621 (organic glass) lie inside. A pile at rest
// depends on e only through how the seeds arrive, so this is a weak effect unless the declared
// value is far off.
#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> restitution_effects(const EffectContext& context) {
  Effect pattern;
  pattern.name = "seed_restitution";
  pattern.description = "coefficient of restitution between seeds";
  pattern.lo = 0.2;
  pattern.hi = 0.8;
  pattern.step = 0.1;
  pattern.verification = "restitution";  // normal impacts return the input e (Chung & Ooi test 3)
  std::vector<Effect> out{seed_pair_effect(context.data, "restitution", "damping.restitution", 0.5, pattern)};
  pattern.name = "wall_restitution";
  for (Effect& e : per_wall_material(context.data, "restitution", "damping.restitution", 0.5, pattern,
                                     "coefficient of restitution of seeds on ")) {
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace demcal::calib
