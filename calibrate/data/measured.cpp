// Reader of the interchange format (examples/paper/paper-maize-2020.json's schema). Only the
// `measured` list is interpreted here; `shapes`, `materials`, `interactions` and `containers`
// are kept in `raw` for the simulators that build DEM jobs from them. Each observable accepts
// either replicates (angle_deg_replicates, angle_x_deg_replicates, ...) or a mean with an
// optional std; angle (mean of the x and y views) is derived from x and y replicates when the
// experiment gives only those.
#include "calibrate/data/measured.h"

#include "calibrate/data/protocol.h"

#include <cmath>
#include <cstdint>
#include <fstream>

#include "dem/errors.h"

namespace demcal::calib {

using nlohmann::json;

double Observable::std_error(double fallback_std) const {
  const double s = std > 0 ? std : fallback_std;
  return s / std::sqrt(static_cast<double>(std::max(1, n)));
}

std::string species_code(const std::string& shape_name) {
  if (shape_name == "horse_tooth") return "HT";
  if (shape_name == "spherical_cone") return "SC";
  if (shape_name == "spherical") return "S";
  throw InputError("composition." + shape_name, "unknown shape (horse_tooth, spherical_cone, spherical)");
}

const Experiment& MeasuredDataSet::experiment(const std::string& id) const {
  for (const Experiment& e : experiments) {
    if (e.id == id) return e;
  }
  throw InputError("experiment", "no experiment '" + id + "' in " + source);
}

namespace {

std::vector<double> numbers(const json& j, const std::string& field) {
  if (!j.is_array()) throw InputError(field, "must be an array of numbers");
  std::vector<double> v;
  for (size_t k = 0; k < j.size(); ++k) {
    if (!j[k].is_number()) throw InputError(field + "[" + std::to_string(k) + "]", "must be a number");
    v.push_back(j[k].get<double>());
  }
  if (v.empty()) throw InputError(field, "must not be empty");
  return v;
}

Observable from_replicates(const std::vector<double>& v) {
  Observable o;
  o.replicates = v;
  o.n = static_cast<int>(v.size());
  double m = 0;
  for (double x : v) m += x;
  m /= o.n;
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  o.mean = m;
  o.std = o.n > 1 ? std::sqrt(ss / (o.n - 1)) : 0.0;
  return o;
}

double number(const json& j, const std::string& key, const std::string& field) {
  if (!j[key].is_number()) throw InputError(field + "." + key, "must be a number");
  return j[key].get<double>();
}

}  // namespace

MeasuredDataSet parse_measured_data(const json& doc, const std::string& source) {
  if (!doc.is_object()) throw InputError("(document)", "must be a JSON object");
  MeasuredDataSet ds;
  ds.source = source;
  ds.raw = doc;
  if (!doc.contains("measured")) throw InputError("measured", "is required");
  const json& list = doc["measured"];
  if (!list.is_array() || list.empty()) throw InputError("measured", "must be a non-empty array of experiments");
  for (const char* key : {"shapes", "materials", "interactions", "containers"}) {
    if (doc.contains(key) && !doc[key].is_object()) throw InputError(key, "must be a JSON object");
  }
  for (size_t k = 0; k < list.size(); ++k) {
    const std::string f = "measured[" + std::to_string(k) + "]";
    const json& m = list[k];
    if (!m.is_object()) throw InputError(f, "must be a JSON object");
    Experiment e;
    if (!m.contains("id") || !m["id"].is_string()) throw InputError(f + ".id", "is required (a string)");
    e.id = m["id"].get<std::string>();
    if (!m.contains("container") || !m["container"].is_string()) {
      throw InputError(f + ".container", "is required (a string)");
    }
    e.container = m["container"].get<std::string>();
    if (doc.contains("containers") && !doc["containers"].contains(e.container)) {
      throw InputError(f + ".container", "names no entry of 'containers' ('" + e.container + "')");
    }
    if (doc.contains("containers")) read_protocol(doc["containers"], e.container);  // checked here, used by the DEM
    if (!m.contains("composition") || !m["composition"].is_object() || m["composition"].empty()) {
      throw InputError(f + ".composition", "is required (shape name → seed count)");
    }
    for (auto it = m["composition"].begin(); it != m["composition"].end(); ++it) {
      const json& n = it.value();
      const bool whole = n.is_number_integer() &&
                         (n.is_number_unsigned() ? n.get<std::uint64_t>() <= 1000000000u
                                                 : n.get<std::int64_t>() > 0 && n.get<std::int64_t>() <= 1000000000);
      if (!whole || n.get<std::int64_t>() <= 0) {
        throw InputError(f + ".composition." + it.key(), "must be a positive whole number of seeds (at most 1e9)");
      }
      std::string code;
      try {
        code = species_code(it.key());
      } catch (const InputError&) {
        throw InputError(f + ".composition." + it.key(), "unknown shape (horse_tooth, spherical_cone, spherical)");
      }
      e.composition[code] = it.value().get<int>();
    }
    if (m.contains("role")) {
      if (!m["role"].is_string() || (m["role"] != "validation" && m["role"] != "calibration")) {
        throw InputError(f + ".role", "must be 'calibration' or 'validation'");
      }
      e.role = m["role"].get<std::string>();
    }
    if (m.contains("angle_deg_replicates")) {
      e.observed["angle"] = from_replicates(numbers(m["angle_deg_replicates"], f + ".angle_deg_replicates"));
    }
    if (m.contains("angle_x_deg_replicates")) {
      e.observed["angle_x"] = from_replicates(numbers(m["angle_x_deg_replicates"], f + ".angle_x_deg_replicates"));
    }
    if (m.contains("angle_y_deg_replicates")) {
      e.observed["angle_y"] = from_replicates(numbers(m["angle_y_deg_replicates"], f + ".angle_y_deg_replicates"));
    }
    if (!e.observed.count("angle") && e.observed.count("angle_x") && e.observed.count("angle_y")) {
      const auto& x = e.observed["angle_x"].replicates;
      const auto& y = e.observed["angle_y"].replicates;
      if (x.size() != y.size()) {
        throw InputError(f + ".angle_y_deg_replicates", "must have as many entries as angle_x_deg_replicates");
      }
      std::vector<double> mean_xy;
      for (size_t i = 0; i < x.size(); ++i) mean_xy.push_back(0.5 * (x[i] + y[i]));
      e.observed["angle"] = from_replicates(mean_xy);
    }
    if (!e.observed.count("angle") && m.contains("mean_deg")) {
      Observable o;
      o.mean = number(m, "mean_deg", f);
      o.std = m.contains("std_deg") ? number(m, "std_deg", f) : 0.0;
      o.n = 1;
      e.observed["angle"] = o;
    }
    if (!e.observed.count("angle")) {
      throw InputError(f, "needs an angle: angle_deg_replicates, angle_x/y_deg_replicates or mean_deg");
    }
    for (const std::string key : {"pile_height_mm", "pile_diameter_mm"}) {
      const std::string name = key.substr(0, key.size() - 3);
      if (m.contains(key + "_replicates")) {
        e.observed[name] = from_replicates(numbers(m[key + "_replicates"], f + "." + key + "_replicates"));
      } else if (m.contains(key)) {
        Observable o;
        o.mean = number(m, key, f);
        o.n = 1;
        e.observed[name] = o;
      }
    }
    for (const Experiment& prev : ds.experiments) {
      if (prev.id == e.id) throw InputError(f + ".id", "repeats the id '" + e.id + "'");
    }
    ds.experiments.push_back(std::move(e));
  }
  return ds;
}

MeasuredDataSet load_measured_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("data", "cannot open '" + path + "'");
  const json doc = json::parse(in, nullptr, false);
  if (doc.is_discarded()) throw InputError("data", "'" + path + "' is not valid JSON");
  return parse_measured_data(doc, path);
}

}  // namespace demcal::calib
