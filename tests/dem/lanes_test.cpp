// The contact law four contacts at a time (dem/contact/lanes.h: pairs and walls) is the same bits as one at a time:
// whole runs with and without the lanes end in the same state, for every lever arm, for spheres
// and clumps, on one thread and two, with species pairs the lanes do not serve (cohesion, the
// EPSD spring) mixed in; and the AVX2 build of the kernel gives the baseline build's bits.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "dem/body/particle_template.h"
#include "dem/contact/lanes.h"
#include "dem/random.h"
#include "dem/scenarios/repose_test.h"
#include "dem/verify/single_body.h"
#include "dem/world.h"
#include "tests/dem/small_pile.h"

namespace demcal::dem {
namespace {

InteractionDef lanes_pair(double mu_r) {
  InteractionDef pp;
  pp.set("damping.restitution", 0.37);
  pp.set("tangential.mu_s", 0.2);
  pp.set("rolling.mu_r", mu_r);
  return pp;
}

/// A 150-sphere cylinder lift (settling and the start of the lift: sliding, rolling, parting).
ReposeTestDef lanes_pile(bool lanes, int threads, LeverArm lever) {
  ReposeTestDef def = test_piles::small_sphere_pile(threads, 150, 5, 0.35, 0.2);
  def.world.lever_arm = lever;
  def.world.contact_lanes = lanes;
  return def;
}

TEST(Lanes, SpherePileHasTheSameBitsForEveryLeverArm) {
  for (LeverArm lever : {LeverArm::kCentreOfMass, LeverArm::kSubSphereRadius, LeverArm::kEffectiveRadius}) {
    const ReposeTestResult plain = run_repose_test(lanes_pile(false, 1, lever));
    EXPECT_EQ(run_repose_test(lanes_pile(true, 1, lever)).state_hash, plain.state_hash) << static_cast<int>(lever);
    EXPECT_EQ(run_repose_test(lanes_pile(true, 2, lever)).state_hash, plain.state_hash) << static_cast<int>(lever);
  }
}

TEST(Lanes, ClumpPileHasTheSameBits) {
  auto clumps = [](bool lanes, int threads) {
    ReposeTestDef def = lanes_pile(lanes, threads, LeverArm::kCentreOfMass);
    test_piles::use_clumps(def, 80, 0.25);
    return def;
  };
  const std::uint64_t plain = run_repose_test(clumps(false, 1)).state_hash;
  EXPECT_EQ(run_repose_test(clumps(true, 1)).state_hash, plain);
  EXPECT_EQ(run_repose_test(clumps(true, 2)).state_hash, plain);
}

/// Three species in a box: 0–0 cdt (the lanes), 0–1 with cohesion and 1–1 with the EPSD spring
/// (one at a time), 0–2 and 2–2 without rolling resistance (the lanes), 1–2 cdt.
World lanes_mixed_box(bool lanes, int threads) {
  WorldDef def = verify::test_world({1e7, 0.3, 1000}, lanes_pair(0.1), verify::cube_planes(0.05), 0.2,
                                    Vec3(0, 0, -9.81));
  def.species = {{"a", 0}, {"b", 0}, {"c", 0}};
  def.interactions.resize(3, 2);
  InteractionDef cohesive = lanes_pair(0.1);
  cohesive.set("cohesion.k", 3e4);
  InteractionDef spring = lanes_pair(0.1);
  spring.set_model(Kind::kRolling, "epsd");
  def.interactions.set_pair(0, 0, lanes_pair(0.1));
  def.interactions.set_pair(0, 1, cohesive);
  def.interactions.set_pair(1, 1, spring);
  def.interactions.set_pair(0, 2, lanes_pair(0.0));
  def.interactions.set_pair(2, 2, lanes_pair(0.0));
  def.interactions.set_pair(1, 2, lanes_pair(0.2));
  for (int s = 0; s < 3; ++s) def.interactions.set_wall(s, 1, lanes_pair(0.1));
  def.threads = threads;
  def.contact_lanes = lanes;
  World w(def);
  Rng rng(3);  // off the lattice's columns, so that the contacts' normals are oblique
  for (int i = 0; i < 120; ++i) {
    const Vec3 at(0.005 + 0.01 * (i % 4) + rng.uniform(-1e-3, 1e-3),
                  0.005 + 0.01 * ((i / 4) % 4) + rng.uniform(-1e-3, 1e-3), 0.005 + 0.008 * (i / 16));
    BodyDef b = sphere_body(i % 3, 0.0035 + 0.00001 * i, 1000, at);
    b.velocity = Vec3(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 0.0);
    w.add_body(b);
  }
  w.finalize();
  return w;
}

TEST(Lanes, MixedTableHasTheSameBits) {
  World plain = lanes_mixed_box(false, 1), one = lanes_mixed_box(true, 1), two = lanes_mixed_box(true, 2);
  int most_touching = 0;
  for (int k = 0; k < 4000; ++k) {
    plain.step();
    one.step();
    two.step();
    most_touching = std::max(most_touching, plain.n_touching_pairs());
  }
  EXPECT_GT(most_touching, 60);  // a settled box (120 spheres): the lanes ran
  EXPECT_EQ(one.state_hash(), plain.state_hash());
  EXPECT_EQ(two.state_hash(), plain.state_hash());
}

TEST(Lanes, Avx2BuildGivesTheBaselineBits) {
  // Random touching pairs (each its own two bodies, spheres and clumps, springs loaded or not,
  // sliding or sticking, spinning or still) and wall contacts through both builds of the kernels.
  const lanes::Kernels &best = lanes::kernels(), &base = lanes::baseline_kernels();
  if (&best == &base) GTEST_SKIP() << "this processor has no AVX2: one build only";
  Rng rng(17);
  const int n = 4000;
  std::vector<double> sub_x(6 * n), sub_r(2 * n), x(6 * n), v(6 * n), w(6 * n), inv_I(2 * n), star(2 * n);
  std::vector<int> sub_body(2 * n), species(2 * n), ij(2 * n), pairs(n);
  std::vector<char> single(2 * n);
  std::vector<double> hist(6 * n, 0.0);
  std::vector<lanes::LawConstants> law(4);
  for (int k = 0; k < 4; ++k) law[k] = {1e7 * (1 + k), 0.3, 4e6, 0.2 + 0.3 * (k % 2), 0.1 * k, k == 0 ? 0.0 : 1.0};
  for (int p = 0; p < n; ++p) {
    const int i = 2 * p, j = 2 * p + 1;
    ij[2 * p] = i;
    ij[2 * p + 1] = j;
    pairs[p] = p;
    sub_r[i] = rng.uniform(0.002, 0.005);
    sub_r[j] = rng.uniform(0.002, 0.005);
    const Vec3 nrm = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const Vec3 xi(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 xj = xi - (sub_r[i] + sub_r[j] - rng.uniform(1e-8, 1e-4)) * nrm;
    for (int s : {i, j}) {
      const Vec3& c = s == i ? xi : xj;
      sub_body[s] = s;
      species[s] = rng.uniform(0, 1) < 0.5 ? 0 : 1;
      single[s] = rng.uniform(0, 1) < 0.5;
      const Vec3 body = single[s] ? c : Vec3(c + Vec3(rng.uniform(-3e-3, 3e-3), rng.uniform(-3e-3, 3e-3), 0.0));
      for (int a = 0; a < 3; ++a) {
        sub_x[3 * s + a] = c[a];
        x[3 * s + a] = body[a];
        v[3 * s + a] = rng.uniform(-0.5, 0.5);
        w[3 * s + a] = rng.uniform(0, 1) < 0.1 ? 0.0 : rng.uniform(-50, 50);
      }
      inv_I[s] = rng.uniform(1e5, 1e7);
    }
    star[2 * p] = sub_r[i] * sub_r[j] / (sub_r[i] + sub_r[j]);
    star[2 * p + 1] = rng.uniform(1e-5, 1e-3);
    if (rng.uniform(0, 1) < 0.7) {
      for (int a = 0; a < 3; ++a) hist[6 * p + a] = rng.uniform(-1e-4, 1e-4);
    }
  }
  lanes::Arrays arrays{.sub_x = sub_x.data(), .sub_r = sub_r.data(), .sub_body = sub_body.data(),
                       .x = x.data(), .v = v.data(), .w = w.data(), .single_sphere = single.data(),
                       .inv_I_min = inv_I.data(), .species = species.data(), .pair_ij = ij.data(),
                       .pair_star = star.data(), .law = law.data(), .n_species = 2};
  // The same sub-spheres against two walls: each sub-sphere i of a pair touches wall p % 2.
  std::vector<double> mass(2 * n), wall_velocity = {0.0, 0.0, 0.0, 0.0, 0.0, 0.05};
  std::vector<lanes::WallContact> contacts(n);
  for (int p = 0; p < n; ++p) {
    mass[2 * p] = mass[2 * p + 1] = rng.uniform(1e-5, 1e-3);
    const Vec3 nrm = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    contacts[p] = {2 * p, p % 2, {nrm.x(), nrm.y(), nrm.z(), sub_r[2 * p] - rng.uniform(1e-8, 1e-4)}};
  }
  arrays.m = mass.data();
  arrays.wall_velocity = wall_velocity.data();
  arrays.wall_law = law.data();  // two species × two walls
  arrays.n_walls = 2;
  arrays.dt = 1e-5;
  // The sphere-world variant (Arrays::spheres: every body one sphere, its position the
  // sub-sphere's) and the additions onto the bodies (Arrays::f, tau) through both builds too.
  const std::vector<char> all_single(2 * n, 1);
  std::vector<double> f0(6 * n), tau0(6 * n);
  for (size_t k = 0; k < f0.size(); ++k) {
    f0[k] = rng.uniform(-1e-2, 1e-2);
    tau0[k] = rng.uniform(-1e-5, 1e-5);
  }
  // And the pairs' prefetch (Arrays::prefetch, for large piles) in the best build: the same bits.
  for (int variant = 0; variant < 8; ++variant) {
    const bool spheres = variant & 1, add = variant & 2, prefetch = variant & 4;
    arrays.spheres = spheres;
    arrays.single_sphere = spheres ? all_single.data() : single.data();
    arrays.x = spheres ? sub_x.data() : x.data();
    std::vector<double> hist_a = hist, hist_b = hist, f_a = f0, f_b = f0, tau_a = tau0, tau_b = tau0;
    for (int lever = 0; lever < 3; ++lever) {
      arrays.lever = lever;
      std::vector<double> res_a(9 * n, -1.0), res_b(9 * n, -2.0);
      arrays.f = add ? f_a.data() : nullptr;
      arrays.tau = add ? tau_a.data() : nullptr;
      arrays.hist = hist_a.data();
      arrays.result = res_a.data();
      arrays.prefetch = prefetch;
      best.pairs(arrays, pairs.data(), n);
      arrays.prefetch = false;
      arrays.f = add ? f_b.data() : nullptr;
      arrays.tau = add ? tau_b.data() : nullptr;
      arrays.hist = hist_b.data();
      arrays.result = res_b.data();
      base.pairs(arrays, pairs.data(), n);
      EXPECT_EQ(std::memcmp(hist_a.data(), hist_b.data(), hist_a.size() * sizeof(double)), 0) << variant << lever;
      if (add) {
        EXPECT_EQ(std::memcmp(f_a.data(), f_b.data(), f_a.size() * sizeof(double)), 0) << variant << lever;
        EXPECT_EQ(std::memcmp(tau_a.data(), tau_b.data(), tau_a.size() * sizeof(double)), 0) << variant << lever;
        EXPECT_NE(f_a, f0) << variant << lever;  // the pairs were added
      } else {
        EXPECT_EQ(std::memcmp(res_a.data(), res_b.data(), res_a.size() * sizeof(double)), 0) << variant << lever;
      }
    }
  }
  arrays.spheres = false;
  arrays.single_sphere = single.data();
  arrays.x = x.data();
  arrays.f = arrays.tau = nullptr;
  for (int lever = 0; lever < 3; ++lever) {
    arrays.lever = lever;
    std::vector<double> hist_a = hist, hist_b = hist, res_a(9 * n, -1.0), res_b(9 * n, -2.0);
    std::vector<double> wall_hist_a(6 * 2 * (2 * n), 0.0), wall_out_a(6 * n, -1.0);
    for (size_t k = 0; k < wall_hist_a.size(); k += 6) wall_hist_a[k] = k % 5 ? rng.uniform(-1e-4, 1e-4) : 0.0;
    std::vector<double> wall_hist_b = wall_hist_a, wall_out_b(6 * n, -2.0);
    auto run = [&](const lanes::Kernels& k, std::vector<double>& h, std::vector<double>& res,
                   std::vector<double>& wall_h, std::vector<double>& wall_out) {
      arrays.hist = h.data();
      arrays.result = res.data();
      arrays.wall_hist = wall_h.data();
      k.pairs(arrays, pairs.data(), n);
      k.walls(arrays, contacts.data(), wall_out.data(), n);
    };
    run(best, hist_a, res_a, wall_hist_a, wall_out_a);
    run(base, hist_b, res_b, wall_hist_b, wall_out_b);
    EXPECT_EQ(std::memcmp(wall_hist_a.data(), wall_hist_b.data(), wall_hist_a.size() * sizeof(double)), 0) << lever;
    EXPECT_EQ(std::memcmp(wall_out_a.data(), wall_out_b.data(), wall_out_a.size() * sizeof(double)), 0) << lever;
    EXPECT_EQ(std::memcmp(hist_a.data(), hist_b.data(), hist_a.size() * sizeof(double)), 0) << lever;
    EXPECT_EQ(std::memcmp(res_a.data(), res_b.data(), res_a.size() * sizeof(double)), 0) << lever;
    int written = 0;  // every pair's result slot
    for (int p = 0; p < n; ++p) written += res_a[9 * p] != -1.0 && res_a[9 * p + 8] != -1.0;
    EXPECT_EQ(written, n) << lever;
  }
}

}  // namespace
}  // namespace demcal::dem
