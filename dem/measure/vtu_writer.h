// VTK XML UnstructuredGrid (.vtu, ASCII) snapshots of sphere centres for ParaView.
//
// Each sphere becomes one point and one vertex cell; its radius, owning particle, species and
// velocity are point data, so ParaView's Glyph filter (sphere glyph, scale by "radius", scale
// factor 2 for diameter) draws the packing as it is.
#pragma once

#include <string>
#include <vector>

#include "dem/math.h"

namespace demcal::dem {

struct VtuPoints {
  std::vector<Vec3> position;  ///< sphere centres (unit: m)
  std::vector<double> radius;  ///< sphere radii (unit: m)
  std::vector<int> body;       ///< owning particle index
  std::vector<int> species;    ///< species index
  std::vector<Vec3> velocity;  ///< sphere centre velocity (unit: m/s)
};

/// Writes points as a .vtu file. radius must match position in size; body, species and
/// velocity must either match it or be empty, and an empty one is left out of the file.
/// Throws std::invalid_argument on mismatched sizes and std::runtime_error naming the path
/// when the file cannot be written. The file is written beside the target and renamed onto
/// it, so a reader never sees a partly written snapshot.
void write_vtu(const std::string& path, const VtuPoints& points);

}  // namespace demcal::dem
