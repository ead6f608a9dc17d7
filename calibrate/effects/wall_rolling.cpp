// Wall-specific rolling friction: the seeds' rolling friction on one container material (tube or
// box walls and the bottom plate) differs from the declared value; one effect per material.
// Rolling on the plate decides how far the pile's outer seeds run out.
#include <set>

#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> wall_rolling_effects(const nlohmann::json& data) {
  std::vector<Effect> out;
  for (const std::string& m : container_materials(data)) {
    const double declared = declared_wall_value(data, m, "rolling_friction", 0.05);
    Effect e;
    e.name = "wall_rolling:" + m;
    e.description = "rolling friction of seeds on " + m + " (walls and plate) other than the declared " +
                    std::to_string(declared).substr(0, 5);
    e.parameter = "rolling_friction_" + m;
    e.unit = "";
    e.off = declared;
    e.lo = 0.0;
    e.hi = 0.6;
    e.step = 0.1;
    e.verification = "rolling_stop";  // a sphere rolling to rest on a wall under constant rolling torque
    e.apply = [m](nlohmann::json& job, double mu_r) {
      for (nlohmann::json& w : job["interactions"]["walls"]) {
        if (w.value("material", "") == m) w["rolling_friction"] = mu_r;
      }
    };
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace demcal::calib
