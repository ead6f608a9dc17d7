// The cell grid finds exactly the pairs the all-pairs reference finds, in (i, j) order.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/neighbour/cell_grid.h"
#include "dem/random.h"

namespace demcal::dem {
namespace {

struct Spheres {
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<int> body;
};

/// n spheres in a layer 0.03 m deep of the same density for every n (1,500 in 0.1 m × 0.1 m).
Spheres random_spheres(int n = 1500) {
  Rng rng(42);
  Spheres s;
  const double half = 0.05 * std::sqrt(n / 1500.0);
  for (int i = 0; i < n; ++i) {
    s.pos.emplace_back(rng.uniform(-half, half), rng.uniform(-half, half), rng.uniform(0, 0.03));
    s.radius.push_back(rng.uniform(0.001, 0.004));
    s.body.push_back(i / 3);  // triples share a body: no pairs inside one
  }
  // A few far-flung spheres force the cell-count cap.
  s.pos.emplace_back(5.0, 5.0, 5.0);
  s.radius.push_back(0.002);
  s.body.push_back(100000);
  return s;
}

TEST(CellGrid, MatchesBruteForce) {
  const Spheres sp = random_spheres();
  const auto& [pos, radius, body] = sp;
  for (double skin : {0.0, 0.001}) {
    CellGrid grid;
    std::vector<std::pair<int, int>> got;
    grid.find_pairs(pos, radius, body, skin, got);
    const auto want = brute_force_pairs(pos, radius, body, skin);
    EXPECT_EQ(got, want) << "skin " << skin;
    EXPECT_GT(want.size(), 100u);
  }
}

// Without a far-flung sphere the cells are the interaction distance wide, and the search's
// rows of three cells meet every face of the grid: grids one cell thick along each axis in
// turn, and a block many cells wide, each against the all-pairs reference.
TEST(CellGrid, MatchesBruteForceAtEveryFaceOfTheGrid) {
  const Vec3 boxes[] = {{0.004, 0.1, 0.1}, {0.1, 0.004, 0.1}, {0.1, 0.1, 0.004}, {0.08, 0.06, 0.05}};
  for (const Vec3& box : boxes) {
    Rng rng(7);
    Spheres s;
    for (int i = 0; i < 1200; ++i) {
      s.pos.emplace_back(rng.uniform(0, box.x()), rng.uniform(0, box.y()), rng.uniform(0, box.z()));
      s.radius.push_back(rng.uniform(0.001, 0.003));
      s.body.push_back(i);
    }
    CellGrid grid;
    std::vector<std::pair<int, int>> got;
    grid.find_pairs(s.pos, s.radius, s.body, 0.0005, got);
    const auto want = brute_force_pairs(s.pos, s.radius, s.body, 0.0005);
    EXPECT_EQ(got, want) << "box " << box.transpose();
    EXPECT_GT(want.size(), 100u);
  }
}

// Called by every thread of a team (as the step's neighbour rebuild does), the search shares
// the cells out and merges what each thread found: the same sorted list as the brute force, at
// every team size, twice in a row (the per-thread lists are reused). Enough spheres that every
// thread gets cells before the others have taken them all.
TEST(CellGrid, ATeamFindsTheSameSortedList) {
  const Spheres sp = random_spheres(20000);
  const auto want = brute_force_pairs(sp.pos, sp.radius, sp.body, 0.001);
  for (int threads : {1, 2, 3, 4}) {
    CellGrid grid;
    std::vector<std::pair<int, int>> got;
    for (int round = 0; round < 2; ++round) {
#pragma omp parallel num_threads(threads)
      grid.find_pairs(sp.pos, sp.radius, sp.body, 0.001, got);
      EXPECT_EQ(got, want) << threads << " threads, round " << round;
    }
  }
}

}  // namespace
}  // namespace demcal::dem
