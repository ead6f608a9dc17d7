// Helpers shared by the effect files (effect.h): the data set's containers and declared values,
// and the two ways an interaction effect reaches the job — every seed-seed pair, or the seeds'
// entries against one wall material.
#include <algorithm>
#include <set>

#include "calibrate/data/measured.h"
#include "calibrate/effects/effect.h"
#include "calibrate/io/simulate_job.h"

namespace demcal::calib {

namespace {

/// The description's rendering of a declared value (five characters, "0.200").
std::string short_number(double v) { return std::to_string(v).substr(0, 5); }

}  // namespace

std::set<std::string> container_materials(const nlohmann::json& data) {
  std::set<std::string> materials;
  if (data.contains("containers") && data["containers"].is_object()) {
    for (const auto& [id, c] : data["containers"].items()) {
      if (c.is_object() && c.contains("material") && c["material"].is_string()) materials.insert(c["material"].get<std::string>());
    }
  }
  return materials;
}

std::string seed_entry(const nlohmann::json& data, const std::string& other) {
  // The seeds' material from the data set (its first species'; the species of a data set share one).
  const std::vector<Species> species = data_species(data);
  if (species.empty() || species.front().material.empty()) return "";
  const std::string& seeds = species.front().material;
  return interaction_key(data.contains("interactions") ? data["interactions"] : nlohmann::json(), seeds,
                         other.empty() ? seeds : other);
}

double declared_value(const nlohmann::json& data, const std::string& entry, const std::string& key, double fallback) {
  if (data.contains("interactions") && data["interactions"].contains(entry) && data["interactions"][entry].contains(key) &&
      data["interactions"][entry][key].is_number()) {
    return data["interactions"][entry][key].get<double>();
  }
  return fallback;
}

void set_on_seed_pairs(io::SimulateJob& job, const std::string& kind_dot_param, double value) {
  const std::vector<std::string> names = job.species_names();
  for (size_t a = 0; a < names.size(); ++a) {
    for (size_t b = a; b < names.size(); ++b) {
      io::set_parameter(job, "interactions." + names[a] + "-" + names[b] + "." + kind_dot_param, value);
    }
  }
}

Effect seed_pair_effect(const nlohmann::json& data, const std::string& key, const std::string& path, double fallback,
                        const Effect& pattern) {
  Effect e = pattern;
  if (e.parameter.empty()) e.parameter = key + "_seeds";
  e.off = declared_value(data, seed_entry(data, ""), key, fallback);
  e.lo = std::min(e.lo, e.off);
  e.hi = std::max(e.hi, e.off);
  e.apply = [path](io::SimulateJob& job, double value) { set_on_seed_pairs(job, path, value); };
  return e;
}

std::vector<Effect> per_wall_material(const nlohmann::json& data, const std::string& key, const std::string& path,
                                      double fallback, const Effect& pattern, const std::string& words) {
  std::vector<Effect> out;
  for (const std::string& m : container_materials(data)) {
    const double declared = declared_value(data, seed_entry(data, m), key, fallback);
    Effect e = pattern;
    e.name = pattern.name + ":" + m;
    e.description = words + m + " (walls and plate) other than the declared " + short_number(declared);
    e.parameter = key + "_" + m;
    e.off = declared;
    e.lo = std::min(e.lo, declared);
    e.hi = std::max(e.hi, declared);
    e.apply = [m, path](io::SimulateJob& job, double value) {
      io::set_parameter(job, "interactions.*-" + m + "." + path, value);
    };
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace demcal::calib
