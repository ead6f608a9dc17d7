#include "dem/shapes/seed_shapes.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace demcal::dem {

namespace {

// Horse-tooth frame: thickness along z (mid-plane z = 0), length H along y (bottom, the wide
// W2 end, at −y), width along x.
std::array<Eigen::Vector2d, 4> trapezoid(const HorseToothDims& d) {
  const double hy = 0.5 * (d.H - d.T);
  const double top = 0.5 * (d.W1 - d.T), bottom = 0.5 * (d.W2 - d.T);
  return {Eigen::Vector2d(-bottom, -hy), Eigen::Vector2d(bottom, -hy), Eigen::Vector2d(top, hy),
          Eigen::Vector2d(-top, hy)};
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

/// Distance from p to the convex quadrilateral q (0 inside); vertices counter-clockwise.
double polygon_distance(const Eigen::Vector2d& p, const std::array<Eigen::Vector2d, 4>& q) {
  bool inside = true;
  double dist = 1e300;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& a = q[k];
    const Eigen::Vector2d& b = q[(k + 1) % 4];
    const Eigen::Vector2d e = b - a, w = p - a;
    if (e.x() * w.y() - e.y() * w.x() < 0) inside = false;
    dist = std::min(dist, segment_distance(p, a, b));
  }
  return inside ? 0.0 : dist;
}

Eigen::Vector2d project_into(const Eigen::Vector2d& p, const std::array<Eigen::Vector2d, 4>& q) {
  if (polygon_distance(p, q) == 0.0) return p;
  Eigen::Vector2d best = q[0];
  double best_d = 1e300;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = q[k], ab = q[(k + 1) % 4] - q[k];
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d c = a + t * ab;
    if ((p - c).norm() < best_d) {
      best_d = (p - c).norm();
      best = c;
    }
  }
  return best;
}

struct Box {
  Vec3 lo, hi;
};

/// Fraction-of-solid sampling grid (cell centres inside the solid), for fast IoU estimates.
template <class Inside>
std::vector<Vec3> solid_samples(Inside inside, const Box& b, double h) {
  std::vector<Vec3> pts;
  for (double z = b.lo.z() + 0.5 * h; z < b.hi.z(); z += h)
    for (double y = b.lo.y() + 0.5 * h; y < b.hi.y(); y += h)
      for (double x = b.lo.x() + 0.5 * h; x < b.hi.x(); x += h)
        if (inside(Vec3(x, y, z))) pts.emplace_back(x, y, z);
  return pts;
}

/// Covered fraction of the solid samples by spheres that all lie inside the solid, which for
/// the horse-tooth (radius T/2, centres in the trapezoid) equals the IoU.
double covered_fraction(const std::vector<Vec3>& pts, const std::vector<Vec3>& c, double r) {
  const double r2 = r * r;
  size_t n = 0;
  for (const Vec3& p : pts) {
    for (const Vec3& ck : c) {
      if ((p - ck).squaredNorm() <= r2) {
        ++n;
        break;
      }
    }
  }
  return static_cast<double>(n) / static_cast<double>(pts.size());
}

ShapeReport finish_report(const std::string& name, const SphereSet& s, double solid_volume, double paper_volume,
                          const OverlapVolumes& ov, const ParticleTemplate& t) {
  ShapeReport r;
  r.name = name;
  r.n_spheres = static_cast<int>(s.radii.size());
  r.solid_volume = solid_volume;
  r.paper_volume = paper_volume;
  r.union_volume = t.volume;
  r.volume_error = t.volume / solid_volume - 1.0;
  r.iou = ov.iou();
  r.min_radius = *std::min_element(s.radii.begin(), s.radii.end());
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (size_t k = 0; k < t.radii.size(); ++k) {
    lo = lo.cwiseMin(t.offsets[k] - Vec3::Constant(t.radii[k]));
    hi = hi.cwiseMax(t.offsets[k] + Vec3::Constant(t.radii[k]));
  }
  r.extent = hi - lo;
  return r;
}

}  // namespace

bool inside_horse_tooth(const HorseToothDims& d, const Vec3& p) {
  const double rho = 0.5 * d.T;
  if (std::abs(p.z()) > rho) return false;
  const double in_plane = polygon_distance(Eigen::Vector2d(p.x(), p.y()), trapezoid(d));
  return in_plane * in_plane + p.z() * p.z() <= rho * rho;
}

double horse_tooth_volume(const HorseToothDims& d) {
  const auto q = trapezoid(d);
  const double area = 0.5 * (d.H - d.T) * ((d.W1 - d.T) + (d.W2 - d.T));
  double perimeter = 0;
  for (int k = 0; k < 4; ++k) perimeter += (q[(k + 1) % 4] - q[k]).norm();
  return d.T * area + kPi * d.T * d.T * perimeter / 8.0 + kPi * d.T * d.T * d.T / 6.0;
}

double horse_tooth_paper_volume(const HorseToothDims& d) {
  // Eq. 16: T/2 (H − T)(W1 + W2) + π/8 T² (W1 + W2 − 2T) + π/12 T³ (printed "T²"; a volume needs T³).
  return 0.5 * d.T * (d.H - d.T) * (d.W1 + d.W2) + kPi / 8.0 * d.T * d.T * (d.W1 + d.W2 - 2 * d.T) +
         kPi / 12.0 * d.T * d.T * d.T;
}

bool inside_spherical_cone(const SphericalConeDims& d, const Vec3& p) {
  // Axis along x from 0 (small end) to H; sphere centres at r1 and H − r2.
  const double r1 = 0.5 * d.D1, r2 = 0.5 * d.D2;
  const double c1 = r1, c2 = d.H - r2;
  const double rho2 = p.y() * p.y() + p.z() * p.z();
  if (p.x() <= c1) return (p - Vec3(c1, 0, 0)).squaredNorm() <= r1 * r1;
  if (p.x() >= c2) return (p - Vec3(c2, 0, 0)).squaredNorm() <= r2 * r2;
  const double r = r1 + (r2 - r1) * (p.x() - c1) / (c2 - c1);
  return rho2 <= r * r;
}

double spherical_cone_volume(const SphericalConeDims& d) {
  const double r1 = 0.5 * d.D1, r2 = 0.5 * d.D2, L = d.H - r1 - r2;
  return 2.0 * kPi / 3.0 * (r1 * r1 * r1 + r2 * r2 * r2) + kPi / 3.0 * L * (r1 * r1 + r2 * r2 + r1 * r2);
}

GeneratedShape horse_tooth_shape(const HorseToothDims& d, int n) {
  const double rho = 0.5 * d.T;
  const auto q = trapezoid(d);
  const Box box{Vec3(-0.5 * d.W2, -0.5 * d.H, -rho), Vec3(0.5 * d.W2, 0.5 * d.H, rho)};
  auto inside = [&](const Vec3& p) { return inside_horse_tooth(d, p); };
  const std::vector<Vec3> samples = solid_samples(inside, box, d.T / 16.0);

  // Lloyd iterations on the samples, centres projected into the trapezoid plane and polygon.
  std::vector<Vec3> c(n);
  for (int k = 0; k < n; ++k) {  // deterministic start: a zig-zag up the tooth
    const double y = box.lo.y() + rho + (d.H - d.T) * (k + 0.5) / n;
    c[k] = Vec3((k % 2 == 0 ? -0.25 : 0.25) * d.W1, y, 0);
  }
  for (int it = 0; it < 60; ++it) {
    std::vector<Vec3> sum(n, Vec3::Zero());
    std::vector<int> cnt(n, 0);
    for (const Vec3& p : samples) {
      int best = 0;
      double bd = 1e300;
      for (int k = 0; k < n; ++k) {
        const double dd = (Vec3(p.x(), p.y(), 0) - c[k]).squaredNorm();
        if (dd < bd) bd = dd, best = k;
      }
      sum[best] += p;
      ++cnt[best];
    }
    for (int k = 0; k < n; ++k) {
      if (cnt[k] == 0) continue;
      const Vec3 m = sum[k] / cnt[k];
      const Eigen::Vector2d pr = project_into(Eigen::Vector2d(m.x(), m.y()), q);
      c[k] = Vec3(pr.x(), pr.y(), 0);
    }
  }
  // Coordinate search on the covered fraction (= IoU here), step halving.
  double best = covered_fraction(samples, c, rho);
  for (double step = 0.1 * d.T; step > 0.005 * d.T; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int k = 0; k < n; ++k) {
        for (int axis = 0; axis < 2; ++axis) {
          for (double sgn : {1.0, -1.0}) {
            Vec3 trial = c[k];
            trial[axis] += sgn * step;
            const Eigen::Vector2d pr = project_into(Eigen::Vector2d(trial.x(), trial.y()), q);
            trial = Vec3(pr.x(), pr.y(), 0);
            const Vec3 keep = c[k];
            c[k] = trial;
            const double f = covered_fraction(samples, c, rho);
            if (f > best + 1e-12) {
              best = f;
              improved = true;
            } else {
              c[k] = keep;
            }
          }
        }
      }
    }
  }
  GeneratedShape g;
  g.spheres.centres = c;
  g.spheres.radii.assign(n, rho);
  g.tmpl = clump_template(g.spheres);
  const OverlapVolumes ov = overlap_volumes(g.spheres, inside, box.lo, box.hi, d.T / 40.0);
  g.report = finish_report("horse_tooth", g.spheres, horse_tooth_volume(d), horse_tooth_paper_volume(d), ov, g.tmpl);
  return g;
}

GeneratedShape spherical_cone_shape(const SphericalConeDims& d, int n) {
  const double r1 = 0.5 * d.D1, r2 = 0.5 * d.D2, c1 = r1, c2 = d.H - r2;
  auto inside = [&](const Vec3& p) { return inside_spherical_cone(d, p); };
  const Box box{Vec3(0, -r2, -r2), Vec3(d.H, r2, r2)};
  auto build = [&](double factor) {
    SphereSet s;
    s.centres.emplace_back(c1, 0, 0);
    s.radii.push_back(r1);
    for (int k = 1; k <= n - 2; ++k) {
      const double x = c1 + (c2 - c1) * k / (n - 1);
      s.centres.emplace_back(x, 0, 0);
      s.radii.push_back(factor * (r1 + (r2 - r1) * (x - c1) / (c2 - c1)));
    }
    if (n >= 2) {
      s.centres.emplace_back(c2, 0, 0);
      s.radii.push_back(r2);
    }
    return s;
  };
  const double h = std::min(r1, r2) / 25.0;
  double best_f = 1.0, best_iou = -1;
  if (n > 2) {
    for (double f = 0.90; f <= 1.10 + 1e-9; f += 0.01) {
      const double iou = overlap_volumes(build(f), inside, box.lo, box.hi, h).iou();
      if (iou > best_iou) best_iou = iou, best_f = f;
    }
  }
  GeneratedShape g;
  g.spheres = build(best_f);
  g.tmpl = clump_template(g.spheres);
  const OverlapVolumes ov = overlap_volumes(g.spheres, inside, box.lo, box.hi, h);
  g.report = finish_report("spherical_cone", g.spheres, spherical_cone_volume(d), spherical_cone_volume(d), ov, g.tmpl);
  return g;
}

GeneratedShape sphere_shape(double diameter) {
  GeneratedShape g;
  g.spheres.centres = {Vec3::Zero()};
  g.spheres.radii = {0.5 * diameter};
  g.tmpl = sphere_template(diameter);
  const double v = kPi * diameter * diameter * diameter / 6.0;
  OverlapVolumes ov;
  ov.union_volume = ov.solid_volume = ov.intersection = v;
  g.report = finish_report("sphere", g.spheres, v, v, ov, g.tmpl);
  return g;
}

}  // namespace demcal::dem
