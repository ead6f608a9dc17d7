// What a calibration method needs from a simulator: the observables of an experiment for a set
// of rolling-friction coefficients and a replicate index.
//
// Parameters are named by species pair in the interchange format's order, "HT-HT", "SC-SC",
// "S-S", "HT-S", "SC-S", "HT-SC" (the symmetric table; "S-HT" is the same entry as "HT-S").
// A request carries the full table; methods fill the fixed entries themselves. Replicate k
// uses packing seed base_seed + k for every parameter value: common random numbers, so the
// difference between two parameter values is not drowned by packing noise.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace demcal::calib {

using ParamValues = std::map<std::string, double>;

/// The pair names of the default species table (calibrate/data/measured.h), in the interchange
/// format's order; a data set's own: MeasuredDataSet::pair_names().
const std::vector<std::string>& pair_names();
/// "S-HT" → "HT-S": the canonical name of a pair of the default table (throws InputError for
/// unknown species); a data set's own: MeasuredDataSet::canonical_pair().
std::string canonical_pair(const std::string& a, const std::string& b);

struct EvalRequest {
  std::string experiment;  ///< experiment id in the data set
  ParamValues params;      ///< all six pairs
  int replicate = 0;
  /// Candidate effects switched on (calibrate/effects): effect name → its parameter value
  /// (a switch: 1); or a parameter path (io::is_parameter_path:
  /// interactions.<a>-<b>.<kind>.<parameter>) → its value. Empty for the declared model; the
  /// DEM simulator applies the registry's effects and sets the paths, the analytic one has
  /// stand-in responses for effects.
  std::map<std::string, double> effects;
  /// What the request varies, for the evaluation records: the pair whose coefficient the method
  /// moves ("HT-SC"), "all" for the unified method's single coefficient, "" when nothing is
  /// varied (validation at the final table). Not part of the simulation (nor of its cache key).
  std::string varied{};
};

struct Observation {
  bool ok = false;
  double angle = 0;                ///< the pile's angle over all measured azimuths (unit: deg)
  double angle_xy = 0;             ///< mean of the x and y views: the lab's reading of one pile (unit: deg)
  double angle_x = 0, angle_y = 0; ///< (unit: deg)
  double pile_height = 0, pile_diameter = 0;   ///< (unit: mm)
  bool settled = true;
  bool cached = false;   ///< answered from the evaluation cache
  double wall_s = 0;     ///< cost of the simulation (0 for cached or tabulated)
  std::string error;     ///< why ok is false
  std::string artifact;  ///< folder of the run's files, if any
  double get(const std::string& observable) const;  ///< "angle", "angle_x", ... ; throws on unknown
};

class Simulator {
 public:
  virtual ~Simulator() = default;
  virtual std::string name() const = 0;
  /// Evaluates a batch; implementations may run the requests in parallel. Results are in
  /// request order. Throws demcal::Cancelled when cancelled.
  virtual std::vector<Observation> evaluate(const std::vector<EvalRequest>& batch) = 0;
  /// Simulations actually run so far (cache hits and table look-ups excluded).
  virtual int simulations_run() const = 0;
  /// Requests answered so far (all of them).
  virtual int requests() const = 0;
  /// Does evaluate() run a batch's requests side by side (so that larger batches use it better)?
  virtual bool runs_batches_in_parallel() const { return false; }
};

}  // namespace demcal::calib
