// Jobs as the CLI and the service run them: a job document (kind simulate, calibrate, diagnose
// or study) is checked completely before anything runs (prepare_job, which throws InputError
// naming the field and the rule), then executed into an output folder with optional observers
// and a stop flag. `demcal simulate`, `demcal calibrate`, `demcal diagnose`, `demcal study` and
// the service's runner share this code, so a job gives the same files whichever way it was
// submitted. Under MPI (docs/mpi.md) rank 0 executes the job with the farm as its executor and
// the other ranks serve its evaluations.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/data/measured.h"
#include "calibrate/diagnose/diagnose_job.h"
#include "calibrate/exec/mpi_farm.h"
#include "calibrate/io/calibrate_job.h"
#include "calibrate/io/simulate_job.h"
#include "calibrate/study/study_job.h"

namespace demcal::jobs {

struct JobProgress {
  std::string phase;          ///< "settle", "lift", "rest" for a simulation; the method's step for a calibration
  int done = 0, planned = 0;  ///< evaluation requests answered / planned (a simulation: 0 or 1 of 1)
  int simulations = 0, cached = 0;
  double sim_time_s = 0, sim_end_s = 0;  ///< the latest running simulation's clock and its limit (unit: s)
};

struct JobHooks {
  const std::atomic<bool>* stop = nullptr;  ///< set → the job throws demcal::Cancelled within a step batch
  /// Called from worker threads, possibly concurrently: must be thread-safe.
  std::function<void(const JobProgress&)> progress;
  std::function<void(const calib::EvalRequest&, const calib::Observation&)> evaluation;
};

struct PreparedJob {
  std::string kind;  ///< simulate | calibrate | diagnose | study
  std::string name;
  io::SimulateJob simulate;
  io::CalibrateJob calibrate;
  io::DiagnoseJob diagnose;
  io::StudyJob study;
  calib::MeasuredDataSet data;  ///< calibrate, diagnose, study: the measured data set
};

/// Parses and checks a job document; relative paths are taken from base_dir. Throws InputError.
PreparedJob prepare_job(const nlohmann::json& doc, const std::string& base_dir);

struct JobOptions {
  int threads = 1;                  ///< simulate: OpenMP threads
  int workers = 0;                  ///< calibrate: simulations at once (0 = the job's dem.workers)
  calib::EvalCache* cache = nullptr;  ///< calibrate on the DEM: the evaluation cache (none = the job's own)
  /// Where the DEM evaluations that miss the cache run (not owned); null: the local pool of
  /// `workers` threads.
  calib::Executor* executor = nullptr;
};

/// Runs the job; writes its files into out_dir and returns its result document (result.json of
/// a simulation, calibration.json of a calibration, diagnosis.json of a diagnosis, study.json of
/// a study). Throws Cancelled, SimulationError,
/// InputError (data that only a run can find wrong) or std::runtime_error.
nlohmann::json execute_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                           const JobHooks& hooks = {});

/// An MPI worker rank's part of a job (rank > 0 of `farm`): builds the job's DEM simulator as
/// rank 0 does and answers rank 0's tasks until it says stop; returns the tasks answered. A job
/// without DEM evaluations (a simulation, a replay calibration) only waits for the stop.
int serve_evaluations(const PreparedJob& job, calib::MpiFarm& farm);
/// What a worker rank runs a job's tasks with: the job's DEM simulator's run_task (without
/// cache or files), or, for a job without DEM evaluations, a runner that says so.
calib::TaskRunner evaluation_runner(std::shared_ptr<const PreparedJob> job);

/// The main result file of a job kind ("result.json", "calibration.json", "diagnosis.json",
/// "study.json").
std::string result_file_name(const std::string& kind);

}  // namespace demcal::jobs
