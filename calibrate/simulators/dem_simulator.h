// The DEM as a calibration simulator. For each experiment of the data set a typed simulate job
// is built once (the data set's shapes, materials, interactions and container, the profile's
// numerics); each request copies it, sets its rolling table through the parameter paths
// (interactions.<a>-<b>.rolling.mu_r), lets its effects change their fields and sets its
// other parameter paths, looks the job up in the evaluation cache by its canonical document,
// and hands the ones that are absent to an executor (calibrate/exec/executor.h): by default a
// pool of worker threads, one single-threaded simulation each (for piles of a few thousand
// sub-spheres one run per core beats threads inside a run; docs/BENCHMARKS.md), or the MPI task
// farm (docs/mpi.md). Every run comes back as its result document, from which the observation
// is read as a cache hit's is: the same bits whichever executor ran it.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/data/measured.h"
#include "calibrate/effects/effect.h"
#include "calibrate/exec/executor.h"
#include "calibrate/io/simulate_job.h"
#include "calibrate/simulator.h"
#include "dem/scenarios/repose_test.h"

namespace demcal::calib {

struct DemSettings {
  double stiffness_scale = 0.01;   ///< explicit factor on the seeds' shear modulus, reported (unit: dimensionless)
  double count_scale = 1.0;        ///< seeds per experiment × this (quick profiles), reported (unit: dimensionless)
  double rayleigh_fraction = 0.2;  ///< (unit: dimensionless)
  double max_s = 10.0;             ///< time limit of one run (unit: s)
  std::uint64_t base_seed = 1;     ///< replicate k packs with seed base_seed + k
  std::string rolling_model = "cdt";  ///< a rolling row of the contact table (dem/contact/table.h)
  std::string lever_arm = "centre_of_mass";
  int workers = 1;                 ///< simulations at once
  int threads = 1;                 ///< OpenMP threads inside each simulation
  std::string runs_dir;            ///< when set, each run's files go to runs_dir/<cache key>/
};

class DemSimulator : public Simulator {
 public:
  DemSimulator(const MeasuredDataSet& data, DemSettings settings, EvalCache* cache,
               const std::atomic<bool>* stop = nullptr);

  std::string name() const override { return "dem"; }
  std::vector<Observation> evaluate(const std::vector<EvalRequest>& batch) override;
  int simulations_run() const override { return simulations_; }
  int requests() const override { return requests_; }
  bool runs_batches_in_parallel() const override { return executor_ != nullptr || settings_.workers > 1; }

  /// Where the simulations that miss the cache run (not owned; null: a pool of
  /// settings().workers threads here, as before executors existed).
  void set_executor(Executor* executor) { executor_ = executor; }
  /// Runs one task (a request that missed the cache) here: what an executor's workers call.
  /// A failed run is an outcome with its reason; throws Cancelled when stopped.
  EvalOutcome run_task(const EvalTask& task, const std::function<void(const dem::Progress&)>& on_step) const;
  /// A request as JSON text and back: the doubles read back to the same bits.
  static std::string request_text(const EvalRequest& r);
  static EvalRequest request_from_text(const std::string& text);

  /// Observers (optional; called from the worker threads, so they must be thread-safe):
  /// `on_step` with the running simulation's progress, `on_result` after each request.
  struct Hooks {
    std::function<void(const dem::Progress&)> on_step;
    std::function<void(const EvalRequest&, const Observation&)> on_result;
  };
  void set_hooks(Hooks hooks) { hooks_ = std::move(hooks); }

  /// The simulate job of a request (what is run).
  io::SimulateJob job_for(const EvalRequest& r) const;
  /// The cache key's text of a request: the canonical document of its job.
  std::string key_text(const EvalRequest& r) const;
  const DemSettings& settings() const { return settings_; }
  /// The protocol each container's experiments follow (calib::describe_protocol), by container.
  nlohmann::json protocols() const;

 private:
  std::optional<Observation> look_up(const EvalRequest& r, std::string& key);
  Observation finish(const EvalRequest& r, const EvalTask& task, const EvalOutcome& done);
  const MeasuredDataSet& data_;
  DemSettings settings_;
  std::map<std::string, io::SimulateJob> base_;  ///< per experiment id, without rolling table and effects
  std::vector<Effect> effects_;                   ///< the data set's candidate effects
  EvalCache* cache_;
  const std::atomic<bool>* stop_;
  Hooks hooks_;
  Executor* executor_ = nullptr;
  std::atomic<int> simulations_{0}, requests_{0};
};

/// Observation from a result.json document.
Observation observation_from_result(const nlohmann::json& result);

}  // namespace demcal::calib
