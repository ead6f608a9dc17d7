// Angle of repose in the organic-glass box (paper section 3.5, Figure 7a): the box stands on
// the plate with its back wall at x = 0 and the baffle at x = L; the baffle is lifted and part of
// the seeds flow out. The angle is the slope of the seeds left in the box, seen from the side
// (looking along y, through the transparent side wall): the outline h(x) of the spheres whose
// centres lie inside the box (0 ≤ x ≤ L, 0 ≤ y ≤ W), sampled as in docs/measurement.md, and a
// least-squares line fitted from where it first drops half a seed diameter below its top
// (moving from the back wall towards the opening) to where it falls below 1.25 seed diameters
// or reaches the opening. angle = atan(|slope|).
#pragma once

#include "dem/measure/repose.h"

namespace demcal::dem {

struct BoxSlopeMeasurement {
  Silhouette profile;      ///< outline of the seeds in the box, s = x (unit: m)
  FlankFit fit;            ///< the fitted slope
  double angle = 0;        ///< (unit: rad)
  double angle_stderr = 0; ///< from the fit, inflated for correlated samples (unit: rad)
  int n_inside = 0;        ///< sub-spheres left in the box
  double d_mean = 0;       ///< (unit: m)
};

BoxSlopeMeasurement measure_box_slope(const PileSpheres& pile, double length, double width, double plate_z);

}  // namespace demcal::dem
