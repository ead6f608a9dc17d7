// Cell-grid neighbour search over sub-spheres.
//
// The grid is rebuilt from scratch at each Verlet-list update: a bounding box of the current
// positions, cubic cells at least as wide as the largest interaction distance (2 r_max + skin),
// and a counting sort of the sub-spheres into cells. Candidate pairs are all (i, j), i < j, of
// different bodies whose centres are closer than r_i + r_j + skin, found with a half stencil
// (each pair of neighbouring cells once); they come out sorted by (i, j), which fixes the
// contact order for determinism. Cost O(N) per build for a bounded
// number of spheres per cell, the cells shared out among a team's threads; the cell count is
// capped so a few far-flung spheres cannot blow up memory (the cells then grow).
#pragma once

#include <utility>
#include <vector>

#include "dem/math.h"

namespace demcal::dem {

class CellGrid {
 public:
  /// Called by every thread of a team, or outside a parallel region by one; returns on every
  /// thread with `out` (shared) filled. Throws std::bad_alloc on every thread when out of memory.
  void find_pairs(const std::vector<Vec3>& pos, const std::vector<double>& radius,
                  const std::vector<int>& body, double skin,
                  std::vector<std::pair<int, int>>& out);

 private:
  void bin(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<int>& body,
           double skin);  // the grid, the counting sort and the cell-ordered copy
  void search_cell(int c, double skin, std::vector<std::pair<int, int>>& out) const;

  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<int> cell_of_, cell_start_, cell_items_;
  std::vector<int> cursor_;  // fill position per cell
  struct Item {              // a sphere in cell order: centre, radius, body, index
    double x, y, z, r;
    int body, id;
  };
  std::vector<Item> item_;
  struct Found {  // one thread's pairs, sorted before the merge, and its counting sort's scratch
    std::vector<std::pair<int, int>> pairs, scratch;
    std::vector<int> start;
  };
  std::vector<Found> found_;  // per thread
  std::vector<std::pair<int, int>> merged_;
  bool failed_ = false;         // the binning or the merge ran out of memory (dem/team.h)
  bool search_failed_ = false;  // a thread's search did (written atomically)
};

/// All-pairs reference for tests only.
std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& pos,
                                                   const std::vector<double>& radius,
                                                   const std::vector<int>& body, double skin);

}  // namespace demcal::dem
