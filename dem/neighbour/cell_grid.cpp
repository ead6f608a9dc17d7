#include "dem/neighbour/cell_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace demcal::dem {

void CellGrid::find_pairs(const std::vector<Vec3>& pos, const std::vector<double>& radius,
                          const std::vector<int>& body, double skin,
                          std::vector<std::pair<int, int>>& out) {
  out.clear();
  const int n = static_cast<int>(pos.size());
  if (n < 2) return;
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
  const int nx = static_cast<int>(d.x()), ny = static_cast<int>(d.y()), nz = static_cast<int>(d.z());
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
  {
    // Fill cells in index order, so each cell lists its spheres ascending; a copy of each
    // sphere's centre, radius and body in that cell order lets the pair test below read
    // contiguous memory.
    std::vector<int>& cursor = cursor_;
    cursor.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (int i = 0; i < n; ++i) cell_items_[cursor[cell_of_[i]]++] = i;
    item_.resize(n);
    for (int a = 0; a < n; ++a) {
      const int i = cell_items_[a];
      item_[a] = {pos[i].x(), pos[i].y(), pos[i].z(), radius[i], body[i], i};
    }
  }

  // Half stencil: each cell against itself and its 13 "forward" neighbours, so every pair of
  // cells is visited once; the list is sorted afterwards to fix the contact order.
  static constexpr int kForward[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},  {-1, -1, 1},
                                          {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1},  {1, 0, 1},
                                          {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};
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
  for (int cz = 0; cz < nz; ++cz) {
    for (int cy = 0; cy < ny; ++cy) {
      for (int cx = 0; cx < nx; ++cx) {
        const int c = (cz * ny + cy) * nx + cx;
        const int a0 = cell_start_[c], a1 = cell_start_[c + 1];
        if (a0 == a1) continue;
        for (int a = a0; a < a1; ++a) test_range(a, a + 1, a1);
        for (const auto& o : kForward) {
          const int x = cx + o[0], y = cy + o[1], z = cz + o[2];
          if (x < 0 || x >= nx || y < 0 || y >= ny || z >= nz) continue;
          const int c2 = (z * ny + y) * nx + x;
          const int b0 = cell_start_[c2], b1 = cell_start_[c2 + 1];
          if (b0 == b1) continue;
          for (int a = a0; a < a1; ++a) test_range(a, b0, b1);
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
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
