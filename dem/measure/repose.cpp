// Angle-of-repose measurement: silhouettes, flank fits and their combination.
//
// What this file guarantees:
//  * The result depends only on the set of spheres and the settings, never on thread timing or
//    hash order: every sum runs in a fixed order (sphere order, or outward from the highest
//    outline sample), medians and quantiles use nth_element on copies, and the body map is used
//    for look-up only, never iterated.
//  * Cost is O(N + bins + N * r/bin_width): each sphere touches only the outline samples under
//    its own shadow; nothing loops over pairs of spheres.
//  * The two views are mirror-consistent. Samples sit at s = k*bin_width with s measured from
//    the median centre, and each flank is accumulated walking outward from the top, so rotating
//    the pile by 90 degrees about z (x, y) -> (-y, x) swaps angle_x and angle_y and mirrors left
//    and right flanks up to rounding in the last bits.
//  * A measurement always comes back finite. A view whose flanks both have fewer than three
//    samples in their window (a flat layer, a pile lower than the toe cut, a near-vertical
//    column) reports the cone angle atan(2H/D) instead, and says so in `fallback`; the caller
//    decides whether such a value is usable. Only an empty pile measures as all zeros.
//  * Why the windows: the cap cut drops the rounded crest, whose curvature is set by the last
//    few particles and not by friction; the toe cut drops the foot, where particles roll out on
//    the plate. Both default to multiples of the mean particle diameter so that the window
//    scales with the particles, as the cuts on a photo of the real test do.
#include "dem/measure/repose.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace demcal::dem {
namespace {

/// Median of the values; for an even count, the mean of the two middle values.
double median(std::vector<double> v) {
  const std::size_t n = v.size();
  const std::size_t mid = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("measure_repose: " + what);
}

void validate(const PileSpheres& pile, const ReposeSettings& st) {
  require(pile.radius.size() == pile.center.size(), "radius and center sizes differ");
  require(pile.body.empty() || pile.body.size() == pile.center.size(),
          "body must be empty or match center in size");
  for (std::size_t i = 0; i < pile.center.size(); ++i) {
    require(pile.center[i].allFinite(), "non-finite centre at sphere " + std::to_string(i));
    require(std::isfinite(pile.radius[i]) && pile.radius[i] > 0.0,
            "radius must be finite and positive at sphere " + std::to_string(i));
  }
  require(std::isfinite(st.plate_z), "plate_z must be finite");
  require(std::isfinite(st.bin_width) && st.bin_width >= 0.0, "bin_width must be >= 0");
  require(std::isfinite(st.cap_drop) && st.cap_drop >= 0.0, "cap_drop must be >= 0");
  require(std::isfinite(st.toe_height) && st.toe_height >= 0.0, "toe_height must be >= 0");
  require(std::isfinite(st.footprint_height) && st.footprint_height >= 0.0,
          "footprint_height must be >= 0");
  require(st.base_fraction > 0.0 && st.base_fraction <= 1.0, "base_fraction must be in (0, 1]");
  require(st.max_samples > 0, "max_samples must be positive");
  require(st.azimuths >= 2 && st.azimuths <= 360, "azimuths must be in [2, 360]");
}

struct BodyStats {
  double d_mean = 0;  ///< mean volume-equivalent particle diameter (unit: m)
  int n_bodies = 0;
};

/// Each particle's diameter is that of the sphere holding its summed sub-sphere volume,
/// 2 * cbrt(sum r^3); overlaps between sub-spheres are not subtracted.
BodyStats body_stats(const PileSpheres& pile) {
  const std::size_t n = pile.center.size();
  std::vector<double> r3_sum;
  if (pile.body.empty()) {
    r3_sum.reserve(n);
    for (double r : pile.radius) r3_sum.push_back(r * r * r);
  } else {
    std::unordered_map<int, std::size_t> slot;
    slot.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto [it, fresh] = slot.try_emplace(pile.body[i], r3_sum.size());
      if (fresh) r3_sum.push_back(0.0);
      const double r = pile.radius[i];
      r3_sum[it->second] += r * r * r;
    }
  }
  double sum_d = 0.0;  // Neumaier-compensated: piles hold up to millions of particles
  double carry = 0.0;
  for (double v : r3_sum) {
    const double d = 2.0 * std::cbrt(v);
    const double next = sum_d + d;
    carry += std::abs(sum_d) >= std::abs(d) ? (sum_d - next) + d : (d - next) + sum_d;
    sum_d = next;
  }
  sum_d += carry;
  BodyStats b;
  b.n_bodies = static_cast<int>(r3_sum.size());
  b.d_mean = r3_sum.empty() ? 0.0 : sum_d / static_cast<double>(r3_sum.size());
  return b;
}

/// Radius of the circle about (cx, cy) that holds the fraction f of the footprint spheres'
/// outer extents sqrt(dx^2 + dy^2) + r; every sphere counts when none lies in the footprint.
double base_radius(const PileSpheres& pile, double cx, double cy, double plate_z,
                   double footprint_height, double f) {
  std::vector<double> extent;
  std::vector<double> all;
  extent.reserve(pile.center.size());
  all.reserve(pile.center.size());
  for (std::size_t i = 0; i < pile.center.size(); ++i) {
    const Vec3& c = pile.center[i];
    const double r = pile.radius[i];
    const double dx = c.x() - cx;
    const double dy = c.y() - cy;
    const double e = std::sqrt(dx * dx + dy * dy) + r;
    all.push_back(e);
    if (c.z() - r - plate_z <= footprint_height) extent.push_back(e);
  }
  if (extent.empty()) extent.swap(all);
  const double q = f * static_cast<double>(extent.size());
  auto m = static_cast<std::size_t>(std::ceil(q * (1.0 - 1e-12)));
  m = std::clamp<std::size_t>(m, 1, extent.size());
  const auto k = static_cast<std::ptrdiff_t>(m - 1);
  std::nth_element(extent.begin(), extent.begin() + k, extent.end());
  return extent[static_cast<std::size_t>(k)];
}

struct Contribution {
  double angle;   ///< (unit: rad)
  double weight;  ///< share in the final angle (unit: dimensionless)
  double sigma;   ///< standard error (unit: rad)
};

}  // namespace

namespace {

/// Outline over the profile coordinate u = ux*x + uy*y (a unit horizontal direction).
Silhouette outline(const PileSpheres& pile, double ux, double uy, double centre_u, double plate_z,
                   double bin_width, long max_samples) {
  if (!(bin_width > 0.0) || !std::isfinite(bin_width)) {
    throw std::invalid_argument("silhouette: bin_width must be finite and positive");
  }
  if (pile.radius.size() != pile.center.size()) {
    throw std::invalid_argument("silhouette: radius and center sizes differ");
  }
  Silhouette view;
  const std::size_t n = pile.center.size();
  if (n == 0) return view;
  // With (ux, uy) = (0, 1) or (1, 0), u is y or x exactly (0 * x adds a signed zero).
  auto u_of = [ux, uy](const Vec3& c) { return ux * c.x() + uy * c.y(); };

  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    const double sc = u_of(pile.center[i]) - centre_u;
    lo = std::min(lo, sc - pile.radius[i]);
    hi = std::max(hi, sc + pile.radius[i]);
  }
  // One sample beyond the extent on each side, so every outline starts and ends at 0.
  const double k_lo = std::floor(lo / bin_width) - 1.0;
  const double k_hi = std::ceil(hi / bin_width) + 1.0;
  constexpr double kIndexLimit = 9.0e15;  // sample indices stay exact as doubles and longs
  if (!(std::abs(k_lo) < kIndexLimit && std::abs(k_hi) < kIndexLimit)) {
    throw std::length_error("silhouette: sample indices out of range; centre_u far from the pile?");
  }
  const double count_d = k_hi - k_lo + 1.0;
  if (!(count_d <= static_cast<double>(max_samples))) {
    throw std::length_error("silhouette: " + std::to_string(count_d) +
                            " samples exceed max_samples = " + std::to_string(max_samples));
  }
  const auto k_min = static_cast<long>(k_lo);
  const auto count = static_cast<long>(count_d);
  view.s.resize(static_cast<std::size_t>(count));
  view.h.assign(static_cast<std::size_t>(count), 0.0);
  for (long i = 0; i < count; ++i) {
    view.s[static_cast<std::size_t>(i)] = static_cast<double>(k_min + i) * bin_width;
  }

  for (std::size_t j = 0; j < n; ++j) {
    const double r = pile.radius[j];
    const double sc = u_of(pile.center[j]) - centre_u;
    const double top = pile.center[j].z() - plate_z;
    const long a = std::max<long>(static_cast<long>(std::ceil((sc - r) / bin_width)) - k_min, 0);
    const long b =
        std::min<long>(static_cast<long>(std::floor((sc + r) / bin_width)) - k_min, count - 1);
    for (long i = a; i <= b; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const double d = view.s[ui] - sc;
      if (!(std::abs(d) <= r)) continue;
      const double outline = top + std::sqrt(r * r - d * d);
      if (outline > view.h[ui]) view.h[ui] = outline;
    }
  }
  view.height = *std::max_element(view.h.begin(), view.h.end());
  return view;
}

}  // namespace

Silhouette silhouette(const PileSpheres& pile, int view_axis, double centre_u, double plate_z,
                      double bin_width, long max_samples) {
  if (view_axis != 0 && view_axis != 1) {
    throw std::invalid_argument("silhouette: view_axis must be 0 (along x) or 1 (along y)");
  }
  // Looking along x the profile runs over y; looking along y, over x.
  return view_axis == 0 ? outline(pile, 0.0, 1.0, centre_u, plate_z, bin_width, max_samples)
                        : outline(pile, 1.0, 0.0, centre_u, plate_z, bin_width, max_samples);
}

Silhouette silhouette_at(const PileSpheres& pile, double phi, double centre_u, double plate_z,
                         double bin_width, long max_samples) {
  if (!std::isfinite(phi)) throw std::invalid_argument("silhouette_at: phi must be finite");
  return outline(pile, -std::sin(phi), std::cos(phi), centre_u, plate_z, bin_width, max_samples);
}

FlankFit fit_flank(const std::vector<double>& s, const std::vector<double>& h, Flank side,
                   double cap_drop, double toe_height) {
  FlankFit fit;
  if (s.size() != h.size()) throw std::invalid_argument("fit_flank: s and h sizes differ");
  const auto n = static_cast<long>(h.size());
  if (n == 0) return fit;
  const double top = *std::max_element(h.begin(), h.end());
  const long step = side == Flank::kLeft ? -1 : 1;
  long i_top = 0;
  if (side == Flank::kLeft) {
    i_top = static_cast<long>(std::find(h.begin(), h.end(), top) - h.begin());
  } else {
    i_top = n - 1 - static_cast<long>(std::find(h.rbegin(), h.rend(), top) - h.rbegin());
  }
  auto inside = [n](long i) { return i >= 0 && i < n; };
  const double cap = top - cap_drop;
  long start = i_top;
  while (inside(start) && h[static_cast<std::size_t>(start)] >= cap) start += step;
  if (!inside(start)) return fit;
  long stop = start;
  while (inside(stop) && h[static_cast<std::size_t>(stop)] >= toe_height) stop += step;
  const long m = (stop - start) * step;  // samples start, start+step, ..., stop-step
  fit.n_points = static_cast<int>(m);
  if (m == 0) return fit;
  const double s_start = s[static_cast<std::size_t>(start)];
  const double s_last = s[static_cast<std::size_t>(stop - step)];
  fit.s_from = std::min(s_start, s_last);
  fit.s_to = std::max(s_start, s_last);
  if (m < 3) return fit;

  const auto md = static_cast<double>(m);
  double sum_s = 0.0;
  double sum_h = 0.0;
  for (long i = start; i != stop; i += step) {
    sum_s += s[static_cast<std::size_t>(i)];
    sum_h += h[static_cast<std::size_t>(i)];
  }
  const double mean_s = sum_s / md;
  const double mean_h = sum_h / md;
  double sxx = 0.0;
  double sxy = 0.0;
  double syy = 0.0;
  for (long i = start; i != stop; i += step) {
    const double ds = s[static_cast<std::size_t>(i)] - mean_s;
    const double dh = h[static_cast<std::size_t>(i)] - mean_h;
    sxx += ds * ds;
    sxy += ds * dh;
    syy += dh * dh;
  }
  fit.slope = sxy / sxx;
  fit.intercept = mean_h - fit.slope * mean_s;
  double ssr = 0.0;
  for (long i = start; i != stop; i += step) {
    const double e = h[static_cast<std::size_t>(i)] - (fit.slope * s[static_cast<std::size_t>(i)] +
                                                      fit.intercept);
    ssr += e * e;
  }
  const double slope_se = std::sqrt(ssr / (md - 2.0) / sxx);
  fit.angle = std::atan(std::abs(fit.slope));
  fit.angle_stderr = slope_se / (1.0 + fit.slope * fit.slope);
  fit.r2 = syy > 0.0 ? 1.0 - ssr / syy : 0.0;
  fit.ok = true;
  return fit;
}

ReposeMeasurement measure_repose(const PileSpheres& pile, const ReposeSettings& settings) {
  validate(pile, settings);
  ReposeMeasurement out;
  out.used = settings;
  const std::size_t n = pile.center.size();
  out.centre = Vec3(0.0, 0.0, settings.plate_z);
  if (n == 0) return out;

  const BodyStats bodies = body_stats(pile);
  const double d = bodies.d_mean;
  out.d_mean = d;
  out.n_bodies = bodies.n_bodies;
  ReposeSettings& st = out.used;
  if (st.bin_width == 0.0) st.bin_width = 0.25 * d;
  if (st.cap_drop == 0.0) st.cap_drop = 0.5 * d;
  if (st.toe_height == 0.0) st.toe_height = 1.25 * d;
  if (st.footprint_height == 0.0) st.footprint_height = 0.5 * d;

  std::vector<double> xs(n);
  std::vector<double> ys(n);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = pile.center[i].x();
    ys[i] = pile.center[i].y();
    top = std::max(top, pile.center[i].z() + pile.radius[i]);
  }
  out.centre = Vec3(median(std::move(xs)), median(std::move(ys)), st.plate_z);
  out.height = top - st.plate_z;
  out.base_diameter = 2.0 * base_radius(pile, out.centre.x(), out.centre.y(), st.plate_z,
                                        st.footprint_height, st.base_fraction);
  const double H = out.height;
  const double D = out.base_diameter;
  out.cone_angle = std::atan2(2.0 * H, D);
  const double denom = D * D + 4.0 * H * H;
  out.cone_angle_stderr =
      denom > 0.0 ? std::sqrt(std::pow(2.0 * D * 0.5 * d, 2) + std::pow(2.0 * H * d, 2)) / denom
                  : 0.0;
  out.fit_stderr_inflation = std::sqrt(std::max(1.0, d / st.bin_width));

  std::vector<Contribution> parts;
  // Fits both flanks of a view; its contributions to angle_stderr go to `sink` when given.
  auto finish_view = [&](Silhouette& view, std::vector<Contribution>* sink) {
    view.left = fit_flank(view.s, view.h, Flank::kLeft, st.cap_drop, st.toe_height);
    view.right = fit_flank(view.s, view.h, Flank::kRight, st.cap_drop, st.toe_height);
    view.n_ok = (view.left.ok ? 1 : 0) + (view.right.ok ? 1 : 0);
    view.fallback = view.n_ok == 0;
    if (view.fallback) {
      view.angle = out.cone_angle;
      if (sink) sink->push_back({out.cone_angle, 0.5, out.cone_angle_stderr});
      return;
    }
    const double w = 0.5 / view.n_ok;
    double sum = 0.0;
    for (const FlankFit* f : {&view.left, &view.right}) {
      if (!f->ok) continue;
      sum += f->angle;
      if (sink) sink->push_back({f->angle, w, out.fit_stderr_inflation * f->angle_stderr});
    }
    view.angle = sum / view.n_ok;
  };

  out.along_x = silhouette(pile, 0, out.centre.y(), st.plate_z, st.bin_width, st.max_samples);
  out.along_y = silhouette(pile, 1, out.centre.x(), st.plate_z, st.bin_width, st.max_samples);
  finish_view(out.along_x, &parts);
  finish_view(out.along_y, &parts);
  out.angle_x = out.along_x.angle;
  out.angle_y = out.along_y.angle;
  out.angle_xy = 0.5 * (out.angle_x + out.angle_y);
  // The N views: view 0 is the x view and, for even N, view N/2 the y view (its mirror image
  // has the same mean flank angle); the others are measured here with the same windows.
  const int n_views = st.azimuths;
  out.view_angles.resize(static_cast<std::size_t>(n_views));
  for (int k = 0; k < n_views; ++k) {
    double a = 0.0;
    if (k == 0) {
      a = out.angle_x;
    } else if (2 * k == n_views) {
      a = out.angle_y;
    } else {
      const double phi = kPi * static_cast<double>(k) / static_cast<double>(n_views);
      const double cu = -std::sin(phi) * out.centre.x() + std::cos(phi) * out.centre.y();
      Silhouette v = silhouette_at(pile, phi, cu, st.plate_z, st.bin_width, st.max_samples);
      finish_view(v, nullptr);
      a = v.angle;
    }
    out.view_angles[static_cast<std::size_t>(k)] = a;
  }
  out.angle = std::accumulate(out.view_angles.begin(), out.view_angles.end(), 0.0) / n_views;
  double ss = 0.0;
  for (double a : out.view_angles) ss += (a - out.angle) * (a - out.angle);
  out.view_angles_std = std::sqrt(ss / (n_views - 1));
  out.n_flanks_ok = out.along_x.n_ok + out.along_y.n_ok;
  out.fallback = out.along_x.fallback || out.along_y.fallback;

  double var_fit = 0.0;
  double var_spread = 0.0;
  for (const Contribution& c : parts) {
    var_fit += c.weight * c.weight * c.sigma * c.sigma;
    var_spread += c.weight * c.weight * (c.angle - out.angle_xy) * (c.angle - out.angle_xy);
  }
  const auto m = static_cast<double>(parts.size());
  var_spread = parts.size() >= 2 ? var_spread * m / (m - 1.0) : 0.0;
  out.angle_stderr = std::sqrt(var_fit + var_spread);
  return out;
}

}  // namespace demcal::dem
