#include "calibrate/diagnose/diagnose.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "calibrate/diagnose/bounded_lsq.h"
#include "calibrate/diagnose/ledger.h"
#include "calibrate/diagnose/profile_interval.h"
#include "calibrate/diagnose/response_surface.h"
#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/distributions.h"
#include "dem/errors.h"

namespace demcal::calib {

namespace {

using Point = LedgerPoint;

/// The ledger's rows: every listed observable of the fitted, then of the held-out experiments;
/// `experiments` receives the experiments in that order.
EvaluationLedger make_ledger(const DiagnoseSettings& s, const MeasuredDataSet& data, std::vector<std::string>& experiments) {
  std::vector<std::string> fitted = s.fitted, held = s.held_out;
  for (const Experiment& e : data.experiments) {
    if (s.fitted.empty() && e.role == "calibration") fitted.push_back(e.id);
    if (s.held_out.empty() && e.role == "validation") held.push_back(e.id);
  }
  if (fitted.empty()) throw InputError("fitted", "names no experiment (and the data set has none with role calibration)");
  for (const std::string& id : held) {
    if (std::find(fitted.begin(), fitted.end(), id) != fitted.end()) {
      throw InputError("held_out", "'" + id + "' is also fitted; an experiment is either fitted or held out");
    }
  }
  const double default_floor = 0.1;  // one run's std floor of an observable std_floor does not list (unit: deg or mm)
  std::vector<LedgerKey> keys;
  auto add = [&](const std::string& id, bool is_fitted) {
    const Experiment& e = data.experiment(id);
    experiments.push_back(id);
    for (const std::string& obs : s.observables) {
      auto it = e.observed.find(obs);
      if (it == e.observed.end()) continue;
      const Observable& o = it->second;
      const double floor = s.std_floor.count(obs) ? s.std_floor.at(obs) : default_floor;
      // A single measurement without spread: the floor stands for its uncertainty.
      const double se = o.n > 1 && o.std > 0 ? o.std / std::sqrt(static_cast<double>(o.n)) : floor;
      keys.push_back({id, obs, is_fitted, o.mean, se});
    }
  };
  for (const std::string& id : fitted) add(id, true);
  for (const std::string& id : held) add(id, false);
  EvaluationLedger ledger(std::move(keys), s.std_floor, s.replicates, default_floor);
  if (ledger.n_fitted() < 2) throw InputError("observables", "the fitted experiments give fewer than two measured observables");
  return ledger;
}

/// Runs the DEM points of the loop into the ledger and reports progress.
class PointRunner {
 public:
  PointRunner(const DiagnoseSettings& s, Simulator& sim, EvaluationLedger& ledger, std::vector<std::string> experiments,
              std::vector<std::string> pairs, const std::function<void(const DiagnoseProgress&)>& progress)
      : s_(s), sim_(sim), ledger_(ledger), experiments_(std::move(experiments)), pairs_(std::move(pairs)),
        progress_(progress) {}

  /// One point: `replicates` runs of every experiment at coefficient mu with `effect` at q.
  Point eval(double mu, const std::string& effect, double q, const std::string& phase) {
    std::vector<EvalRequest> batch;
    std::vector<std::string> experiment_of;
    for (const std::string& id : experiments_) {
      for (int r = 0; r < s_.replicates; ++r) {
        EvalRequest req;
        req.experiment = id;
        for (const std::string& p : pairs_) req.params[p] = mu;
        req.varied = "all";
        req.replicate = r;
        if (!effect.empty()) req.effects[effect] = q;
        batch.push_back(std::move(req));
        experiment_of.push_back(id);
      }
    }
    report(phase);
    const std::vector<Observation> obs = sim_.evaluate(batch);
    done_ += static_cast<int>(batch.size());
    for (size_t b = 0; b < batch.size(); ++b) {
      if (!obs[b].ok) {
        throw SimulationError(phase + ": the simulation of " + batch[b].experiment + " replicate " +
                              std::to_string(batch[b].replicate) + " failed: " + obs[b].error);
      }
    }
    const Point p = ledger_.record(effect, mu, q, experiment_of, obs);
    report(phase);
    return p;
  }

  void plan(int points) { planned_ = std::max(planned_, done_ + points * batch_size()); }
  int done() const { return done_; }

 private:
  void report(const std::string& phase) {
    planned_ = std::max(planned_, done_);
    if (progress_) progress_({phase, done_, planned_});
  }
  int batch_size() const { return static_cast<int>(experiments_.size()) * s_.replicates; }

  const DiagnoseSettings& s_;
  Simulator& sim_;
  EvaluationLedger& ledger_;
  std::vector<std::string> experiments_;
  std::vector<std::string> pairs_;  ///< the data set's species pairs
  std::function<void(const DiagnoseProgress&)> progress_;
  int done_ = 0, planned_ = 0;
};

/// χ² split, residual rows, p-value and BIC of a prediction with k parameters.
FitSummary summarize(const EvaluationLedger& ledger, const Eigen::VectorXd& prediction, double mu, double value, int k) {
  FitSummary f;
  f.mu = mu;
  f.value = value;
  f.k = k;
  f.n_fitted = ledger.n_fitted();
  f.n_held_out = ledger.n_held_out();
  const Eigen::VectorXd sig = ledger.sigma(), sd = ledger.sim_std(), y = ledger.measured();
  const std::vector<LedgerKey>& keys = ledger.keys();
  for (size_t i = 0; i < keys.size(); ++i) {
    const auto e = static_cast<Eigen::Index>(i);
    ResidualRow r;
    r.experiment = keys[i].experiment;
    r.observable = keys[i].observable;
    r.fitted = keys[i].fitted;
    r.measured = y[e];
    r.measured_se = keys[i].se;
    r.simulated = prediction[e];
    r.sim_std = sd[e];
    r.sigma = sig[e];
    r.z = (y[e] - prediction[e]) / sig[e];
    (r.fitted ? f.chi2_fitted : f.chi2_held_out) += r.z * r.z;
    f.rows.push_back(r);
  }
  f.chi2 = f.chi2_fitted + f.chi2_held_out;
  f.p_value = chi2_survival(f.chi2, std::max(1, f.n_fitted + f.n_held_out - k));
  f.bic = f.chi2_fitted + k * std::log(static_cast<double>(f.n_fitted));
  return f;
}

/// The evaluated point (of one model) with the lowest fitted χ².
const Point& best_point(const EvaluationLedger& ledger, const std::vector<Point>& pts) {
  size_t best = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    if (ledger.fitted_chi2(pts[i].mean) < ledger.fitted_chi2(pts[best].mean)) best = i;
  }
  return pts[best];
}

/// A point's coordinates: x = (coefficient) or (coefficient, effect parameter); a declared
/// point has the effect at its absent value `off` (a switch's parameter is 0 off, 1 on).
Eigen::VectorXd x_of(const Point& p, int dims, double off) {
  Eigen::VectorXd x(dims);
  x[0] = p.mu;
  if (dims > 1) x[1] = p.model.empty() ? off : p.q;
  return x;
}

/// The affine response surface over the points' means.
AffineSurface affine_of(const std::vector<Point>& pts, int dims, double off) {
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd X(n, dims), Y(n, pts.front().mean.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    X.row(i) = x_of(pts[static_cast<size_t>(i)], dims, off).transpose();
    Y.row(i) = pts[static_cast<size_t>(i)].mean.transpose();
  }
  return fit_affine(X, Y);
}

/// The points of one effect's model (not the declared points it shares).
std::vector<Point> effect_points(const std::vector<Point>& pts, const std::string& effect) {
  std::vector<Point> out;
  for (const Point& p : pts) {
    if (p.model == effect) out.push_back(p);
  }
  return out;
}

/// The profile interval of the effect's parameter over every point of its model.
ProfileInterval effect_profile(const EvaluationLedger& ledger, const std::vector<Point>& pts, const Effect& eff,
                               const Bounds& mu_bounds, double chi2_quantile, int dof) {
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size());
  Eigen::VectorXd mu(n), q(n);
  Eigen::MatrixXd Y(n, pts.front().mean.size());
  ProfileSpec spec;
  spec.q_min = eff.hi;
  spec.q_max = eff.lo;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Point& p = pts[static_cast<size_t>(i)];
    mu[i] = p.mu;
    q[i] = p.model.empty() ? eff.off : p.q;
    Y.row(i) = p.mean.transpose();
    spec.q_min = std::min(spec.q_min, q[i]);
    spec.q_max = std::max(spec.q_max, q[i]);
  }
  spec.q_lo = eff.lo;
  spec.q_hi = eff.hi;
  spec.mu_lo = mu_bounds.lo;
  spec.mu_hi = mu_bounds.hi;
  spec.chi2_quantile = chi2_quantile;
  spec.dof = dof;
  return profile_interval(fit_profile_surface(mu, q, Y), ledger.measured(), ledger.weights(), spec);
}

}  // namespace

DiagnosisResult run_diagnosis(const DiagnoseSettings& s, const MeasuredDataSet& data, Simulator& sim,
                              const std::function<void(const DiagnoseProgress&)>& progress) {
  if (!(s.bounds.lo < s.bounds.hi) || s.start < s.bounds.lo || s.start > s.bounds.hi) {
    throw InputError("declared.start", "must lie within declared.bounds");
  }
  if (s.replicates < 2) throw InputError("replicates", "must be at least 2 (the simulation noise is estimated from them)");
  std::vector<Effect> candidates;
  if (s.candidates.empty()) {
    candidates = effects_for(data.raw, s.rolling_model, s.stiffness_scale);
  } else {
    for (size_t i = 0; i < s.candidates.size(); ++i) {
      candidates.push_back(
          find_effect(data.raw, s.candidates[i], "candidates[" + std::to_string(i) + "]", s.rolling_model,
                      s.stiffness_scale));
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> experiments;
  EvaluationLedger ledger = make_ledger(s, data, experiments);
  PointRunner runner(s, sim, ledger, experiments, data.pair_names(), progress);
  DiagnosisResult out;
  const Eigen::VectorXd y = ledger.measured();

  // 1. The declared model: Gauss-Newton on an affine fit to every declared point so far.
  std::vector<Point> declared;
  runner.plan(2 + s.max_iterations);
  declared.push_back(runner.eval(s.start, "", 0, "declared model: first point"));
  const double mu2 = s.start + s.step <= s.bounds.hi ? s.start + s.step : s.start - s.step;
  declared.push_back(runner.eval(mu2, "", 0, "declared model: sensitivity"));
  const Eigen::VectorXd mu_lo = Eigen::VectorXd::Constant(1, s.bounds.lo), mu_hi = Eigen::VectorXd::Constant(1, s.bounds.hi);
  for (int it = 0; it < s.max_iterations; ++it) {
    const AffineSurface f = affine_of(declared, 1, 0);
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(1, best_point(ledger, declared).mu);
    const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(x0), ledger.weights(), x0, mu_lo, mu_hi);
    const double next = x0[0] + dx[0];
    const double sd_mu = std::sqrt(std::max(0.0, least_squares_covariance(f.J, ledger.weights())(0, 0)));
    bool near = false;
    for (const Point& p : declared) near = near || std::abs(p.mu - next) < std::max(1e-6, 0.25 * sd_mu);
    if (near) break;
    declared.push_back(runner.eval(next, "", 0, "declared model: iteration " + std::to_string(it + 1)));
  }
  const Point star = best_point(ledger, declared);
  out.declared = summarize(ledger, star.mean, star.mu, 0, 1);
  const size_t n_all = static_cast<size_t>(out.declared.n_fitted + out.declared.n_held_out);
  out.threshold_z = normal_two_sided(s.significance / static_cast<double>(n_all));
  out.misfit = out.declared.p_value < s.significance;
  out.after = out.declared;
  if (!out.misfit) {
    out.notes.push_back("the declared model's misfit is within noise (chi2 = " + fmt(out.declared.chi2) + ", dof " +
                        std::to_string(n_all - 1) + ", p = " + fmt(out.declared.p_value, 3) +
                        " >= " + fmt(s.significance, 3) + "): no effect is added and no candidate is traced");
  }

  // The two-parameter problem of one effect: x = (coefficient, effect parameter); a switch's
  // parameter is pinned at 1 (on).
  struct Space {
    Eigen::VectorXd lo, hi, x0;
    double off = 0;
  };
  auto space_of = [&](const Effect& e) {
    Space sp;
    sp.off = e.is_switch() ? 0.0 : e.off;
    sp.lo.resize(2);
    sp.hi.resize(2);
    sp.x0.resize(2);
    sp.lo << s.bounds.lo, e.is_switch() ? 1.0 : e.lo;
    sp.hi << s.bounds.hi, e.is_switch() ? 1.0 : e.hi;
    sp.x0 << star.mu, sp.off;
    return sp;
  };

  // 2. Candidates: signature (one point with the effect on, same seeds) and the refit.
  std::map<std::string, std::vector<Point>> model_points;  // declared points + the effect's own
  if (out.misfit) {
    runner.plan(static_cast<int>(candidates.size()) + s.max_iterations);
    for (const Effect& e : candidates) {
      CandidateResult c;
      c.effect = e.name;
      c.description = e.description;
      c.parameter = e.parameter;
      c.unit = e.unit;
      c.verification = e.verification;
      c.off = e.off;
      const Space sp = space_of(e);
      const double q1 = e.is_switch() ? 1.0 : (e.off + e.step <= e.hi ? e.off + e.step : e.off - e.step);
      std::vector<Point>& pts = model_points[e.name];
      pts = declared;
      pts.push_back(runner.eval(star.mu, e.name, q1, "signature of " + e.name));
      const AffineSurface f = affine_of(pts, 2, sp.off);
      const Eigen::VectorXd sig = ledger.sigma();
      double norm = 0;
      for (size_t i = 0; i < ledger.keys().size(); ++i) {
        if (!ledger.keys()[i].fitted) continue;
        const auto k = static_cast<Eigen::Index>(i);
        norm += std::pow(f.J(k, 1) * (q1 - sp.off) / sig[k], 2);
      }
      c.sensitivity_norm = std::sqrt(norm);
      if (!e.is_switch()) {
        const double sd_q = std::sqrt(std::max(0.0, least_squares_covariance(f.J, ledger.weights())(1, 1)));
        if (!(sd_q < (e.hi - e.lo))) {
          c.identifiable = false;
          c.note = "the fitted experiments hardly respond to it (its standard error " + fmt(sd_q, 3) +
                   " exceeds its whole range)";
        }
      }
      const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(sp.x0), ledger.weights(), sp.x0, sp.lo, sp.hi);
      const Eigen::VectorXd x = sp.x0 + dx;
      c.predicted = summarize(ledger, f.at(x), x[0], x[1], 2);
      c.delta_bic = c.predicted.bic - out.declared.bic;
      out.ranking.push_back(c);
    }
    std::stable_sort(out.ranking.begin(), out.ranking.end(), [](const CandidateResult& a, const CandidateResult& b) {
      if (a.identifiable != b.identifiable) return a.identifiable;
      return a.predicted.bic < b.predicted.bic;
    });
  }

  // 3. Add the best, if it earns its parameter: Gauss-Newton on the affine fit to all of its
  //    points, one DEM point per iteration; the last point's runs are the model "after".
  if (out.misfit && !out.ranking.empty() && out.ranking[0].identifiable &&
      out.ranking[0].delta_bic <= -s.min_delta_bic) {
    const CandidateResult& best = out.ranking[0];
    const Effect eff = find_effect(data.raw, best.effect, "effect", s.rolling_model, s.stiffness_scale);
    const Space sp = space_of(eff);
    std::vector<Point>& pts = model_points[eff.name];
    Eigen::VectorXd x(2);
    x << best.predicted.mu, best.predicted.value;
    Point last = pts.back();
    AffineSurface f = affine_of(pts, 2, sp.off);
    for (int it = 0; it < s.max_iterations; ++it) {
      last = runner.eval(x[0], eff.name, x[1], "adding " + eff.name + ": iteration " + std::to_string(it + 1));
      pts.push_back(last);
      f = affine_of(pts, 2, sp.off);
      const Eigen::VectorXd xl = x_of(last, 2, sp.off);
      const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(xl), ledger.weights(), xl, sp.lo, sp.hi);
      const Eigen::MatrixXd cov = least_squares_covariance(f.J, ledger.weights());
      bool small = true;
      for (Eigen::Index c = 0; c < 2; ++c) {
        if (sp.lo[c] == sp.hi[c]) continue;
        small = small && std::abs(dx[c]) < 0.25 * std::sqrt(std::max(0.0, cov(c, c)));
      }
      if (small) break;
      x = xl + dx;
    }
    // The interval: a profile of the fitted χ² over the effect's parameter, on a response
    // surface quadratic in the parameter and linear in the coefficient, fitted to every point of
    // this model, after two more points on either side of the estimate. Where the profile is
    // still below the threshold at the last evaluated value on a side, the data do not bound it
    // there and the interval runs to the parameter's bound.
    const double z = z_from_confidence(s.confidence);
    if (!eff.is_switch()) {
      const double sd_lin = std::sqrt(std::max(0.0, least_squares_covariance(f.J, ledger.weights())(1, 1)));
      const double delta = std::max(2 * sd_lin, eff.step);
      const double qhat = best_point(ledger, effect_points(pts, eff.name)).q;
      for (double qq : {qhat - delta, qhat + delta}) {
        qq = std::clamp(qq, eff.lo, eff.hi);
        bool seen = false;
        for (const Point& p : pts) seen = seen || (p.model == eff.name && std::abs(p.q - qq) < 1e-3 * (eff.hi - eff.lo));
        if (seen) continue;
        Eigen::VectorXd lo = sp.lo, hi = sp.hi, xq(2);
        lo[1] = hi[1] = qq;
        xq << last.mu, qq;
        const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(xq), ledger.weights(), xq, lo, hi);
        pts.push_back(runner.eval(xq[0] + dx[0], eff.name, qq, "interval of " + eff.name));
      }
    }
    const Point best_after = best_point(ledger, effect_points(pts, eff.name));
    const double q = eff.is_switch() ? 1.0 : best_after.q;
    out.after = summarize(ledger, best_after.mean, best_after.mu, q, 2);
    if (!eff.is_switch()) {
      // The wider of two intervals: the profile (which sees a response that saturates or
      // bends) and the linearised one about the estimate, from the affine fit's covariance
      // inflated by sqrt(chi2/dof) when that exceeds 1 (which sees the local slope alone).
      const int dof = std::max(1, out.after.n_fitted - 2);
      const ProfileInterval iv = effect_profile(ledger, pts, eff, s.bounds, z * z, dof);
      const AffineSurface fa = affine_of(pts, 2, sp.off);
      const double inflate = std::sqrt(std::max(1.0, out.after.chi2_fitted / dof));
      const double sd = std::sqrt(std::max(0.0, least_squares_covariance(fa.J, ledger.weights())(1, 1))) * inflate;
      out.after.lo = std::max(eff.lo, std::min({iv.lo, q, q - z * sd}));
      out.after.hi = std::min(eff.hi, std::max({iv.hi, q, q + z * sd}));
    } else {
      out.after.lo = out.after.hi = 1.0;
    }
    last = best_after;
    // The DEM must confirm what the linearised refit promised: the refined model's BIC from its
    // own runs has to beat the declared model's by the same margin.
    if (out.after.bic > out.declared.bic - s.min_delta_bic) {
      out.notes.push_back("the best candidate, " + eff.name + ", promised BIC " + fmt(best.predicted.bic) +
                          " in the linearised refit, but its DEM refinement reached only " + fmt(out.after.bic) +
                          " against the declared model's " + fmt(out.declared.bic) +
                          ": not confirmed, nothing added; no candidate explains the residual");
      out.rejected = eff.name;
      out.rejected_fit = out.after;
      out.after = out.declared;
    } else {
      out.added = eff.name;
      out.notes.push_back("added " + eff.name + (eff.is_switch() ? "" : " = " + fmt(q) + " " + eff.unit) +
                          "; declared coefficient refitted to " + fmt(last.mu));
    }
  } else if (out.misfit) {
    out.notes.push_back(out.ranking.empty() || !out.ranking[0].identifiable
                            ? "the misfit exceeds noise but no candidate can be fitted from these experiments"
                            : "the misfit exceeds noise but no candidate improves the BIC by " + fmt(s.min_delta_bic) +
                                  " or more: no candidate explains the residual");
  }
  bool within = true;
  for (const ResidualRow& r : out.after.rows) within = within && std::abs(r.z) <= out.threshold_z;
  out.within_noise_after = within;
  for (const Point& p : ledger.points()) {
    const FitSummary f = summarize(ledger, p.mean, p.mu, p.q, 1);
    out.path.push_back({p.model.empty() ? "declared" : p.model, p.mu, p.q, f.chi2_fitted, f.chi2});
  }
  out.points = static_cast<int>(ledger.points().size());
  out.requests = sim.requests();
  out.simulations = sim.simulations_run();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (progress) progress({"done", runner.done(), runner.done()});
  return out;
}

}  // namespace demcal::calib
