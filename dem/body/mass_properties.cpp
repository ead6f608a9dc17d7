#include "dem/body/mass_properties.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace demcal::dem {

MassProperties union_mass_properties(const SphereSet& s, double cells_per_min_radius) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double r_min = 1e300;
  for (size_t k = 0; k < s.radii.size(); ++k) {
    lo = lo.cwiseMin(s.centres[k] - Vec3::Constant(s.radii[k]));
    hi = hi.cwiseMax(s.centres[k] + Vec3::Constant(s.radii[k]));
    r_min = std::min(r_min, s.radii[k]);
  }
  const double h = r_min / cells_per_min_radius;
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h));
  const int nz = static_cast<int>(std::ceil((hi.z() - lo.z()) / h));
  // Sums in a scan over z-columns: for each (x, y) the union is a set of z-intervals, one per
  // sphere crossing that column, merged; cells are counted per interval without a 3D loop.
  double n = 0;
  Vec3 sum = Vec3::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // Σ p pᵀ
  std::vector<std::pair<int, int>> runs;
  for (int ix = 0; ix < nx; ++ix) {
    const double x = lo.x() + (ix + 0.5) * h;
    for (int iy = 0; iy < ny; ++iy) {
      const double y = lo.y() + (iy + 0.5) * h;
      runs.clear();
      for (size_t k = 0; k < s.radii.size(); ++k) {
        const double dx = x - s.centres[k].x(), dy = y - s.centres[k].y();
        const double rem = s.radii[k] * s.radii[k] - dx * dx - dy * dy;
        if (rem < 0) continue;
        const double half = std::sqrt(rem);
        // cells whose centre z_c = lo.z + (i + 0.5) h lies in [zc − half, zc + half]
        const int i0 = static_cast<int>(std::ceil((s.centres[k].z() - half - lo.z()) / h - 0.5));
        const int i1 = static_cast<int>(std::floor((s.centres[k].z() + half - lo.z()) / h - 0.5));
        if (i1 >= i0) runs.emplace_back(std::max(0, i0), std::min(nz - 1, i1));
      }
      if (runs.empty()) continue;
      std::sort(runs.begin(), runs.end());
      int cur0 = runs[0].first, cur1 = runs[0].second;
      auto flush = [&](int a, int b) {
        // cells a..b: z_i = lo.z + (i + 0.5) h
        const double m = b - a + 1;
        const double z0 = lo.z() + (a + 0.5) * h, z1 = lo.z() + (b + 0.5) * h;
        const double sz = m * 0.5 * (z0 + z1);
        // Σ z² over an arithmetic sequence
        double szz = 0;
        for (int i = a; i <= b; ++i) {
          const double z = lo.z() + (i + 0.5) * h;
          szz += z * z;
        }
        n += m;
        sum += Vec3(m * x, m * y, sz);
        second(0, 0) += m * x * x;
        second(1, 1) += m * y * y;
        second(2, 2) += szz;
        second(0, 1) += m * x * y;
        second(0, 2) += x * sz;
        second(1, 2) += y * sz;
      };
      for (size_t k = 1; k < runs.size(); ++k) {
        if (runs[k].first <= cur1 + 1) {
          cur1 = std::max(cur1, runs[k].second);
        } else {
          flush(cur0, cur1);
          cur0 = runs[k].first;
          cur1 = runs[k].second;
        }
      }
      flush(cur0, cur1);
    }
  }
  second(1, 0) = second(0, 1);
  second(2, 0) = second(0, 2);
  second(2, 1) = second(1, 2);
  MassProperties mp;
  const double cell = h * h * h;
  mp.volume = n * cell;
  mp.centre = sum / n;
  // Second moment about the centre, per unit density, plus each cube's own h²/12 per axis.
  const Eigen::Matrix3d C = (second / n - mp.centre * mp.centre.transpose()) * mp.volume +
                            Eigen::Matrix3d::Identity() * (mp.volume * h * h / 12.0);
  mp.inertia_per_density = Eigen::Matrix3d::Identity() * C.trace() - C;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia_per_density);
  mp.principal = eig.eigenvalues();
  mp.axes = eig.eigenvectors();
  if (mp.axes.determinant() < 0) mp.axes.col(2) *= -1.0;  // a proper rotation
  return mp;
}

}  // namespace demcal::dem
