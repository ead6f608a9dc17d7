// The study job file (docs/job_format.md, "Study jobs"): a measured data set (interchange
// format, a path or inline), the DEM profile (the `dem` block of a calibrate job), the base
// model's rolling-friction table, the experiments and observables, replicates (>= 4), and the
// terms — registry effects (calibrate/effects) at chosen values or switched on, or any
// parameter path at chosen values; none listed: every effect that applies, at its bounds.
//
// Parsing checks the document alone; load_study_data() then resolves it against the data set
// and checks every term on every experiment's DEM job (paths that name nothing, values outside
// the effect's or the contact table's bounds), so a study is refused before anything runs.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

#include "calibrate/data/measured.h"
#include "calibrate/simulators/dem_simulator.h"
#include "calibrate/study/study.h"

namespace demcal::io {

/// A term as the job gives it (resolved by load_study_data).
struct StudyTermSpec {
  std::string effect;          ///< registry effect name ("" = a parameter path)
  std::string parameter;       ///< parameter path ("" = an effect)
  std::string name;            ///< "" = the effect's name or the path
  std::vector<double> values;  ///< as given (empty: an effect's bounds)
  bool has_values = false;
};

struct StudyJob {
  std::string name;
  std::string data_path;       ///< resolved; "" when inline
  nlohmann::json data_inline;
  calib::DemSettings dem;
  std::string cache_path;      ///< SQLite file of the evaluation cache ("" = none)
  std::map<std::string, double> coefficients;  ///< canonical pair or "*" → coefficient, as given
  std::vector<StudyTermSpec> term_specs;       ///< as given (empty: every effect that applies)
  /// Experiments (empty until loaded: every one of the data set), observables, replicates and
  /// seed from the document; the rolling table and the terms filled in by load_study_data().
  calib::StudySettings settings;
};

/// Throws InputError{field, rule}; relative paths are taken from base_dir.
StudyJob parse_study_job(const nlohmann::json& doc, const std::string& base_dir = ".");

/// The data set; completes job.settings against it (the experiments, the base rolling table,
/// the terms with their base values) and checks every term on every experiment's DEM job.
/// Throws InputError naming the job's field.
calib::MeasuredDataSet load_study_data(StudyJob& job);

}  // namespace demcal::io
