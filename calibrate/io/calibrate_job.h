// The calibrate job file: which data set, method, solver, simulator and numerics
// (docs/calibration.md lists every field; examples/calibrate/ holds ready jobs).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "calibrate/calibration.h"
#include "calibrate/simulators/dem_simulator.h"

namespace demcal::io {

struct CalibrateJob {
  std::string name;
  std::string data_path;            ///< measured data set (interchange format), resolved; "" when inline
  nlohmann::json data_inline;       ///< the data set given in the job itself (null when a path)
  std::string simulator = "dem";    ///< dem | replay
  std::string cache_path;           ///< SQLite file of the evaluation cache ("" = none)
  calib::CalibrationSettings settings;
  calib::DemSettings dem;
};

/// Throws InputError{field, rule}; relative paths are taken from base_dir.
CalibrateJob parse_calibrate_job(const nlohmann::json& doc, const std::string& base_dir = ".");

/// The `dem` object of calibrate, diagnose and synth jobs (stiffness and count scales, seeds,
/// rolling model, workers); throws InputError naming "dem.<field>".
calib::DemSettings parse_dem_settings(const nlohmann::json& dem);

/// The job's measured data set (from its file or inline), with every `validate` experiment
/// checked to exist; throws InputError.
calib::MeasuredDataSet load_job_data(const CalibrateJob& job);

}  // namespace demcal::io
