// Subcommands of the demcal binary; each returns the process exit code
// (0 success, 1 failure of the run or a failed check, 2 bad input).
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "calibrate/jobs/execute.h"
#include "server/service/limits.h"

namespace demcal::cli {

/// Reads a JSON job file and applies the --set overrides; on failure prints the reason
/// (naming the file and field) and returns false, and the command exits with code 2.
bool load_job(const std::string& path, const std::vector<std::string>& sets, nlohmann::json& doc);
/// The --set assignments whose key is a parameter path (interactions.<a>-<b>.<kind>.<parameter>),
/// applied to a parsed simulate job (`job` null: any such assignment is an error); prints the
/// error and returns false on a bad one.
bool apply_parameter_sets(const std::string& path, const std::vector<std::string>& sets, io::SimulateJob* job);

/// Where a job's DEM evaluations run: "local" (threads of this process) or "mpi" (the MPI task
/// farm, docs/mpi.md: the process is one rank of an mpirun launch; rank 0 runs the job, the
/// other ranks serve its evaluations).
struct ExecutorOptions {
  std::string executor = "local";
  double mpi_silence_s = 120;  ///< a busy worker rank silent this long is taken for dead (unit: s)
};

/// Loads a job file of `kind` (with the overrides and `adjust`), checks it and runs it with
/// progress on stderr into out_dir; `result` receives its result document. Prints the reason of
/// a failure and returns the exit code (0, 1 run failed, 2 bad input). On an MPI worker rank it
/// serves rank 0's evaluations, leaves `result` null and returns 0.
int run_job_file(const std::string& path, const std::vector<std::string>& sets, const std::string& kind,
                 const std::string& out_dir, int workers, bool quiet, nlohmann::json& result,
                 const std::function<void(nlohmann::json&)>& adjust = {}, const ExecutorOptions& exec = {});

struct SimulateOptions {
  std::string job_path;
  std::string out_dir;
  int threads = 1;
  std::vector<std::string> sets;
  bool quiet = false;
};
int run_simulate(const SimulateOptions& o);

struct VerifyOptions {
  bool json = false;
  std::string filter;
  int threads = 1;
};
int run_verify(const VerifyOptions& o);

struct MeasureOptions {
  std::string dump_path;
  double plate_z_mm = 0;
  int azimuths = 16;
};
int run_measure(const MeasureOptions& o);

struct ShapesOptions {
  std::string out_dir;
  int horse_tooth_spheres = 11;
  int spherical_cone_spheres = 3;
};
int run_shapes(const ShapesOptions& o);

/// Job progress on stderr, one line per finished evaluation or new phase (thread-safe).
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet) {}
  void operator()(const jobs::JobProgress& p);

 private:
  bool quiet_;
  std::mutex mutex_;
  std::string last_phase_;
  int last_done_ = -1;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

struct CalibrateOptions {
  std::string job_path;
  std::string out_dir;
  std::vector<std::string> sets;
  bool replay = false;
  int workers = 0;  ///< 0 = the job's dem.workers
  bool quiet = false;
  ExecutorOptions exec;
};
int run_calibrate(const CalibrateOptions& o);

struct DiagnoseOptions {
  std::string job_path;
  std::string out_dir;
  std::vector<std::string> sets;
  int workers = 0;
  bool quiet = false;
  ExecutorOptions exec;
};
int run_diagnose(const DiagnoseOptions& o);

struct StudyOptions {
  std::string job_path;
  std::string out_dir;
  std::vector<std::string> sets;
  int workers = 0;
  bool quiet = false;
  ExecutorOptions exec;
};
int run_study(const StudyOptions& o);

struct SynthOptions {
  std::string job_path;
  std::string out_path;  ///< the data set file written
  std::vector<std::string> sets;
  int workers = 0;
  bool quiet = false;
};
int run_synth(const SynthOptions& o);

struct ServeOptions {
  int port = 8080;
  std::string bind = "127.0.0.1";
  std::string db = "var/demcal.db";
  std::string jobs_dir;  ///< "" = jobs/ beside the database
  std::string web_root;  ///< "" = the built status page
  std::string token;
  int workers = 1;       ///< jobs at once
  int sim_workers = 0;   ///< simulations at once per calibration (0 = the job's dem.workers)
  bool quiet = false;
  std::vector<std::string> data_roots;    ///< folders job documents may name files in (none = inline data only)
  double max_file_mib = 64;               ///< largest file read from a data root
  bool token_for_reads = false;           ///< the token on GETs too
  std::vector<std::string> allowed_hosts; ///< Host values besides the bound address
  std::vector<std::string> cors_origins;  ///< origins answered with CORS headers
  int max_attempts = 3;                   ///< crashes of the server while a job runs before it is failed
  double max_body_mib = 16;
  int io_timeout_s = 5;                   ///< one read or write on a connection
  service::ServiceLimits limits;
  service::ConnectionLimits connections;
  ExecutorOptions exec;  ///< mpi: rank 0 serves and runs the jobs, the other ranks simulate (docs/mpi.md)
};
int run_serve(const ServeOptions& o);

}  // namespace demcal::cli
