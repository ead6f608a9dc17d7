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

namespace {

// The default species table: the interchange format's shape names (the paper's data set names no
// code, builder or material) with their codes and template builders, in canonical order. The one
// place these names are written outside the shape library and the examples.
struct DefaultSpecies {
  const char* shape;
  const char* code;
  const char* builder;
};
constexpr DefaultSpecies kDefaultSpecies[] = {
    {"horse_tooth", "HT", "horse_tooth"}, {"spherical_cone", "SC", "spherical_cone"}, {"spherical", "S", "sphere"}};

std::string string_key(const json& entry, const char* key, const std::string& field, const std::string& fallback) {
  if (!entry.contains(key)) return fallback;
  if (!entry[key].is_string() || entry[key].get<std::string>().empty()) {
    throw InputError(field + "." + key, "must be a non-empty string");
  }
  return entry[key].get<std::string>();
}

/// The material seeds touch seeds with: the one material m of `materials` with an entry
/// "m-m" in `interactions` ("" when there is not exactly one).
std::string self_interaction_material(const json& doc) {
  if (!doc.contains("materials") || !doc["materials"].is_object() || !doc.contains("interactions") ||
      !doc["interactions"].is_object()) {
    return "";
  }
  std::string found;
  for (const auto& [m, _] : doc["materials"].items()) {
    if (!doc["interactions"].contains(m + "-" + m)) continue;
    if (!found.empty()) return "";
    found = m;
  }
  return found;
}

}  // namespace

std::vector<Species> data_species(const json& doc) {
  std::vector<Species> out;
  const std::string material = self_interaction_material(doc);
  if (!doc.contains("shapes") || !doc["shapes"].is_object()) {
    for (const DefaultSpecies& d : kDefaultSpecies) out.push_back({d.shape, d.code, d.builder, material});
    return out;
  }
  const json& shapes = doc["shapes"];
  std::vector<Species> others;
  for (const DefaultSpecies& d : kDefaultSpecies) {
    if (shapes.contains(d.shape)) out.push_back({d.shape, d.code, d.builder, material});
  }
  for (const auto& [name, entry] : shapes.items()) {
    const std::string f = "shapes." + name;
    if (!entry.is_object()) throw InputError(f, "must be a JSON object");
    Species* sp = nullptr;
    for (Species& s : out) sp = s.shape == name ? &s : sp;
    if (!sp) {
      others.push_back({name, name, "", material});
      sp = &others.back();
    }
    sp->code = string_key(entry, "code", f, sp->code);
    sp->builder = string_key(entry, "template", f, sp->builder);
    sp->material = string_key(entry, "material", f, sp->material);
    if (sp->code.find('-') != std::string::npos || sp->code.find('+') != std::string::npos) {
      throw InputError(f + ".code", "must not contain '-' or '+' (pair and experiment names use them)");
    }
  }
  out.insert(out.end(), others.begin(), others.end());
  for (size_t i = 0; i < out.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (out[i].code == out[j].code) {
        throw InputError("shapes." + out[i].shape + ".code", "repeats the code '" + out[i].code + "' of shapes." + out[j].shape);
      }
    }
  }
  return out;
}

std::string interaction_key(const json& interactions, const std::string& a, const std::string& b) {
  if (interactions.is_object() && !interactions.contains(a + "-" + b) && interactions.contains(b + "-" + a)) return b + "-" + a;
  return a + "-" + b;
}

const std::vector<Species>& default_species() {
  static const std::vector<Species> table = [] {
    std::vector<Species> t;
    for (const DefaultSpecies& d : kDefaultSpecies) t.push_back({d.shape, d.code, d.builder, ""});
    return t;
  }();
  return table;
}

std::vector<std::string> pair_names_of(const std::vector<Species>& species) {
  std::vector<std::string> names;
  for (const Species& s : species) names.push_back(s.code + "-" + s.code);
  for (size_t b = species.size(); b-- > 1;) {
    for (size_t a = 0; a < b; ++a) names.push_back(species[a].code + "-" + species[b].code);
  }
  return names;
}

std::string canonical_pair_of(const std::vector<Species>& species, const std::string& a, const std::string& b) {
  auto rank = [&](const std::string& code) {
    for (size_t i = 0; i < species.size(); ++i) {
      if (species[i].code == code) return i;
    }
    std::string known;
    for (const Species& s : species) known += (known.empty() ? "" : ", ") + s.code;
    throw InputError("pair", "unknown species '" + code + "' (one of " + known + ")");
  };
  return rank(a) <= rank(b) ? a + "-" + b : b + "-" + a;
}

const Species& MeasuredDataSet::species_by_code(const std::string& code) const {
  for (const Species& s : species) {
    if (s.code == code) return s;
  }
  throw InputError("species", "no species '" + code + "' in " + source);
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
  ds.species = data_species(doc);
  std::string shape_list;
  for (const Species& sp : ds.species) shape_list += (shape_list.empty() ? "" : ", ") + sp.shape;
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
      const Species* sp = nullptr;
      for (const Species& x : ds.species) sp = x.shape == it.key() ? &x : sp;
      if (!sp) throw InputError(f + ".composition." + it.key(), "unknown shape (the data set's shapes: " + shape_list + ")");
      e.composition[sp->code] = it.value().get<int>();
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
