// demcal study JOB.json --out DIR: the effect of each modelling term on each observable, with
// error bars; study.json, report.md and the tornado charts.
#include <cstdio>

#include "server/cli/commands.h"

namespace demcal::cli {

using nlohmann::json;

int run_study(const StudyOptions& o) {
  json r;
  const int rc = run_job_file(o.job_path, o.sets, "study", o.out_dir, o.workers, o.quiet, r, {}, o.exec);
  if (rc != 0 || r.is_null()) return rc;  // null: an MPI worker rank
  for (const json& b : r["baseline"]) {
    std::printf("baseline %-10s %-14s %9.3f ± %.3f %s\n", b["experiment"].get<std::string>().c_str(),
                b["observable"].get<std::string>().c_str(), b["mean"].get<double>(), b["se"].get<double>(),
                b["unit"].get<std::string>().c_str());
  }
  for (const json& t : r["terms"]) {
    for (const json& p : t["points"]) {
      for (const json& e : p["effects"]) {
        std::printf("%-28s %-6s %-10s %-14s delta %+9.3f ± %.3f  z %+7.2f\n", t["name"].get<std::string>().c_str(),
                    p["label"].get<std::string>().c_str(), e["experiment"].get<std::string>().c_str(),
                    e["observable"].get<std::string>().c_str(), e["delta"].get<double>(), e["se"].get<double>(),
                    e["z"].get<double>());
      }
    }
  }
  std::printf("%d evaluations, %d simulations, %d cached, %.1f s; %s/study.json, %s/report.md\n",
              r["requests"].get<int>(), r["simulations"].get<int>(), r["cached"].get<int>(), r["wall_s"].get<double>(),
              o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

}  // namespace demcal::cli
