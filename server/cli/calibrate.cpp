// demcal calibrate JOB.json --out DIR [--replay]: rolling-friction coefficients from measured
// angles, with intervals, identifiability and validation; calibration.json and report.md.
#include <cstdio>

#include "server/cli/commands.h"

namespace demcal::cli {

using nlohmann::json;

int run_calibrate(const CalibrateOptions& o) {
  json result;
  const int rc = run_job_file(o.job_path, o.sets, "calibrate", o.out_dir, o.workers, o.quiet, result, [&](json& doc) {
    if (o.replay) doc["simulator"] = "replay";
  }, o.exec);
  if (rc != 0 || result.is_null()) return rc;  // null: an MPI worker rank
  for (const json& c : result["coefficients"]) {
    std::printf("%-6s %-10s %s %.4f  [%.4f, %.4f]  %s\n", c["pair"].get<std::string>().c_str(),
                c["experiment"].get<std::string>().c_str(),
                !c["identifiable"].get<bool>() ? "n/d " : c.value("one_sided", false) ? "1-sd" : "root",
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
