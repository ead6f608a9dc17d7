#include "calibrate/jobs/execute.h"

#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>

#include "calibrate/diagnose/diagnosis_report.h"
#include "calibrate/io/json_reader.h"
#include "calibrate/io/result_files.h"
#include "calibrate/report/calibration_report.h"
#include "calibrate/simulators/dem_simulator.h"
#include "calibrate/simulators/replay_simulator.h"
#include "calibrate/study/study_report.h"
#include "dem/errors.h"

namespace demcal::jobs {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* phase_name(int p) { return p == 0 ? "settle" : p == 1 ? "lift" : "rest"; }

json run_simulation(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                    const JobHooks& hooks) {
  const io::SimulateJob& sj = job.simulate;
  dem::ReposeTestDef def = sj.run_def();
  def.world.threads = options.threads;
  std::function<void(const dem::Progress&)> step;
  if (hooks.progress) {
    step = [&](const dem::Progress& p) {
      hooks.progress({phase_name(p.phase), 0, 1, 0, 0, p.t, p.t_max});
    };
  }
  const dem::ReposeTestResult r = dem::run_repose_test(def, step, hooks.stop);
  const json result = io::write_simulation_files(out_dir, sj, r);
  if (hooks.progress) hooks.progress({"done", 1, 1, 1, 0, r.simulated_s, sj.def.max_time_s});
  return result;
}

/// A DEM simulator for a job, with its evaluation cache and the job's observers wired in: one
/// progress record updated from the method (phase, plan) and from the simulator's workers (each
/// finished request, the running simulation's clock).
class DemRun {
 public:
  DemRun(const calib::MeasuredDataSet& data, calib::DemSettings dem, const std::string& cache_path,
         const std::string& out_dir, const JobOptions& options, const JobHooks& hooks)
      : hooks_(hooks) {
    if (options.workers > 0) dem.workers = options.workers;
    cache_ = options.cache;
    if (!cache_ && !cache_path.empty()) {
      const fs::path parent = fs::path(cache_path).parent_path();
      if (!parent.empty()) fs::create_directories(parent);
      own_cache_ = std::make_unique<calib::EvalCache>(cache_path);
      cache_ = own_cache_.get();
    }
    runs_dir_ = (fs::path(out_dir) / "runs").string();
    dem.runs_dir = runs_dir_;
    sim_ = std::make_unique<calib::DemSimulator>(data, dem, cache_, hooks.stop);
    sim_->set_executor(options.executor);
    calib::DemSimulator::Hooks h;
    h.on_step = [this](const dem::Progress& p) {
      std::lock_guard<std::mutex> lock(mutex_);
      state_.sim_time_s = p.t;
      state_.sim_end_s = p.t_max;
      publish();
    };
    h.on_result = [this](const calib::EvalRequest& r, const calib::Observation& o) {
      std::lock_guard<std::mutex> lock(mutex_);
      state_.done += 1;
      state_.planned = std::max(state_.planned, state_.done);
      if (o.cached) state_.cached += 1; else if (o.ok) state_.simulations += 1;
      if (hooks_.evaluation) hooks_.evaluation(r, o);
      publish();
    };
    sim_->set_hooks(std::move(h));
  }
  calib::DemSimulator& sim() { return *sim_; }
  const std::string& runs_dir() const { return runs_dir_; }
  /// The method's phase and plan.
  void plan(const std::string& phase, int planned) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_.phase = phase;
    state_.planned = std::max(planned, state_.done);
    publish();
  }

 private:
  void publish() {
    if (hooks_.progress) hooks_.progress(state_);
  }
  const JobHooks& hooks_;
  std::unique_ptr<calib::EvalCache> own_cache_;
  calib::EvalCache* cache_ = nullptr;
  std::string runs_dir_;
  std::unique_ptr<calib::DemSimulator> sim_;
  std::mutex mutex_;
  JobProgress state_;
};

json run_calibration_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                         const JobHooks& hooks) {
  const io::CalibrateJob& cj = job.calibrate;
  const auto t0 = std::chrono::steady_clock::now();
  calib::CalibrationResult result;
  std::string runs_dir;
  int simulations = 0, requests = 0;
  if (cj.simulator == "replay") {
    calib::ReplaySimulator sim(job.data);
    result = calib::run_calibration(cj.settings, job.data, sim, [&](const calib::CalibrationProgress& p) {
      if (hooks.progress) hooks.progress({p.phase, p.done, p.planned, 0, 0, 0, 0});
    });
    simulations = sim.simulations_run();
    requests = sim.requests();
  } else {
    DemRun run(job.data, cj.dem, cj.cache_path, out_dir, options, hooks);
    result = calib::run_calibration(cj.settings, job.data, run.sim(),
                                    [&](const calib::CalibrationProgress& p) { run.plan(p.phase, p.planned); });
    simulations = run.sim().simulations_run();
    requests = run.sim().requests();
    runs_dir = run.runs_dir();
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.simulations = simulations;
  result.requests = requests;
  report::write_calibration_report(out_dir, cj, result, job.data, runs_dir);
  return report::calibration_json(cj, result, job.data);
}

json run_diagnosis_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                       const JobHooks& hooks) {
  const io::DiagnoseJob& dj = job.diagnose;
  DemRun run(job.data, dj.dem, dj.cache_path, out_dir, options, hooks);
  const calib::DiagnosisResult result = calib::run_diagnosis(
      dj.settings, job.data, run.sim(), [&](const calib::DiagnoseProgress& p) { run.plan(p.phase, p.planned); });
  report::write_diagnosis_report(out_dir, dj, result, job.data);
  return report::diagnosis_json(dj, result, job.data);
}

json run_study_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                   const JobHooks& hooks) {
  const io::StudyJob& st = job.study;
  DemRun run(job.data, st.dem, st.cache_path, out_dir, options, hooks);
  const calib::StudyResult result = calib::run_study(
      st.settings, run.sim(), [&](const calib::StudyProgress& p) { run.plan(p.phase, p.planned); });
  report::write_study_report(out_dir, st, result, job.data);
  return report::study_json(st, result, job.data);
}

}  // namespace

PreparedJob prepare_job(const json& doc, const std::string& base_dir) {
  if (!doc.is_object()) throw InputError("(document)", "must be a JSON object");
  PreparedJob job;
  job.kind = doc.value("kind", "");
  if (!doc.contains("kind") || !doc["kind"].is_string()) {
    throw InputError("kind", "is required: simulate, calibrate, diagnose or study");
  }
  if (job.kind == "simulate") {
    job.simulate = io::parse_simulate_job(doc, base_dir);
  } else if (job.kind == "calibrate") {
    job.calibrate = io::parse_calibrate_job(doc, base_dir);
    job.data = io::load_job_data(job.calibrate);
  } else if (job.kind == "diagnose") {
    job.diagnose = io::parse_diagnose_job(doc, base_dir);
    job.data = io::load_diagnose_data(job.diagnose);
  } else if (job.kind == "study") {
    job.study = io::parse_study_job(doc, base_dir);
    job.data = io::load_study_data(job.study);
  } else {
    throw InputError("kind", "must be simulate, calibrate, diagnose or study (got '" + job.kind + "')");
  }
  job.name = doc.contains("name") && doc["name"].is_string() ? doc["name"].get<std::string>() : std::string();
  return job;
}

json execute_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                 const JobHooks& hooks) {
  fs::create_directories(out_dir);
  if (job.kind == "simulate") return run_simulation(job, out_dir, options, hooks);
  if (job.kind == "diagnose") return run_diagnosis_job(job, out_dir, options, hooks);
  if (job.kind == "study") return run_study_job(job, out_dir, options, hooks);
  return run_calibration_job(job, out_dir, options, hooks);
}

calib::TaskRunner evaluation_runner(std::shared_ptr<const PreparedJob> job) {
  const calib::DemSettings* dem = nullptr;
  if (job->kind == "calibrate" && job->calibrate.simulator == "dem") dem = &job->calibrate.dem;
  if (job->kind == "diagnose") dem = &job->diagnose.dem;
  if (job->kind == "study") dem = &job->study.dem;
  if (!dem) return calib::failing_runner("this job has no DEM evaluations");
  // No cache, no files: rank 0 keeps those. The simulator refers to the job's data set, so the
  // runner holds the job.
  auto sim = std::make_shared<const calib::DemSimulator>(job->data, *dem, nullptr);
  return [job, sim](const calib::EvalTask& t, const std::function<void(const dem::Progress&)>& step) {
    return sim->run_task(t, step);
  };
}

int serve_evaluations(const PreparedJob& job, calib::MpiFarm& farm) {
  return farm.serve(evaluation_runner(std::make_shared<const PreparedJob>(job)));
}

std::string result_file_name(const std::string& kind) {
  if (kind == "simulate") return "result.json";
  if (kind == "diagnose") return "diagnosis.json";
  if (kind == "study") return "study.json";
  return "calibration.json";
}

}  // namespace demcal::jobs
