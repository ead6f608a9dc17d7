// demcal measure DUMP: the angle-of-repose measurement of a pile written by another engine.
#include <iostream>
#include <stdexcept>

#include "calibrate/io/lammps_dump.h"
#include "dem/errors.h"
#include "server/cli/commands.h"
#include "calibrate/io/result_files.h"

namespace demcal::cli {

int run_measure(const MeasureOptions& o) {
  dem::PileSpheres pile;
  try {
    pile = io::read_lammps_dump(o.dump_path);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  dem::ReposeSettings rs;
  rs.plate_z = o.plate_z_mm * 1e-3;
  rs.azimuths = o.azimuths;
  dem::ReposeMeasurement m;
  try {
    m = dem::measure_repose(pile, rs);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  nlohmann::json j = io::measurement_json(m);
  j["n_sub_spheres"] = pile.center.size();
  j["source"] = o.dump_path;
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace demcal::cli
