// The study's method (study.h): baseline, then each term at each point with the same replicate
// seeds, deltas paired over the replicates.
#include "calibrate/study/study.h"

#include <chrono>
#include <cmath>

#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/summary.h"
#include "dem/errors.h"

namespace demcal::calib {

namespace {

/// A point's observations: [experiment][replicate].
using Runs = std::vector<std::vector<Observation>>;

std::string point_label(const StudyTerm& t, size_t k) {
  if (t.is_switch) return "on";
  if (t.values.size() == 1) return "value";
  if (k == 0) return "low";
  if (k + 1 == t.values.size()) return "high";
  return fmt(t.values[k]);
}

class Runner {
 public:
  Runner(const StudySettings& s, Simulator& sim, const std::function<void(const StudyProgress&)>& progress)
      : s_(s), sim_(sim), progress_(progress), planned_(study_evaluations(s)) {}

  /// Every experiment's replicates at one point (term null: the baseline), one batch each.
  Runs run_point(const StudyTerm* term, double value, const std::string& phase) {
    Runs runs;
    for (const std::string& id : s_.experiments) {
      std::vector<EvalRequest> batch;
      for (int k = 0; k < s_.replicates; ++k) batch.push_back(study_request(s_, id, k, term, value));
      report(phase + (phase.empty() ? "" : ", ") + "experiment " + id);
      std::vector<Observation> obs = sim_.evaluate(batch);
      for (size_t b = 0; b < obs.size(); ++b) {
        if (!obs[b].ok) {
          throw SimulationError("study: the simulation of " + id + " replicate " + std::to_string(batch[b].replicate) +
                                (term ? " at " + term->name + " = " + fmt(value) : std::string(" (baseline)")) +
                                " failed: " + obs[b].error);
        }
        if (obs[b].cached) ++cached_;
      }
      done_ += static_cast<int>(batch.size());
      runs.push_back(std::move(obs));
    }
    return runs;
  }

  void report(const std::string& phase) {
    if (progress_) progress_({phase, done_, planned_});
  }
  int done() const { return done_; }
  int cached() const { return cached_; }

 private:
  const StudySettings& s_;
  Simulator& sim_;
  const std::function<void(const StudyProgress&)>& progress_;
  int planned_ = 0, done_ = 0, cached_ = 0;
};

std::vector<double> values_of(const std::vector<Observation>& runs, const std::string& observable) {
  std::vector<double> v;
  for (const Observation& o : runs) v.push_back(o.get(observable));
  return v;
}

}  // namespace

EvalRequest study_request(const StudySettings& s, const std::string& experiment, int replicate, const StudyTerm* term,
                          double value) {
  EvalRequest r;
  r.experiment = experiment;
  r.params = s.coefficients;
  r.replicate = replicate;
  if (!term) return r;
  if (term->is_switch) r.effects[term->effect] = 1.0;
  else if (!term->effect.empty()) r.effects[term->effect] = value;
  else if (!term->pair.empty()) r.params[term->pair] = value;
  else r.effects[term->path] = value;  // a parameter path: the DEM simulator sets it
  return r;
}

bool at_base_value(const StudyTerm& term, double value) {
  return !term.is_switch && term.base_value && *term.base_value == value;
}

int study_evaluations(const StudySettings& s) {
  int points = 1;
  for (const StudyTerm& t : s.terms) {
    if (t.is_switch) ++points;
    for (double v : t.values) points += at_base_value(t, v) ? 0 : 1;
  }
  return points * static_cast<int>(s.experiments.size()) * s.replicates;
}

StudyResult run_study(const StudySettings& s, Simulator& sim, const std::function<void(const StudyProgress&)>& progress) {
  DEMCAL_ASSERT(s.replicates >= 2, "paired differences need replicates");
  const auto t0 = std::chrono::steady_clock::now();
  const int requests0 = sim.requests(), simulations0 = sim.simulations_run();
  Runner runner(s, sim, progress);
  StudyResult out;
  const Runs base = runner.run_point(nullptr, 0, "baseline");
  for (size_t e = 0; e < s.experiments.size(); ++e) {
    for (const std::string& obs : s.observables) {
      const std::vector<double> v = values_of(base[e], obs);
      StudyBaseline b{s.experiments[e], obs, mean(v), sample_std(v), 0, static_cast<int>(v.size())};
      b.se = b.std / std::sqrt(static_cast<double>(b.n));
      out.baseline.push_back(b);
    }
  }
  const int n_terms = static_cast<int>(s.terms.size());
  for (int t = 0; t < n_terms; ++t) {
    const StudyTerm& term = s.terms[static_cast<size_t>(t)];
    StudyTermResult tr{term, {}};
    const size_t n_points = term.is_switch ? 1 : term.values.size();
    for (size_t k = 0; k < n_points; ++k) {
      StudyPoint p;
      p.label = point_label(term, k);
      p.value = term.is_switch ? 1.0 : term.values[k];
      const std::string phase = "term " + std::to_string(t + 1) + "/" + std::to_string(n_terms) + " " + term.name +
                                ", point " + p.label;
      const Runs runs = at_base_value(term, p.value) ? base : runner.run_point(&term, p.value, phase);
      for (size_t e = 0; e < s.experiments.size(); ++e) {
        for (const std::string& obs : s.observables) {
          const std::vector<double> at = values_of(runs[e], obs), b = values_of(base[e], obs);
          std::vector<double> d(at.size());
          for (size_t r = 0; r < at.size(); ++r) d[r] = at[r] - b[r];  // replicate r against replicate r
          StudyEffect ef{s.experiments[e], obs, mean(at), mean(d), 0, 0};
          ef.se = sample_std(d) / std::sqrt(static_cast<double>(d.size()));
          ef.z = ef.se > 0 ? ef.delta / ef.se : 0.0;
          p.effects.push_back(ef);
        }
      }
      tr.points.push_back(std::move(p));
    }
    out.terms.push_back(std::move(tr));
  }
  runner.report("done");
  out.requests = sim.requests() - requests0;
  out.simulations = sim.simulations_run() - simulations0;
  out.cached = runner.cached();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace demcal::calib
