// The simulate job: one angle-of-repose test, as a typed struct (SI inside) and as JSON at the
// edge (mm, degrees and mm/s; docs/job_format.md describes every field, examples/ holds ready
// files).
//
// The struct is what the calibration builds and changes (parameter paths below) and what the
// DEM runs (run_def()); the JSON codec reads job files and writes the canonical document that
// keys the evaluation cache. Contact parameters and sub-model names come from the table of
// contact sub-models (dem/contact/table.h): the codec reads every kind's parameters by the job
// keys the table declares, with the table's bounds and defaults.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "dem/scenarios/repose_test.h"
#include "dem/shapes/seed_shapes.h"

namespace demcal::io {

/// A seed shape as a job gives it (the template is generated from it by run_def()).
struct ShapeSpec {
  std::string type = "sphere";       ///< sphere | horse_tooth | spherical_cone | clump
  double diameter = 0;               ///< sphere (unit: m)
  dem::HorseToothDims horse_tooth;   ///< (unit: m)
  dem::SphericalConeDims spherical_cone;  ///< (unit: m)
  int n_spheres = 0;                 ///< horse_tooth, spherical_cone
  dem::SphereSet clump;              ///< clump (unit: m)
};
dem::ParticleTemplate make_template(const ShapeSpec& s);

struct SpeciesSpec {
  std::string name;
  int material = 0;  ///< index into def.world.materials
  ShapeSpec shape;
  double volume_std_fraction = 0;  ///< (unit: dimensionless)
  int count = 0;                   ///< seeds of this species in the experiment
};

struct SimulateJob {
  std::string name;
  std::string scenario;          ///< "cylinder_lift" | "box_baffle"
  double stiffness_scale = 1.0;  ///< factor applied to the particle materials' shear modulus
  /// Everything but the population, with the materials' moduli as given (unscaled);
  /// def.world.species mirrors `species`.
  dem::ReposeTestDef def;
  std::vector<SpeciesSpec> species;
  std::string initial_state_file;     ///< initial_state.lammps_data as given ("" = none)
  std::string initial_state_species;  ///< initial_state.species

  /// The DEM's input: the population drawn from `species`, the stiffness scale applied to the
  /// particle materials.
  dem::ReposeTestDef run_def() const;
  std::vector<std::string> species_names() const;
};

/// The row `name` of `kind` in the table of contact sub-models; throws InputError{field,
/// "must be one of <the kind's rows> (got ...)"}.
int model_index_or_throw(dem::Kind kind, const std::string& name, const std::string& field);
/// centre_of_mass | sub_sphere_radius | effective_radius; throws InputError{field}.
dem::LeverArm parse_lever_arm(const std::string& name, const std::string& field);

/// A job with the codec's defaults for everything a job file may leave out (time block,
/// container speeds and fill, lever arm): the start of a job built in code.
SimulateJob simulate_job_defaults();

/// Parses and validates; throws InputError{field, rule} naming the first problem. Relative
/// file names inside the job (initial_state.lammps_data) are taken from `base_dir`.
SimulateJob parse_simulate_job(const nlohmann::json& doc, const std::string& base_dir = ".");

/// The canonical job document of a job (every field explicit, every interaction entry with all
/// of the table's parameters). It parses back to the same job up to the mm↔m rounding of the
/// lengths; its text is the evaluation cache's key.
nlohmann::json encode_simulate_job(const SimulateJob& job);

/// Checks a job built in code (not parsed) as the codec would check its document: the table's
/// bounds on every contact parameter in use; throws InputError.
void check_simulate_job(const SimulateJob& job);

// --- parameter paths --------------------------------------------------------------------------
// interactions.<a>-<b>.<kind>.<parameter> names one contact parameter of the species pair a, b
// (in either order) or of species a against wall material b; interactions.<a>-<b>.<kind>.model
// names the sub-model of that kind. "*" on either side stands for every species; on the right
// also for every wall material. Kinds and parameters are the table's ("rolling.mu_r",
// "damping.restitution", "tangential.mu_s", "cohesion.k", "rolling.eta_r", "rolling.model").

/// Whether `path` has the shape of a parameter path (it may still name nothing).
bool is_parameter_path(const std::string& path);
/// Sets a parameter (value parsed as a number) or a model (value a row name); throws
/// InputError{path, rule} when the path names nothing or the value is out of the table's bounds.
/// Returns the number of interaction entries changed (≥ 1).
int set_parameter(SimulateJob& job, const std::string& path, const std::string& value);
int set_parameter(SimulateJob& job, const std::string& path, double value);
/// The value at a path naming exactly one entry; throws InputError otherwise.
double get_parameter(const SimulateJob& job, const std::string& path);

/// Spheres of a LAMMPS/LIGGGHTS `atom_style granular` data file (Atoms: id type diameter
/// density x y z, SI units) as bodies of species `species` with the given density.
std::vector<dem::BodyDef> read_lammps_granular_data(const std::string& path, int species, double density);

}  // namespace demcal::io
