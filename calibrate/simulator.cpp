// Pair names and observable look-up shared by every simulator and method.
//
// The three species of the maize model are ordered HT < SC < S, the order of the interchange
// format's pair list ("HT-HT", "SC-SC", "S-S", "HT-S", "SC-S", "HT-SC"): a pair is written with
// its species in that order, so "S-HT" and "HT-S" name one entry of the symmetric table. Any
// other species code is an input error, never a silently new pair.
#include "calibrate/simulator.h"

#include <array>

#include "dem/errors.h"

namespace demcal::calib {

namespace {

constexpr std::array<const char*, 3> kSpeciesOrder = {"HT", "SC", "S"};  // canonical order

int species_rank(const std::string& code) {
  for (std::size_t i = 0; i < kSpeciesOrder.size(); ++i)
    if (code == kSpeciesOrder[i]) return static_cast<int>(i);
  throw InputError("pair", "unknown species '" + code + "' (one of HT, SC, S)");
}

}  // namespace

const std::vector<std::string>& pair_names() {
  static const std::vector<std::string> names = {"HT-HT", "SC-SC", "S-S", "HT-S", "SC-S", "HT-SC"};
  return names;
}

std::string canonical_pair(const std::string& a, const std::string& b) {
  const int ra = species_rank(a), rb = species_rank(b);
  return ra <= rb ? a + "-" + b : b + "-" + a;
}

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
