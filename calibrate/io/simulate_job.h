// The simulate job file: one angle-of-repose test as JSON (mm, degrees and mm/s at this edge,
// SI inside). docs/job_format.md describes every field; examples/ holds ready files.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "dem/scenarios/repose_test.h"

namespace demcal::io {

struct SimulateJob {
  std::string name;
  std::string scenario;          ///< "cylinder_lift" | "box_baffle"
  double stiffness_scale = 1.0;  ///< factor applied to the particle materials' shear modulus
  dem::ReposeTestDef def;
  std::vector<std::string> species_names;
};

/// Parses and validates; throws InputError{field, rule} naming the first problem.
SimulateJob parse_simulate_job(const nlohmann::json& doc);

}  // namespace demcal::io
