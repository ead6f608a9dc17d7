// The sjkr cohesion kernel (dem/contact/cohesion_sjkr.h) against LIGGGHTS' own expressions and
// its potential against a quadrature of the force; k = 0 switches the row off, k > 0 moves the state.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "dem/contact/cohesion_sjkr.h"
#include "dem/contact/table.h"
#include "dem/verify/single_body.h"

namespace demcal::dem {
namespace {

/// ∫ f over [a, b], composite Simpson with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n = 2000) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

TEST(CohesionSjkr, PairAreaIsTheIntersectionCircle) {
  for (double delta : {1e-7, 1e-5, 1e-3}) {
    const double ri = 0.003, rj = 0.005, d = ri + rj - delta;
    // LIGGGHTS' form with the centre distance d.
    const double liggghts = -kPi / 4.0 * ((d - ri - rj) * (d + ri - rj) * (d - ri + rj) * (d + ri + rj)) / (d * d);
    // The circle itself: the plane where the surfaces meet lies x from centre i, a² = r_i² − x².
    const double x = (d * d + ri * ri - rj * rj) / (2.0 * d);
    const double circle = kPi * (ri * ri - x * x);
    // 1e-9: the d form loses about eps (r_i + r_j) / δ to the cancellation in d − r_i − r_j.
    EXPECT_NEAR(sjkr_contact_area(ri, rj, delta), liggghts, 1e-9 * liggghts) << delta;
    EXPECT_NEAR(sjkr_contact_area(ri, rj, delta), circle, 1e-9 * circle) << delta;
  }
}

TEST(CohesionSjkr, WallAreaIsThePlaneCut) {
  const double r = 0.004;
  for (double delta : {1e-7, 1e-5, 1e-3}) {
    const double h = r - delta;  // centre to plane
    EXPECT_NEAR(sjkr_contact_area(r, 0.0, delta), kPi * (r * r - h * h), 1e-9 * kPi * (r * r - h * h));
    // A very large partner sphere is a plane.
    EXPECT_NEAR(sjkr_contact_area(r, 1e4, delta), sjkr_contact_area(r, 0.0, delta),
                1e-6 * sjkr_contact_area(r, 0.0, delta));
  }
}

TEST(CohesionSjkr, ForceIsEnergyDensityTimesArea) {
  EXPECT_EQ(cohesion_sjkr(0.0, 0.003, 0.004, 1e-5), 0.0);
  EXPECT_DOUBLE_EQ(cohesion_sjkr(2e4, 0.003, 0.004, 1e-5), 2e4 * sjkr_contact_area(0.003, 0.004, 1e-5));
}

TEST(CohesionSjkr, PotentialIsTheWorkOfTheForce) {
  const double k = 5e4;
  for (double rj : {0.0, 0.002, 0.005}) {
    const double ri = 0.0035;
    for (double delta : {1e-6, 1e-4, 1e-3}) {
      const double work = simpson([&](double d) { return cohesion_sjkr(k, ri, rj, d); }, 0.0, delta);
      EXPECT_NEAR(cohesion_sjkr_energy(k, ri, rj, delta), -work, 1e-10 * work) << rj << " " << delta;
    }
  }
}

/// 27 spheres dropped into a box of six planes: damping, Coulomb friction, cdt rolling, pair and
/// wall contacts (27 pairs touch at the end without cohesion).
std::uint64_t box_scene_hash(double k) {
  InteractionDef d;
  d.set("damping.restitution", 0.4);
  d.set("tangential.mu_s", 0.3);
  d.set("rolling.mu_r", 0.05);
  d.set("cohesion.k", k);
  const double L = 0.03, R = 0.003;
  const std::vector<WallDef> walls = verify::cube_planes(L);
  World world(verify::test_world({1e7, 0.3, 1000}, d, walls, 0.2, Vec3(0, 0, -9.81)));
  for (int i = 0; i < 27; ++i) {
    const Vec3 p(0.008 + 0.007 * (i % 3) + 0.0005 * (i % 2), 0.008 + 0.007 * ((i / 3) % 3),
                 0.004 + 0.0075 * (i / 9));
    world.add_body(sphere_body(0, R, 1000, p));
  }
  world.finalize();
  world.run(0.2);
  EXPECT_GE(world.n_touching_pairs(), 20);
  return world.state_hash();
}

TEST(CohesionSjkr, OffIsSkippedAndOnMovesTheState) {
  // k = 0 switches the row off: the law never enters the cohesion step (its constants say so),
  // so the state is that of a law without cohesion; k > 0 changes it.
  InteractionDef off;
  off.set("cohesion.k", 0.0);
  const MaterialDef m{};
  EXPECT_EQ(make_contact_constants(m, m, off)[Kind::kCohesion].model, -1);
  InteractionDef on;
  on.set("cohesion.k", 5e4);
  EXPECT_GE(make_contact_constants(m, m, on)[Kind::kCohesion].model, 0);
  EXPECT_NE(box_scene_hash(5e4), box_scene_hash(0.0));
}

}  // namespace
}  // namespace demcal::dem
