// Wall-specific sliding friction: the seeds' static friction on one container material (tube
// or box walls and the bottom plate) differs from the declared value; one effect per material.
#include <set>

#include "calibrate/data/measured.h"
#include "calibrate/effects/effect.h"
#include "calibrate/io/simulate_job.h"

namespace demcal::calib {

std::set<std::string> container_materials(const nlohmann::json& data) {
  std::set<std::string> materials;
  if (data.contains("containers") && data["containers"].is_object()) {
    for (const auto& [id, c] : data["containers"].items()) {
      if (c.is_object() && c.contains("material") && c["material"].is_string()) materials.insert(c["material"].get<std::string>());
    }
  }
  return materials;
}

double declared_wall_value(const nlohmann::json& data, const std::string& material, const std::string& key,
                           double fallback) {
  // The seeds' material from the data set (its first species'; the paper's species share one).
  const std::vector<Species> species = data_species(data);
  if (species.empty() || species.front().material.empty()) return fallback;
  const std::string seeds = species.front().material;
  const std::string k = interaction_key(data.contains("interactions") ? data["interactions"] : nlohmann::json(), seeds, material);
  if (data.contains("interactions") && data["interactions"].contains(k) && data["interactions"][k].contains(key) &&
      data["interactions"][k][key].is_number()) {
    return data["interactions"][k][key].get<double>();
  }
  return fallback;
}

std::vector<Effect> per_wall_material(const nlohmann::json& data, const std::string& key, const std::string& path,
                                      double fallback, const Effect& pattern, const std::string& words) {
  std::vector<Effect> out;
  for (const std::string& m : container_materials(data)) {
    const double declared = declared_wall_value(data, m, key, fallback);
    Effect e = pattern;
    e.name = pattern.name + ":" + m;
    e.description = words + m + " (walls and plate) other than the declared " + std::to_string(declared).substr(0, 5);
    e.parameter = key + "_" + m;
    e.off = declared;
    e.apply = [m, path](io::SimulateJob& job, double value) {
      io::set_parameter(job, "interactions.*-" + m + "." + path, value);
    };
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<Effect> wall_friction_effects(const EffectContext& context) {
  Effect pattern;
  pattern.name = "wall_friction";
  pattern.lo = 0.05;
  pattern.hi = 1.5;
  pattern.step = 0.2;
  pattern.verification = "rolling_slide";  // a sphere sliding then rolling on a wall: the wall friction law
  return per_wall_material(context.data, "static_friction", "tangential.mu_s", 0.3, pattern, "sliding friction of seeds on ");
}

}  // namespace demcal::calib
