// Candidate effects: physics the declared model may lack, each a DEM sub-model that can be
// switched on in a simulate job, with at most one parameter, its bounds, the value at which
// the effect is absent, and the `demcal verify` checks of the sub-model behind it.
//
// The closing loop (calibrate/diagnose) asks the registry for every effect that applies to a
// data set, measures each one's signature on the observables, and ranks them. `demcal synth`
// uses the same code to hide an effect in synthetic "measured" data. Adding an effect is adding
// one file here (a factory returning its instances for a data set) and one line in registry.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <set>
#include <string>
#include <vector>

namespace demcal::io {
struct SimulateJob;
}

namespace demcal::calib {

struct Effect {
  std::string name;          ///< unique, e.g. "cohesion", "wall_friction:organic_glass"
  std::string description;   ///< one line for reports
  std::string parameter;     ///< e.g. "cohesion_energy_density_j_m3"; "" for a switch (another sub-model)
  std::string unit;          ///< of the parameter
  double off = 0;            ///< parameter value at which the effect is absent (declared model)
  double lo = 0, hi = 0;     ///< bounds of the parameter
  double step = 0;           ///< finite-difference step for its sensitivity (unit: the parameter's)
  std::string verification;  ///< `demcal verify --filter` text of the checks behind the sub-model
  /// Switches the effect on in a simulate job (built by DemSimulator::job_for) at `value`
  /// (a switch ignores the value), through the job's typed fields and parameter paths.
  std::function<void(io::SimulateJob& job, double value)> apply;
  bool is_switch() const { return parameter.empty(); }
};

/// What the effects of a data set are measured against: the data set (raw interchange
/// document), the declared model's rolling row and the stiffness scale its runs use.
struct EffectContext {
  const nlohmann::json& data;
  std::string rolling_model = "cdt";
  double stiffness_scale = 1.0;  ///< the runs' factor on the seeds' shear modulus (unit: dimensionless)
};

/// Makes the instances of one kind of effect for a data set: none, one, or one per container
/// material (or per alternative row of the contact table).
using EffectFactory = std::vector<Effect> (*)(const EffectContext& context);

/// Every effect that applies to the data set, in registry order. `stiffness_scale` is the one
/// the runs use (DemSettings::stiffness_scale): the stiffness effect is absent there.
std::vector<Effect> effects_for(const nlohmann::json& data, const std::string& rolling_model = "cdt",
                                double stiffness_scale = 1.0);
/// The named effect; throws InputError{field, ...} listing the known names.
Effect find_effect(const nlohmann::json& data, const std::string& name, const std::string& field = "effect",
                   const std::string& rolling_model = "cdt", double stiffness_scale = 1.0);

// --- helpers for effect files (common.cpp) ------------------------------------------------------

/// The materials of the data set's containers.
std::set<std::string> container_materials(const nlohmann::json& data);
/// The data set's interaction entry of its seeds' material with `other` (a wall material, or ""
/// for the seeds themselves), as calib::interaction_key finds it; "" when the data set names no
/// seed material.
std::string seed_entry(const nlohmann::json& data, const std::string& other);
/// The declared value `key` ("static_friction", "restitution", …) of the data set's interaction
/// entry `entry` (seed_entry); `fallback` when it gives no number.
double declared_value(const nlohmann::json& data, const std::string& entry, const std::string& key,
                      double fallback);
/// Sets the contact parameter `kind_dot_param` ("tangential.mu_s") on every seed-seed pair of
/// the job, each pair once (the table is symmetric); the seeds' wall entries keep theirs.
void set_on_seed_pairs(io::SimulateJob& job, const std::string& kind_dot_param, double value);
/// One effect that sets `path` (e.g. "damping.restitution") on every seed-seed pair: parameter
/// "<key>_seeds" unless `pattern` names one, absent at the declared seed-seed `key` (else
/// `fallback`); name, description, bounds (widened to hold the declared value), step and checks
/// from `pattern`.
Effect seed_pair_effect(const nlohmann::json& data, const std::string& key, const std::string& path, double fallback,
                        const Effect& pattern);
/// One effect per container material that sets the seeds' wall value `key` on that material's
/// walls and plate through the parameter path interactions.*-<material>.<path> (`path` e.g.
/// "tangential.mu_s"): named "<pattern.name>:<material>", parameter "<key>_<material>", absent
/// at the declared seed-<material> value (else `fallback`); bounds (widened to hold the
/// declared value), step and checks from `pattern`; `words` starts the description ("sliding
/// friction of seeds on ").
std::vector<Effect> per_wall_material(const nlohmann::json& data, const std::string& key, const std::string& path,
                                      double fallback, const Effect& pattern, const std::string& words);

}  // namespace demcal::calib
