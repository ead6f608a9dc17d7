// The diagnose and synth job files (docs/diagnose.md lists every field).
//
// diagnose: a measured data set (interchange format), the declared model (one rolling-friction
// coefficient for all pairs, its start, bounds and step), which experiments are fitted and
// which held out, the observables, the candidate effects, replicates, the test's α, and the
// DEM profile.
// synth: a "measured" data set made by the DEM: experiments (container, composition), the
// true coefficient, optionally one hidden effect with its value, measurement noise, replicates.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>

#include "calibrate/data/measured.h"
#include "calibrate/diagnose/diagnose.h"
#include "calibrate/simulators/dem_simulator.h"

namespace demcal::io {

struct DiagnoseJob {
  std::string name;
  std::string data_path;        ///< resolved; "" when inline
  nlohmann::json data_inline;
  calib::DiagnoseSettings settings;
  calib::DemSettings dem;
  std::string cache_path;
};

/// Throws InputError{field, rule}; relative paths are taken from base_dir.
DiagnoseJob parse_diagnose_job(const nlohmann::json& doc, const std::string& base_dir = ".");
/// The data set, with every named experiment and candidate checked; throws InputError.
calib::MeasuredDataSet load_diagnose_data(const DiagnoseJob& job);

struct SynthJob {
  std::string name;
  nlohmann::json base;          ///< the data set whose shapes, materials, interactions, containers are used
  nlohmann::json experiments;   ///< [{id, container, composition, role}]
  double rolling_friction = 0.05;  ///< every pair (unit: dimensionless)
  std::string hidden_effect;    ///< "" = none
  double hidden_value = 0;
  std::map<std::string, double> noise;  ///< observable → std of the measurement noise (unit: deg, mm)
  int replicates = 4;           ///< measured piles per experiment
  std::uint64_t noise_seed = 1;
  calib::DemSettings dem;
  std::string cache_path;
};

SynthJob parse_synth_job(const nlohmann::json& doc, const std::string& base_dir = ".");
/// The data set document `synth` writes before its measurements are filled in (experiments
/// with placeholder angles): what the DEM simulator builds its jobs from.
nlohmann::json synth_skeleton(const SynthJob& job);

}  // namespace demcal::io
