// diagnosis.json and diagnosis.md: the declared model's misfit, the ranking of the candidate
// effects, the effect added with its value and interval, and the error of every observable
// before and after, fitted and held-out experiments apart.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "calibrate/diagnose/diagnose.h"
#include "calibrate/diagnose/diagnose_job.h"

namespace demcal::report {

nlohmann::json diagnosis_json(const io::DiagnoseJob& job, const calib::DiagnosisResult& r,
                              const calib::MeasuredDataSet& data);
/// Writes diagnosis.json and diagnosis.md into out_dir.
void write_diagnosis_report(const std::string& out_dir, const io::DiagnoseJob& job,
                            const calib::DiagnosisResult& r, const calib::MeasuredDataSet& data);

}  // namespace demcal::report
