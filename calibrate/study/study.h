// A study: the effect of each modelling term on each observable, with error bars — the design
// of experiments an EDEM user does by hand, as one job (docs/job_format.md, "Study jobs").
//
// Method:
//  1. Baseline: the base model (its rolling-friction table) on every experiment, R replicates;
//     replicate k packs with seed base + k.
//  2. Each term is moved to each of its points, one at a time, everything else at the base
//     model, with the same R replicates: common random numbers, so replicate k at a point and
//     replicate k of the baseline share their packing and the difference is paired.
//  3. Per (point, experiment, observable): delta = mean_k (x_k − x_base,k), se = sample std of
//     the paired differences / sqrt(R), z = delta / se (0 when se = 0). A point at the term's
//     base value is the baseline itself (delta 0, se 0, nothing run).
// A term is a registry effect (calibrate/effects, EvalRequest::effects: a parameter at chosen
// values, or a switch with one point "on"), a coefficient of the rolling table (the path
// interactions.<a>-<b>.rolling.mu_r between two species: EvalRequest::params, which every
// simulator knows), or any other parameter path (a key of EvalRequest::effects that the DEM
// simulator sets).
// Batches are one (point, experiment) with its R replicates, so the simulator runs the
// replicates in parallel and the progress names the term, the point and the experiment.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/simulator.h"

namespace demcal::calib {

struct StudyTerm {
  std::string name;          ///< unique in the study: the effect's name or the job's "name"
  std::string description;   ///< one line for reports
  std::string parameter;     ///< what is varied, for reports: the effect's parameter or the path ("" for a switch)
  std::string unit;          ///< of the parameter
  std::string effect;        ///< registry effect switched on at each value ("" = not an effect)
  std::string pair;          ///< rolling-table pair set to each value, "HT-S" ("" = none)
  std::string path;          ///< other parameter path set to each value ("" = none)
  bool is_switch = false;    ///< an effect without a parameter: one point, "on"
  std::optional<double> base_value;  ///< the base model's value (none: a switch, or entries that differ)
  std::vector<double> values;        ///< ascending and distinct (unit: the parameter's); empty for a switch
};

struct StudySettings {
  std::vector<std::string> experiments;  ///< ids in the data set
  std::vector<std::string> observables = {"angle", "pile_height", "pile_diameter"};
  int replicates = 4;                    ///< packings per point, >= 4
  std::uint64_t seed = 1;                ///< the simulator's base packing seed (reported)
  ParamValues coefficients;              ///< the base model's rolling table, all six pairs (unit: dimensionless)
  std::vector<StudyTerm> terms;
};

/// The base model on one (experiment, observable).
struct StudyBaseline {
  std::string experiment, observable;
  double mean = 0, std = 0, se = 0;  ///< over the replicates; std of one run, se = std / sqrt(n) (unit: deg or mm)
  int n = 0;
};

/// One point of a term on one (experiment, observable).
struct StudyEffect {
  std::string experiment, observable;
  double mean = 0;   ///< at the point (unit: deg or mm)
  double delta = 0;  ///< mean of the paired differences point − baseline (unit: deg or mm)
  double se = 0;     ///< their sample std / sqrt(n) (unit: deg or mm)
  double z = 0;      ///< delta / se, 0 when se = 0 (unit: dimensionless)
};

struct StudyPoint {
  std::string label;  ///< "low", "high", the value between them, "value" for a lone value, "on" for a switch
  double value = 1;   ///< the parameter's value (a switch: 1)
  std::vector<StudyEffect> effects;  ///< experiments × observables, in settings order
};

struct StudyTermResult {
  StudyTerm term;
  std::vector<StudyPoint> points;
};

struct StudyResult {
  std::vector<StudyBaseline> baseline;  ///< experiments × observables, in settings order
  std::vector<StudyTermResult> terms;
  int requests = 0;     ///< evaluations sent to the simulator
  int simulations = 0;  ///< of them run (not from the cache or a table)
  int cached = 0;       ///< of them answered by the evaluation cache
  double wall_s = 0;
};

struct StudyProgress {
  std::string phase;  ///< "baseline, experiment HT-Al", "term 2/3 cohesion, point high, experiment HT-Al"
  int done = 0, planned = 0;  ///< evaluations
};

/// The request of one replicate of one experiment: the base model with `term` at `value`
/// (a switch ignores the value), or the baseline when `term` is null.
EvalRequest study_request(const StudySettings& s, const std::string& experiment, int replicate,
                          const StudyTerm* term = nullptr, double value = 0);
/// Whether a point of `term` is the base model itself (not run: delta 0, se 0).
bool at_base_value(const StudyTerm& term, double value);
/// Evaluations the study asks for: (1 + points not at the base value) × experiments × replicates.
int study_evaluations(const StudySettings& s);

/// Runs the study. Throws SimulationError when a simulation fails, Cancelled when cancelled.
StudyResult run_study(const StudySettings& s, Simulator& sim,
                      const std::function<void(const StudyProgress&)>& progress = {});

}  // namespace demcal::calib
