// The registry of candidate effects: one line per kind (see effect.h).
#include "calibrate/effects/effect.h"
#include "dem/errors.h"

namespace demcal::calib {

std::vector<Effect> cohesion_effects(const EffectContext& context);
std::vector<Effect> wall_friction_effects(const EffectContext& context);
std::vector<Effect> wall_rolling_effects(const EffectContext& context);
std::vector<Effect> rolling_model_effects(const EffectContext& context);
std::vector<Effect> size_width_effects(const EffectContext& context);
std::vector<Effect> seed_friction_effects(const EffectContext& context);
std::vector<Effect> restitution_effects(const EffectContext& context);
std::vector<Effect> stiffness_effects(const EffectContext& context);
std::vector<Effect> clump_resolution_effects(const EffectContext& context);

namespace {

constexpr EffectFactory kRegistry[] = {
    cohesion_effects,          // moisture: simplified JKR surface energy between seeds, and per wall material
    wall_friction_effects,     // sliding friction of seeds on one container material
    wall_rolling_effects,      // rolling friction of seeds on one container material
    rolling_model_effects,     // another rolling row of the contact table in place of the declared one
    size_width_effects,        // a wider (or narrower) seed-size distribution than declared
    seed_friction_effects,     // sliding friction between seeds other than the declared
    restitution_effects,       // restitution between seeds, and per wall material
    stiffness_effects,         // another stiffness scale than the runs' (transfer to full stiffness)
    clump_resolution_effects,  // sub-sphere count of each multi-sphere shape (surface smoothness)
};

}  // namespace

std::vector<Effect> effects_for(const nlohmann::json& data, const std::string& rolling_model, double stiffness_scale) {
  const EffectContext context{data, rolling_model, stiffness_scale};
  std::vector<Effect> out;
  for (EffectFactory f : kRegistry) {
    for (Effect& e : f(context)) out.push_back(std::move(e));
  }
  return out;
}

Effect find_effect(const nlohmann::json& data, const std::string& name, const std::string& field,
                   const std::string& rolling_model, double stiffness_scale) {
  std::string known;
  for (Effect& e : effects_for(data, rolling_model, stiffness_scale)) {
    if (e.name == name) return e;
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw InputError(field, "unknown effect '" + name + "' (known for this data set: " + known + ")");
}

}  // namespace demcal::calib
