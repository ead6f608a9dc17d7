// Shared by the subcommands that take a job file.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "calibrate/exec/mpi_farm.h"
#include "calibrate/io/json_reader.h"
#include "calibrate/io/simulate_job.h"
#include "dem/errors.h"
#include "server/cli/commands.h"

namespace demcal::cli {

bool load_job(const std::string& path, const std::vector<std::string>& sets, nlohmann::json& doc) {
  std::ifstream in(path);
  doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded()) {
    std::cerr << "error: " << path << ": not valid JSON\n";
    return false;
  }
  try {
    for (const std::string& s : sets) {
      if (!io::is_parameter_path(s.substr(0, s.find('=')))) io::apply_override(doc, s);  // the others: after parsing
    }
  } catch (const InputError& e) {
    std::cerr << "error: " << path << ": " << e.field << ": " << e.rule << "\n";
    return false;
  }
  return true;
}

bool apply_parameter_sets(const std::string& path, const std::vector<std::string>& sets, io::SimulateJob* job) {
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || !io::is_parameter_path(s.substr(0, eq))) continue;
    try {
      if (!job) throw InputError("--set " + s.substr(0, eq), "parameter paths apply to simulate jobs only");
      io::set_parameter(*job, s.substr(0, eq), s.substr(eq + 1));
    } catch (const InputError& e) {
      std::cerr << "error: " << path << ": " << e.field << ": " << e.rule << "\n";
      return false;
    }
  }
  return true;
}

void ProgressPrinter::operator()(const jobs::JobProgress& p) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (quiet_ || (p.done == last_done_ && p.phase == last_phase_)) return;  // not the simulation clock
  last_done_ = p.done;
  last_phase_ = p.phase;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  std::fprintf(stderr, "[%6.0f s] %s: %d/%d evaluations, %d simulations run\n", el, p.phase.c_str(), p.done, p.planned,
               p.simulations);
}

int run_job_file(const std::string& path, const std::vector<std::string>& sets, const std::string& kind,
                 const std::string& out_dir, int workers, bool quiet, nlohmann::json& result,
                 const std::function<void(nlohmann::json&)>& adjust, const ExecutorOptions& exec) {
  result = nullptr;
  // Under MPI every rank reads the job; rank 0 runs it, the others serve its evaluations. The
  // farm is destroyed (its workers told to stop) before the session ends MPI.
  std::optional<calib::MpiSession> session;
  std::optional<calib::MpiFarm> farm;
  if (exec.executor == "mpi") {
    try {
      session.emplace();
    } catch (const std::exception& e) {
      std::cerr << "error: --executor mpi: " << e.what() << "\n";
      return 1;
    }
    farm.emplace(*session, calib::MpiFarmSettings{exec.mpi_silence_s, nullptr});
  }
  const bool worker = farm && farm->rank() > 0;
  nlohmann::json doc;
  if (!load_job(path, sets, doc) || !apply_parameter_sets(path, sets, nullptr)) return 2;
  if (adjust) adjust(doc);
  if (!doc.contains("kind")) doc["kind"] = kind;
  jobs::PreparedJob job;
  try {
    job = jobs::prepare_job(doc, std::filesystem::path(path).parent_path().string());
    if (job.kind != kind) throw InputError("kind", "must be '" + kind + "' for demcal " + kind + " (got '" + job.kind + "')");
  } catch (const InputError& e) {
    std::cerr << "error: " << path << ": " << e.field << ": " << e.rule << "\n";
    return 2;
  }
  if (worker) {
    try {
      jobs::serve_evaluations(job, *farm);
    } catch (const std::exception& e) {
      std::cerr << "error: MPI rank " << farm->rank() << ": " << e.what() << "\n";
      return 1;
    }
    return 0;
  }
  if (farm) {  // one line, also with --quiet: which launch this was
    std::fprintf(stderr, "MPI task farm: %d ranks, rank 0 runs the %s and %d simulate\n", session->size(), kind.c_str(),
                 session->size() - 1);
  }
  ProgressPrinter printer(quiet);
  jobs::JobHooks hooks;
  hooks.progress = [&](const jobs::JobProgress& p) { printer(p); };
  try {
    jobs::JobOptions options{1, workers, nullptr, farm ? &*farm : nullptr};
    result = jobs::execute_job(job, out_dir, options, hooks);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.field << ": " << e.rule << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << kind << " failed: " << e.what() << "\n";
    return 1;
  } catch (...) {  // caught here, so that the farm's destructor still releases the workers
    std::cerr << "error: " << kind << " failed with an unknown error\n";
    return 1;
  }
  return 0;
}

}  // namespace demcal::cli
