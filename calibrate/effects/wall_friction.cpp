// Wall-specific sliding friction: the seeds' static friction on one container material (tube
// or box walls and the bottom plate) differs from the declared value; one effect per material.
#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> wall_friction_effects(const EffectContext& context) {
  Effect pattern;
  pattern.name = "wall_friction";
  pattern.lo = 0.05;
  pattern.hi = 1.5;
  pattern.step = 0.2;
  pattern.verification = "rolling_slide";  // a sphere sliding then rolling on a wall: the wall friction law
  return per_wall_material(context.data, "static_friction", "tangential.mu_s", 0.3, pattern, "sliding friction of seeds on ");
}

}  // namespace demcal::calib
