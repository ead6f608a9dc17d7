// Internal helpers shared by the calibration methods (not part of the library's API).
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "calibrate/calibration.h"

namespace demcal::calib::detail {

/// What one run of a method shares: its inputs, the simulator, and the progress bookkeeping.
class RunContext {
 public:
  RunContext(const CalibrationSettings& settings, const MeasuredDataSet& data, Simulator& sim,
             const std::function<void(const CalibrationProgress&)>& progress);
  ~RunContext();

  /// One simulator batch, reported to the progress callback as `phase`. Inside side_by_side,
  /// the batch waits for the other jobs' and goes to the simulator merged with them.
  std::vector<Observation> evaluate(const std::vector<EvalRequest>& batch, const std::string& phase);
  void plan(int requests);               ///< add to the planned total
  void finish(const std::string& phase);  ///< last report: planned = done

  /// Runs independent jobs (each its own thread) whose batches share the simulator: whenever
  /// every job still running waits on a batch, their batches go out as one, in job order, so
  /// a pool of workers is not left idle at the end of one job's batch while another job has
  /// runs to give it. Each job's batches, and so its results, are what they would be run
  /// alone; only the grouping into simulator calls differs. Without a simulator that runs a
  /// batch in parallel the jobs run one after the other. Rethrows the first job's exception
  /// (in job order) after every job has ended.
  void side_by_side(const std::vector<std::function<void()>>& jobs);
  /// Requests and simulations this thread's job (or the whole run, outside side_by_side) made
  /// so far: what calibrate_coefficient reports per step.
  int requests_made() const;
  int simulations_made() const;

  const CalibrationSettings& settings;
  const MeasuredDataSet& data;
  Simulator& sim;
  double z = 1.96;  ///< two-sided normal quantile of settings.confidence

 private:
  struct Shared;  // side_by_side's pending batches and their hand-over
  struct SharedJob;  // one job's batch and answers
  SharedJob& my_job() const;  // the calling thread's job (throws std::logic_error for another thread)
  /// One call of the simulator, with the progress reports before and after it.
  std::vector<Observation> send(const std::vector<EvalRequest>& batch, const std::string& phase);
  void flush(std::unique_lock<std::mutex>& lock);
  const std::function<void(const CalibrationProgress&)>& progress_;
  int done_ = 0, planned_ = 0;
  int requests_ = 0, simulations_ = 0;  // outside side_by_side
  std::unique_ptr<Shared> shared_;      // set while side_by_side runs
};

struct Target {
  double mean = 0, se = 0;  ///< (unit: deg)
  std::string note;         ///< e.g. "no spread given; pooled measurement std used"
};

/// The measured target of settings.observable, its standard error (where the experiment gives
/// no spread, the pooled std of the data set's replicated measurements of the same observable).
Target target_of(const RunContext& ctx, const Experiment& e);

std::set<std::string> species_of(const Experiment& e);
/// The first experiment whose species are exactly `species` and whose role is `role` (or any
/// role when `role` is empty); nullptr when none. A note is set when several match.
const Experiment* find_experiment(const MeasuredDataSet& data, const std::set<std::string>& species,
                                  const std::string& role, std::string* note = nullptr);
/// Does experiment e involve the pair ("HT-S": both species present; "HT-HT": HT present)?
bool involves(const Experiment& e, const std::string& pair);

Bounds bounds_for(const CalibrationSettings& s, const std::string& pair);
std::vector<double> sweep_for(const CalibrationSettings& s, const std::string& pair, const Bounds& b);
/// Does the user give a sweep for this pair (settings.sweeps or settings.sweep)?
bool has_explicit_sweep(const CalibrationSettings& s, const std::string& pair);
/// Every pair at settings.fixed, 0.05 where not given.
ParamValues initial_table(const CalibrationSettings& s);
/// `base` with `pair` set to mu ("all": every pair).
ParamValues with_value(ParamValues base, const std::string& pair, double mu);
/// "S-HT" → "HT-S"; throws InputError{field, …} for anything that is not a pair.
std::string canonical_pair_name(const std::string& name, const std::string& field);

/// One coefficient fitted on one experiment with the solver of the settings (surrogate sweep
/// and confirming run, or NLopt on the simulator), with interval and identifiability verdict.
CoefficientResult calibrate_coefficient(RunContext& ctx, const std::string& pair, const Experiment& e,
                                        const ParamValues& base, const std::string& phase);
/// Requests calibrate_coefficient is expected to make (for the progress total).
int planned_requests(const CalibrationSettings& s, const std::string& pair);
/// The value a later step and the final table use: the value if identifiable, else the middle
/// of the allowed interval.
double table_value(const CoefficientResult& r);

void run_detailed(RunContext& ctx, CalibrationResult& out);
void run_unified(RunContext& ctx, CalibrationResult& out);
void run_joint(RunContext& ctx, CalibrationResult& out);
/// The unified method's experiment: all species of the data set, in the aluminium cylinder.
const Experiment* unified_experiment(const MeasuredDataSet& data, std::string* note = nullptr);

}  // namespace demcal::calib::detail
