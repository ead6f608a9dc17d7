// Wall-specific sliding friction: the seeds' static friction on one container material (tube
// or box walls and the bottom plate) differs from the declared value; one effect per material.
#include <set>

#include "calibrate/effects/effect.h"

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
  const std::string k = "maize-" + material;
  if (data.contains("interactions") && data["interactions"].contains(k) && data["interactions"][k].contains(key) &&
      data["interactions"][k][key].is_number()) {
    return data["interactions"][k][key].get<double>();
  }
  return fallback;
}

std::vector<Effect> wall_friction_effects(const nlohmann::json& data) {
  std::vector<Effect> out;
  for (const std::string& m : container_materials(data)) {
    const double declared = declared_wall_value(data, m, "static_friction", 0.3);
    Effect e;
    e.name = "wall_friction:" + m;
    e.description = "sliding friction of seeds on " + m + " (walls and plate) other than the declared " + std::to_string(declared).substr(0, 5);
    e.parameter = "static_friction_" + m;
    e.unit = "";
    e.off = declared;
    e.lo = 0.05;
    e.hi = 1.5;
    e.step = 0.2;
    e.verification = "rolling_slide";  // a sphere sliding then rolling on a wall: the wall friction law
    e.apply = [m](nlohmann::json& job, double mu) {
      for (nlohmann::json& w : job["interactions"]["walls"]) {
        if (w.value("material", "") == m) w["static_friction"] = mu;
      }
    };
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace demcal::calib
