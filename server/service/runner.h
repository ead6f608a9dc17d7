// The runner: a bounded pool of job threads fed from the store's queue. Each running job has a
// stop flag (cancel, shutdown) that the DEM loop checks every step batch, an in-memory progress
// record (saved to the store at most once a second and on every finished evaluation) and a
// change counter that server-sent-event streams wait on.
//
// Failure isolation: whatever a job throws — a bad document found only at run time, a
// simulation that fails, a full disk — ends that job as failed with the reason; the server
// and the other jobs go on. A failed simulation inside a calibration fails its job at once.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/exec/mpi_farm.h"
#include "calibrate/io/sandbox.h"
#include "server/service/job_store.h"

namespace demcal::service {

struct RunnerOptions {
  int workers = 1;              ///< jobs at once
  std::string base_dir = ".";   ///< relative paths in job documents are taken from here
  int sim_workers = 0;          ///< simulations at once inside a calibration (0 = the job's dem.workers)
  const io::PathSandbox* sandbox = nullptr;  ///< where job documents may name files (nullptr = anywhere)
  /// The MPI task farm the jobs' DEM evaluations go to (`demcal serve --executor mpi`, rank 0;
  /// not owned; null: each job's local pool). The jobs share it, one batch at a time.
  calib::MpiFarm* farm = nullptr;
};

/// What an MPI worker rank of the service gets for a job (MpiFarm::serve's `open`): the job's
/// document and the folder its relative paths are taken from.
std::string farm_job_text(const nlohmann::json& document, const std::string& base_dir);
/// The worker's runner of such a text: the job prepared as rank 0 prepared it (under `sandbox`).
calib::TaskRunner open_farm_job(const std::string& text, const io::PathSandbox* sandbox);

class Runner {
 public:
  Runner(JobStore& store, calib::EvalCache& cache, RunnerOptions options);
  ~Runner();

  void start();
  /// Graceful stop: running jobs are interrupted and put back in the queue for the next start.
  void shutdown();
  /// A job was queued.
  void wake();
  /// Sets the stop flag of a running job; false when it is not running here.
  bool cancel(std::int64_t id);
  /// The live progress of a running job (null when not running here).
  nlohmann::json live_progress(std::int64_t id);
  /// Blocks until something changed after `seen` (or timeout / shutdown); returns the counter.
  std::uint64_t wait_change(std::uint64_t seen, int timeout_ms);
  std::uint64_t change_counter();
  bool stopping() const { return stopping_; }
  int workers() const { return options_.workers; }

 private:
  struct Active {
    std::atomic<bool> stop{false};
    bool cancel_requested = false;
    nlohmann::json progress = nlohmann::json::object();
    int saved_done = -1;
    std::chrono::steady_clock::time_point saved_at{};
  };
  void loop();
  void run(JobRecord job);
  void bump();

  JobStore& store_;
  calib::EvalCache& cache_;
  RunnerOptions options_;
  std::mutex mutex_;
  std::condition_variable work_cv_, change_cv_;
  std::map<std::int64_t, std::shared_ptr<Active>> active_;
  std::uint64_t changes_ = 0;
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> threads_;
};

}  // namespace demcal::service
