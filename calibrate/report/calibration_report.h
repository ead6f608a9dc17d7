// calibration.json and report.md (with SVG figures) of a calibration run.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "calibrate/calibration.h"
#include "calibrate/io/calibrate_job.h"

namespace demcal::report {

nlohmann::json calibration_json(const io::CalibrateJob& job, const calib::CalibrationResult& r,
                                const calib::MeasuredDataSet& data);

/// Writes calibration.json, report.md, curve_<pair>.svg and, for DEM validation runs whose files
/// are in `runs_dir`, process.csv and process_*.svg (the paper's Figures 19–21).
void write_calibration_report(const std::string& out_dir, const io::CalibrateJob& job,
                              const calib::CalibrationResult& r, const calib::MeasuredDataSet& data,
                              const std::string& runs_dir);

}  // namespace demcal::report
