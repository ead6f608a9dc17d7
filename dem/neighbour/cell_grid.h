// Cell-grid neighbour search over sub-spheres.
//
// The grid is rebuilt from scratch at each Verlet-list update: a bounding box of the current
// positions, cubic cells at least as wide as the largest interaction distance (2 r_max + skin),
// and a counting sort of the sub-spheres into cells. Candidate pairs are all (i, j), i < j, of
// different bodies whose centres are closer than r_i + r_j + skin, found with a half stencil
// (each pair of neighbouring cells once); they come out sorted by (i, j), which fixes the
// contact order for determinism. Cost O(N) per build for a bounded
// number of spheres per cell; the cell count is capped so a few far-flung spheres cannot blow
// up memory (the cells then grow).
#pragma once

#include <utility>
#include <vector>

#include "dem/math.h"

namespace demcal::dem {

class CellGrid {
 public:
  void find_pairs(const std::vector<Vec3>& pos, const std::vector<double>& radius,
                  const std::vector<int>& body, double skin,
                  std::vector<std::pair<int, int>>& out);

 private:
  std::vector<int> cell_of_, cell_start_, cell_items_;
  std::vector<int> cursor_;  // fill position per cell
  struct Item {              // a sphere in cell order: centre, radius, body, index
    double x, y, z, r;
    int body, id;
  };
  std::vector<Item> item_;
};

/// All-pairs reference for tests only.
std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& pos,
                                                   const std::vector<double>& radius,
                                                   const std::vector<int>& body, double skin);

}  // namespace demcal::dem
