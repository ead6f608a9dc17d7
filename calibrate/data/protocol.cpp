#include "calibrate/data/protocol.h"

#include <sstream>

#include "calibrate/io/json_reader.h"
#include "dem/errors.h"
#include "dem/scenarios/repose_test.h"

namespace demcal::calib {

using nlohmann::json;

namespace {

constexpr double kMm = 1e-3;  // m per mm

std::optional<double> positive_or_none(io::JsonReader& r, const std::string& key, double unit) {
  if (!r.optional_value(key)) return std::nullopt;
  return r.positive(key, r.number(key)) * unit;
}

}  // namespace

Protocol read_protocol(const json& containers, const std::string& container) {
  Protocol p;
  if (!containers.is_object()) return p;
  if (containers.contains("lift_speed_mm_s")) {
    io::JsonReader all(containers, "containers");
    p.lift_speed = all.positive("lift_speed_mm_s", all.number("lift_speed_mm_s")) * kMm;
  }
  if (!containers.contains(container) || !containers[container].is_object() ||
      !containers[container].contains("protocol")) {
    return p;
  }
  const std::string f = "containers." + container + ".protocol";
  io::JsonReader r(containers[container]["protocol"], f);
  p.settle_s = positive_or_none(r, "settle_s", 1.0);
  if (auto v = positive_or_none(r, "lift_speed_mm_s", kMm)) p.lift_speed = v;
  p.lift_end = positive_or_none(r, "lift_end_mm", kMm);
  p.rest_s = positive_or_none(r, "rest_s", 1.0);
  if (const json* until = r.optional_value("rest_until")) {
    if (p.rest_s) throw InputError(f + ".rest_until", "give either rest_s (a fixed wait) or rest_until, not both");
    p.rest_until = true;
    io::JsonReader u(*until, f + ".rest_until");
    p.rest_speed = positive_or_none(u, "speed_mm_s", kMm);
    p.rest_window = positive_or_none(u, "window_s", 1.0);
    u.finish();
  }
  r.finish();
  return p;
}

void apply_protocol(const Protocol& p, dem::ReposeTestDef& def) {
  if (p.settle_s) def.settle_min_s = def.settle_max_s = *p.settle_s;
  if (p.lift_speed) def.lift_speed = *p.lift_speed;
  if (p.lift_end) def.lift_end_height = *p.lift_end;
  if (p.rest_s) def.rest_time_s = *p.rest_s;
  if (p.rest_speed) def.rest_speed = *p.rest_speed;
  if (p.rest_window) def.rest_window_s = *p.rest_window;
}

json describe_protocol(const Protocol& p, const dem::ReposeTestDef& def) {
  auto source = [](bool stated) { return stated ? "data set" : "default"; };
  json d;
  if (p.settle_s) {
    d["settle"] = {{"rule", "fixed time"}, {"s", *p.settle_s}, {"source", source(true)}};
  } else {
    d["settle"] = {{"rule", "until every seed is slower than the speed after the minimum time, at most the maximum"},
                   {"speed_mm_s", def.settle_speed / kMm}, {"min_s", def.settle_min_s}, {"max_s", def.settle_max_s},
                   {"source", source(false)}};
  }
  d["lift_speed_mm_s"] = {{"value", def.lift_speed / kMm}, {"source", source(p.lift_speed.has_value())}};
  if (def.lift_end_height > 0) {
    d["lift_end"] = {{"rule", "rim height"}, {"mm", def.lift_end_height / kMm}, {"source", source(p.lift_end.has_value())}};
  } else {
    d["lift_end"] = {{"rule", "one particle diameter above the highest seed"}, {"source", source(false)}};
  }
  if (def.rest_time_s > 0) {
    d["rest"] = {{"rule", "fixed wait"}, {"s", def.rest_time_s}, {"source", source(p.rest_s.has_value())}};
  } else {
    d["rest"] = {{"rule", "until at rest"}, {"speed_mm_s", def.rest_speed / kMm}, {"window_s", def.rest_window_s},
                 {"thresholds", source(p.rest_speed.has_value() || p.rest_window.has_value())},
                 {"source", source(p.rest_until)}};
  }
  return d;
}

std::string protocol_line(const json& d) {
  std::ostringstream s;
  const json& settle = d["settle"];
  if (settle["rule"] == "fixed time") {
    s << "settle " << settle["s"].get<double>() << " s";
  } else {
    s << "settle until slower than " << settle["speed_mm_s"].get<double>() << " mm/s (" << settle["min_s"].get<double>()
      << "–" << settle["max_s"].get<double>() << " s)";
  }
  s << " [" << settle["source"].get<std::string>() << "]; lift at " << d["lift_speed_mm_s"]["value"].get<double>()
    << " mm/s [" << d["lift_speed_mm_s"]["source"].get<std::string>() << "] ";
  const json& end = d["lift_end"];
  if (end["rule"] == "rim height") {
    s << "to a rim height of " << end["mm"].get<double>() << " mm";
  } else {
    s << "to one particle diameter above the pile";
  }
  s << " [" << end["source"].get<std::string>() << "]; measure ";
  const json& rest = d["rest"];
  if (rest["rule"] == "fixed wait") {
    s << rest["s"].get<double>() << " s after the lift";
  } else {
    s << "when at rest (every seed slower than " << rest["speed_mm_s"].get<double>() << " mm/s for "
      << rest["window_s"].get<double>() << " s [" << rest["thresholds"].get<std::string>() << "])";
  }
  s << " [" << rest["source"].get<std::string>() << "]";
  return s.str();
}

}  // namespace demcal::calib
