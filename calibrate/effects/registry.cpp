// The registry of candidate effects: one line per kind (see effect.h).
#include "calibrate/effects/effect.h"
#include "dem/errors.h"

namespace demcal::calib {

std::vector<Effect> cohesion_effects(const nlohmann::json& data);
std::vector<Effect> wall_friction_effects(const nlohmann::json& data);
std::vector<Effect> wall_rolling_effects(const nlohmann::json& data);
std::vector<Effect> rolling_model_effects(const nlohmann::json& data);
std::vector<Effect> size_width_effects(const nlohmann::json& data);

namespace {

constexpr EffectFactory kRegistry[] = {
    cohesion_effects,       // moisture: simplified JKR surface energy between seeds and on walls
    wall_friction_effects,  // sliding friction of seeds on one container material
    wall_rolling_effects,   // rolling friction of seeds on one container material
    rolling_model_effects,  // the elastic-plastic spring-dashpot rolling model in place of the constant torque
    size_width_effects,     // a wider (or narrower) seed-size distribution than declared
};

}  // namespace

std::vector<Effect> effects_for(const nlohmann::json& data) {
  std::vector<Effect> out;
  for (EffectFactory f : kRegistry) {
    for (Effect& e : f(data)) out.push_back(std::move(e));
  }
  return out;
}

Effect find_effect(const nlohmann::json& data, const std::string& name, const std::string& field) {
  std::string known;
  for (Effect& e : effects_for(data)) {
    if (e.name == name) return e;
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw InputError(field, "unknown effect '" + name + "' (known for this data set: " + known + ")");
}

}  // namespace demcal::calib
