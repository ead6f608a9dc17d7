#include "calibrate/jobs/execute.h"

#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>

#include "calibrate/io/json_reader.h"
#include "calibrate/io/result_files.h"
#include "calibrate/report/calibration_report.h"
#include "calibrate/simulators/dem_simulator.h"
#include "calibrate/simulators/replay_simulator.h"
#include "dem/errors.h"

namespace demcal::jobs {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* phase_name(int p) { return p == 0 ? "settle" : p == 1 ? "lift" : "rest"; }

json run_simulation(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                    const JobHooks& hooks) {
  io::SimulateJob sj = job.simulate;
  sj.def.world.threads = options.threads;
  std::function<void(const dem::Progress&)> step;
  if (hooks.progress) {
    step = [&](const dem::Progress& p) {
      hooks.progress({phase_name(p.phase), 0, 1, 0, 0, p.t, p.t_max});
    };
  }
  const dem::ReposeTestResult r = dem::run_repose_test(sj.def, step, hooks.stop);
  const json result = io::repose_result_json(sj, r);
  const fs::path out(out_dir);
  io::write_text(out / "result.json", result.dump(2) + "\n");
  io::write_timeseries_csv(out / "timeseries.csv", r);
  io::write_silhouette_csv(out / "silhouette.csv", r.measurement);
  dem::write_vtu((out / "final.vtu").string(), r.points);
  io::write_dump(out / "final.dump", r);
  if (hooks.progress) hooks.progress({"done", 1, 1, 1, 0, r.simulated_s, sj.def.max_time_s});
  return result;
}

json run_calibration_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                         const JobHooks& hooks) {
  io::CalibrateJob cj = job.calibrate;
  if (options.workers > 0) cj.dem.workers = options.workers;
  const std::string runs_dir = (fs::path(out_dir) / "runs").string();
  std::unique_ptr<calib::EvalCache> own_cache;
  calib::EvalCache* cache = options.cache;
  std::unique_ptr<calib::Simulator> sim;
  calib::DemSimulator* dem_sim = nullptr;
  if (cj.simulator == "replay") {
    sim = std::make_unique<calib::ReplaySimulator>(job.data);
  } else {
    if (!cache && !cj.cache_path.empty()) {
      const fs::path parent = fs::path(cj.cache_path).parent_path();
      if (!parent.empty()) fs::create_directories(parent);
      own_cache = std::make_unique<calib::EvalCache>(cj.cache_path);
      cache = own_cache.get();
    }
    cj.dem.runs_dir = runs_dir;
    auto d = std::make_unique<calib::DemSimulator>(job.data, cj.dem, cache, hooks.stop);
    dem_sim = d.get();
    sim = std::move(d);
  }

  // One progress record, updated from the calibration (phase, plan) and from the simulator's
  // workers (each finished request, the running simulation's clock).
  std::mutex mutex;
  JobProgress state;
  auto publish = [&] {
    if (hooks.progress) hooks.progress(state);
  };
  if (dem_sim) {
    calib::DemSimulator::Hooks h;
    h.on_step = [&](const dem::Progress& p) {
      std::lock_guard<std::mutex> lock(mutex);
      state.sim_time_s = p.t;
      state.sim_end_s = p.t_max;
      publish();
    };
    h.on_result = [&](const calib::EvalRequest& r, const calib::Observation& o) {
      std::lock_guard<std::mutex> lock(mutex);
      state.done += 1;
      state.planned = std::max(state.planned, state.done);
      if (o.cached) state.cached += 1; else if (o.ok) state.simulations += 1;
      if (hooks.evaluation) hooks.evaluation(r, o);
      publish();
    };
    dem_sim->set_hooks(std::move(h));
  }
  auto on_plan = [&](const calib::CalibrationProgress& p) {
    std::lock_guard<std::mutex> lock(mutex);
    state.phase = p.phase;
    state.planned = std::max(p.planned, state.done);
    if (!dem_sim) state.done = p.done;
    publish();
  };

  const auto t0 = std::chrono::steady_clock::now();
  calib::CalibrationResult result = calib::run_calibration(cj.settings, job.data, *sim, on_plan);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.simulations = sim->simulations_run();
  result.requests = sim->requests();
  report::write_calibration_report(out_dir, cj, result, job.data, dem_sim ? runs_dir : "");
  return report::calibration_json(cj, result, job.data);
}

}  // namespace

PreparedJob prepare_job(const json& doc, const std::string& base_dir) {
  if (!doc.is_object()) throw InputError("(document)", "must be a JSON object");
  PreparedJob job;
  job.kind = doc.value("kind", "");
  if (!doc.contains("kind") || !doc["kind"].is_string()) throw InputError("kind", "is required: simulate or calibrate");
  if (job.kind == "simulate") {
    job.simulate = io::parse_simulate_job(doc, base_dir);
  } else if (job.kind == "calibrate") {
    job.calibrate = io::parse_calibrate_job(doc, base_dir);
    job.data = io::load_job_data(job.calibrate);
  } else {
    throw InputError("kind", "must be simulate or calibrate (got '" + job.kind + "')");
  }
  job.name = doc.contains("name") && doc["name"].is_string() ? doc["name"].get<std::string>() : std::string();
  return job;
}

json execute_job(const PreparedJob& job, const std::string& out_dir, const JobOptions& options,
                 const JobHooks& hooks) {
  fs::create_directories(out_dir);
  if (job.kind == "simulate") return run_simulation(job, out_dir, options, hooks);
  return run_calibration_job(job, out_dir, options, hooks);
}

std::string result_file_name(const std::string& kind) {
  return kind == "simulate" ? "result.json" : kind == "diagnose" ? "diagnosis.json" : "calibration.json";
}

}  // namespace demcal::jobs
