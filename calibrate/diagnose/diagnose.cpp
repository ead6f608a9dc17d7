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
#include "calibrate/methods/method.h"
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
              std::vector<std::string> pairs, std::vector<std::string> coefficient_pairs,
              const std::function<void(const DiagnoseProgress&)>& progress)
      : s_(s), sim_(sim), ledger_(ledger), experiments_(std::move(experiments)), pairs_(std::move(pairs)),
        coefficient_pairs_(std::move(coefficient_pairs)), progress_(progress) {}

  /// One point: `replicates` runs of every experiment at the declared coefficients `c` (one per
  /// entry of `coefficient_pairs`; "all" sets every pair) with `effects` switched on; `model`
  /// names it in the ledger.
  Point eval(const Eigen::VectorXd& c, const std::map<std::string, double>& effects, const std::string& phase) {
    std::string model;
    for (const auto& [name, value] : effects) model += (model.empty() ? "" : "+") + name;
    std::vector<EvalRequest> batch;
    std::vector<std::string> experiment_of;
    for (const std::string& id : experiments_) {
      for (int r = 0; r < s_.replicates; ++r) {
        EvalRequest req;
        req.experiment = id;
        if (coefficient_pairs_.size() == 1 && coefficient_pairs_[0] == "all") {
          for (const std::string& p : pairs_) req.params[p] = c[0];
          req.varied = "all";
        } else {
          // A pair no fitted experiment constrains keeps the declared start (held-out
          // experiments that involve it are predicted with it).
          for (const std::string& p : pairs_) req.params[p] = s_.start;
          for (size_t j = 0; j < coefficient_pairs_.size(); ++j) {
            req.params[coefficient_pairs_[j]] = c[static_cast<Eigen::Index>(j)];
          }
          req.varied = "detailed";
        }
        req.replicate = r;
        req.effects = effects;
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
    const double q = effects.empty() ? 0.0 : effects.begin()->second;
    const Point p = ledger_.record(model, c[0], q, experiment_of, obs, std::vector<double>(c.data(), c.data() + c.size()),
                                   effects);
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
  std::vector<std::string> coefficient_pairs_;  ///< the declared coefficients' pairs ({"all"}: unified)
  std::function<void(const DiagnoseProgress&)> progress_;
  int done_ = 0, planned_ = 0;
};

/// χ² split, residual rows, p-value and BIC of a prediction with k parameters; `param_var`
/// (empty: none) is each row's variance from the parameters' uncertainty, added to its σ².
FitSummary summarize(const EvaluationLedger& ledger, const Eigen::VectorXd& prediction, double mu, double value, int k,
                     const Eigen::VectorXd& param_var = Eigen::VectorXd()) {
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
    r.param_sd = param_var.size() ? std::sqrt(param_var[e]) : 0.0;
    r.sigma = std::sqrt(sig[e] * sig[e] + r.param_sd * r.param_sd);
    r.z = (y[e] - prediction[e]) / r.sigma;
    (r.fitted ? f.chi2_fitted : f.chi2_held_out) += r.z * r.z;
    f.rows.push_back(r);
  }
  f.chi2 = f.chi2_fitted + f.chi2_held_out;
  f.p_value = chi2_survival(f.chi2, std::max(1, f.n_fitted + f.n_held_out - k));
  f.p_fitted = chi2_survival(f.chi2_fitted, std::max(1, f.n_fitted - k));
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

/// The parameter space of one model: the m declared coefficients, then the parameters of the
/// effects switched on (a switch's pinned at 1, absent at 0), with their bounds and the start.
struct Space {
  int m = 1;
  std::vector<Effect> effects;
  /// Per effect, the ledger's keys it reaches (from its signature; empty: every key).
  std::vector<std::vector<bool>> reach;
  Eigen::VectorXd lo, hi, x0;
  int dims() const { return m + static_cast<int>(effects.size()); }
  bool pinned(Eigen::Index c) const { return lo[c] == hi[c]; }  ///< a switch: its column never moves
  double off(size_t j) const { return effects[j].is_switch() ? 0.0 : effects[j].off; }
  std::string model() const {
    std::map<std::string, double> names;  // ordered as PointRunner::eval names a point's model
    for (const Effect& e : effects) names[e.name] = 0;
    std::string out;
    for (const auto& [name, v] : names) out += (out.empty() ? "" : "+") + name;
    return out;
  }
};

/// A point's coordinates in `sp`: its declared coefficients, then each effect's parameter (at
/// its absent value where the point does not switch it on).
Eigen::VectorXd x_of(const Point& p, const Space& sp) {
  Eigen::VectorXd x(sp.dims());
  for (int j = 0; j < sp.m; ++j) x[j] = p.coefficients.empty() ? p.mu : p.coefficients[static_cast<size_t>(j)];
  for (size_t j = 0; j < sp.effects.size(); ++j) {
    const auto it = p.effects.find(sp.effects[j].name);
    x[sp.m + static_cast<Eigen::Index>(j)] = it == p.effects.end() ? sp.off(j) : it->second;
  }
  return x;
}

/// The affine response surface over the points' means; a key an effect does not reach has no
/// slope in its parameter.
AffineSurface affine_of(const std::vector<Point>& pts, const Space& sp) {
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size()), keys = pts.front().mean.size();
  Eigen::MatrixXd X(n, sp.dims()), Y(n, keys);
  for (Eigen::Index i = 0; i < n; ++i) {
    X.row(i) = x_of(pts[static_cast<size_t>(i)], sp).transpose();
    Y.row(i) = pts[static_cast<size_t>(i)].mean.transpose();
  }
  Reach reach = Reach::Constant(keys, sp.dims(), true);
  for (size_t j = 0; j < sp.reach.size(); ++j) {
    if (sp.reach[j].empty()) continue;
    for (Eigen::Index k = 0; k < keys; ++k) reach(k, sp.m + static_cast<Eigen::Index>(j)) = sp.reach[j][static_cast<size_t>(k)];
  }
  return fit_affine(X, Y, reach);
}

/// The variance a held-out prediction takes from the uncertainty of the parameters the fitted
/// experiments determine: J_h C J_hᵀ, C the linearised covariance of the free parameters (a
/// pinned switch has none). Zero for the fitted rows, whose residuals already carry it (it
/// shrinks them); a held-out row is a prediction, and its error is the measurement's, the
/// runs' and the parameters' together.
Eigen::VectorXd held_out_variance(const EvaluationLedger& ledger, const AffineSurface& f, const Space& sp) {
  Eigen::MatrixXd J = f.J;
  for (Eigen::Index c = 0; c < J.cols(); ++c) {
    if (sp.pinned(c)) J.col(c).setZero();
  }
  const Eigen::MatrixXd cov = least_squares_covariance(J, ledger.weights());
  Eigen::VectorXd var = Eigen::VectorXd::Zero(J.rows());
  for (size_t i = 0; i < ledger.keys().size(); ++i) {
    if (ledger.keys()[i].fitted) continue;
    const auto k = static_cast<Eigen::Index>(i);
    var[k] = std::max(0.0, J.row(k).dot(cov * J.row(k).transpose()));
  }
  return var;
}

/// The effects of x's effect part, as PointRunner::eval takes them.
std::map<std::string, double> effects_at(const Space& sp, const Eigen::VectorXd& x) {
  std::map<std::string, double> out;
  for (size_t j = 0; j < sp.effects.size(); ++j) out[sp.effects[j].name] = x[sp.m + static_cast<Eigen::Index>(j)];
  return out;
}

/// The declared coefficients of a point.
Eigen::VectorXd coefficients_of(const Point& p, int m) {
  Eigen::VectorXd c(m);
  for (int j = 0; j < m; ++j) c[j] = p.coefficients.empty() ? p.mu : p.coefficients[static_cast<size_t>(j)];
  return c;
}

/// The pairs the fitted experiments constrain: the pairs of the species of each, in the data
/// set's pair order.
std::vector<std::string> constrained_pairs(const MeasuredDataSet& data, const EvaluationLedger& ledger) {
  std::vector<std::string> out;
  for (const std::string& pair : data.pair_names()) {
    bool used = false;
    for (const LedgerKey& k : ledger.keys()) used = used || (k.fitted && detail::involves(data.experiment(k.experiment), pair));
    if (used) out.push_back(pair);
  }
  return out;
}

/// The points of one effect's model (not the declared points it shares).
std::vector<Point> effect_points(const std::vector<Point>& pts, const std::string& effect) {
  std::vector<Point> out;
  for (const Point& p : pts) {
    if (p.model == effect) out.push_back(p);
  }
  return out;
}

/// The free parameters (not pinned: a switch is) in which the points do not vary.
std::vector<Eigen::Index> unvaried_free(const std::vector<Point>& pts, const Space& sp) {
  std::vector<Eigen::VectorXd> xs;
  for (const Point& p : pts) xs.push_back(x_of(p, sp));
  std::vector<Eigen::Index> out;
  for (Eigen::Index c = 0; c < sp.dims(); ++c) {
    if (sp.pinned(c)) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::VectorXd& x : xs) {
      lo = std::min(lo, x[c]);
      hi = std::max(hi, x[c]);
    }
    if (!(hi - lo > 1e-9 * (sp.hi[c] - sp.lo[c]))) out.push_back(c);
  }
  return out;
}

/// Whether the points span every free parameter: at least one more point than free
/// parameters, and their differences of full rank in those (each scaled by its range).
bool spans_free(const std::vector<Point>& pts, const Space& sp) {
  std::vector<Eigen::Index> free;
  for (Eigen::Index c = 0; c < sp.dims(); ++c) {
    if (!sp.pinned(c)) free.push_back(c);
  }
  const auto nf = static_cast<Eigen::Index>(free.size());
  if (static_cast<Eigen::Index>(pts.size()) < nf + 1) return false;
  if (nf == 0) return true;
  const Eigen::VectorXd x0 = x_of(pts.front(), sp);
  Eigen::MatrixXd D(static_cast<Eigen::Index>(pts.size()) - 1, nf);
  for (size_t i = 1; i < pts.size(); ++i) {
    const Eigen::VectorXd x = x_of(pts[i], sp);
    for (Eigen::Index j = 0; j < nf; ++j) {
      const Eigen::Index c = free[static_cast<size_t>(j)];
      D(static_cast<Eigen::Index>(i) - 1, j) = (x[c] - x0[c]) / (sp.hi[c] - sp.lo[c]);
    }
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(D);
  qr.setThreshold(1e-6);
  return qr.rank() == nf;
}

/// The surface a model's refinement steps on: the affine fit to the model's own points once
/// they span its free parameters — the local slopes with the effect on, since an effect and
/// the coefficients need not add (a cohesive pile answers the rolling friction otherwise than
/// a dry one) — and before that the fit to every point (the declared points give the
/// coefficients' slopes). A pinned switch's column is constant over its own points: it goes
/// into the offset, and its slope is 0.
AffineSurface model_surface(const std::vector<Point>& pts, const Space& sp, const std::string& model) {
  const std::vector<Point> own = effect_points(pts, model);
  if (!spans_free(own, sp)) return affine_of(pts, sp);
  AffineSurface f = affine_of(own, sp);
  const Eigen::VectorXd x0 = x_of(own.front(), sp);
  for (Eigen::Index c = 0; c < sp.dims(); ++c) {
    if (!sp.pinned(c)) continue;
    f.a += f.J.col(c) * x0[c];
    f.J.col(c).setZero();
  }
  return f;
}

/// The profile interval of the effect's parameter over every point of its model; `reach`: the
/// keys the effect reaches (empty: all).
ProfileInterval effect_profile(const EvaluationLedger& ledger, const std::vector<Point>& pts, const Effect& eff,
                               const std::vector<bool>& reach, const Bounds& mu_bounds, double chi2_quantile, int dof) {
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
  return profile_interval(fit_profile_surface(mu, q, Y, reach), ledger.measured(), ledger.weights(), spec);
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
  if (s.declared != "unified" && s.declared != "detailed") {
    throw InputError("declared", "must be unified (one coefficient for every pair) or detailed (one per pair)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> experiments;
  EvaluationLedger ledger = make_ledger(s, data, experiments);
  const std::vector<std::string> coefficient_pairs =
      s.declared == "unified" ? std::vector<std::string>{"all"} : constrained_pairs(data, ledger);
  const int m = static_cast<int>(coefficient_pairs.size());
  if (ledger.n_fitted() <= m) {
    throw InputError("observables", "the fitted experiments give no more measured observables than the declared "
                                    "model has coefficients (" + std::to_string(m) + ")");
  }
  PointRunner runner(s, sim, ledger, experiments, data.pair_names(), coefficient_pairs, progress);
  DiagnosisResult out;
  out.declared_model = s.declared;
  out.coefficient_pairs = coefficient_pairs;
  const Eigen::VectorXd y = ledger.measured();

  // The keys each candidate reaches, from its signature (step 2).
  std::map<std::string, std::vector<bool>> reach_of;
  // The space of a model with `effects` switched on, started at the declared optimum `c0`.
  auto space_of = [&](const std::vector<Effect>& effects, const Eigen::VectorXd& c0) {
    Space sp;
    sp.m = m;
    sp.effects = effects;
    for (const Effect& e : effects) sp.reach.push_back(reach_of.count(e.name) ? reach_of.at(e.name) : std::vector<bool>{});
    const int d = sp.dims();
    sp.lo.resize(d);
    sp.hi.resize(d);
    sp.x0.resize(d);
    for (int j = 0; j < m; ++j) {
      sp.lo[j] = s.bounds.lo;
      sp.hi[j] = s.bounds.hi;
      sp.x0[j] = c0[j];
    }
    for (size_t j = 0; j < effects.size(); ++j) {
      const Effect& e = effects[j];
      const auto k = static_cast<Eigen::Index>(m + static_cast<int>(j));
      sp.lo[k] = e.is_switch() ? 1.0 : e.lo;
      sp.hi[k] = e.is_switch() ? 1.0 : e.hi;
      sp.x0[k] = sp.off(j);
    }
    return sp;
  };

  // 1. The declared model: Gauss-Newton on an affine fit to every declared point so far; the
  //    first points move each coefficient by one step from the start.
  const Space decl = space_of({}, Eigen::VectorXd::Constant(m, s.start));
  std::vector<Point> declared;
  runner.plan(1 + m + s.max_iterations);
  declared.push_back(runner.eval(decl.x0, {}, "declared model: first point"));
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd c = decl.x0;
    c[j] = s.start + s.step <= s.bounds.hi ? s.start + s.step : s.start - s.step;
    declared.push_back(runner.eval(c, {}, m == 1 ? "declared model: sensitivity"
                                                 : "declared model: sensitivity to " + coefficient_pairs[static_cast<size_t>(j)]));
  }
  for (int it = 0; it < s.max_iterations; ++it) {
    const AffineSurface f = affine_of(declared, decl);
    const Eigen::VectorXd x0 = coefficients_of(best_point(ledger, declared), m);
    const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(x0), ledger.weights(), x0, decl.lo, decl.hi);
    const Eigen::VectorXd next = x0 + dx;
    const Eigen::MatrixXd cov = least_squares_covariance(f.J, ledger.weights());
    bool near = false;
    for (const Point& p : declared) {
      bool all = true;
      for (int j = 0; j < m; ++j) {
        all = all && std::abs(coefficients_of(p, m)[j] - next[j]) < std::max(1e-6, 0.25 * std::sqrt(std::max(0.0, cov(j, j))));
      }
      near = near || all;
    }
    if (near) break;
    declared.push_back(runner.eval(next, {}, "declared model: iteration " + std::to_string(it + 1)));
  }
  const Point star = best_point(ledger, declared);
  const Eigen::VectorXd c_star = coefficients_of(star, m);
  out.declared = summarize(ledger, star.mean, star.mu, 0, m, held_out_variance(ledger, affine_of(declared, decl), decl));
  out.declared.coefficients.assign(c_star.data(), c_star.data() + m);
  const size_t n_all = static_cast<size_t>(out.declared.n_fitted + out.declared.n_held_out);
  out.threshold_z = normal_two_sided(s.significance / static_cast<double>(n_all));
  out.misfit = out.declared.p_value < s.significance;
  out.after = out.declared;
  if (!out.misfit) {
    out.notes.push_back("the declared model's misfit is within noise (chi2 = " + fmt(out.declared.chi2) + ", dof " +
                        std::to_string(n_all - static_cast<size_t>(m)) + ", p = " + fmt(out.declared.p_value, 3) +
                        " >= " + fmt(s.significance, 3) + "): no effect is added and no candidate is traced");
  }

  // The linearised refit of a model from its points: bounded least squares from the start.
  auto refit = [&](const std::vector<Point>& pts, const Space& sp) {
    const AffineSurface f = affine_of(pts, sp);
    const Eigen::VectorXd x = sp.x0 + bounded_least_squares(f.J, y - f.at(sp.x0), ledger.weights(), sp.x0, sp.lo, sp.hi);
    FitSummary fs = summarize(ledger, f.at(x), x[0], x[m], sp.dims(), held_out_variance(ledger, f, sp));
    fs.coefficients.assign(x.data(), x.data() + m);
    if (sp.effects.size() > 1) fs.value2 = x[m + 1];
    return fs;
  };
  auto describe = [](CandidateResult& c, const Effect& e) {
    c.effect = e.name;
    c.description = e.description;
    c.parameter = e.parameter;
    c.unit = e.unit;
    c.verification = e.verification;
    c.off = e.off;
  };

  // 2. Candidates: signature (one point with the effect on, same seeds) and the refit.
  std::map<std::string, std::vector<Point>> model_points;  // declared points + the effect's own
  std::map<std::string, Effect> effect_of;
  if (out.misfit) {
    runner.plan(static_cast<int>(candidates.size()) + s.max_iterations);
    for (const Effect& e : candidates) {
      effect_of[e.name] = e;
      CandidateResult c;
      describe(c, e);
      const double q1 = e.is_switch() ? 1.0 : (e.off + e.step <= e.hi ? e.off + e.step : e.off - e.step);
      std::vector<Point>& pts = model_points[e.name];
      pts = declared;
      pts.push_back(runner.eval(c_star, {{e.name, q1}}, "signature of " + e.name));
      // The signature runs at the declared optimum's coefficients: where they equal its runs,
      // the effect does not reach the experiment.
      reach_of[e.name] = ledger.differing_keys(star, pts.back());
      const Space sp = space_of({e}, c_star);
      const AffineSurface f = affine_of(pts, sp);
      const Eigen::VectorXd sig = ledger.sigma();
      double norm = 0;
      for (size_t i = 0; i < ledger.keys().size(); ++i) {
        if (!ledger.keys()[i].fitted) continue;
        const auto k = static_cast<Eigen::Index>(i);
        norm += std::pow(f.J(k, m) * (q1 - sp.off(0)) / sig[k], 2);
      }
      c.sensitivity_norm = std::sqrt(norm);
      if (!e.is_switch()) {
        const double sd_q = std::sqrt(std::max(0.0, least_squares_covariance(f.J, ledger.weights())(m, m)));
        if (!(sd_q < (e.hi - e.lo))) {
          c.identifiable = false;
          c.note = "the fitted experiments hardly respond to it (its standard error " + fmt(sd_q, 3) +
                   " exceeds its whole range)";
        }
      }
      c.predicted = refit(pts, sp);
      c.delta_bic = c.predicted.bic - out.declared.bic;
      out.ranking.push_back(c);
    }
    std::stable_sort(out.ranking.begin(), out.ranking.end(), [](const CandidateResult& a, const CandidateResult& b) {
      if (a.identifiable != b.identifiable) return a.identifiable;
      return a.predicted.bic < b.predicted.bic;
    });
  }
  const bool single_earns = out.misfit && !out.ranking.empty() && out.ranking[0].identifiable &&
                            out.ranking[0].delta_bic <= -s.min_delta_bic;

  // 2b. Two-term additions: when the best single one leaves the fitted χ² above noise, every
  //     pair of the best few, linearised from the two signatures (superposed).
  if (out.misfit && !out.ranking.empty() && out.ranking[0].identifiable && out.ranking[0].predicted.p_fitted < s.significance) {
    std::vector<const CandidateResult*> pool;
    for (const CandidateResult& c : out.ranking) {
      if (c.identifiable && static_cast<int>(pool.size()) < s.pair_pool) pool.push_back(&c);
    }
    for (size_t i = 0; i < pool.size(); ++i) {
      for (size_t j = i + 1; j < pool.size(); ++j) {
        const Effect& a = effect_of.at(pool[i]->effect);
        const Effect& b = effect_of.at(pool[j]->effect);
        std::vector<Point> pts = declared;
        pts.push_back(model_points[a.name].back());
        pts.push_back(model_points[b.name].back());
        CandidateResult c;
        describe(c, a);
        c.second = b.name;
        c.description = a.description + "; and " + b.description;
        c.sensitivity_norm = std::hypot(pool[i]->sensitivity_norm, pool[j]->sensitivity_norm);
        c.predicted = refit(pts, space_of({a, b}, c_star));
        c.delta_bic = c.predicted.bic - out.declared.bic;
        out.pairs.push_back(c);
      }
    }
    std::stable_sort(out.pairs.begin(), out.pairs.end(), [](const CandidateResult& a, const CandidateResult& b) {
      return a.predicted.bic < b.predicted.bic;
    });
  }

  // 3. Refinement: Gauss-Newton on the affine fit to all of a model's points, one DEM point per
  //    iteration; the best point's runs are the model "after", with its parameters' intervals.
  const double z = z_from_confidence(s.confidence);
  auto refine = [&](const Space& sp, std::vector<Point>& pts, const CandidateResult& cand) {
    const std::string name = sp.model();
    Eigen::VectorXd x(sp.dims());
    for (int j = 0; j < m; ++j) x[j] = cand.predicted.coefficients[static_cast<size_t>(j)];
    x[m] = cand.predicted.value;
    if (sp.effects.size() > 1) x[m + 1] = cand.predicted.value2;
    Point last = pts.back();
    AffineSurface f = affine_of(pts, sp);
    for (int it = 0; it < s.max_iterations; ++it) {
      last = runner.eval(x.head(m), effects_at(sp, x), "adding " + name + ": iteration " + std::to_string(it + 1));
      pts.push_back(last);
      if (it == 0) {
        // A free parameter the model's points have not moved (the refit kept a coefficient at
        // its bound, say): one point stepped in it, toward the inside of its bounds, so that
        // its slope is measured with the effect on.
        for (const Eigen::Index c : unvaried_free(effect_points(pts, name), sp)) {
          const double step = c < m ? s.step : sp.effects[static_cast<size_t>(c - m)].step;
          Eigen::VectorXd xs = x_of(last, sp);
          xs[c] = xs[c] + step <= sp.hi[c] ? xs[c] + step : std::max(sp.lo[c], xs[c] - step);
          const std::string what = c < m ? (m == 1 ? "the coefficient" : coefficient_pairs[static_cast<size_t>(c)])
                                         : sp.effects[static_cast<size_t>(c - m)].name;
          pts.push_back(runner.eval(xs.head(m), effects_at(sp, xs), "adding " + name + ": sensitivity to " + what));
        }
      }
      f = model_surface(pts, sp, name);
      const Eigen::VectorXd xl = x_of(last, sp);
      const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(xl), ledger.weights(), xl, sp.lo, sp.hi);
      const Eigen::MatrixXd cov = least_squares_covariance(f.J, ledger.weights());
      bool small = true;
      for (Eigen::Index c = 0; c < sp.dims(); ++c) {
        if (sp.pinned(c)) continue;
        small = small && std::abs(dx[c]) < 0.25 * std::sqrt(std::max(0.0, cov(c, c)));
      }
      if (small) break;
      x = xl + dx;
    }
    const bool profiled = sp.effects.size() == 1 && !sp.effects[0].is_switch();
    const Effect& eff = sp.effects[0];
    // One effect: two more points on either side of the estimate, with the coefficients
    // refitted at each, for the interval.
    if (profiled) {
      const double sd_lin = std::sqrt(std::max(0.0, least_squares_covariance(f.J, ledger.weights())(m, m)));
      const double delta = std::max(2 * sd_lin, eff.step);
      const double qhat = best_point(ledger, effect_points(pts, eff.name)).q;
      for (double qq : {qhat - delta, qhat + delta}) {
        qq = std::clamp(qq, eff.lo, eff.hi);
        bool seen = false;
        for (const Point& p : pts) seen = seen || (p.model == eff.name && std::abs(p.q - qq) < 1e-3 * (eff.hi - eff.lo));
        if (seen) continue;
        Eigen::VectorXd lo = sp.lo, hi = sp.hi, xq = x_of(last, sp);
        lo[m] = hi[m] = qq;
        xq[m] = qq;
        const Eigen::VectorXd dx = bounded_least_squares(f.J, y - f.at(xq), ledger.weights(), xq, lo, hi);
        pts.push_back(runner.eval((xq + dx).head(m), {{eff.name, qq}}, "interval of " + eff.name));
      }
    }
    const Point best_after = best_point(ledger, effect_points(pts, name));
    const Eigen::VectorXd xb = x_of(best_after, sp);
    const AffineSurface fa = model_surface(pts, sp, name);
    FitSummary fs = summarize(ledger, best_after.mean, best_after.mu, xb[m], sp.dims(), held_out_variance(ledger, fa, sp));
    fs.coefficients.assign(xb.data(), xb.data() + m);
    if (sp.effects.size() > 1) fs.value2 = xb[m + 1];
    // The intervals: the linearised one about the estimate, from the affine fit's covariance
    // inflated by sqrt(chi2/dof) when that exceeds 1 (which sees the local slope alone); for
    // one effect on the unified model the wider of that and the profile (which sees a
    // response that saturates or bends).
    const int dof = std::max(1, fs.n_fitted - sp.dims());
    const double inflate = std::sqrt(std::max(1.0, fs.chi2_fitted / dof));
    const Eigen::MatrixXd cov = least_squares_covariance(fa.J, ledger.weights());
    for (size_t j = 0; j < sp.effects.size(); ++j) {
      const Effect& e = sp.effects[j];
      const auto k = static_cast<Eigen::Index>(m + static_cast<int>(j));
      double lo = 1.0, hi = 1.0;
      if (!e.is_switch()) {
        const double q = xb[k];
        const double sd = std::sqrt(std::max(0.0, cov(k, k))) * inflate;
        lo = std::min(q, q - z * sd);
        hi = std::max(q, q + z * sd);
        if (profiled && m == 1) {
          const ProfileInterval iv = effect_profile(ledger, pts, e, sp.reach[j], s.bounds, z * z, dof);
          lo = std::min(lo, iv.lo);
          hi = std::max(hi, iv.hi);
        }
        lo = std::max(e.lo, lo);
        hi = std::min(e.hi, hi);
      }
      (j == 0 ? fs.lo : fs.lo2) = lo;
      (j == 0 ? fs.hi : fs.hi2) = hi;
    }
    return fs;
  };
  auto added_note = [&](const Space& sp, const FitSummary& fs) {
    std::string what;
    for (size_t j = 0; j < sp.effects.size(); ++j) {
      const Effect& e = sp.effects[j];
      what += (j ? " and " : "") + e.name + (e.is_switch() ? "" : " = " + fmt(j == 0 ? fs.value : fs.value2) + " " + e.unit);
    }
    std::string coef = fmt(fs.coefficients[0]);
    for (int j = 1; j < m; ++j) coef += ", " + fmt(fs.coefficients[static_cast<size_t>(j)]);
    return "added " + what + "; declared coefficient" + (m > 1 ? "s" : "") + " refitted to " + coef;
  };

  // 3. Add the best single one, if it earns its parameter; the DEM must confirm what the
  //    linearised refit promised: the refined model's BIC from its own runs has to beat the
  //    declared model's by the same margin.
  bool single_added = false;
  if (single_earns) {
    const CandidateResult& best = out.ranking[0];
    const Effect eff = find_effect(data.raw, best.effect, "effect", s.rolling_model, s.stiffness_scale);
    const Space sp = space_of({eff}, c_star);
    std::vector<Point>& pts = model_points[eff.name];
    const FitSummary fs = refine(sp, pts, best);
    if (fs.bic > out.declared.bic - s.min_delta_bic) {
      out.notes.push_back("the best candidate, " + eff.name + ", promised BIC " + fmt(best.predicted.bic) +
                          " in the linearised refit, but its DEM refinement reached only " + fmt(fs.bic) +
                          " against the declared model's " + fmt(out.declared.bic) +
                          ": not confirmed; no single candidate explains the residual");
      out.rejected = eff.name;
      out.rejected_fit = fs;
    } else {
      single_added = true;
      out.added = eff.name;
      out.after = fs;
      out.notes.push_back(added_note(sp, fs));
    }
  }

  // 3b. Where one term is not enough — none confirmed, or the refined single leaves the fitted
  //     χ² above noise — the best pair is refined, and added when its own runs beat the model
  //     it would replace (the single, else the declared one) by min_delta_bic.
  bool pair_added = false;
  const bool one_not_enough = out.misfit && (!single_added || out.after.p_fitted < s.significance);
  if (!out.pairs.empty() && one_not_enough) {
    const CandidateResult& bp = out.pairs[0];
    const double beat = single_added ? out.after.bic : out.declared.bic;
    if (bp.predicted.bic <= beat - s.min_delta_bic) {
      const Space sp = space_of({effect_of.at(bp.effect), effect_of.at(bp.second)}, c_star);
      std::vector<Point> pts = declared;
      pts.push_back(model_points[bp.effect].back());
      pts.push_back(model_points[bp.second].back());
      const FitSummary fs = refine(sp, pts, bp);
      if (fs.bic <= beat - s.min_delta_bic) {
        pair_added = true;
        out.added = sp.effects[0].name;
        out.added_second = sp.effects[1].name;
        out.after = fs;
        out.notes.push_back(added_note(sp, fs));
      } else {
        out.notes.push_back("the best pair, " + bp.effect + " + " + bp.second + ", promised BIC " + fmt(bp.predicted.bic) +
                            " in the linearised refit, but its DEM refinement reached only " + fmt(fs.bic) + " against " +
                            fmt(beat) + ": not confirmed");
        if (!single_added) {
          out.rejected = sp.model();
          out.rejected_fit = fs;
        }
      }
    } else {
      out.notes.push_back("no pair of the best " + std::to_string(s.pair_pool) + " candidates improves the BIC " + fmt(beat) +
                          " by " + fmt(s.min_delta_bic) + " or more");
    }
    if (bp.predicted.p_fitted < s.significance) {
      out.notes.push_back("even the best pair, " + bp.effect + " + " + bp.second +
                          ", leaves the fitted misfit above noise in its linearised refit (chi2 = " +
                          fmt(bp.predicted.chi2_fitted) + ", p = " + fmt(bp.predicted.p_fitted, 3) +
                          "): two added terms are not enough");
    }
  }
  if (!single_added && !pair_added && out.misfit && single_earns) {
    out.notes.push_back("nothing added: no candidate explains the residual");
  } else if (!single_added && !pair_added && out.misfit) {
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
