// Same input and seed → the same state bits, on every run and for every thread count
// (docs/architecture.md, "Determinism"): per-contact results are computed in parallel into
// their own slots and summed serially in contact order.
#include <gtest/gtest.h>

#include <omp.h>

#include <memory>
#include <string>

#include "dem/body/particle_template.h"
#include "dem/scenarios/repose_test.h"
#include "dem/errors.h"
#include "dem/verify/single_body.h"
#include "tests/dem/small_pile.h"

namespace demcal::dem {
namespace {

ReposeTestDef small_pile(int threads) {
  return test_piles::small_sphere_pile(threads, 200, 11, 0.45, 0.25);  // settling and the start of the lift
}

TEST(Determinism, SameHashAcrossRunsAndThreadCounts) {
  const std::uint64_t h1 = run_repose_test(small_pile(1)).state_hash;
  EXPECT_EQ(run_repose_test(small_pile(1)).state_hash, h1);
  EXPECT_EQ(run_repose_test(small_pile(2)).state_hash, h1);
  EXPECT_EQ(run_repose_test(small_pile(3)).state_hash, h1);
}

TEST(Determinism, ClumpPileHasTheSameHashAcrossThreadCounts) {
  // Rigid clumps: every body has several sub-spheres, rotates (the implicit midpoint rule in the
  // shared drift) and gathers the pairs and walls of all its sub-spheres.
  auto clump_pile = [](int threads) {
    ReposeTestDef def = small_pile(threads);
    test_piles::use_clumps(def, 120, 0.3);
    return def;
  };
  const ReposeTestResult r1 = run_repose_test(clump_pile(1));
  EXPECT_EQ(run_repose_test(clump_pile(2)).state_hash, r1.state_hash);
  EXPECT_EQ(run_repose_test(clump_pile(3)).state_hash, r1.state_hash);
}

TEST(Determinism, RunStepsTakesTheStepsOfOneAtATime) {
  // One team for many steps (World::run_steps) against step() one at a time: the same number
  // of steps, clock and bits, with a wall moving (its motion advanced by the team between
  // steps) and the stop time falling inside a chunk.
  auto world = [](int threads) {
    const double L = 0.06;
    std::vector<WallDef> walls = verify::cube_planes(L);
    walls[1].velocity = Vec3(-0.2, 0, 0);  // x+ pushes the spheres in
    WorldDef d = verify::test_world({3.8e8, 0.4, 1180}, InteractionDef{}, walls, 0.2, Vec3(0, 0, -9.81));
    d.threads = threads;
    auto w = std::make_unique<World>(d);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        for (int k = 0; k < 5; ++k)
          w->add_body(sphere_body(0, 0.0035, 1180, Vec3(0.006 + 0.0095 * i, 0.006 + 0.0095 * j + 0.0004 * k, 0.005 + 0.0085 * k)));
    w->finalize();
    return w;
  };
  auto one_at_a_time = world(2);
  const double until = 3000.5 * one_at_a_time->dt();
  while (one_at_a_time->time() < until) one_at_a_time->step();
  for (const int threads : {1, 2, 3}) {
    auto chunked = world(threads);
    std::int64_t taken = 0;
    while (chunked->time() < until) taken += chunked->run_steps(7, until);
    EXPECT_EQ(taken, one_at_a_time->steps()) << threads;
    EXPECT_EQ(chunked->steps(), one_at_a_time->steps()) << threads;
    EXPECT_EQ(chunked->time(), one_at_a_time->time()) << threads;
    EXPECT_EQ(chunked->rebuilds(), one_at_a_time->rebuilds()) << threads;
    EXPECT_EQ(chunked->state_hash(), one_at_a_time->state_hash()) << threads;
    EXPECT_EQ(chunked->run_steps(5, until), 0) << "no step at or past the stop time";
  }
  EXPECT_GT(one_at_a_time->rebuilds(), 1) << "the list should be rebuilt inside the run";
}

TEST(Determinism, ATeamSmallerThanAskedTakesNoStep) {
  // A team's lanes add onto the bodies by a cut made for its thread count: run inside another
  // parallel region (nested teams off, so the runtime gives one thread) the world refuses
  // with a message instead of stepping with a cut that is not its team's.
  WorldDef d = verify::test_world({3.8e8, 0.4, 1180}, InteractionDef{}, verify::cube_planes(0.03), 0.2, Vec3(0, 0, -9.81));
  d.threads = 2;
  World w(d);
  for (int k = 0; k < 4; ++k) w.add_body(sphere_body(0, 0.0035, 1180, Vec3(0.008 + 0.0069 * k, 0.015, 0.004)));
  w.finalize();
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  std::string message;
#pragma omp parallel num_threads(2)
#pragma omp master
  try {
    w.run_steps(3, 1.0);
  } catch (const SimulationError& e) {
    message = e.what();
  }
  omp_set_max_active_levels(levels);
  EXPECT_NE(message.find("asked for 2 threads"), std::string::npos) << message;
  EXPECT_EQ(w.steps(), 0);
  EXPECT_EQ(w.run_steps(3, 1.0), 3) << "a team of its own size steps";
}

TEST(Determinism, SeedChangesThePacking) {
  ReposeTestDef a = small_pile(1), b = small_pile(1);
  b.seed = 12;
  a.max_time_s = b.max_time_s = 0.01;
  EXPECT_NE(run_repose_test(a).state_hash, run_repose_test(b).state_hash);
}

TEST(TimeStep, AboveCriticalIsRefused) {
  WorldDef d = verify::test_world({3.8e8, 0.4, 1180}, InteractionDef{}, {verify::floor_plane()}, 0.2,
                                  Vec3(0, 0, -9.81));
  d.dt = 1e-3;  // far above the ~3e-5 s Rayleigh time of a 7 mm maize sphere
  World w(d);
  w.add_body(sphere_body(0, 0.0035, 1180, Vec3(0, 0, 0.01)));
  try {
    w.finalize();
    FAIL() << "expected a SimulationError";
  } catch (const demcal::SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("critical"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace demcal::dem
