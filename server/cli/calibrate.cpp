// demcal calibrate JOB.json --out DIR [--replay]: rolling-friction coefficients from measured
// angles, with intervals, identifiability and validation; calibration.json and report.md.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <mutex>

#include "calibrate/jobs/execute.h"
#include "dem/errors.h"
#include "server/cli/commands.h"

namespace demcal::cli {

namespace fs = std::filesystem;
using nlohmann::json;

void ProgressPrinter::operator()(const jobs::JobProgress& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (quiet_ || (p.done == last_done_ && p.phase == last_phase_)) return;  // not the simulation clock
  last_done_ = p.done;
  last_phase_ = p.phase;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  std::fprintf(stderr, "[%6.0f s] %s: %d/%d evaluations, %d simulations run\n", el, p.phase.c_str(), p.done, p.planned,
               p.simulations);
}

int run_calibrate(const CalibrateOptions& o) {
  json doc;
  if (!load_job(o.job_path, o.sets, doc)) return 2;
  if (o.replay) doc["simulator"] = "replay";
  if (!doc.contains("kind")) doc["kind"] = "calibrate";
  jobs::PreparedJob job;
  try {
    job = jobs::prepare_job(doc, fs::path(o.job_path).parent_path().string());
    if (job.kind != "calibrate") throw InputError("kind", "must be 'calibrate' for demcal calibrate (got '" + job.kind + "')");
  } catch (const InputError& e) {
    std::cerr << "error: " << o.job_path << ": " << e.field << ": " << e.rule << "\n";
    return 2;
  }
  ProgressPrinter printer(o.quiet);
  jobs::JobHooks hooks;
  hooks.progress = [&](const jobs::JobProgress& p) { printer(p); };
  json result;
  try {
    result = jobs::execute_job(job, o.out_dir, {1, o.workers, nullptr}, hooks);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.field << ": " << e.rule << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: calibration failed: " << e.what() << "\n";
    return 1;
  }
  for (const json& c : result["coefficients"]) {
    std::printf("%-6s %-10s %s %.4f  [%.4f, %.4f]  %s\n", c["pair"].get<std::string>().c_str(),
                c["experiment"].get<std::string>().c_str(), c["identifiable"].get<bool>() ? "root" : "n/d ",
                c["value"].get<double>(), c["interval"][0].get<double>(), c["interval"][1].get<double>(),
                c["note"].get<std::string>().c_str());
  }
  for (const json& v : result["validation"]) {
    std::printf("validate %-10s measured %.2f simulated %.2f  error %.2f %%\n", v["experiment"].get<std::string>().c_str(),
                v["measured_deg"].get<double>(), v["simulated_deg"].get<double>(), v["relative_error_pct"].get<double>());
  }
  std::printf("%d evaluations, %d simulations, %.1f s; %s/calibration.json, %s/report.md\n", result["requests"].get<int>(),
              result["simulations"].get<int>(), result["wall_s"].get<double>(), o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

}  // namespace demcal::cli
