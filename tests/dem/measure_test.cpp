// Tests of the angle-of-repose measurement and the .vtu writer against analytic facts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/measure/repose.h"
#include "dem/measure/vtu_writer.h"

namespace demcal::dem {
namespace {

const double kSqrt3 = std::sqrt(3.0);

/// Spheres of radius r on a lattice that is hexagonal in each horizontal layer (rows along x
/// with spacing a*sqrt(3)/2 in y, odd rows shifted by a/2 in x, a = 2r so neighbours touch) and
/// stacked directly above each other at spacing a. A centre is kept when it lies in the solid
/// z - plate <= apex - tan(alpha) * sqrt(dx^2 + (stretch_y*dy)^2), z - plate >= r.
struct LatticeCone {
  double r = 1e-3;                   ///< sphere radius (unit: m)
  double slope = 30.0 / kDegPerRad;  ///< flank angle alpha (unit: rad)
  double apex = 0.05;                ///< apex height above the plate (unit: m)
  double stretch_y = 1.0;            ///< the flank seen along x has slope stretch_y*tan(alpha) (unit: dimensionless)
  Vec3 axis = Vec3::Zero();          ///< cone axis x, y; z unused (unit: m)
  double plate_z = 0.0;              ///< (unit: m)
  bool one_layer = false;            ///< keep only the bottom layer
};

PileSpheres make_cone(const LatticeCone& c) {
  const double a = 2.0 * c.r;
  const double row = a * kSqrt3 / 2.0;
  const double t = std::tan(c.slope);
  const double reach = c.apex / t;
  const int ni = static_cast<int>(reach / a) + 2;
  const int nj = static_cast<int>(reach / row) + 2;
  const int nl = static_cast<int>(c.apex / a) + 1;
  PileSpheres p;
  int id = 0;
  for (int l = 0; l <= (c.one_layer ? 0 : nl); ++l) {
    const double z = c.r + l * a;
    for (int j = -nj; j <= nj; ++j) {
      const double y = j * row;
      const double shift = (j % 2 != 0) ? c.r : 0.0;
      for (int i = -ni; i <= ni; ++i) {
        const double x = i * a + shift;
        const double rho = std::sqrt(x * x + c.stretch_y * c.stretch_y * y * y);
        if (z > c.apex - t * rho) continue;
        p.center.emplace_back(c.axis.x() + x, c.axis.y() + y, c.plate_z + z);
        p.radius.push_back(c.r);
        p.body.push_back(id++);
      }
    }
  }
  return p;
}

/// Worst-case OLS slope error for data within a band of width delta about a straight line:
/// b - b0 = sum (s_i - mean)(e_i - m) / Sxx with |e_i - m| <= delta/2, so
/// |b - b0| <= (delta/2) * sum|s_i - mean| / Sxx. The window samples are s_from + k*w.
double slope_error_bound(const FlankFit& f, double w, double delta) {
  const int n = f.n_points;
  const double mean = 0.5 * (f.s_from + f.s_to);
  double abs_sum = 0.0;
  double sxx = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = f.s_from + k * w - mean;
    abs_sum += std::abs(d);
    sxx += d * d;
  }
  return 0.5 * delta * abs_sum / sxx;
}

// Band of the lattice cone's outline about the ideal line h = apex - |s| t, t = tan(alpha).
// Upper edge: a sphere seen at s has |u_c - s| <= r and rho >= |u_c|, its centre lies in the
// cone and its outline rises at most r above the centre, so h(s) <= apex - |s| t + r t + r.
// Lower edge: the lattice column nearest s lies within c1 of s, and the sphere of that column
// nearest the axis has rho <= |u_c| + c2. Along x (rows r sqrt(3) apart, odd rows shifted by r)
// c1 = sqrt(3) r / 2, c2 = r; along y (columns r apart, odd columns on rows at y = +-sqrt(3) r)
// c1 = r / 2, c2 = sqrt(3) r. That column's top centre is less than a = 2r below the cone
// surface and its outline at s is at least sqrt(r^2 - c1^2) above it. With the worse of each
// term, h(s) >= apex - |s| t - (0.5 + sqrt(3)) r t - a + r/2. The band width is therefore
// delta = (r t + r) + ((0.5 + sqrt(3)) r t + a - r/2) = ((1.5 + sqrt(3)) t + 2.5) r.
double band_width(double r, double t) { return ((1.5 + kSqrt3) * t + 2.5) * r; }
double band_upper(double r, double t) { return r * t + r; }

void check_cone(double slope_deg) {
  LatticeCone c;
  c.r = 1e-3;
  c.slope = slope_deg / kDegPerRad;
  c.apex = 100.0 * c.r;
  c.axis = Vec3(0.3, -0.2, 0.0);
  c.plate_z = 0.1;
  const PileSpheres pile = make_cone(c);
  ReposeSettings st;
  st.plate_z = c.plate_z;
  const ReposeMeasurement m = measure_repose(pile, st);
  const double r = c.r;
  const double a = 2.0 * r;
  const double t = std::tan(c.slope);
  const double delta = band_width(r, t);

  EXPECT_NEAR(m.d_mean, 2.0 * r, 1e-15 * r);
  EXPECT_NEAR(m.centre.x(), c.axis.x(), 1e-12);
  EXPECT_NEAR(m.centre.y(), c.axis.y(), 1e-12);
  EXPECT_EQ(m.centre.z(), c.plate_z);
  // The apex column sits on the axis; its top centre is less than a below the apex.
  EXPECT_LE(std::abs(m.height - c.apex), r * (1 + 1e-9));
  // Footprint: the bottom layer's centres fill the disc rho <= R1 = (apex - r)/t. A hexagonal
  // cell of area a^2 sqrt(3)/2 has circumradius a/sqrt(3), which bounds the lattice count and
  // hence the 98 % quantile radius from below by sqrt(f)(R1 - a/sqrt(3)) - a/sqrt(3).
  const double R1 = (c.apex - r) / t;
  const double f = st.base_fraction;
  EXPECT_LE(m.base_diameter, 2.0 * (R1 + r) * (1 + 1e-12));
  EXPECT_GE(m.base_diameter, 2.0 * (std::sqrt(f) * (R1 - a / kSqrt3) - a / kSqrt3 + r));
  EXPECT_NEAR(m.cone_angle, std::atan2(2.0 * m.height, m.base_diameter), 1e-15);

  EXPECT_EQ(m.n_flanks_ok, 4);
  EXPECT_FALSE(m.fallback);
  const double w = m.used.bin_width;
  for (const Silhouette* v : {&m.along_x, &m.along_y}) {
    // The premise of the bound: every window sample lies in the band about the ideal line.
    for (std::size_t i = 0; i < v->s.size(); ++i) {
      const double ideal = c.apex - std::abs(v->s[i]) * t;
      EXPECT_LE(v->h[i], ideal + band_upper(r, t) + 1e-12);
      const bool in_window = (v->s[i] >= v->left.s_from && v->s[i] <= v->left.s_to) ||
                             (v->s[i] >= v->right.s_from && v->s[i] <= v->right.s_to);
      if (in_window) {
        EXPECT_GE(v->h[i], ideal + band_upper(r, t) - delta - 1e-12);
      }
    }
    ASSERT_TRUE(v->left.ok);
    ASSERT_TRUE(v->right.ok);
    EXPECT_LE(v->left.s_to, 0.0);
    EXPECT_GE(v->right.s_from, 0.0);
    EXPECT_GT(v->left.slope, 0.0);
    EXPECT_LT(v->right.slope, 0.0);
    // |d atan(b)/db| <= 1, so an angle error is at most the slope error.
    for (const FlankFit* fl : {&v->left, &v->right}) {
      const double tol = slope_error_bound(*fl, w, delta);
      EXPECT_NEAR(fl->angle, c.slope, tol) << "flank window [" << fl->s_from << ", " << fl->s_to
                                           << "] tol " << tol * kDegPerRad << " deg";
      EXPECT_GT(fl->r2, 0.99);
      EXPECT_GT(fl->angle_stderr, 0.0);
      EXPECT_LT(fl->angle_stderr, tol);
    }
    const double tol_view =
        std::max(slope_error_bound(v->left, w, delta), slope_error_bound(v->right, w, delta));
    EXPECT_NEAR(v->angle, c.slope, tol_view);
  }
  EXPECT_NEAR(m.angle_xy, 0.5 * (m.angle_x + m.angle_y), 1e-15);
  EXPECT_GT(m.angle_stderr, 0.0);
  std::printf("slope %.1f deg: N=%zu angle_x %.3f angle_y %.3f stderr %.3f deg, H/r %.2f, "
              "D/(2(R1+r)) %.4f, bound %.2f deg\n",
              slope_deg, pile.center.size(), m.angle_x * kDegPerRad, m.angle_y * kDegPerRad,
              m.angle_stderr * kDegPerRad, m.height / r, m.base_diameter / (2 * (R1 + r)),
              slope_error_bound(m.along_x.left, w, delta) * kDegPerRad);
}

TEST(Repose, LatticeCone25Degrees) { check_cone(25.0); }
TEST(Repose, LatticeCone35Degrees) { check_cone(35.0); }

// A flat layer is 2r high: the cap cut (H - r = r) lies below the toe cut (2.5 r), so every
// flank window is empty, no fit is ok, and both views report the cone angle atan(2H/D).
TEST(Repose, FlatLayerFallsBackToConeAngle) {
  LatticeCone c;
  c.r = 5e-4;
  c.slope = 1.0 / kDegPerRad;
  c.apex = 20.0 * c.r * std::tan(c.slope) + c.r;  // bottom layer disc radius 20 r
  c.one_layer = true;
  const PileSpheres pile = make_cone(c);
  const ReposeMeasurement m = measure_repose(pile);
  EXPECT_NEAR(m.height, 2.0 * c.r, 1e-15);
  EXPECT_EQ(m.n_flanks_ok, 0);
  EXPECT_TRUE(m.fallback);
  for (const Silhouette* v : {&m.along_x, &m.along_y}) {
    EXPECT_TRUE(v->fallback);
    EXPECT_EQ(v->left.n_points, 0);
    EXPECT_EQ(v->right.n_points, 0);
    EXPECT_FALSE(v->left.ok);
    EXPECT_FALSE(v->right.ok);
  }
  EXPECT_EQ(m.angle_x, m.cone_angle);
  EXPECT_EQ(m.angle_y, m.cone_angle);
  EXPECT_EQ(m.angle_xy, m.cone_angle);
  EXPECT_DOUBLE_EQ(m.angle, m.cone_angle);  // the mean of 16 equal values, to rounding
  EXPECT_NEAR(m.cone_angle, std::atan2(2.0 * m.height, m.base_diameter), 1e-15);
  // The layer's disc has radius 20 r, so D >= 2 (sqrt(0.98) (20 r - a/sqrt3) - a/sqrt3 + r).
  const double a = 2.0 * c.r;
  const double d_low = 2.0 * (std::sqrt(0.98) * (20.0 * c.r - a / kSqrt3) - a / kSqrt3 + c.r);
  EXPECT_LE(m.cone_angle, std::atan(4.0 * c.r / d_low));
  EXPECT_NEAR(m.angle_stderr, m.cone_angle_stderr / std::sqrt(2.0), 1e-15);
}

TEST(Repose, SingleSphereSilhouetteIsItsCircle) {
  PileSpheres p;
  const double R = 0.0123;
  const Vec3 c(0.41, -0.27, 0.05 + R);
  p.center.push_back(c);
  p.radius.push_back(R);
  ReposeSettings st;
  st.plate_z = 0.05;
  const ReposeMeasurement m = measure_repose(p, st);
  EXPECT_EQ(m.centre.x(), c.x());
  EXPECT_EQ(m.centre.y(), c.y());
  EXPECT_NEAR(m.d_mean, 2.0 * R, 1e-17);
  const double w = 0.25 * 2.0 * R;
  EXPECT_NEAR(m.used.bin_width, w, 1e-18);
  for (const Silhouette* v : {&m.along_x, &m.along_y}) {
    ASSERT_GE(v->s.size(), 3u);
    EXPECT_EQ(v->h.front(), 0.0);
    EXPECT_EQ(v->h.back(), 0.0);
    EXPECT_NEAR(v->height, 2.0 * R, 1e-15);
    for (std::size_t i = 0; i < v->s.size(); ++i) {
      const double s = v->s[i];
      EXPECT_NEAR(s, std::round(s / w) * w, 1e-15);
      const double expect = std::abs(s) <= R ? R + std::sqrt(R * R - s * s) : 0.0;
      EXPECT_NEAR(v->h[i], expect, 1e-12 * R) << "s = " << s;
    }
  }
}

TEST(Repose, QuarterTurnSwapsViews) {
  LatticeCone c;
  c.r = 1e-3;
  c.slope = 25.0 / kDegPerRad;
  c.apex = 40.0 * c.r;
  c.stretch_y = 1.3;
  c.axis = Vec3(0.02, 0.01, 0.0);
  const PileSpheres pile = make_cone(c);
  PileSpheres turned = pile;
  for (Vec3& p : turned.center) p = Vec3(-p.y(), p.x(), p.z());  // exact 90 degrees about z
  const ReposeMeasurement m = measure_repose(pile);
  const ReposeMeasurement q = measure_repose(turned);
  // The views see different slopes (atan(1.3 tan 25 deg) = 31.2 deg against 25 deg).
  EXPECT_GT(m.angle_x - m.angle_y, 3.0 / kDegPerRad);
  const double eps = 1e-12;
  EXPECT_NEAR(q.angle_x, m.angle_y, eps);
  EXPECT_NEAR(q.angle_y, m.angle_x, eps);
  EXPECT_NEAR(q.angle, m.angle, eps);
  EXPECT_NEAR(q.angle_stderr, m.angle_stderr, eps);
  EXPECT_EQ(q.height, m.height);
  EXPECT_NEAR(q.base_diameter, m.base_diameter, eps * m.base_diameter);
  // Looking along x at the turned pile is looking along y at the original; looking along y
  // at the turned pile sees the original's x view mirrored, so its flanks trade places.
  EXPECT_NEAR(q.along_x.left.slope, m.along_y.left.slope, eps);
  EXPECT_NEAR(q.along_x.right.slope, m.along_y.right.slope, eps);
  EXPECT_NEAR(q.along_y.left.slope, -m.along_x.right.slope, eps);
  EXPECT_NEAR(q.along_y.right.slope, -m.along_x.left.slope, eps);
  EXPECT_EQ(q.along_y.left.n_points, m.along_x.right.n_points);
}

/// A conical shell: one sphere of radius r at the apex and rings of spheres whose centres lie on
/// the line z = apex - tan(alpha) * rho, spaced `slant_step` along it, each ring with
/// ceil(2 pi rho / arc_step) spheres (the ring's start angle turned by the golden angle from
/// ring to ring), down to the lowest ring with its centre at least r above the plate. The
/// outline seen from any azimuth lies under the line h = apex - t |s| + r sqrt(1 + t^2) (every
/// circle's centre is on or under the cone line) and, in the flank window, above it by at most
/// (r - sqrt(r^2 - slant_step^2 / 4)) sqrt(1 + t^2) (the dip between neighbouring rings' circles) plus
/// t * rho (1 - cos(pi / n)) (the ring's sphere nearest the line of sight is at most half a
/// spacing off it), taking the worst ring that reaches the window (rho >= r).
struct ConicalShell {
  PileSpheres pile;
  double band = 0;  ///< the band's width below the offset line (unit: m)
};

ConicalShell make_shell(double r, double alpha, double apex, double slant_step, double arc_step) {
  ConicalShell c;
  const double t = std::tan(alpha);
  c.pile.center.emplace_back(0.0, 0.0, apex);
  c.pile.radius.push_back(r);
  double ring_deficit = 0.0;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int l = 1;; ++l) {
    const double rho = l * slant_step * std::cos(alpha);
    const double z = apex - t * rho;
    if (z < r) break;
    const int n = static_cast<int>(std::ceil(2.0 * kPi * rho / arc_step));
    for (int k = 0; k < n; ++k) {
      const double th = l * golden + 2.0 * kPi * k / n;
      c.pile.center.emplace_back(rho * std::cos(th), rho * std::sin(th), z);
      c.pile.radius.push_back(r);
    }
    if (rho >= r) ring_deficit = std::max(ring_deficit, t * rho * (1.0 - std::cos(kPi / n)));
  }
  // The dip is r - sqrt(r^2 - step^2/4) perpendicular to the line, sqrt(1 + t^2) times that vertically.
  c.band = (r - std::sqrt(r * r - 0.25 * slant_step * slant_step)) * std::sqrt(1.0 + t * t) + ring_deficit;
  return c;
}

// Every one of the N views of an axisymmetric cone sees its flank angle, within the bound that
// the outline band gives each fit, and the N-view angle is their mean; view 0 is the x view,
// view N/2 the y view, and two views make the two-view angle exactly.
TEST(Repose, EveryAzimuthSeesTheConeAngle) {
  const double r = 1e-3;
  const double alpha = 30.0 / kDegPerRad;
  const double t = std::tan(alpha);
  const double apex = 0.06;
  const ConicalShell c = make_shell(r, alpha, apex, 0.5 * r, 0.25 * r);
  ReposeSettings st;
  st.azimuths = 16;
  const ReposeMeasurement m = measure_repose(c.pile, st);
  ASSERT_EQ(m.view_angles.size(), 16u);
  EXPECT_EQ(m.view_angles[0], m.angle_x);
  EXPECT_EQ(m.view_angles[8], m.angle_y);
  const double w = m.used.bin_width;
  const double offset = r * std::sqrt(1.0 + t * t);
  double worst = 0.0;
  double sum = 0.0;
  for (int k = 0; k < 16; ++k) {
    const double phi = kPi * k / 16.0;
    // s is measured from the median centre, a little off the axis; the ideal line is about the axis.
    const double cu = -std::sin(phi) * m.centre.x() + std::cos(phi) * m.centre.y();
    Silhouette v = silhouette_at(c.pile, phi, cu, 0.0, w);
    v.left = fit_flank(v.s, v.h, Flank::kLeft, m.used.cap_drop, m.used.toe_height);
    v.right = fit_flank(v.s, v.h, Flank::kRight, m.used.cap_drop, m.used.toe_height);
    ASSERT_TRUE(v.left.ok && v.right.ok) << "azimuth " << k;
    for (const FlankFit* f : {&v.left, &v.right}) {
      for (std::size_t i = 0; i < v.s.size(); ++i) {
        if (v.s[i] < f->s_from || v.s[i] > f->s_to) continue;
        const double ideal = apex - t * std::abs(v.s[i] + cu) + offset;
        EXPECT_LE(v.h[i], ideal + 1e-12) << "azimuth " << k << " s " << v.s[i];
        EXPECT_GE(v.h[i], ideal - c.band - 1e-12) << "azimuth " << k << " s " << v.s[i];
      }
      const double tol = slope_error_bound(*f, w, c.band);
      EXPECT_NEAR(f->angle, alpha, tol) << "azimuth " << k;
      worst = std::max(worst, tol);
    }
    EXPECT_NEAR(m.view_angles[static_cast<std::size_t>(k)], 0.5 * (v.left.angle + v.right.angle), 1e-15);
    sum += m.view_angles[static_cast<std::size_t>(k)];
  }
  EXPECT_NEAR(m.angle, sum / 16.0, 1e-15);
  EXPECT_NEAR(m.angle, alpha, worst);
  EXPECT_LT(worst, 0.5 / kDegPerRad);  // the bound itself is tight enough to mean something

  st.azimuths = 2;
  const ReposeMeasurement two = measure_repose(c.pile, st);
  EXPECT_EQ(two.angle, two.angle_xy);
  EXPECT_EQ(two.angle_xy, m.angle_xy);
  EXPECT_NEAR(m.angle_xy, 0.5 * (m.angle_x + m.angle_y), 1e-15);
}

// A cone stretched along y is steeper seen along x than along y; the N views sample the slope
// at every azimuth, so their mean lies strictly between the two extreme views and the views
// vary monotonically from the x view (k = 0) to the y view (k = N/2).
TEST(Repose, StretchedConeViewsVaryWithAzimuth) {
  LatticeCone c;
  c.r = 1e-3;
  c.slope = 25.0 / kDegPerRad;
  c.apex = 60.0 * c.r;
  c.stretch_y = 1.3;
  const PileSpheres pile = make_cone(c);
  ReposeSettings st;
  st.azimuths = 8;
  const ReposeMeasurement m = measure_repose(pile, st);
  ASSERT_EQ(m.view_angles.size(), 8u);
  EXPECT_GT(m.angle_x - m.angle_y, 3.0 / kDegPerRad);
  EXPECT_LT(m.angle, m.angle_x);
  EXPECT_GT(m.angle, m.angle_y);
  EXPECT_GT(m.view_angles_std, 0.0);
  for (int k = 0; k < 4; ++k) EXPECT_GT(m.view_angles[k], m.view_angles[k + 1]) << k;
  for (int k = 4; k < 7; ++k) EXPECT_LT(m.view_angles[k], m.view_angles[k + 1]) << k;
}

TEST(Repose, MultiSphereBodiesSetMeanDiameter) {
  PileSpheres p;
  p.center = {Vec3(0, 0, 1), Vec3(0, 0, 2.5), Vec3(5, 0, 1)};
  p.radius = {1.0, 2.0, 1.0};
  p.body = {7, 7, 3};
  const ReposeMeasurement m = measure_repose(p);
  EXPECT_EQ(m.n_bodies, 2);
  EXPECT_NEAR(m.d_mean, 0.5 * (2.0 * std::cbrt(9.0) + 2.0), 1e-14);
  EXPECT_NEAR(m.height, 4.5, 1e-15);
}

TEST(Repose, RepeatsBitForBit) {
  LatticeCone c;
  c.apex = 30.0 * c.r;
  const PileSpheres pile = make_cone(c);
  const ReposeMeasurement a = measure_repose(pile);
  const ReposeMeasurement b = measure_repose(pile);
  EXPECT_EQ(a.angle, b.angle);
  EXPECT_EQ(a.angle_stderr, b.angle_stderr);
  EXPECT_EQ(a.along_x.h, b.along_x.h);
}

TEST(Repose, EmptyPileAndBadInput) {
  const ReposeMeasurement m = measure_repose(PileSpheres{});
  EXPECT_EQ(m.angle, 0.0);
  EXPECT_EQ(m.height, 0.0);
  PileSpheres bad;
  bad.center = {Vec3(0, 0, 0)};
  EXPECT_THROW(measure_repose(bad), std::invalid_argument);
  bad.radius = {-1.0};
  EXPECT_THROW(measure_repose(bad), std::invalid_argument);
  bad.radius = {1.0};
  ReposeSettings st;
  st.base_fraction = 1.5;
  EXPECT_THROW(measure_repose(bad, st), std::invalid_argument);
}

// ---- .vtu writer ---------------------------------------------------------------------------

std::string read_text(const std::string& path) {
  std::ifstream is(path);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

/// Checks that opening and closing tags nest; returns the root element's name.
std::string check_nesting(const std::string& text) {
  std::vector<std::string> stack;
  std::string root;
  std::size_t pos = 0;
  while ((pos = text.find('<', pos)) != std::string::npos) {
    const std::size_t end = text.find('>', pos);
    EXPECT_NE(end, std::string::npos);
    if (end == std::string::npos) break;
    const std::string tag = text.substr(pos + 1, end - pos - 1);
    pos = end + 1;
    if (tag.empty() || tag[0] == '?') continue;
    if (tag[0] == '/') {
      EXPECT_FALSE(stack.empty()) << tag;
      if (stack.empty()) break;
      EXPECT_EQ(stack.back(), tag.substr(1));
      stack.pop_back();
      continue;
    }
    const std::string name = tag.substr(0, tag.find_first_of(" /"));
    if (root.empty()) root = name;
    if (tag.back() != '/') stack.push_back(name);
  }
  EXPECT_TRUE(stack.empty());
  return root;
}

TEST(Vtu, WritesWellFormedFileThatRoundTrips) {
  VtuPoints p;
  p.position = {Vec3(1.0 / 3.0, -2.0 / 7.0, kPi * 1e-3), Vec3(1e-300, 12345.678901234567, -0.1),
                Vec3(0.0, -0.0, 6.02214076e23), Vec3(std::nextafter(1.0, 2.0), 1e-17, 0.7)};
  p.radius = {1e-3, 2e-3, 3e-3, 1.0 / 3.0};
  p.body = {0, 0, 1, 2};
  p.species = {1, 1, 0, 3};
  p.velocity = {Vec3(1, 2, 3), Vec3(-1, 0, 0), Vec3(0, 0, 0), Vec3(0.1, 0.2, 0.3)};
  const std::string path =
      (std::filesystem::temp_directory_path() / "demcal_measure_test.vtu").string();
  write_vtu(path, p);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const std::string text = read_text(path);
  EXPECT_EQ(check_nesting(text), "VTKFile");
  EXPECT_NE(text.find("type=\"UnstructuredGrid\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPoints=\"4\" NumberOfCells=\"4\""), std::string::npos);
  for (const char* name : {"Name=\"radius\"", "Name=\"body\"", "Name=\"species\"",
                           "Name=\"velocity\" NumberOfComponents=\"3\""}) {
    EXPECT_NE(text.find(name), std::string::npos) << name;
  }
  const std::string head = "Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">";
  const std::size_t at = text.find(head);
  ASSERT_NE(at, std::string::npos);
  std::istringstream is(text.substr(at + head.size()));
  for (const Vec3& expect : p.position) {
    for (int k = 0; k < 3; ++k) {
      double v = 0;
      is >> v;
      ASSERT_TRUE(is);
      EXPECT_LE(std::abs(v - expect[k]), 1e-15 * std::abs(expect[k]));
    }
  }
  std::string after;
  is >> after;
  EXPECT_EQ(after, "</DataArray>");
  std::filesystem::remove(path);
}

TEST(Vtu, FailureNamesThePath) {
  VtuPoints p;
  p.position = {Vec3::Zero()};
  p.radius = {1.0};
  const std::string path = "/nonexistent_demcal_dir/snapshot.vtu";
  try {
    write_vtu(path, p);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  p.radius.clear();
  EXPECT_THROW(write_vtu("/tmp/unused.vtu", p), std::invalid_argument);
}

}  // namespace
}  // namespace demcal::dem
