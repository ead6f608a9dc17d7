#include "dem/neighbour/cell_grid.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dem/team.h"

namespace demcal::dem {

namespace {

// Half stencil: each cell against itself and its 13 "forward" neighbours, so every pair of
// cells is visited once; the list is sorted afterwards to fix the contact order. Cells are
// stored x fastest, so a row of three cells along x lies contiguously in the items: the
// forward neighbours are the next cell in the row (taken with the cell's own items) and four
// whole rows (dy, dz) of x − 1 .. x + 1: five ranges of items per item instead of fourteen.
constexpr int kForwardRows[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};

/// Sorts pairs (i, j), 0 <= i < j < n, by (i, j): a counting sort on i (one count per sphere,
/// so linear in pairs + spheres), then each sphere's few partners by insertion. `scratch` and
/// `start` keep their capacity between calls.
void sort_pairs(std::vector<std::pair<int, int>>& pairs, int n, std::vector<std::pair<int, int>>& scratch,
                std::vector<int>& start) {
  start.assign(static_cast<size_t>(n) + 1, 0);
  for (const auto& [i, j] : pairs) ++start[i + 1];
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  scratch.resize(pairs.size());
  for (const auto& pr : pairs) scratch[start[pr.first]++] = pr;  // start[i] ends at i's end
  for (int i = 0, begin = 0; i < n; begin = start[i++]) {
    for (int a = begin + 1; a < start[i]; ++a) {
      const std::pair<int, int> v = scratch[a];
      int b = a;
      for (; b > begin && scratch[b - 1].second > v.second; --b) scratch[b] = scratch[b - 1];
      scratch[b] = v;
    }
  }
  pairs.swap(scratch);
}

}  // namespace

void CellGrid::bin(const std::vector<Vec3>& pos, const std::vector<double>& radius, const std::vector<int>& body,
                   double skin) {
  const int n = static_cast<int>(pos.size());
  Vec3 lo = pos[0], hi = pos[0];
  double r_max = 0;
  for (int i = 0; i < n; ++i) {
    lo = lo.cwiseMin(pos[i]);
    hi = hi.cwiseMax(pos[i]);
    r_max = std::max(r_max, radius[i]);
  }
  double h = 2.0 * r_max + skin;
  // Cap the cell count at a few per sphere: far-flung spheres make cells coarser, not more.
  const double max_cells = 8.0 * n + 4096.0;
  auto dims = [&](double cell) {
    Vec3 d = ((hi - lo) / cell).array().floor() + 1.0;
    return d;
  };
  Vec3 d = dims(h);
  while (d.x() * d.y() * d.z() > max_cells) {
    h *= 1.25;
    d = dims(h);
  }
  nx_ = static_cast<int>(d.x());
  ny_ = static_cast<int>(d.y());
  nz_ = static_cast<int>(d.z());
  const int nx = nx_, ny = ny_, nz = nz_;
  const int n_cells = nx * ny * nz;
  const double inv_h = 1.0 / h;

  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  cell_items_.resize(n);
  auto coord = [&](const Vec3& p, int& cx, int& cy, int& cz) {  // NOLINT
    cx = std::min(nx - 1, static_cast<int>((p.x() - lo.x()) * inv_h));
    cy = std::min(ny - 1, static_cast<int>((p.y() - lo.y()) * inv_h));
    cz = std::min(nz - 1, static_cast<int>((p.z() - lo.z()) * inv_h));
  };
  for (int i = 0; i < n; ++i) {
    int cx, cy, cz;
    coord(pos[i], cx, cy, cz);
    cell_of_[i] = (cz * ny + cy) * nx + cx;
    ++cell_start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  // Fill cells in index order, so each cell lists its spheres ascending; a copy of each
  // sphere's centre, radius and body in that cell order lets the pair test read contiguous
  // memory.
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) cell_items_[cursor_[cell_of_[i]]++] = i;
  item_.resize(n);
  for (int a = 0; a < n; ++a) {
    const int i = cell_items_[a];
    item_[a] = {pos[i].x(), pos[i].y(), pos[i].z(), radius[i], body[i], i};
  }
}

void CellGrid::search_cell(int c, double skin, std::vector<std::pair<int, int>>& out) const {
  const int a0 = cell_start_[c], a1 = cell_start_[c + 1];
  if (a0 == a1) return;
  const Item* items = item_.data();
  // Item a against items [b0, b1): different bodies closer than r_a + r_b + skin.
  auto test_range = [&](int a, int b0, int b1) {
    const Item& p = items[a];
    for (int b = b0; b < b1; ++b) {
      const Item& q = items[b];
      if (q.body == p.body) continue;
      const double cut = p.r + q.r + skin;
      const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
      if (dx * dx + dy * dy + dz * dz < cut * cut) out.emplace_back(std::min(p.id, q.id), std::max(p.id, q.id));
    }
  };
  const int cx = c % nx_, cy = (c / nx_) % ny_, cz = c / (nx_ * ny_);
  // The cell's own items after a, with the next cell's in the row.
  const int own_end = cx + 1 < nx_ ? cell_start_[c + 2] : a1;
  int row_begin[4], row_end[4], rows = 0;
  for (const auto& o : kForwardRows) {
    const int y = cy + o[0], z = cz + o[1];
    if (y < 0 || y >= ny_ || z >= nz_) continue;
    const int row = (z * ny_ + y) * nx_;  // the row's first cell
    const int b0 = cell_start_[row + std::max(cx - 1, 0)], b1 = cell_start_[row + std::min(cx + 1, nx_ - 1) + 1];
    if (b0 == b1) continue;
    row_begin[rows] = b0;
    row_end[rows++] = b1;
  }
  for (int a = a0; a < a1; ++a) {
    test_range(a, a + 1, own_end);
    for (int k = 0; k < rows; ++k) test_range(a, row_begin[k], row_end[k]);
  }
}

void CellGrid::find_pairs(const std::vector<Vec3>& pos, const std::vector<double>& radius,
                          const std::vector<int>& body, double skin,
                          std::vector<std::pair<int, int>>& out) {
  // Every thread of a team calls this (outside a parallel region the constructs bind to a team
  // of one): one thread bins, the cells are shared out, each thread sorts what it found, and
  // one merges the sorted lists. The pairs are unique, so the result is the same sorted list
  // for any number of threads.
  const int n = static_cast<int>(pos.size());
  if (n < 2) {
#pragma omp single
    out.clear();
    return;
  }
  on_one_thread(failed_, [&] {
    bin(pos, radius, body, skin);
    found_.resize(static_cast<size_t>(omp_get_num_threads()));
    search_failed_ = false;
  });
  Found& f = found_[static_cast<size_t>(omp_get_thread_num())];
  std::vector<std::pair<int, int>>& mine = f.pairs;
  mine.clear();
  const int n_cells = nx_ * ny_ * nz_;
  bool failed = false;
#pragma omp for schedule(dynamic, 32) nowait
  for (int c = 0; c < n_cells; ++c) {
    if (failed) continue;
    try {
      search_cell(c, skin, mine);
    } catch (...) {  // out of memory: this thread stops, and after the barrier every thread throws
      failed = true;
    }
  }
  if (!failed) {
    try {
      sort_pairs(mine, n, f.scratch, f.start);
    } catch (...) {
      failed = true;
    }
  }
  if (failed) {
#pragma omp atomic write
    search_failed_ = true;
  }
#pragma omp barrier
  if (search_failed_) throw std::bad_alloc();
  on_one_thread(failed_, [&] {
    out.clear();
    if (found_.size() == 1) {
      out.swap(found_[0].pairs);
      return;
    }
    for (const Found& t : found_) {
      const auto& part = t.pairs;
      merged_.resize(out.size() + part.size());
      std::merge(out.begin(), out.end(), part.begin(), part.end(), merged_.begin());
      out.swap(merged_);
    }
  });
}

std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& pos,
                                                   const std::vector<double>& radius,
                                                   const std::vector<int>& body, double skin) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(pos.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (body[i] == body[j]) continue;
      const double cut = radius[i] + radius[j] + skin;
      if ((pos[i] - pos[j]).squaredNorm() < cut * cut) out.emplace_back(i, j);
    }
  }
  return out;
}

}  // namespace demcal::dem
