// The cell grid finds exactly the pairs the all-pairs reference finds, in (i, j) order.
#include <gtest/gtest.h>

#include "dem/neighbour/cell_grid.h"
#include "dem/random.h"

namespace demcal::dem {
namespace {

TEST(CellGrid, MatchesBruteForce) {
  Rng rng(42);
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<int> body;
  for (int i = 0; i < 1500; ++i) {
    pos.emplace_back(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(0, 0.03));
    radius.push_back(rng.uniform(0.001, 0.004));
    body.push_back(i / 3);  // triples share a body: no pairs inside one
  }
  // A few far-flung spheres force the cell-count cap.
  pos.emplace_back(5.0, 5.0, 5.0);
  radius.push_back(0.002);
  body.push_back(100000);
  for (double skin : {0.0, 0.001}) {
    CellGrid grid;
    std::vector<std::pair<int, int>> got;
    grid.find_pairs(pos, radius, body, skin, got);
    const auto want = brute_force_pairs(pos, radius, body, skin);
    EXPECT_EQ(got, want) << "skin " << skin;
    EXPECT_GT(want.size(), 100u);
  }
}

}  // namespace
}  // namespace demcal::dem
