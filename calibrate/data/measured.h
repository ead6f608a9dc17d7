// Measured data sets: experiments (a container, a composition by count per species, a role)
// and their observables with replicates and uncertainty.
//
// The interchange format is the schema of examples/paper/paper-maize-2020.json: its `shapes`,
// `materials`, `interactions`, `containers` and `measured` keys. load_measured_data() reads
// any file in that schema (unknown top-level keys are kept, not required); errors name the
// field ("measured[3].angle_x_deg_replicates[2]: must be a number").
//
// Species come from the data set, never from the code: every entry of `shapes` is a species,
// and may say its code (`code`, the name pair keys use), its template builder (`template`:
// sphere, horse_tooth or spherical_cone, the shape library of dem/shapes) and its material
// (`material`, a key of `materials`). What an entry leaves out comes from one default table
// (measured.cpp, kDefaultSpecies: the paper's shape names with their codes and builders; the
// shape's own name otherwise), and the material from the data set's one self-interaction
// `<m>-<m>` in `interactions` (the material seeds touch seeds with). Species are ordered as in
// that table, then in the order of `shapes`; a pair is written with its species in that order.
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

/// One seed species of a data set.
struct Species {
  std::string shape;     ///< its entry in the data set's `shapes` (the key compositions use)
  std::string code;      ///< its name in pair keys and Experiment::composition
  std::string builder;   ///< template builder: sphere | horse_tooth | spherical_cone ("" = none known)
  std::string material;  ///< its entry in `materials` ("" when the data set does not tell)
};

/// The species of a data set document, in canonical order (see above); the default table's
/// species when the document has no `shapes`. Throws InputError{"shapes.<name>…"} for a
/// malformed entry.
std::vector<Species> data_species(const nlohmann::json& doc);
/// The species table's pair names, each written in canonical order: every self pair, then the
/// cross pairs grouped by their later species, last first ("HT-HT", "SC-SC", "S-S", "HT-S",
/// "SC-S", "HT-SC" for the paper's species: the interchange format's order).
std::vector<std::string> pair_names_of(const std::vector<Species>& species);
/// The canonical name "a-b" of a pair of species codes of the table; throws InputError{"pair"}.
std::string canonical_pair_of(const std::vector<Species>& species, const std::string& a, const std::string& b);
/// The key of the interaction entry of materials a and b in a data set's `interactions`:
/// "a-b", or "b-a" when only that one is present.
std::string interaction_key(const nlohmann::json& interactions, const std::string& a, const std::string& b);
/// The default species table (kDefaultSpecies) without materials: the table of a calibration
/// job's pair names before its data set is read.
const std::vector<Species>& default_species();

struct MeasuredDataSet {
  std::string source;                   ///< file it came from
  std::vector<Experiment> experiments;
  std::vector<Species> species = default_species();  ///< data_species(raw); a set built in code: the default table
  nlohmann::json raw;                   ///< the whole document (shapes, materials, interactions, containers, paper_simulations)

  const Experiment& experiment(const std::string& id) const;  ///< throws InputError if absent
  const Species& species_by_code(const std::string& code) const;  ///< throws InputError if absent
  std::vector<std::string> pair_names() const { return pair_names_of(species); }
  std::string canonical_pair(const std::string& a, const std::string& b) const {
    return canonical_pair_of(species, a, b);
  }
};

/// Throws demcal::InputError{field, rule}.
MeasuredDataSet parse_measured_data(const nlohmann::json& doc, const std::string& source);
MeasuredDataSet load_measured_data(const std::string& path);

}  // namespace demcal::calib
