// demcal calibrate JOB.json --out DIR [--replay]: rolling-friction coefficients from measured
// angles, with intervals, identifiability and validation; calibration.json and report.md.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/io/calibrate_job.h"
#include "calibrate/io/json_reader.h"
#include "calibrate/report/calibration_report.h"
#include "calibrate/simulators/dem_simulator.h"
#include "calibrate/simulators/replay_simulator.h"
#include "dem/errors.h"
#include "server/cli/commands.h"

namespace demcal::cli {

namespace fs = std::filesystem;
using nlohmann::json;

int run_calibrate(const CalibrateOptions& o) {
  json doc;
  if (!load_job(o.job_path, o.sets, doc)) return 2;
  io::CalibrateJob job;
  calib::MeasuredDataSet data;
  try {
    if (o.replay) doc["simulator"] = "replay";
    job = io::parse_calibrate_job(doc, fs::path(o.job_path).parent_path().string());
    if (o.workers > 0) job.dem.workers = o.workers;
    data = calib::load_measured_data(job.data_path);
    for (const std::string& id : job.settings.validate) data.experiment(id);
  } catch (const InputError& e) {
    std::cerr << "error: " << o.job_path << ": " << e.field << ": " << e.rule << "\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    std::cerr << "error: cannot create " << o.out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  std::unique_ptr<calib::EvalCache> cache;
  std::unique_ptr<calib::Simulator> sim;
  const std::string runs_dir = (fs::path(o.out_dir) / "runs").string();
  if (job.simulator == "replay") {
    sim = std::make_unique<calib::ReplaySimulator>(data);
  } else {
    if (!job.cache_path.empty()) {
      fs::create_directories(fs::path(job.cache_path).parent_path().empty() ? fs::path(".")
                                                                            : fs::path(job.cache_path).parent_path());
      cache = std::make_unique<calib::EvalCache>(job.cache_path);
    }
    job.dem.runs_dir = runs_dir;
    sim = std::make_unique<calib::DemSimulator>(data, job.dem, cache.get());
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](const calib::CalibrationProgress& p) {
    if (o.quiet) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "[%6.0f s] %s: %d/%d evaluations, %d simulations run\n", el, p.phase.c_str(), p.done, p.planned,
                 sim->simulations_run());
  };
  calib::CalibrationResult result;
  try {
    result = calib::run_calibration(job.settings, data, *sim, progress);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.field << ": " << e.rule << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: calibration failed: " << e.what() << "\n";
    return 1;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.simulations = sim->simulations_run();
  result.requests = sim->requests();
  try {
    report::write_calibration_report(o.out_dir, job, result, data, job.simulator == "dem" ? runs_dir : "");
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  for (const calib::CoefficientResult& c : result.steps) {
    std::printf("%-6s %-10s %s %.4f  [%.4f, %.4f]  %s\n", c.pair.c_str(), c.experiment.c_str(),
                c.identifiable ? "root" : "n/d ", c.value, c.lo, c.hi, c.note.c_str());
  }
  for (const calib::ValidationRow& v : result.validation) {
    std::printf("validate %-10s measured %.2f simulated %.2f  error %.2f %%\n", v.experiment.c_str(), v.measured,
                v.simulated, 100 * v.relative_error);
  }
  std::printf("%d evaluations, %d simulations, %.1f s; %s/calibration.json, %s/report.md\n", result.requests,
              result.simulations, result.wall_s, o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

}  // namespace demcal::cli
