// Where the DEM simulator's evaluations run. The simulator answers what it can from the
// evaluation cache and hands the rest to an executor as tasks; the executor runs each task
// with the simulator's task runner (here, in a pool of threads: LocalPool; on other MPI ranks:
// calibrate/exec/mpi_farm.h) and gives back, for each task, the result document as text.
//
// What every executor guarantees: outcomes in task order; an outcome is complete (its result
// text is a whole result.json) or failed with a reason, never partial; the same task gives the
// same result text wherever it runs, because the runner is the same code on the same job (the
// task carries the request, which every rank turns into the same simulate job, and the
// canonical job text, which the runner checks against its own). `done` is called once per task
// as it finishes (from pool threads for LocalPool, so it must be thread-safe).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dem/scenarios/repose_test.h"

namespace demcal::calib {

struct EvalTask {
  std::string request;   ///< the evaluation request as JSON text (DemSimulator::request_text)
  std::string key;       ///< the canonical simulate-job text: the cache key, checked by the runner
  bool want_files = false;  ///< also return the run's timeseries.csv and silhouette.csv
};

struct EvalOutcome {
  bool ok = false;
  std::string result;  ///< result.json of the run (io::repose_result_json), compact text
  std::string error;   ///< why ok is false
  double wall_s = 0;   ///< cost of the simulation (unit: s)
  std::vector<std::pair<std::string, std::string>> files;  ///< file name → text (want_files)
  bool cancelled = false;  ///< the stop flag ended the run
};

/// Runs one task where it is called; `on_step` gets the running simulation's progress.
using TaskRunner = std::function<EvalOutcome(const EvalTask&, const std::function<void(const dem::Progress&)>& on_step)>;
/// A runner that answers every task with a failed outcome saying `why`.
inline TaskRunner failing_runner(std::string why) {
  return [why = std::move(why)](const EvalTask&, const std::function<void(const dem::Progress&)>&) {
    return EvalOutcome{false, "", why, 0, {}, false};
  };
}

struct ExecutorCalls {
  TaskRunner run;                                              ///< the simulator's runner
  std::function<void(const dem::Progress&)> on_step;           ///< optional
  std::function<void(size_t, const EvalOutcome&)> done;        ///< optional: task k finished
};

class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::string name() const = 0;
  /// Runs every task; outcomes in task order. Throws demcal::Cancelled when a run was cancelled.
  virtual std::vector<EvalOutcome> run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) = 0;
};

/// Today's behaviour: `workers` threads in this process, one single-threaded simulation each.
class LocalPool : public Executor {
 public:
  explicit LocalPool(int workers) : workers_(workers) {}
  std::string name() const override { return "local"; }
  std::vector<EvalOutcome> run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) override;

 private:
  int workers_;
};

/// Wire form of an outcome (what a worker rank sends back); decode throws std::runtime_error on
/// a malformed text.
std::string encode_outcome(const EvalOutcome& o);
EvalOutcome decode_outcome(const std::string& text);

}  // namespace demcal::calib
