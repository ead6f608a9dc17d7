#include "server/service/runner.h"

#include <chrono>
#include <filesystem>
#include <optional>

#include <spdlog/spdlog.h>

#include "calibrate/io/sandbox.h"
#include "calibrate/jobs/execute.h"
#include "dem/errors.h"

namespace demcal::service {

using nlohmann::json;

namespace {

json progress_json(const jobs::JobProgress& p) {
  double fraction = 0;
  if (p.planned > 0 && p.done > 0) fraction = static_cast<double>(p.done) / p.planned;
  if (p.planned == 1 && p.done == 0 && p.sim_end_s > 0) fraction = std::min(0.99, p.sim_time_s / p.sim_end_s);
  return {{"phase", p.phase},           {"done", p.done},         {"planned", p.planned},
          {"fraction", std::min(1.0, fraction)},
          {"simulations", p.simulations}, {"cached", p.cached},
          {"sim_time_s", p.sim_time_s},   {"sim_end_s", p.sim_end_s}};
}

json evaluation_json(const calib::EvalRequest& r, const calib::Observation& o, const std::string& out_dir) {
  std::string artifact;
  if (!o.artifact.empty()) artifact = std::filesystem::path(o.artifact).lexically_relative(out_dir).string();
  return {{"experiment", r.experiment}, {"params", r.params},   {"replicate", r.replicate},
          {"ok", o.ok},                 {"error", o.error},     {"angle", o.angle},
          {"angle_x", o.angle_x},       {"angle_y", o.angle_y}, {"pile_height", o.pile_height},
          {"pile_diameter", o.pile_diameter}, {"settled", o.settled}, {"cached", o.cached},
          {"wall_s", o.wall_s},         {"artifact", artifact}, {"varied", r.varied},
          {"effects", r.effects}};  // what the run switches on beyond the table (a cheap fidelity's stiffness_scale)
}

}  // namespace

std::string farm_job_text(const json& document, const std::string& base_dir) {
  return json{{"document", document}, {"base_dir", base_dir}}.dump();
}

calib::TaskRunner open_farm_job(const std::string& text, const io::PathSandbox* sandbox) {
  const json j = json::parse(text);
  const io::SandboxScope scope(sandbox);
  try {
    return jobs::evaluation_runner(
        std::make_shared<const jobs::PreparedJob>(jobs::prepare_job(j.at("document"), j.at("base_dir").get<std::string>())));
  } catch (const InputError& e) {
    throw std::runtime_error(e.field + ": " + e.rule);
  }
}

Runner::Runner(JobStore& store, calib::EvalCache& cache, RunnerOptions options)
    : store_(store), cache_(cache), options_(std::move(options)) {}

Runner::~Runner() { shutdown(); }

void Runner::start() {
  for (int k = 0; k < options_.workers; ++k) threads_.emplace_back([this] { loop(); });
}

void Runner::shutdown() {
  if (stopping_.exchange(true)) {
    for (std::thread& t : threads_) if (t.joinable()) t.join();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, a] : active_) a->stop = true;
  }
  work_cv_.notify_all();
  bump();
  for (std::thread& t : threads_) if (t.joinable()) t.join();
}

void Runner::wake() { work_cv_.notify_one(); }

void Runner::bump() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++changes_;
  }
  change_cv_.notify_all();
}

std::uint64_t Runner::change_counter() {
  std::lock_guard<std::mutex> lock(mutex_);
  return changes_;
}

std::uint64_t Runner::wait_change(std::uint64_t seen, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  change_cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return changes_ != seen || stopping_; });
  return changes_;
}

bool Runner::cancel(std::int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(id);
  if (it == active_.end()) return false;
  it->second->cancel_requested = true;
  it->second->stop = true;
  return true;
}

json Runner::live_progress(std::int64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(id);
  return it == active_.end() ? json() : it->second->progress;
}

void Runner::loop() {
  while (!stopping_) {
    std::optional<JobRecord> job;
    try {
      job = store_.claim_next();
    } catch (const std::exception& e) {  // e.g. the database busy or full: try again later
      spdlog::error("cannot claim a job: {}", e.what());
    } catch (...) {
      spdlog::error("cannot claim a job");
    }
    if (!job) {
      std::unique_lock<std::mutex> lock(mutex_);
      work_cv_.wait_for(lock, std::chrono::seconds(2));  // also polls, in case a wake-up was missed
      continue;
    }
    const std::int64_t id = job->id;
    try {
      run(std::move(*job));
    } catch (const std::exception& e) {  // run() catches the job's own errors; this is the store failing
      spdlog::error("job {}: {}", id, e.what());
    } catch (...) {
      spdlog::error("job {}: unknown error", id);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_.erase(id);
    }
    bump();
  }
}

void Runner::run(JobRecord rec) {
  auto active = std::make_shared<Active>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_[rec.id] = active;
    if (stopping_) active->stop = true;
  }
  bump();
  std::string failure;        // a failed simulation inside the job
  std::mutex failure_mutex;
  jobs::JobHooks hooks;
  hooks.stop = &active->stop;
  hooks.progress = [&](const jobs::JobProgress& p) {
    const json pj = progress_json(p);
    bool save = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active->progress = pj;
      const auto now = std::chrono::steady_clock::now();
      if (p.done != active->saved_done || now - active->saved_at > std::chrono::seconds(1)) {
        active->saved_done = p.done;
        active->saved_at = now;
        save = true;
      }
    }
    if (save) {
      try {
        store_.set_progress(rec.id, pj);
      } catch (const std::exception& e) {  // progress is advisory: the job goes on
        spdlog::warn("job {}: progress not saved: {}", rec.id, e.what());
      }
    }
    bump();
  };
  hooks.evaluation = [&](const calib::EvalRequest& r, const calib::Observation& o) {
    try {
      store_.add_evaluation(rec.id, evaluation_json(r, o, rec.out_dir));
    } catch (const std::exception& e) {
      spdlog::warn("job {}: evaluation not saved: {}", rec.id, e.what());
    }
    if (!o.ok) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (failure.empty()) failure = "simulation of " + r.experiment + " replicate " + std::to_string(r.replicate) + " failed: " + o.error;
      active->stop = true;
    }
  };

  std::string state = "succeeded", error;
  bool requeue = false;
  try {
    store_.clear_evaluations(rec.id);
    const io::SandboxScope sandbox(options_.sandbox);
    const jobs::PreparedJob job = jobs::prepare_job(rec.document, options_.base_dir);
    jobs::JobOptions opt;
    opt.workers = options_.sim_workers;
    opt.cache = &cache_;
    std::optional<calib::MpiFarmJob> farm;
    if (options_.farm) {
      farm.emplace(*options_.farm, farm_job_text(rec.document, options_.base_dir), &active->stop);
      opt.executor = &*farm;
    }
    jobs::execute_job(job, rec.out_dir, opt, hooks);
  } catch (const Cancelled&) {
    std::lock_guard<std::mutex> lock(failure_mutex);
    if (!failure.empty()) {
      state = "failed";
      error = failure;
    } else if (active->cancel_requested || !stopping_) {
      state = "cancelled";
      error = "cancelled";
    } else {
      requeue = true;  // shutdown: the next start resumes it
    }
  } catch (const InputError& e) {
    state = "failed";
    error = e.field + ": " + e.rule;
  } catch (const std::exception& e) {
    state = "failed";
    error = e.what();
  } catch (...) {
    state = "failed";
    error = "the job stopped with an unknown error";
  }
  {
    std::lock_guard<std::mutex> lock(failure_mutex);
    if (state == "succeeded" && !failure.empty()) {
      state = "failed";
      error = failure;
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!active->progress.empty()) store_.set_progress(rec.id, active->progress);
  }
  if (requeue) {
    store_.requeue(rec.id);
  } else {
    store_.finish(rec.id, state, error);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_.erase(rec.id);
  }
  bump();
}

}  // namespace demcal::service
