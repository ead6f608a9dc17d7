// The lab's protocol of an angle-of-repose test, as data: how long the seeds settle before the
// lift, how fast the tube (or baffle) is lifted and where the lift ends, and how long the pile
// rests before it is measured — or that it is measured "when at rest", with the threshold that
// means. A data set states it per container under `containers.<name>.protocol`:
//
//   "protocol": { "settle_s": 1.0, "lift_speed_mm_s": 20, "lift_end_mm": 150,
//                 "rest_s": 5 }                                   // a fixed wait, or
//   "protocol": { "lift_speed_mm_s": 20,
//                 "rest_until": { "speed_mm_s": 5, "window_s": 0.1 } }  // until at rest
//
// Every field is optional; an absent one keeps the simulation's default (the settle rule
// "slower than 20 mm/s after 0.2 s, at most 1 s", a lift to one particle diameter above the
// pile, rest "every seed slower than 5 mm/s for 0.1 s"), and the report says which values came
// from the data set and which are defaults. The containers-wide `lift_speed_mm_s` of older data
// sets is read as every container's lift speed.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace demcal::dem {
struct ReposeTestDef;
}

namespace demcal::calib {

struct Protocol {
  std::optional<double> settle_s;     ///< fixed settling time before the lift (unit: s)
  std::optional<double> lift_speed;   ///< (unit: m/s)
  std::optional<double> lift_end;     ///< rim (edge) height above the plate at the end of the lift (unit: m)
  std::optional<double> rest_s;       ///< fixed wait after the lift before measuring (unit: s)
  std::optional<double> rest_speed;   ///< "at rest": every seed slower than this (unit: m/s)
  std::optional<double> rest_window;  ///< ... for this long (unit: s)
  bool rest_until = false;            ///< the data set says "measured when at rest" (rest_until given)
};

/// Reads the protocol of one container; `containers` is the data set's containers object.
/// Throws InputError naming the field (containers.<name>.protocol.<key>).
Protocol read_protocol(const nlohmann::json& containers, const std::string& container);

/// Sets the scenario's fields that the protocol states; the others keep their values.
void apply_protocol(const Protocol& p, dem::ReposeTestDef& def);

/// The protocol a scenario follows, field by field with its value (mm, s) and where it came
/// from ("data set" or "default"), as the reports print it.
nlohmann::json describe_protocol(const Protocol& p, const dem::ReposeTestDef& def);
/// One line of it for report.md.
std::string protocol_line(const nlohmann::json& described);

}  // namespace demcal::calib
