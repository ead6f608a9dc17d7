#include "calibrate/io/lammps_dump.h"

#include <fstream>
#include <sstream>
#include <vector>

#include "dem/errors.h"

namespace demcal::io {

dem::PileSpheres read_lammps_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the dump file");
  dem::PileSpheres pile;
  std::string line;
  int cx = -1, cy = -1, cz = -1, cr = -1, cm = -1;  // column of x, y, z, radius, molecule (body)
  double r_factor = 1.0;
  bool reading = false;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM:", 0) == 0) {
      reading = false;
      if (line.rfind("ITEM: ATOMS", 0) == 0) {
        std::istringstream ss(line.substr(11));
        std::string col;
        std::vector<std::string> cols;
        while (ss >> col) cols.push_back(col);
        cx = cy = cz = cr = cm = -1;
        for (int k = 0; k < static_cast<int>(cols.size()); ++k) {
          if (cols[k] == "x") cx = k;
          if (cols[k] == "y") cy = k;
          if (cols[k] == "z") cz = k;
          if (cols[k] == "mol") cm = k;
          if (cols[k] == "radius") cr = k, r_factor = 1.0;
          if (cols[k] == "diameter") cr = k, r_factor = 0.5;
        }
        if (cx < 0 || cy < 0 || cz < 0 || cr < 0) {
          throw InputError(path, "ITEM: ATOMS needs x y z and radius or diameter columns");
        }
        pile = dem::PileSpheres{};  // keep only the last snapshot
        reading = true;
      }
      continue;
    }
    if (!reading) continue;
    std::istringstream ss(line);
    std::vector<double> v;
    double d;
    while (ss >> d) v.push_back(d);
    if (v.empty()) continue;
    const int need = std::max(std::max(cx, cy), std::max(cz, cr));
    if (static_cast<int>(v.size()) <= need) throw InputError(path, "short ATOMS line: " + line);
    pile.center.emplace_back(v[cx], v[cy], v[cz]);
    pile.radius.push_back(r_factor * v[cr]);
    pile.body.push_back(cm >= 0 ? static_cast<int>(v[cm]) : static_cast<int>(pile.body.size()));
  }
  if (pile.center.empty()) throw InputError(path, "no ITEM: ATOMS snapshot");
  return pile;
}

}  // namespace demcal::io
