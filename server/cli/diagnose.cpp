// demcal diagnose JOB.json --out DIR: the closing loop (residuals, tracing, adding an effect).
// demcal synth JOB.json --out DATA.json: synthetic "measured" data with a hidden effect.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/diagnose/synth.h"
#include "calibrate/io/result_files.h"
#include "calibrate/simulators/dem_simulator.h"
#include "dem/errors.h"
#include "server/cli/commands.h"

namespace demcal::cli {

namespace fs = std::filesystem;
using nlohmann::json;

int run_diagnose(const DiagnoseOptions& o) {
  json r;
  const int rc = run_job_file(o.job_path, o.sets, "diagnose", o.out_dir, o.workers, o.quiet, r, {}, o.exec);
  if (rc != 0 || r.is_null()) return rc;  // null: an MPI worker rank
  const json& d = r["declared"];
  std::printf("declared: coefficient %.4f, chi2 %.2f (fitted %.2f, held out %.2f), p = %.3g: %s\n",
              d["coefficient"].get<double>(), d["chi2"].get<double>(), d["chi2_fitted"].get<double>(),
              d["chi2_held_out"].get<double>(), d["p_value"].get<double>(),
              r["misfit"].get<bool>() ? "misfit above noise" : "within noise");
  for (const json& c : r["ranking"]) {
    std::printf("  %-28s dBIC %8.2f  value %-10.4g coefficient %.4f%s\n", c["effect"].get<std::string>().c_str(),
                c["delta_bic"].get<double>(), c["value"].get<double>(), c["coefficient"].get<double>(),
                c["identifiable"].get<bool>() ? "" : "  (not identifiable)");
  }
  if (r["added"].is_null()) {
    std::printf("added: nothing\n");
  } else {
    const json& a = r["added"];
    std::printf("added: %s = %.4g [%.4g, %.4g] %s; coefficient %.4f; chi2 after %.2f, p = %.3g, within noise: %s\n",
                a["effect"].get<std::string>().c_str(), a["value"].get<double>(), a["interval"][0].get<double>(),
                a["interval"][1].get<double>(), a["unit"].get<std::string>().c_str(), a["coefficient"].get<double>(),
                r["after"]["chi2"].get<double>(), r["after"]["p_value"].get<double>(),
                r["after"]["within_noise"].get<bool>() ? "yes" : "no");
  }
  std::printf("%d evaluations, %d simulations, %.1f s; %s/diagnosis.json, %s/diagnosis.md\n",
              r["runs"]["requests"].get<int>(), r["runs"]["simulations"].get<int>(), r["runs"]["wall_s"].get<double>(),
              o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

int run_synth(const SynthOptions& o) {
  json doc;
  if (!load_job(o.job_path, o.sets, doc)) return 2;
  io::SynthJob job;
  calib::MeasuredDataSet skeleton;
  try {
    job = io::parse_synth_job(doc, fs::path(o.job_path).parent_path().string());
    skeleton = calib::parse_measured_data(io::synth_skeleton(job), o.job_path);
  } catch (const InputError& e) {
    std::cerr << "error: " << o.job_path << ": " << e.field << ": " << e.rule << "\n";
    return 2;
  }
  if (o.workers > 0) job.dem.workers = o.workers;
  std::unique_ptr<calib::EvalCache> cache;
  if (!job.cache_path.empty()) cache = std::make_unique<calib::EvalCache>(job.cache_path);
  calib::DemSimulator sim(skeleton, job.dem, cache.get());
  ProgressPrinter printer(o.quiet);
  int done = 0;
  const int planned = static_cast<int>(job.experiments.size()) * job.replicates;
  calib::DemSimulator::Hooks hooks;
  std::mutex mutex;
  hooks.on_result = [&](const calib::EvalRequest&, const calib::Observation& ob) {
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    printer({"synth", done, planned, sim.simulations_run(), ob.cached ? 1 : 0, 0, 0});
  };
  sim.set_hooks(hooks);
  try {
    const json data = calib::synthesize(job, sim);
    const fs::path out(o.out_path);
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    io::write_text(out, data.dump(2) + "\n");
    for (const json& m : data["measured"]) {
      std::printf("%-12s angle %.2f ± %.2f deg, height %s mm, diameter %s mm\n", m["id"].get<std::string>().c_str(),
                  m["mean_deg"].get<double>(), m["std_deg"].get<double>(), m["pile_height_mm_replicates"].dump().c_str(),
                  m["pile_diameter_mm_replicates"].dump().c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "error: synth failed: " << e.what() << "\n";
    return 1;
  }
  std::printf("%d simulations; %s\n", sim.simulations_run(), o.out_path.c_str());
  return 0;
}

}  // namespace demcal::cli
