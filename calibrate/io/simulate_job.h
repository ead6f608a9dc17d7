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

/// Parses and validates; throws InputError{field, rule} naming the first problem. Relative
/// file names inside the job (initial_state.lammps_data) are taken from `base_dir`.
SimulateJob parse_simulate_job(const nlohmann::json& doc, const std::string& base_dir = ".");

/// Spheres of a LAMMPS/LIGGGHTS `atom_style granular` data file (Atoms: id type diameter
/// density x y z, SI units) as bodies of species `species` with the given density.
std::vector<dem::BodyDef> read_lammps_granular_data(const std::string& path, int species, double density);

}  // namespace demcal::io
