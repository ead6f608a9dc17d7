// Reading final states written by LAMMPS/LIGGGHTS `dump custom` (ITEM: ATOMS with at least
// x y z and radius or diameter, SI units), so that piles from other engines are measured by
// exactly the same rule as demcal's own.
#pragma once

#include <string>

#include "dem/measure/repose.h"

namespace demcal::io {

/// The last snapshot of the dump file as spheres (each its own body). Throws InputError.
dem::PileSpheres read_lammps_dump(const std::string& path);

}  // namespace demcal::io
