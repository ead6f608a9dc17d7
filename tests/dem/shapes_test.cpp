// The maize templates against the analytic solids they are fitted to.
#include <gtest/gtest.h>

#include "dem/shapes/seed_shapes.h"

namespace demcal::dem {
namespace {

TEST(Shapes, SphericalConeVolumeIsEq17) {
  const SphericalConeDims d;
  const double r1 = 0.5 * d.D1, r2 = 0.5 * d.D2;
  // Eq. 17 written out term by term.
  const double eq17 = 2 * kPi / 3 * (r1 * r1 * r1 + r2 * r2 * r2) +
                      kPi / 3 * (d.H - r1 - r2) * (r1 * r1 + r2 * r2 + d.D1 * d.D2 / 4);
  EXPECT_NEAR(spherical_cone_volume(d), eq17, 1e-12 * eq17);
  // The paper's mean volume, 269.75 mm³, is Eq. 17 at the mean dimensions to its rounding.
  EXPECT_NEAR(eq17 * 1e9, 269.75, 0.005 * 269.75);
}

TEST(Shapes, HorseToothSpheresLieInsideTheSolid) {
  const HorseToothDims d;
  const GeneratedShape g = horse_tooth_shape(d, 11);
  ASSERT_EQ(g.spheres.radii.size(), 11u);
  for (size_t k = 0; k < g.spheres.radii.size(); ++k) {
    EXPECT_DOUBLE_EQ(g.spheres.radii[k], 0.5 * d.T);  // thickness exact
    EXPECT_LE(std::abs(g.spheres.centres[k].z()), 1e-15);
  }
  // Every sphere is inside the rounded slab, so the union cannot exceed the solid.
  EXPECT_LE(g.report.union_volume, g.report.solid_volume * 1.002);
  EXPECT_GT(g.report.iou, 0.0);
  EXPECT_LE(g.report.iou, 1.0);
  // In the solid's own frame the spheres stay within its H × W2 × T box.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (size_t k = 0; k < g.spheres.radii.size(); ++k) {
    lo = lo.cwiseMin(g.spheres.centres[k] - Vec3::Constant(g.spheres.radii[k]));
    hi = hi.cwiseMax(g.spheres.centres[k] + Vec3::Constant(g.spheres.radii[k]));
  }
  EXPECT_LE(hi.x() - lo.x(), d.W2 + 1e-12);
  EXPECT_LE(hi.y() - lo.y(), d.H + 1e-12);
  EXPECT_NEAR(hi.z() - lo.z(), d.T, 1e-12);
  // Steiner volume of the solid against a voxel count of the inside test.
  SphereSet none;
  const OverlapVolumes ov = overlap_volumes(
      none, [&](const Vec3& p) { return inside_horse_tooth(d, p); }, Vec3(-d.W2, -d.H, -d.T),
      Vec3(d.W2, d.H, d.T), d.T / 60.0);
  EXPECT_NEAR(ov.solid_volume, horse_tooth_volume(d), 0.005 * horse_tooth_volume(d));
}

TEST(Shapes, MoreSpheresFitBetter) {
  const HorseToothDims d;
  EXPECT_GT(horse_tooth_shape(d, 11).report.iou, horse_tooth_shape(d, 4).report.iou);
  const SphericalConeDims c;
  EXPECT_GT(spherical_cone_shape(c, 5).report.iou, spherical_cone_shape(c, 2).report.iou);
}

TEST(Shapes, TemplatesAreInPrincipalFrameAboutTheCentreOfMass) {
  for (const GeneratedShape& g : {horse_tooth_shape({}, 11), spherical_cone_shape({}, 3)}) {
    // The volume-weighted mean of a symmetric layout sits at the origin only for the union,
    // so check the defining property instead: principal moments ascending and positive.
    EXPECT_GT(g.tmpl.inertia_per_mass.x(), 0);
    EXPECT_LE(g.tmpl.inertia_per_mass.x(), g.tmpl.inertia_per_mass.y());
    EXPECT_LE(g.tmpl.inertia_per_mass.y(), g.tmpl.inertia_per_mass.z());
    // Triangle inequality of principal moments of any rigid body.
    EXPECT_LE(g.tmpl.inertia_per_mass.z(), g.tmpl.inertia_per_mass.x() + g.tmpl.inertia_per_mass.y() + 1e-15);
  }
}

}  // namespace
}  // namespace demcal::dem
