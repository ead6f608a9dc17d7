// The world stores bodies in spatial (Morton) order and re-sorts them as they move; what a caller
// sees must not depend on it: ids stay the add order, and a contact whose two ends swap places in
// the storage keeps its history (seen from the other side), so the motion is the unsorted
// world's up to round-off.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/geometry.h"
#include "dem/verify/single_body.h"
#include "dem/world.h"

namespace demcal::dem {
namespace {

constexpr double kR = 0.005;  // sphere radius (unit: m)

InteractionDef sticky_rolling_contact() {
  InteractionDef d;
  d.set("damping.restitution", 0.5);
  d.set("tangential.mu_s", 0.5);
  d.set_model(Kind::kRolling, "epsd");  // a rolling spring: history of its own
  d.set("rolling.mu_r", 0.1);
  return d;
}

/// Sphere B slides off the top of a heavy sphere A resting on the floor; a third sphere C far
/// away fixes the corner of the sort's grid. B moves by −0.1 m/s in x from the cell A sits in
/// to the one before it, so the Morton order of the touching pair flips while their tangential
/// spring and rolling spring are loaded.
World sliding_scene(int sort_interval) {
  WorldDef def = verify::test_world({1e8, 0.3, 1000}, sticky_rolling_contact(), {verify::floor_plane()}, 0.2,
                                    Vec3(0, 0, -9.81));
  def.sort_interval = sort_interval;
  World w(def);
  const double h = 2 * kR + 0.5 * kR;  // the sort's cell: 2 r_max + skin (skin r_min / 2)
  const Vec3 corner(0.5 * h, 0.5 * h, kR);
  const Vec3 a = corner + Vec3(16.02 * h, 10.5 * h, 0.0);
  w.add_body(sphere_body(0, kR, 1e6, a));                            // A, id 0: heavy
  BodyDef b = sphere_body(0, kR, 1000, a + Vec3(0, 0, 2 * kR - 1e-6));
  b.velocity = Vec3(-0.1, 0, 0);
  w.add_body(b);                                                     // B, id 1
  w.add_body(sphere_body(0, kR, 1000, corner));                      // C, id 2
  w.finalize();
  return w;
}

// The histories' storage: what goes in comes out, moved with its slot; the spring torque only
// where it is kept (else it reads as zero), and both quantities change sign with the side.
TEST(SpatialOrder, HistoryStoreMovesAndTurnsEachSlotWhole) {
  const ContactHistory a{Vec3(1, 2, 3), Vec3(4, 5, 6)}, b{Vec3(-7, 8, 9), Vec3(10, -11, 12)};
  for (const bool spring : {false, true}) {
    HistoryStore h, scratch;
    h.keep_spring_torque(spring);
    h.assign(3);
    h.set(0, a);
    h.set(2, b);
    const Vec3 m_a = spring ? a.m_roll : Vec3::Zero(), m_b = spring ? b.m_roll : Vec3::Zero();
    EXPECT_EQ(h.get(0).delta_t, a.delta_t);
    EXPECT_EQ(h.get(0).m_roll, m_a);
    EXPECT_EQ(h.get(1).delta_t, Vec3::Zero());
    h.permute({2, 0, 1}, scratch);  // slot k = old slot order[k]
    EXPECT_EQ(scratch.keeps_spring_torque(), spring);
    EXPECT_EQ(h.get(0).delta_t, b.delta_t);
    EXPECT_EQ(h.get(0).m_roll, m_b);
    EXPECT_EQ(h.get(1).delta_t, a.delta_t);
    h.flip(1);
    EXPECT_EQ(h.get(1).delta_t, -a.delta_t);
    EXPECT_EQ(h.get(1).m_roll, -m_a);
    HistoryStore merged;  // as the rebuild's merge fills it: a surviving pair, then a new one
    merged.keep_spring_torque(spring);
    merged.resize(2);
    merged.copy(h, 1, 0, 1);
    merged.reset(1);
    ASSERT_EQ(merged.size(), 2u);
    EXPECT_EQ(merged.get(0).delta_t, -a.delta_t);
    EXPECT_EQ(merged.get(1).delta_t, Vec3::Zero());
    merged.reset(0);
    EXPECT_EQ(merged.get(0).delta_t, Vec3::Zero());
    EXPECT_EQ(merged.get(0).m_roll, Vec3::Zero());
  }
}

TEST(SpatialOrder, AContactWhoseEndsSwapKeepsItsHistory) {
  World sorted = sliding_scene(1), plain = sliding_scene(0);
  ASSERT_LT(sorted.slot_of(0), sorted.slot_of(1));  // same cell: ties keep the add order
  bool flipped_in_contact = false;
  double max_dx = 0, max_dw = 0;
  for (int k = 0; k < 4000; ++k) {
    sorted.step();
    plain.step();
    if (sorted.slot_of(0) > sorted.slot_of(1) && sorted.n_touching_pairs() == 1) flipped_in_contact = true;
    for (int b = 0; b < 3; ++b) {
      max_dx = std::max(max_dx, (sorted.position(b) - plain.position(b)).norm());
      max_dw = std::max(max_dw, (sorted.omega(b) - plain.omega(b)).norm());
    }
  }
  EXPECT_TRUE(flipped_in_contact) << "the scene must swap the touching pair's storage order";
  EXPECT_EQ(plain.slot_of(1), 1);
  // The two worlds differ in the order of floating-point operations only: positions of ~0.2 m
  // over 4,000 steps agree to far better than 1e-10 m (round-off is ~1e-16 relative per
  // operation). A history taken from the wrong side would reverse the tangential and rolling
  // springs and move B by micrometres.
  EXPECT_LT(max_dx, 1e-10);
  EXPECT_LT(max_dw, 1e-10 / kR);
  // B has left A's cell and slid down A's side: the flip happened with the contact loaded.
  EXPECT_LT(plain.position(1).x(), plain.position(0).x() - 0.03 * kR);
}

TEST(SpatialOrder, IdsStayTheAddOrderThroughResorts) {
  // 60 bodies (spheres of distinct radii and two-sphere clumps) dropped in a box in an order
  // unrelated to space; re-sorted every 20 steps.
  WorldDef def = verify::test_world({1e7, 0.3, 1000}, sticky_rolling_contact(), verify::cube_planes(0.06), 0.2,
                                    Vec3(0, 0, -9.81));
  def.sort_interval = 20;
  World w(def);
  std::vector<double> radius;
  std::vector<Vec3> offset;
  for (int i = 0; i < 60; ++i) {
    const int p = (i * 37) % 60;  // a scrambled placement
    const Vec3 at(0.006 + 0.012 * (p % 4), 0.006 + 0.012 * ((p / 4) % 4), 0.006 + 0.012 * (p / 16));
    const double r = 0.0025 + 0.00002 * i;
    BodyDef b = sphere_body(0, r, 1000, at);
    if (i % 3 == 0) {  // a clump of two touching spheres along x
      b.offsets = {Vec3(-0.5 * r, 0, 0), Vec3(0.5 * r, 0, 0)};
      b.radii = {r, r};
      b.inertia = Vec3(0.4, 0.65, 0.65) * b.mass * r * r;
    }
    w.add_body(b);
    for (size_t k = 0; k < b.radii.size(); ++k) {
      radius.push_back(b.radii[k]);
      offset.push_back(b.offsets[k]);
    }
  }
  w.finalize();
  w.run(0.05);
  EXPECT_GT(w.sorts(), 3);
  std::vector<int> seen(60, 0);
  int moved = 0;
  for (int b = 0; b < 60; ++b) {
    ++seen[w.slot_of(b)];
    moved += w.slot_of(b) != b;
    ASSERT_EQ(w.sub_count(b), b % 3 == 0 ? 2 : 1);
    for (int s = w.sub_begin(b); s < w.sub_begin(b) + w.sub_count(b); ++s) {
      EXPECT_EQ(w.sub_body(s), b);
      EXPECT_EQ(w.sub_radius(s), radius[s]);
      const Vec3 expected = w.position(b) + w.orientation(b) * offset[s];
      EXPECT_LT((w.sub_position(s) - expected).norm(), 1e-15);
    }
  }
  for (int c : seen) EXPECT_EQ(c, 1);  // slots are a permutation
  EXPECT_GT(moved, 30);                // and far from the add order
}

}  // namespace
}  // namespace demcal::dem
