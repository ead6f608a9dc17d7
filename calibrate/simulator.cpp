// Pair names and observable look-up shared by every simulator and method.
//
// The global pair table is the default species table of the data layer (calibrate/data/
// measured.h, default_species()): the names a calibration job's pair keys are checked against
// before any data set is read. A pair is written with its species in the table's order, so
// "S-HT" and "HT-S" name one entry of the symmetric table; any other species code is an input
// error, never a silently new pair. Code that holds a data set asks the data set instead
// (MeasuredDataSet::pair_names, canonical_pair), whose species come from its own `shapes`.
#include "calibrate/simulator.h"

#include "calibrate/data/measured.h"
#include "dem/errors.h"

namespace demcal::calib {

const std::vector<std::string>& pair_names() {
  static const std::vector<std::string> names = pair_names_of(default_species());
  return names;
}

std::string canonical_pair(const std::string& a, const std::string& b) { return canonical_pair_of(default_species(), a, b); }

double Observation::get(const std::string& observable) const {
  if (observable == "angle") return angle;
  if (observable == "angle_xy") return angle_xy;
  if (observable == "angle_x") return angle_x;
  if (observable == "angle_y") return angle_y;
  if (observable == "pile_height") return pile_height;
  if (observable == "pile_diameter") return pile_diameter;
  throw InputError("observable",
                   "unknown observable '" + observable + "' (angle, angle_xy, angle_x, angle_y, pile_height, pile_diameter)");
}

}  // namespace demcal::calib
