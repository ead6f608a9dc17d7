#include "calibrate/diagnose/diagnose.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "calibrate/solvers/surrogate.h"
#include "dem/errors.h"

namespace demcal::calib {

namespace {

struct Key {
  std::string experiment, observable;
  bool fitted = true;
  double y = 0, se = 0;
};

struct Point {
  double mu = 0;
  std::string effect;  ///< "" = declared model
  double q = 0;
  std::vector<std::vector<double>> reps;  ///< [key][replicate]
  Eigen::VectorXd mean;
};

class Engine {
 public:
  Engine(const DiagnoseSettings& s, const MeasuredDataSet& d, Simulator& sim,
         const std::function<void(const DiagnoseProgress&)>& progress)
      : s_(s), data_(d), sim_(sim), progress_(progress) {}

  void setup() {
    std::vector<std::string> fitted = s_.fitted, held = s_.held_out;
    for (const Experiment& e : data_.experiments) {
      if (s_.fitted.empty() && e.role == "calibration") fitted.push_back(e.id);
      if (s_.held_out.empty() && e.role == "validation") held.push_back(e.id);
    }
    if (fitted.empty()) throw InputError("fitted", "names no experiment (and the data set has none with role calibration)");
    for (const std::string& id : held) {
      if (std::find(fitted.begin(), fitted.end(), id) != fitted.end()) {
        throw InputError("held_out", "'" + id + "' is also fitted; an experiment is either fitted or held out");
      }
    }
    auto add = [&](const std::string& id, bool is_fitted) {
      const Experiment& e = data_.experiment(id);
      experiments_.push_back(id);
      for (const std::string& obs : s_.observables) {
        auto it = e.observed.find(obs);
        if (it == e.observed.end()) continue;
        const Observable& o = it->second;
        const double floor = s_.std_floor.count(obs) ? s_.std_floor.at(obs) : 0.1;
        // A single measurement without spread: the floor stands for its uncertainty.
        const double se = o.n > 1 && o.std > 0 ? o.std / std::sqrt(static_cast<double>(o.n)) : floor;
        keys_.push_back({id, obs, is_fitted, o.mean, se});
      }
    };
    for (const std::string& id : fitted) add(id, true);
    for (const std::string& id : held) add(id, false);
    for (const Key& k : keys_) (k.fitted ? n_fitted_ : n_held_) += 1;
    if (n_fitted_ < 2) throw InputError("observables", "the fitted experiments give fewer than two measured observables");
  }

  Point eval(double mu, const std::string& effect, double q, const std::string& phase) {
    std::vector<EvalRequest> batch;
    for (const std::string& id : experiments_) {
      for (int r = 0; r < s_.replicates; ++r) {
        EvalRequest req;
        req.experiment = id;
        for (const std::string& p : pair_names()) req.params[p] = mu;
        req.replicate = r;
        if (!effect.empty()) req.effects[effect] = q;
        batch.push_back(std::move(req));
      }
    }
    report(phase);
    const std::vector<Observation> obs = sim_.evaluate(batch);
    done_ += static_cast<int>(batch.size());
    Point p;
    p.mu = mu;
    p.effect = effect;
    p.q = q;
    p.reps.assign(keys_.size(), {});
    p.mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(keys_.size()));
    for (size_t b = 0; b < batch.size(); ++b) {
      if (!obs[b].ok) {
        throw SimulationError(phase + ": the simulation of " + batch[b].experiment + " replicate " +
                              std::to_string(batch[b].replicate) + " failed: " + obs[b].error);
      }
      for (size_t k = 0; k < keys_.size(); ++k) {
        if (keys_[k].experiment == batch[b].experiment) p.reps[k].push_back(obs[b].get(keys_[k].observable));
      }
    }
    for (size_t k = 0; k < keys_.size(); ++k) {
      double m = 0;
      for (double v : p.reps[k]) m += v;
      p.mean[static_cast<Eigen::Index>(k)] = m / static_cast<double>(p.reps[k].size());
    }
    points_.push_back(p);
    report(phase);
    return p;
  }

  /// Pooled std of one run per observable over every evaluated point, with the floor.
  Eigen::VectorXd sim_std() const {
    Eigen::VectorXd s(static_cast<Eigen::Index>(keys_.size()));
    for (size_t k = 0; k < keys_.size(); ++k) {
      double ss = 0;
      int dof = 0;
      for (const Point& p : points_) {
        const double m = p.mean[static_cast<Eigen::Index>(k)];
        for (double v : p.reps[k]) ss += (v - m) * (v - m);
        dof += static_cast<int>(p.reps[k].size()) - 1;
      }
      const double floor = s_.std_floor.count(keys_[k].observable) ? s_.std_floor.at(keys_[k].observable) : 0.1;
      s[static_cast<Eigen::Index>(k)] = std::max(floor, dof > 0 ? std::sqrt(ss / dof) : floor);
    }
    return s;
  }

  Eigen::VectorXd sigma() const {
    const Eigen::VectorXd s = sim_std();
    Eigen::VectorXd out(s.size());
    for (Eigen::Index k = 0; k < s.size(); ++k) {
      const double se = keys_[static_cast<size_t>(k)].se;
      out[k] = std::sqrt(se * se + s[k] * s[k] / s_.replicates);
    }
    return out;
  }

  Eigen::VectorXd measured() const {
    Eigen::VectorXd y(static_cast<Eigen::Index>(keys_.size()));
    for (size_t k = 0; k < keys_.size(); ++k) y[static_cast<Eigen::Index>(k)] = keys_[k].y;
    return y;
  }

  /// χ² split, residual rows, p-value and BIC of a prediction with k parameters.
  FitSummary summarize(const Eigen::VectorXd& prediction, double mu, double value, int k) const {
    FitSummary f;
    f.mu = mu;
    f.value = value;
    f.k = k;
    f.n_fitted = n_fitted_;
    f.n_held_out = n_held_;
    const Eigen::VectorXd sig = sigma(), sd = sim_std(), y = measured();
    for (size_t i = 0; i < keys_.size(); ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      ResidualRow r;
      r.experiment = keys_[i].experiment;
      r.observable = keys_[i].observable;
      r.fitted = keys_[i].fitted;
      r.measured = y[e];
      r.measured_se = keys_[i].se;
      r.simulated = prediction[e];
      r.sim_std = sd[e];
      r.sigma = sig[e];
      r.z = (y[e] - prediction[e]) / sig[e];
      (r.fitted ? f.chi2_fitted : f.chi2_held_out) += r.z * r.z;
      f.rows.push_back(r);
    }
    f.chi2 = f.chi2_fitted + f.chi2_held_out;
    f.p_value = chi2_survival(f.chi2, std::max(1, n_fitted_ + n_held_ - k));
    f.bic = f.chi2_fitted + k * std::log(static_cast<double>(n_fitted_));
    return f;
  }

  double fitted_chi2(const Eigen::VectorXd& prediction) const { return summarize(prediction, 0, 0, 1).chi2_fitted; }

  /// Weighted least squares on the fitted rows: the step dx (columns of J) from `base`,
  /// keeping x + dx inside [lo, hi] (active set: a variable that leaves is fixed at its bound).
  Eigen::VectorXd solve(const Eigen::MatrixXd& J, const Eigen::VectorXd& residual, const Eigen::VectorXd& x,
                        const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
    const Eigen::VectorXd sig = sigma();
    const Eigen::Index n = J.cols();
    std::vector<bool> fixed(static_cast<size_t>(n), false);
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
    for (int pass = 0; pass <= n; ++pass) {
      std::vector<Eigen::Index> free;
      for (Eigen::Index c = 0; c < n; ++c) if (!fixed[static_cast<size_t>(c)]) free.push_back(c);
      Eigen::VectorXd r = residual;
      for (Eigen::Index c = 0; c < n; ++c) if (fixed[static_cast<size_t>(c)]) r -= J.col(c) * dx[c];
      if (!free.empty()) {
        Eigen::MatrixXd A(n_fitted_, static_cast<Eigen::Index>(free.size()));
        Eigen::VectorXd b(n_fitted_);
        Eigen::Index row = 0;
        for (size_t i = 0; i < keys_.size(); ++i) {
          if (!keys_[i].fitted) continue;
          const auto e = static_cast<Eigen::Index>(i);
          for (size_t c = 0; c < free.size(); ++c) A(row, static_cast<Eigen::Index>(c)) = J(e, free[c]) / sig[e];
          b[row] = r[e] / sig[e];
          ++row;
        }
        const Eigen::VectorXd sol = A.completeOrthogonalDecomposition().solve(b);
        for (size_t c = 0; c < free.size(); ++c) dx[free[c]] = sol[static_cast<Eigen::Index>(c)];
      }
      bool changed = false;
      for (Eigen::Index c = 0; c < n; ++c) {
        if (fixed[static_cast<size_t>(c)]) continue;
        if (x[c] + dx[c] < lo[c]) { dx[c] = lo[c] - x[c]; fixed[static_cast<size_t>(c)] = true; changed = true; }
        else if (x[c] + dx[c] > hi[c]) { dx[c] = hi[c] - x[c]; fixed[static_cast<size_t>(c)] = true; changed = true; }
      }
      if (!changed) break;
    }
    return dx;
  }

  /// Covariance of the fitted parameters, (Jᵀ W J)⁻¹ on the fitted rows.
  Eigen::MatrixXd covariance(const Eigen::MatrixXd& J) const {
    const Eigen::VectorXd sig = sigma();
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(J.cols(), J.cols());
    for (size_t i = 0; i < keys_.size(); ++i) {
      if (!keys_[i].fitted) continue;
      const auto e = static_cast<Eigen::Index>(i);
      F += J.row(e).transpose() * J.row(e) / (sig[e] * sig[e]);
    }
    return F.completeOrthogonalDecomposition().pseudoInverse();
  }

  void report(const std::string& phase) {
    planned_ = std::max(planned_, done_);
    if (progress_) progress_({phase, done_, planned_});
  }
  void plan(int points) { planned_ = std::max(planned_, done_ + points * batch_size()); }
  int batch_size() const { return static_cast<int>(experiments_.size()) * s_.replicates; }

  const DiagnoseSettings& s_;
  const MeasuredDataSet& data_;
  Simulator& sim_;
  std::function<void(const DiagnoseProgress&)> progress_;
  std::vector<std::string> experiments_;
  std::vector<Key> keys_;
  std::vector<Point> points_;
  int n_fitted_ = 0, n_held_ = 0;
  int done_ = 0, planned_ = 0;
};

/// The evaluated point (of one model) with the lowest fitted χ².
const Point& best_point(const Engine& en, const std::vector<Point>& pts) {
  size_t best = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    if (en.fitted_chi2(pts[i].mean) < en.fitted_chi2(pts[best].mean)) best = i;
  }
  return pts[best];
}

/// A local affine response surface F(x) ≈ a + J x, fitted by least squares to the means of
/// evaluated points (common random numbers make their differences far less noisy than the
/// points themselves). x = (coefficient) or (coefficient, effect parameter); a switch's
/// parameter is 0 (off) or 1 (on).
struct Affine {
  Eigen::VectorXd a;
  Eigen::MatrixXd J;
  Eigen::VectorXd at(const Eigen::VectorXd& x) const { return a + J * x; }
};

Eigen::VectorXd x_of(const Point& p, int dims, double off) {
  Eigen::VectorXd x(dims);
  x[0] = p.mu;
  if (dims > 1) x[1] = p.effect.empty() ? off : p.q;
  return x;
}

Affine fit_affine(const std::vector<Point>& pts, int dims, double off) {
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd X(n, dims + 1);
  Eigen::MatrixXd Y(n, pts.front().mean.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    X(i, 0) = 1.0;
    X.row(i).tail(dims) = x_of(pts[static_cast<size_t>(i)], dims, off).transpose();
    Y.row(i) = pts[static_cast<size_t>(i)].mean.transpose();
  }
  const Eigen::MatrixXd B = X.completeOrthogonalDecomposition().solve(Y);  // (dims + 1) × observables
  Affine f;
  f.a = B.row(0).transpose();
  f.J = B.bottomRows(dims).transpose();
  return f;
}

/// The points of one effect's model (not the declared points it shares).
std::vector<Point> effect_points(const std::vector<Point>& pts, const std::string& effect) {
  std::vector<Point> out;
  for (const Point& p : pts) {
    if (p.effect == effect) out.push_back(p);
  }
  return out;
}

struct ProfileInterval {
  double lo = 0, hi = 0;
};

ProfileInterval profile_interval(const Engine& en, const std::vector<Point>& pts, const Effect& eff, const Bounds& mu_bounds,
                          const Eigen::VectorXd& y, double chi2_quantile, int dof) {
  // Response surface F = a + b mu + c q + d q^2 per observable, least squares over the points.
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd X(n, 4), Y(n, y.size());
  double q_min = eff.hi, q_max = eff.lo;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Point& p = pts[static_cast<size_t>(i)];
    const double q = p.effect.empty() ? eff.off : p.q;
    X.row(i) << 1.0, p.mu, q, q * q;
    Y.row(i) = p.mean.transpose();
    q_min = std::min(q_min, q);
    q_max = std::max(q_max, q);
  }
  const Eigen::MatrixXd B = X.completeOrthogonalDecomposition().solve(Y);
  const Eigen::VectorXd sig = en.sigma();
  auto chi2_at = [&](double q) {
    // minimise over mu (linear, clamped to its bounds)
    double num = 0, den = 0;
    for (size_t i = 0; i < en.keys_.size(); ++i) {
      if (!en.keys_[i].fitted) continue;
      const auto k = static_cast<Eigen::Index>(i);
      const double r = y[k] - (B(0, k) + B(2, k) * q + B(3, k) * q * q), b = B(1, k), w = 1 / (sig[k] * sig[k]);
      num += w * b * r;
      den += w * b * b;
    }
    const double mu = den > 0 ? std::clamp(num / den, mu_bounds.lo, mu_bounds.hi) : mu_bounds.lo;
    double c = 0;
    for (size_t i = 0; i < en.keys_.size(); ++i) {
      if (!en.keys_[i].fitted) continue;
      const auto k = static_cast<Eigen::Index>(i);
      c += std::pow((y[k] - (B(0, k) + B(1, k) * mu + B(2, k) * q + B(3, k) * q * q)) / sig[k], 2);
    }
    return c;
  };
  const int grid = 400;
  std::vector<double> qs(grid + 1), cs(grid + 1);
  size_t best = 0;
  for (int g = 0; g <= grid; ++g) {
    qs[g] = q_min + (q_max - q_min) * g / grid;
    cs[g] = chi2_at(qs[g]);
    if (cs[g] < cs[best]) best = static_cast<size_t>(g);
  }
  const double threshold = cs[best] + chi2_quantile * std::max(1.0, cs[best] / dof);
  size_t a = best, b = best;
  while (a > 0 && cs[a - 1] <= threshold) --a;
  while (b < qs.size() - 1 && cs[b + 1] <= threshold) ++b;
  ProfileInterval iv{qs[a], qs[b]};
  if (a == 0) iv.lo = eff.lo;   // not bounded below by the evaluated points
  if (b == qs.size() - 1) iv.hi = eff.hi;
  return iv;
}

}  // namespace

double chi2_survival(double x, double dof) {
  // Q(a, x/2) with a = dof/2: series for x < a + 1, continued fraction otherwise
  // (Numerical Recipes, 3rd ed., §6.2).
  const double a = 0.5 * dof, z = 0.5 * x;
  if (z <= 0) return 1.0;
  const double gln = std::lgamma(a);
  if (z < a + 1) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 1000; ++n) {
      ap += 1;
      del *= z / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-z + a * std::log(z) - gln);
  }
  const double tiny = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  double b = z + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-z + a * std::log(z) - gln) * h;
}

double normal_two_sided(double alpha) { return z_from_confidence(1.0 - alpha); }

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
  Engine en(s, data, sim, progress);
  en.setup();
  DiagnosisResult out;
  const Eigen::VectorXd y = en.measured();

  // 1. The declared model: Gauss-Newton on an affine fit to every declared point so far.
  std::vector<Point> declared;
  en.plan(2 + s.max_iterations);
  declared.push_back(en.eval(s.start, "", 0, "declared model: first point"));
  const double mu2 = s.start + s.step <= s.bounds.hi ? s.start + s.step : s.start - s.step;
  declared.push_back(en.eval(mu2, "", 0, "declared model: sensitivity"));
  const Eigen::VectorXd mu_lo = Eigen::VectorXd::Constant(1, s.bounds.lo), mu_hi = Eigen::VectorXd::Constant(1, s.bounds.hi);
  for (int it = 0; it < s.max_iterations; ++it) {
    const Affine f = fit_affine(declared, 1, 0);
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(1, best_point(en, declared).mu);
    const Eigen::VectorXd dx = en.solve(f.J, y - f.at(x0), x0, mu_lo, mu_hi);
    const double next = x0[0] + dx[0];
    const double sd_mu = std::sqrt(std::max(0.0, en.covariance(f.J)(0, 0)));
    bool near = false;
    for (const Point& p : declared) near = near || std::abs(p.mu - next) < std::max(1e-6, 0.25 * sd_mu);
    if (near) break;
    declared.push_back(en.eval(next, "", 0, "declared model: iteration " + std::to_string(it + 1)));
  }
  const Point star = best_point(en, declared);
  out.declared = en.summarize(star.mean, star.mu, 0, 1);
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
    en.plan(static_cast<int>(candidates.size()) + s.max_iterations);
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
      pts.push_back(en.eval(star.mu, e.name, q1, "signature of " + e.name));
      const Affine f = fit_affine(pts, 2, sp.off);
      const Eigen::VectorXd sig = en.sigma();
      double norm = 0;
      for (size_t i = 0; i < en.keys_.size(); ++i) {
        if (!en.keys_[i].fitted) continue;
        const auto k = static_cast<Eigen::Index>(i);
        norm += std::pow(f.J(k, 1) * (q1 - sp.off) / sig[k], 2);
      }
      c.sensitivity_norm = std::sqrt(norm);
      if (!e.is_switch()) {
        const double sd_q = std::sqrt(std::max(0.0, en.covariance(f.J)(1, 1)));
        if (!(sd_q < (e.hi - e.lo))) {
          c.identifiable = false;
          c.note = "the fitted experiments hardly respond to it (its standard error " + fmt(sd_q, 3) +
                   " exceeds its whole range)";
        }
      }
      const Eigen::VectorXd dx = en.solve(f.J, y - f.at(sp.x0), sp.x0, sp.lo, sp.hi);
      const Eigen::VectorXd x = sp.x0 + dx;
      c.predicted = en.summarize(f.at(x), x[0], x[1], 2);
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
    Affine f = fit_affine(pts, 2, sp.off);
    for (int it = 0; it < s.max_iterations; ++it) {
      last = en.eval(x[0], eff.name, x[1], "adding " + eff.name + ": iteration " + std::to_string(it + 1));
      pts.push_back(last);
      f = fit_affine(pts, 2, sp.off);
      const Eigen::VectorXd xl = x_of(last, 2, sp.off);
      const Eigen::VectorXd dx = en.solve(f.J, y - f.at(xl), xl, sp.lo, sp.hi);
      const Eigen::MatrixXd cov = en.covariance(f.J);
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
      const double sd_lin = std::sqrt(std::max(0.0, en.covariance(f.J)(1, 1)));
      const double delta = std::max(2 * sd_lin, eff.step);
      const double qhat = best_point(en, effect_points(pts, eff.name)).q;
      for (double qq : {qhat - delta, qhat + delta}) {
        qq = std::clamp(qq, eff.lo, eff.hi);
        bool seen = false;
        for (const Point& p : pts) seen = seen || (p.effect == eff.name && std::abs(p.q - qq) < 1e-3 * (eff.hi - eff.lo));
        if (seen) continue;
        Eigen::VectorXd lo = sp.lo, hi = sp.hi, xq(2);
        lo[1] = hi[1] = qq;
        xq << last.mu, qq;
        const Eigen::VectorXd dx = en.solve(f.J, y - f.at(xq), xq, lo, hi);
        pts.push_back(en.eval(xq[0] + dx[0], eff.name, qq, "interval of " + eff.name));
      }
    }
    const Point best_after = best_point(en, effect_points(pts, eff.name));
    const double q = eff.is_switch() ? 1.0 : best_after.q;
    out.after = en.summarize(best_after.mean, best_after.mu, q, 2);
    if (!eff.is_switch()) {
      // The wider of two intervals: the profile (which sees a response that saturates or
      // bends) and the linearised one about the estimate, from the affine fit's covariance
      // inflated by sqrt(chi2/dof) when that exceeds 1 (which sees the local slope alone).
      const int dof = std::max(1, out.after.n_fitted - 2);
      const ProfileInterval iv = profile_interval(en, pts, eff, s.bounds, y, z * z, dof);
      const Affine fa = fit_affine(pts, 2, sp.off);
      const double inflate = std::sqrt(std::max(1.0, out.after.chi2_fitted / dof));
      const double sd = std::sqrt(std::max(0.0, en.covariance(fa.J)(1, 1))) * inflate;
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
  for (const Point& p : en.points_) {
    const FitSummary f = en.summarize(p.mean, p.mu, p.q, 1);
    out.path.push_back({p.effect.empty() ? "declared" : p.effect, p.mu, p.q, f.chi2_fitted, f.chi2});
  }
  out.points = static_cast<int>(en.points_.size());
  out.requests = sim.requests();
  out.simulations = sim.simulations_run();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (progress) progress({"done", en.done_, en.done_});
  return out;
}

}  // namespace demcal::calib
