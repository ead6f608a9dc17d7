// Calibration of rolling-friction coefficients against measured angles of repose.
//
// Methods (calibrate/methods/): "detailed" (the paper's: each self coefficient on its
// single-shape experiment, then each cross coefficient on its two-shape experiment with the self
// coefficients fixed), "unified" (one coefficient for every pair, on the mixed experiment),
// "joint" (all six at once, least squares over every calibration experiment).
// Solvers (calibrate/solvers/): "surrogate" (a sweep with replicates, a linear, quadratic or
// Gaussian-process fit, its root, then one confirming simulation at the root) and "nlopt"
// (a derivative-free NLopt algorithm on the squared residual, common random numbers).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calibrate/data/measured.h"
#include "calibrate/simulator.h"

namespace demcal::calib {

struct Bounds {
  double lo = 0.005, hi = 0.18;  ///< the paper's literature range for maize (unit: dimensionless)
};

/// Multi-fidelity (surrogate solver, docs/calibration.md): the sweep runs at a cheaper fidelity
/// (softer seeds: a larger time step, fewer steps), corrected by the shift to the reference
/// fidelity (the job's own) measured with common packings at the sweep's two end values.
struct FidelitySettings {
  double stiffness_scale = 0;    ///< the cheap runs' stiffness scale; 0 = off (unit: dimensionless)
  int reference_replicates = 0;  ///< packings per reference point; 0 = replicates
  bool enabled() const { return stiffness_scale > 0; }
};

struct CalibrationSettings {
  std::string method = "detailed";    ///< detailed | unified | joint
  std::string solver = "surrogate";   ///< surrogate | nlopt
  std::string fit = "linear";         ///< surrogate fit: linear | quadratic | gp
  std::vector<double> sweep;          ///< surrogate sweep points; empty = 4 evenly in the bounds (replay: the table's values)
  std::map<std::string, std::vector<double>> sweeps;  ///< per pair ("HT-S") or "all": overrides sweep
  std::string algorithm = "LN_BOBYQA";  ///< NLopt algorithm name for solver nlopt
  int max_evaluations = 12;           ///< per coefficient (nlopt) (unit: parameter values)
  int replicates = 2;                 ///< packing seeds per parameter value
  double confidence = 0.95;           ///< level of every interval
  std::string observable = "angle";   ///< what is matched: angle (mean of x and y) by default
  Bounds default_bounds;
  std::map<std::string, Bounds> bounds;  ///< per pair ("HT-S") or "all" for unified
  ParamValues fixed;                  ///< start/fixed values for pairs not being fitted
  std::vector<std::string> validate;  ///< experiments predicted with the result (held out)
  double sim_std_floor = 0.1;         ///< lower bound on the simulation std estimate (unit: deg)
  /// Replicates until determined (surrogate): while a coefficient's interval is wider than
  /// this, more replicates (common random numbers) are run at every sweep value, doubling up to
  /// max_replicates, unless the numbers show that more cannot help (docs/calibration.md).
  /// 0 = a fixed design of `replicates` per value. (unit: dimensionless, the coefficient's)
  double interval_tolerance = 0;
  int max_replicates = 8;             ///< ceiling of the sequential design (unit: packings per value)
  /// Surrogate steps: a confirming run also where the data do not determine the coefficient
  /// (its value is then the middle of the allowed range, not a root: nothing to confirm).
  bool confirm_always = false;
  FidelitySettings fidelity;          ///< off by default
};

struct SweepPoint {
  double mu = 0;                      ///< (unit: dimensionless)
  std::vector<double> values;         ///< observable per replicate (unit: deg)
  double mean = 0;
};

/// One reference point of a multi-fidelity step: the same packings at both fidelities.
struct FidelityShift {
  double mu = 0;                      ///< (unit: dimensionless)
  std::vector<double> reference, low; ///< the observable per packing at each fidelity (unit: deg)
  double shift = 0, se = 0;           ///< mean of reference − low and its standard error (unit: deg)
};

/// What a multi-fidelity step measured and decided.
struct FidelityRecord {
  bool used = false;
  double low_stiffness_scale = 0;     ///< (unit: dimensionless)
  std::vector<FidelityShift> points;  ///< the sweep's two end values
  double difference = 0, difference_se = 0;  ///< shift at the high end − at the low end, its standard error (unit: deg)
  double threshold = 0;               ///< Student's t of the confidence for the differences' dof (normal z with one packing)
  bool constant = false;              ///< |difference| <= threshold · difference_se
  double shift = 0, shift_se = 0;     ///< the shift applied to the cheap runs (0 after a fallback) (unit: deg)
  /// "constant shift" or "shift not constant: the sweep rerun at the reference fidelity".
  std::string verdict;
  int low_runs = 0, reference_runs = 0;  ///< evaluations at each fidelity (confirming run included in reference)
};

struct CoefficientResult {
  std::string pair;                   ///< "HT-SC", or "all" for unified
  std::string experiment;             ///< calibrated on
  double target = 0, target_std_error = 0;  ///< measured mean and its standard error (unit: deg)
  double value = 0;                   ///< the root / best value (unit: dimensionless)
  double lo = 0, hi = 0;              ///< confidence interval, within bounds (unit: dimensionless)
  bool identifiable = true;           ///< false: "not determined by these data"; [lo, hi] is the range allowed
  /// Identifiable, but no root in bounds and the interval reaching a bound: the data bound the
  /// coefficient from one side only (the value is where the fit comes nearest the target).
  bool one_sided = false;
  /// "determined", "bounded on one side only" or "not determined by these data".
  std::string status() const {
    return !identifiable ? "not determined by these data" : one_sided ? "bounded on one side only" : "determined";
  }
  std::string note;                   ///< e.g. why not determined, bound hits, paper inconsistencies
  double sim_std = 0;                 ///< simulation std of one run (unit: deg)
  double slope = 0;                   ///< d observable / d mu at the root (unit: deg)
  std::string fit;                    ///< surrogate fit used, with its coefficients in words
  std::vector<double> fit_coefficients;
  std::vector<SweepPoint> sweep;      ///< the sweep's runs (multi-fidelity: at the cheap fidelity, without the shift)
  double confirm = 0;                 ///< simulated mean at the value (confirming run) (unit: deg)
  bool confirmed = false;             ///< a confirming run was made (surrogate: not for a step the data do not determine, unless settings.confirm_always)
  int replicates = 0;                 ///< packings per sweep value at the end (the sequential design may add some)
  /// The sequential design's verdict: "fixed design", "determined", "measurement-limited",
  /// "out of reach", "at max_replicates".
  std::string design;
  int requests = 0, simulations = 0;  ///< parameter-value × replicate evaluations; actual runs
  FidelityRecord fidelity;            ///< used = false for a single-fidelity step
};

struct ValidationRow {
  std::string experiment;
  double measured = 0, simulated = 0, simulated_std = 0;  ///< (unit: deg)
  double relative_error = 0;          ///< |sim − meas| / meas (unit: dimensionless)
  int replicates = 0;
};

struct CalibrationResult {
  std::string method, solver, simulator;
  ParamValues coefficients;           ///< the full six-pair table that results
  std::vector<CoefficientResult> steps;  ///< one per fitted coefficient (joint: one per pair)
  std::vector<ValidationRow> validation;
  int requests = 0, simulations = 0;
  double wall_s = 0;
  std::vector<std::string> notes;

  /// The step that fitted `pair` (the first, for a joint job); throws std::out_of_range if none did.
  const CoefficientResult& step(const std::string& pair) const;
};

struct CalibrationProgress {
  std::string phase;                  ///< e.g. "detailed: HT-SC on HT+SC-Al"
  int done = 0, planned = 0;          ///< evaluation requests
};

CalibrationResult run_calibration(const CalibrationSettings& settings, const MeasuredDataSet& data, Simulator& sim,
                                  const std::function<void(const CalibrationProgress&)>& progress = {});

}  // namespace demcal::calib
