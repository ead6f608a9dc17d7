// study.json, report.md and the tornado charts of a study (docs/job_format.md, "Study jobs",
// has the result's fields).
//
// A tornado chart is one panel per (experiment, observable), one SVG each
// (tornado_<experiment>_<observable>.svg): one horizontal bar per term spanning its points'
// deltas (low … high, or 0 … on for a switch and a lone value), whiskers ±se at the ends,
// terms sorted by the bar's length, longest on top, and the measured value minus the
// baseline as a vertical line — how far a term would have to move the observable to reach
// the measurement.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "calibrate/data/measured.h"
#include "calibrate/study/study.h"
#include "calibrate/study/study_job.h"

namespace demcal::report {

nlohmann::json study_json(const io::StudyJob& job, const calib::StudyResult& r, const calib::MeasuredDataSet& data);
/// Writes study.json, report.md and tornado_*.svg into out_dir.
void write_study_report(const std::string& out_dir, const io::StudyJob& job, const calib::StudyResult& r,
                        const calib::MeasuredDataSet& data);
/// The file of one panel's tornado chart: characters other than letters, digits, '-' and '.'
/// of the experiment id become '_' ("HT+S-Al" → tornado_HT_S-Al_angle.svg).
std::string tornado_file(const std::string& experiment, const std::string& observable);

}  // namespace demcal::report
