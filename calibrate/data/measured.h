// Measured data sets: experiments (a container, a composition by count per species, a role)
// and their observables with replicates and uncertainty.
//
// The interchange format is the schema of examples/paper/paper-maize-2020.json: its `shapes`,
// `materials`, `interactions`, `containers` and `measured` keys. load_measured_data() reads
// any file in that schema (unknown top-level keys are kept, not required); errors name the
// field ("measured[3].angle_x_deg_replicates[2]: must be a number").
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace demcal::calib {

/// One measured quantity of one experiment: "angle" (mean of x and y, deg), "angle_x",
/// "angle_y" (deg), "pile_height", "pile_diameter" (mm).
struct Observable {
  std::vector<double> replicates;  ///< individual measurements (may be empty)
  double mean = 0;                 ///< (unit: deg or mm)
  double std = 0;                  ///< sample std of one measurement; 0 if unknown (unit: deg or mm)
  int n = 0;                       ///< number of measurements behind mean (≥ 1)
  /// Standard error of the mean; where the data give no spread, `fallback_std` / sqrt(n).
  double std_error(double fallback_std) const;
};

struct Experiment {
  std::string id;                          ///< e.g. "HT+S-Al"
  std::string container;                   ///< key into the data set's containers
  std::map<std::string, int> composition;  ///< species code (HT, SC, S) → seed count
  std::string role = "calibration";        ///< "calibration" or "validation"
  std::map<std::string, Observable> observed;
};

/// Species codes of the interchange format's shape names.
std::string species_code(const std::string& shape_name);  // horse_tooth → HT, spherical_cone → SC, spherical → S

struct MeasuredDataSet {
  std::string source;                   ///< file it came from
  std::vector<Experiment> experiments;
  nlohmann::json raw;                   ///< the whole document (shapes, materials, interactions, containers, paper_simulations)

  const Experiment& experiment(const std::string& id) const;  ///< throws InputError if absent
};

/// Throws demcal::InputError{field, rule}.
MeasuredDataSet parse_measured_data(const nlohmann::json& doc, const std::string& source);
MeasuredDataSet load_measured_data(const std::string& path);

}  // namespace demcal::calib
