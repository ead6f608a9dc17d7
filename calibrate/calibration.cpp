// run_calibration: settings checks, method dispatch, validation, and the helpers the methods
// share.
//
// What it guarantees:
//  * every problem with the settings or the data is an InputError naming the field
//    ("calibration.method", "calibration.bounds.HT-S", "measured.MIX-Al.angle") and is raised
//    before the first simulation, so a bad job costs nothing;
//  * the simulator sees whole batches: a sweep, one optimiser step, a Jacobian or the
//    validation set goes out in one evaluate() call so that the simulator may run it in
//    parallel; progress is reported after each batch with the phase and the requests done
//    against those planned;
//  * the result's table always holds all six pairs: fitted, kept at the middle of the allowed
//    interval where the data do not determine them, or at the fixed value (settings.fixed,
//    0.05 by default) where no experiment involves them, each case said in a note;
//  * validation predicts the listed experiments (all with role "validation" when none are
//    listed) with the final table and reports |sim − meas| / meas; a validation experiment
//    that a method fitted on is flagged, since its row is then no held-out check.
#include "calibrate/calibration.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <stdexcept>
#include <thread>
#include <utility>

#include "calibrate/methods/method.h"
#include "calibrate/simulators/replay_simulator.h"
#include "calibrate/solvers/root_nlopt.h"
#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/distributions.h"
#include "calibrate/stats/summary.h"
#include "dem/errors.h"

namespace demcal::calib {

namespace detail {

RunContext::RunContext(const CalibrationSettings& s, const MeasuredDataSet& d, Simulator& simulator,
                       const std::function<void(const CalibrationProgress&)>& progress)
    : settings(s), data(d), sim(simulator), z(z_from_confidence(s.confidence)), progress_(progress) {}

struct RunContext::SharedJob {
  const std::vector<EvalRequest>* batch = nullptr;  // waiting on this batch
  std::string phase;
  std::vector<Observation> result;
  std::exception_ptr error;  // the merged call's, for every job in it
  bool ready = false, running = true;
  int requests = 0, simulations = 0;
};

struct RunContext::Shared {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<SharedJob> jobs;
  bool flushing = false;
};

RunContext::~RunContext() = default;

namespace {
/// Did the simulator run this observation (rather than answer it from its cache)? The DEM
/// simulator's own count, but for a run whose files could not be written (counted there, failed
/// here); side_by_side needs a simulator that runs batches in parallel, i.e. the DEM one.
int simulated(const Observation& o) { return o.ok && !o.cached ? 1 : 0; }

/// The side_by_side run a thread works for, and its job there (set by the thread itself).
thread_local const void* tl_shared = nullptr;
thread_local size_t tl_job = 0;
}  // namespace

RunContext::SharedJob& RunContext::my_job() const {
  if (!shared_ || tl_shared != shared_.get())
    throw std::logic_error("RunContext: a call from a thread that is not one of side_by_side's jobs");
  return shared_->jobs[tl_job];
}

std::vector<Observation> RunContext::send(const std::vector<EvalRequest>& batch, const std::string& phase) {
  if (progress_) progress_({phase, done_, std::max(planned_, done_)});
  std::vector<Observation> out = sim.evaluate(batch);
  done_ += static_cast<int>(batch.size());
  if (progress_) progress_({phase, done_, std::max(planned_, done_)});
  return out;
}

std::vector<Observation> RunContext::evaluate(const std::vector<EvalRequest>& batch, const std::string& phase) {
  if (!shared_) {
    const int requests0 = sim.requests(), simulations0 = sim.simulations_run();
    std::vector<Observation> out = send(batch, phase);
    requests_ += sim.requests() - requests0;
    simulations_ += sim.simulations_run() - simulations0;
    return out;
  }
  std::unique_lock<std::mutex> lock(shared_->mutex);
  SharedJob& me = my_job();
  me.batch = &batch;
  me.phase = phase;
  me.ready = false;
  flush(lock);
  shared_->changed.wait(lock, [&] { return me.ready; });
  if (me.error) std::rethrow_exception(std::exchange(me.error, nullptr));
  return std::move(me.result);
}

/// With the lock held: if every running job waits on a batch, sends them as one (the lock
/// released meanwhile: no job can change while all wait) and hands each its part.
void RunContext::flush(std::unique_lock<std::mutex>& lock) {
  Shared& sh = *shared_;
  bool all_wait = !sh.flushing;
  bool any = false;
  for (const SharedJob& j : sh.jobs) {
    if (!j.running) continue;
    any = true;
    all_wait = all_wait && j.batch && !j.ready;
  }
  if (!any || !all_wait) return;
  sh.flushing = true;
  // Unlocked from here to the hand-over: every running job waits, and `flushing` keeps any
  // other flush out. Whatever throws (the simulator's Cancelled, an allocation) reaches every
  // waiting job as its batch's error, and the flag is always cleared.
  lock.unlock();
  std::exception_ptr error;
  std::vector<Observation> out;
  try {
    std::vector<EvalRequest> merged;
    std::string phase;
    for (const SharedJob& j : sh.jobs) {
      if (!j.running) continue;
      merged.insert(merged.end(), j.batch->begin(), j.batch->end());
      phase += (phase.empty() ? "" : " | ") + j.phase;
    }
    out = send(merged, phase);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  size_t at = 0;
  for (SharedJob& j : sh.jobs) {
    if (!j.running) continue;
    const size_t n = j.batch->size();
    if (!error) {
      try {
        j.result.assign(std::make_move_iterator(out.begin() + at), std::make_move_iterator(out.begin() + at + n));
        j.requests += static_cast<int>(n);
        for (const Observation& o : j.result) j.simulations += simulated(o);
      } catch (...) {
        error = std::current_exception();  // this job and the ones after it
      }
    }
    if (error) j.error = error;
    at += n;
    j.batch = nullptr;
    j.ready = true;
  }
  sh.flushing = false;
  sh.changed.notify_all();
}

void RunContext::side_by_side(const std::vector<std::function<void()>>& jobs) {
  if (jobs.size() < 2 || !sim.runs_batches_in_parallel() || shared_) {
    for (const auto& job : jobs) job();
    return;
  }
  shared_ = std::make_unique<Shared>();
  shared_->jobs.resize(jobs.size());  // every job counts as running until its thread ends it
  std::vector<std::exception_ptr> errors(jobs.size());
  std::vector<std::thread> threads;
  threads.reserve(jobs.size());
  std::exception_ptr start_failed;
  try {
    for (size_t k = 0; k < jobs.size(); ++k) {
      threads.emplace_back([&, k] {
        tl_shared = shared_.get();
        tl_job = k;
        try {
          jobs[k]();
        } catch (...) {
          errors[k] = std::current_exception();
        }
        std::unique_lock<std::mutex> ended(shared_->mutex);
        shared_->jobs[k].running = false;
        flush(ended);  // the others may all be waiting on this one
        tl_shared = nullptr;
      });
    }
  } catch (...) {  // a thread could not be started: the jobs without one never run
    start_failed = std::current_exception();
    std::unique_lock<std::mutex> lock(shared_->mutex);
    for (size_t k = threads.size(); k < jobs.size(); ++k) shared_->jobs[k].running = false;
    flush(lock);  // the started ones may all be waiting
  }
  for (std::thread& t : threads) t.join();
  for (const SharedJob& j : shared_->jobs) {
    requests_ += j.requests;
    simulations_ += j.simulations;
  }
  shared_.reset();
  if (start_failed) std::rethrow_exception(start_failed);
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

void RunContext::plan(int requests) {
  if (!shared_) {
    planned_ += requests;
    return;
  }
  std::lock_guard<std::mutex> lock(shared_->mutex);
  planned_ += requests;
}

int RunContext::requests_made() const {
  if (!shared_) return requests_;
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return my_job().requests;
}

int RunContext::simulations_made() const {
  if (!shared_) return simulations_;
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return my_job().simulations;
}

void RunContext::finish(const std::string& phase) {
  planned_ = done_;
  if (progress_) progress_({phase, done_, planned_});
}

Target target_of(const RunContext& ctx, const Experiment& e) {
  const std::string& obs = ctx.settings.observable;
  const auto it = e.observed.find(obs);
  if (it == e.observed.end())
    throw InputError("measured." + e.id + "." + obs, "is required to calibrate on this experiment");
  double ss = 0;
  int dof = 0;
  for (const Experiment& x : ctx.data.experiments) {
    const auto o = x.observed.find(obs);
    if (o == x.observed.end() || o->second.std <= 0 || o->second.n < 2) continue;
    ss += (o->second.n - 1) * o->second.std * o->second.std;
    dof += o->second.n - 1;
  }
  const double pooled = dof > 0 ? std::sqrt(ss / dof) : 0.0;
  Target t;
  t.mean = it->second.mean;
  t.se = it->second.std_error(pooled);
  if (it->second.std <= 0)
    t.note = e.id + " gives no spread for " + obs + "; its standard error uses the pooled std of the data set's "
             "replicated measurements, " + fmt(pooled, 3) + " (n = " + std::to_string(std::max(1, it->second.n)) + ")";
  return t;
}

std::set<std::string> species_of(const Experiment& e) {
  std::set<std::string> s;
  for (const auto& [code, count] : e.composition)
    if (count > 0) s.insert(code);
  return s;
}

const Experiment* find_experiment(const MeasuredDataSet& data, const std::set<std::string>& species,
                                  const std::string& role, std::string* note) {
  const Experiment* found = nullptr;
  for (const Experiment& e : data.experiments) {
    if (species_of(e) != species || (!role.empty() && e.role != role)) continue;
    if (!found) {
      found = &e;
    } else if (note) {
      *note = "several experiments match; " + found->id + " is used, " + e.id + " is not";
    }
  }
  return found;
}

bool involves(const Experiment& e, const std::string& pair) {
  const std::set<std::string> s = species_of(e);
  const std::size_t dash = pair.find('-');
  return s.count(pair.substr(0, dash)) && s.count(pair.substr(dash + 1));
}

std::string canonical_pair_name(const std::string& name, const std::string& field) {
  const std::size_t dash = name.find('-');
  if (dash == std::string::npos) throw InputError(field, "'" + name + "' is not a pair (e.g. HT-S)");
  try {
    return canonical_pair(name.substr(0, dash), name.substr(dash + 1));
  } catch (const InputError& err) {
    throw InputError(field, err.rule);
  }
}

Bounds bounds_for(const CalibrationSettings& s, const std::string& pair) {
  for (const auto& [key, b] : s.bounds)
    if (key == pair || (key != "all" && pair != "all" && canonical_pair_name(key, "calibration.bounds") == pair)) return b;
  return s.default_bounds;
}

std::vector<double> sweep_for(const CalibrationSettings& s, const std::string& pair, const Bounds& b) {
  for (const auto& [key, v] : s.sweeps)
    if (key == pair || (key != "all" && pair != "all" && canonical_pair_name(key, "calibration.sweeps") == pair)) return v;
  if (!s.sweep.empty()) return s.sweep;
  std::vector<double> v;
  for (int i = 0; i < 4; ++i) v.push_back(b.lo + (b.hi - b.lo) * i / 3.0);
  return v;
}

bool has_explicit_sweep(const CalibrationSettings& s, const std::string& pair) {
  if (!s.sweep.empty()) return true;
  for (const auto& [key, v] : s.sweeps)
    if (key == pair || (key != "all" && pair != "all" && canonical_pair_name(key, "calibration.sweeps") == pair)) return true;
  return false;
}

ParamValues initial_table(const CalibrationSettings& s) {
  ParamValues t;
  for (const std::string& p : pair_names()) t[p] = 0.05;
  for (const auto& [key, v] : s.fixed) t[canonical_pair_name(key, "calibration.fixed." + key)] = v;
  return t;
}

ParamValues with_value(ParamValues base, const std::string& pair, double mu) {
  if (pair == "all") {
    for (const std::string& p : pair_names()) base[p] = mu;
  } else {
    base[pair] = mu;
  }
  return base;
}

double table_value(const CoefficientResult& r) { return r.identifiable ? r.value : 0.5 * (r.lo + r.hi); }

}  // namespace detail

namespace {

using namespace detail;

void check_bounds(const Bounds& b, const std::string& field) {
  if (!(b.lo >= 0) || !(b.hi > b.lo)) throw InputError(field, "needs 0 ≤ lo < hi");
}

void check_sweep(const std::vector<double>& v, const std::string& fit, const std::string& field) {
  std::set<double> distinct;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= 0)) throw InputError(field + "[" + std::to_string(i) + "]", "must be ≥ 0");
    distinct.insert(v[i]);
  }
  const std::size_t need = fit == "quadratic" ? 3 : 2;
  if (distinct.size() < need)
    throw InputError(field, "the " + fit + " fit needs at least " + std::to_string(need) + " distinct values");
}

void check_settings(const CalibrationSettings& s, const MeasuredDataSet& data) {
  if (s.method != "detailed" && s.method != "unified" && s.method != "joint")
    throw InputError("calibration.method", "must be detailed, unified or joint");
  if (s.solver != "surrogate" && s.solver != "nlopt") throw InputError("calibration.solver", "must be surrogate or nlopt");
  if (s.fit != "linear" && s.fit != "quadratic" && s.fit != "gp")
    throw InputError("calibration.fit", "must be linear, quadratic or gp");
  if (s.replicates < 1) throw InputError("calibration.replicates", "must be ≥ 1");
  if (s.max_evaluations < 1) throw InputError("calibration.max_evaluations", "must be ≥ 1");
  if (!(s.confidence > 0 && s.confidence < 1)) throw InputError("calibration.confidence", "must lie in (0, 1)");
  if (!(s.sim_std_floor >= 0)) throw InputError("calibration.sim_std_floor", "must be ≥ 0");
  Observation probe;
  try {
    probe.get(s.observable);
  } catch (const InputError& e) {
    throw InputError("calibration.observable", e.rule);
  }
  check_bounds(s.default_bounds, "calibration.default_bounds");
  for (const auto& [key, b] : s.bounds) {
    if (key != "all") canonical_pair_name(key, "calibration.bounds." + key);
    check_bounds(b, "calibration.bounds." + key);
  }
  for (const auto& [key, v] : s.fixed) {
    canonical_pair_name(key, "calibration.fixed." + key);
    if (!(v >= 0)) throw InputError("calibration.fixed." + key, "must be ≥ 0");
  }
  if (s.solver == "surrogate" && s.method != "joint") {
    if (!s.sweep.empty()) check_sweep(s.sweep, s.fit, "calibration.sweep");
    for (const auto& [key, v] : s.sweeps) {
      if (key != "all") canonical_pair_name(key, "calibration.sweeps." + key);
      check_sweep(v, s.fit, "calibration.sweeps." + key);
    }
  }
  if (s.solver == "nlopt" && s.method != "joint") check_nlopt_algorithm(s.algorithm, 1, "calibration.algorithm");
  for (std::size_t i = 0; i < s.validate.size(); ++i) {
    bool known = false;
    for (const Experiment& e : data.experiments) known = known || e.id == s.validate[i];
    if (!known) throw InputError("calibration.validate[" + std::to_string(i) + "]", "no experiment '" + s.validate[i] + "'");
  }
}

std::vector<const Experiment*> validation_set(const CalibrationSettings& s, const MeasuredDataSet& data) {
  std::vector<const Experiment*> v;
  if (!s.validate.empty()) {
    for (const std::string& id : s.validate) v.push_back(&data.experiment(id));
  } else {
    for (const Experiment& e : data.experiments)
      if (e.role == "validation") v.push_back(&e);
  }
  return v;
}

void validate(RunContext& ctx, const std::vector<const Experiment*>& exps, CalibrationResult& out) {
  const CalibrationSettings& s = ctx.settings;
  std::vector<const Experiment*> usable;
  std::vector<EvalRequest> batch;
  for (const Experiment* e : exps) {
    if (!e->observed.count(s.observable)) {
      out.notes.push_back("validation: " + e->id + " has no measured " + s.observable + "; not predicted");
      continue;
    }
    usable.push_back(e);
    for (int k = 0; k < s.replicates; ++k) batch.push_back({e->id, out.coefficients, k, {}});
  }
  if (batch.empty()) return;
  const std::vector<Observation> obs = ctx.evaluate(batch, "validation");
  for (std::size_t i = 0; i < usable.size(); ++i) {
    const Experiment& e = *usable[i];
    std::vector<double> v;
    std::string error;
    for (int k = 0; k < s.replicates; ++k) {
      const Observation& o = obs[i * s.replicates + k];
      if (o.ok) {
        v.push_back(o.get(s.observable));
      } else if (error.empty()) {
        error = o.error;
      }
    }
    if (v.empty()) {
      out.notes.push_back("validation: " + e.id + " could not be predicted: " + error);
      continue;
    }
    ValidationRow row;
    row.experiment = e.id;
    row.measured = e.observed.at(s.observable).mean;
    row.simulated = mean(v);
    row.simulated_std = sample_std(v, row.simulated);
    row.relative_error = row.measured != 0 ? std::abs(row.simulated - row.measured) / std::abs(row.measured) : 0.0;
    row.replicates = static_cast<int>(v.size());
    out.validation.push_back(row);
    for (const CoefficientResult& st : out.steps)
      if (st.experiment == e.id) {
        out.notes.push_back("validation: " + e.id + " was fitted on (" + st.pair + "); its row is no held-out check");
        break;
      }
  }
}

}  // namespace

CalibrationResult run_calibration(const CalibrationSettings& settings, const MeasuredDataSet& data, Simulator& sim,
                                  const std::function<void(const CalibrationProgress&)>& progress) {
  check_settings(settings, data);
  const auto t0 = std::chrono::steady_clock::now();
  const int requests0 = sim.requests(), simulations0 = sim.simulations_run();
  RunContext ctx(settings, data, sim, progress);
  CalibrationResult out;
  out.method = settings.method;
  out.solver = settings.method == "joint" ? "nlopt" : settings.solver;
  out.simulator = sim.name();
  out.coefficients = initial_table(settings);
  const std::vector<const Experiment*> held_out = validation_set(settings, data);
  ctx.plan(static_cast<int>(held_out.size()) * settings.replicates);
  if (settings.method == "detailed") {
    run_detailed(ctx, out);
  } else if (settings.method == "unified") {
    run_unified(ctx, out);
  } else {
    run_joint(ctx, out);
  }
  validate(ctx, held_out, out);
  ctx.finish("done");
  // A replay answers from the paper's tables; what it assumed belongs with the result.
  if (const auto* replay = dynamic_cast<const ReplaySimulator*>(&sim))
    for (const std::string& n : replay->notes()) out.notes.push_back(n);
  out.requests = sim.requests() - requests0;
  out.simulations = sim.simulations_run() - simulations0;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

const CoefficientResult& CalibrationResult::step(const std::string& pair) const {
  for (const CoefficientResult& c : steps)
    if (c.pair == pair) return c;
  throw std::out_of_range("the calibration has no step for " + pair);
}

}  // namespace demcal::calib
