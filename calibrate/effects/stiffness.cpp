// The stiffness scale: the runs soften the seeds (DemSettings::stiffness_scale, G/100 in the quick
// profiles) to afford a larger time step; this effect runs them at another scale, which asks
// whether the calibrated answer transfers to full stiffness. Softer seeds overlap more
// (δ ∝ E*^(−2/3) at a given load), so they pack denser, roll over each other more easily and
// feel more cohesion at a given k; a pile that depends on the scale says that the quick
// profile's coefficient holds at that scale only.
//
// Range 0.01–1 (widened down to the runs' scale when that is smaller): 1 is the seeds' measured
// modulus; below 1/100 the overlaps under a pile's weight exceed about 1 % of a seed's radius,
// where Hertz contact stops describing the seeds. Each run takes ∝ √scale more steps (the time
// step is a fraction of the Rayleigh time, ∝ 1/√G): full stiffness costs 10× the steps of G/100.
// The signature point is at 4× the runs' scale (half the time step, twice the steps), or at half
// the runs' scale when 4× would exceed 1.
#include <algorithm>

#include "calibrate/effects/effect.h"
#include "calibrate/io/simulate_job.h"

namespace demcal::calib {

std::vector<Effect> stiffness_effects(const EffectContext& context) {
  Effect e;
  e.name = "stiffness_scale";
  e.description = "the seeds' shear modulus scaled by another factor than the runs' (transfer to full stiffness)";
  e.parameter = "stiffness_scale";
  e.unit = "";
  e.off = context.stiffness_scale;
  e.lo = std::min(0.01, e.off);
  e.hi = 1.0;
  e.step = 4.0 * e.off <= e.hi ? 3.0 * e.off : 0.5 * e.off;
  e.verification = "hertz";  // contact duration, overlap and force of the Hertz law against E*
  e.apply = [](io::SimulateJob& job, double s) { job.stiffness_scale = s; };
  return {e};
}

}  // namespace demcal::calib
