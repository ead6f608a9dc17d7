// The other rolling-resistance model: elastic-plastic spring-dashpot (EPSD) in place of the
// constant directional torque (CDT), same coefficients. A switch: no parameter of its own.
#include "calibrate/effects/effect.h"

namespace demcal::calib {

std::vector<Effect> rolling_model_effects(const nlohmann::json&) {
  Effect e;
  e.name = "rolling_model:epsd";
  e.description = "elastic-plastic spring-dashpot rolling resistance in place of the constant torque";
  e.verification = "rolling";
  e.apply = [](nlohmann::json& job, double) { job["interactions"]["rolling_model"] = "epsd"; };
  return {e};
}

}  // namespace demcal::calib
