#include "dem/measure/box_slope.h"

#include <algorithm>
#include <cmath>

namespace demcal::dem {

BoxSlopeMeasurement measure_box_slope(const PileSpheres& pile, double length, double width, double plate_z) {
  BoxSlopeMeasurement m;
  PileSpheres in;
  for (size_t k = 0; k < pile.center.size(); ++k) {
    const Vec3& c = pile.center[k];
    if (c.x() < 0 || c.x() > length || c.y() < 0 || c.y() > width) continue;
    in.center.push_back(c);
    in.radius.push_back(pile.radius[k]);
    if (!pile.body.empty()) in.body.push_back(pile.body[k]);
  }
  m.n_inside = static_cast<int>(in.center.size());
  if (in.center.empty()) return m;
  // Mean equivalent diameter per body, as measure_repose defines it.
  ReposeSettings rs;
  rs.plate_z = plate_z;
  m.d_mean = measure_repose(in, rs).d_mean;
  const double bin = m.d_mean / 4.0;
  m.profile = silhouette(in, 1, 0.0, plate_z, bin);
  // Outside the box the outline is empty by construction; keep samples with 0 ≤ x ≤ L.
  std::vector<double> s, h;
  for (size_t k = 0; k < m.profile.s.size(); ++k) {
    if (m.profile.s[k] < 0 || m.profile.s[k] > length) continue;
    s.push_back(m.profile.s[k]);
    h.push_back(m.profile.h[k]);
  }
  m.fit = fit_flank(s, h, Flank::kRight, 0.5 * m.d_mean, 1.25 * m.d_mean);
  m.angle = m.fit.ok ? m.fit.angle : 0.0;
  m.angle_stderr = m.fit.angle_stderr * std::sqrt(std::max(1.0, m.d_mean / bin));
  return m;
}

}  // namespace demcal::dem
