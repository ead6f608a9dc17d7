// The DEM as a calibration simulator: each request becomes a complete simulate job (the data
// set's shapes, materials, interactions and container, the request's rolling table, the
// profile's numerics), looked up in the evaluation cache by that job's text, and run when
// absent — in parallel over a pool of worker threads, one single-threaded simulation each
// (for piles of a few thousand sub-spheres one run per core beats threads inside a run;
// docs/BENCHMARKS.md).
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/data/measured.h"
#include "calibrate/simulator.h"
#include "dem/scenarios/repose_test.h"

namespace demcal::calib {

struct DemSettings {
  double stiffness_scale = 0.01;   ///< explicit factor on the seeds' shear modulus, reported (unit: dimensionless)
  double count_scale = 1.0;        ///< seeds per experiment × this (quick profiles), reported (unit: dimensionless)
  double rayleigh_fraction = 0.2;  ///< (unit: dimensionless)
  double max_s = 10.0;             ///< time limit of one run (unit: s)
  std::uint64_t base_seed = 1;     ///< replicate k packs with seed base_seed + k
  std::string rolling_model = "cdt";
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

  /// Observers (optional; called from the worker threads, so they must be thread-safe):
  /// `on_step` with the running simulation's progress, `on_result` after each request.
  struct Hooks {
    std::function<void(const dem::Progress&)> on_step;
    std::function<void(const EvalRequest&, const Observation&)> on_result;
  };
  void set_hooks(Hooks hooks) { hooks_ = std::move(hooks); }

  /// The simulate job of a request (what is run, and the cache key's text).
  nlohmann::json job_for(const EvalRequest& r) const;
  const DemSettings& settings() const { return settings_; }

 private:
  Observation run_one(const EvalRequest& r);
  Observation simulate_or_look_up(const EvalRequest& r);
  const MeasuredDataSet& data_;
  DemSettings settings_;
  EvalCache* cache_;
  const std::atomic<bool>* stop_;
  Hooks hooks_;
  std::atomic<int> simulations_{0}, requests_{0};
};

/// Observation from a result.json document.
Observation observation_from_result(const nlohmann::json& result);

}  // namespace demcal::calib
