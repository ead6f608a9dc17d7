// The joint method (beyond the paper): all six pairs at once, by weighted least squares over
// every calibration experiment.
//
// The detailed method fixes each self coefficient before the cross pairs see it, so an error
// in HT-HT passes straight into HT-S and HT-SC. Here the objective is
//   χ²(θ) = Σ_e ((mean_e(θ) − meas_e) / σ_e)²,  σ_e² = se_e² + sim_std²/replicates,
// over every experiment with role "calibration", minimised by a bounded derivative-free NLopt
// algorithm (LN_BOBYQA by default) with common random numbers (replicate k at seed k for every
// θ). Each objective value is one batch: every experiment × replicate. The simulation std is
// estimated once, at the start point, pooled over the replicates of every experiment, so the
// weights do not move under the optimiser's feet.
//
// Uncertainty: the Jacobian J_ej = d mean_e / d θ_j by finite differences (step 0.02, central
// where the bounds allow; one batch for all columns), W = diag(1/σ_e²), covariance (JᵀWJ)⁻¹.
// A column whose change over the whole range, |J_ej|·(hi − lo), stays within z times the
// comparison's noise σ_e (and the finite difference's own noise) in every experiment is within
// noise: that pair is "not determined by these data", reported with its whole range and left
// out of the covariance (which would otherwise be singular). Pairs no calibration experiment
// involves keep their fixed value.
//
// Noise that differs between parameter values (the part common seeds do not remove) makes
// the objective rough, and BOBYQA's trust region can then shrink and stop early, far from the
// optimum. The Jacobian's wide step averages over that roughness, so up to three Gauss–Newton
// steps on the determined pairs follow the optimiser, each kept only if it lowers the χ² of
// the local linear model (which averages 2n + 1 points, unlike the optimiser's luckiest run).
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

// GCC 12+ reports -Wmaybe-uninitialized inside Eigen's dynamic-size products (a known false
// positive of its inliner); silenced for Eigen's own lines only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Dense>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <nlopt.hpp>

#include "calibrate/methods/method.h"
#include "calibrate/solvers/root_nlopt.h"
#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/summary.h"
#include "dem/errors.h"

namespace demcal::calib::detail {

namespace {

constexpr double kJacobianStep = 0.02;  // finite-difference step in mu (unit: dimensionless)
constexpr int kPolishSteps = 3;         // Gauss–Newton steps after the optimiser, at most

/// Pseudo-inverse of a symmetric positive semi-definite matrix; eigenvalues below 1e-10 of the
/// largest count as zero, and `rank` says how many did not.
Eigen::MatrixXd pinv_symmetric(const Eigen::MatrixXd& F, int* rank) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(F);
  const Eigen::VectorXd& lambda = es.eigenvalues();
  const double cut = 1e-10 * std::max(lambda.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(lambda.size());
  int r = 0;
  for (Eigen::Index i = 0; i < lambda.size(); ++i)
    if (lambda(i) > cut) {
      inv(i) = 1.0 / lambda(i);
      ++r;
    }
  if (rank) *rank = r;
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

/// The evaluation records' `varied` of a joint request on `e`: every free pair moves at once, so
/// the record names the free pair that e's own species form (the one it chiefly measures), or
/// "" where e holds more than two species or its pair is not free.
std::string own_pair(const Experiment& e, const std::vector<std::string>& free) {
  const std::set<std::string> s = species_of(e);
  if (s.empty() || s.size() > 2) return "";
  const std::string &a = *s.begin(), &b = *s.rbegin();
  for (const std::string& p : free)
    if (p == a + "-" + b || p == b + "-" + a) return p;
  return "";
}

struct Joint {
  RunContext* ctx;
  std::vector<const Experiment*> exps;
  std::vector<Target> targets;
  std::vector<std::string> pairs;  // free pairs
  std::vector<Bounds> bounds;
  ParamValues base;
  std::vector<double> sigma;       // per experiment (unit: deg)
  std::vector<double> best_theta, best_means;
  double best_chi2 = std::numeric_limits<double>::infinity();
  int step = 0;
  std::exception_ptr error;

  ParamValues table(const std::vector<double>& theta) const {
    ParamValues p = base;
    for (std::size_t j = 0; j < pairs.size(); ++j) p[pairs[j]] = theta[j];
    return p;
  }
  /// Per θ, per experiment, the replicate values; one batch for all. Where `only` is given,
  /// θ number t is run only on the experiments involving pair only[t] (the others stay empty).
  std::vector<std::vector<std::vector<double>>> observe(const std::vector<std::vector<double>>& thetas, const std::string& phase,
                                                        const std::vector<int>& only = {}) {
    const int R = ctx->settings.replicates;
    auto wanted = [&](std::size_t t, std::size_t e) {
      return only.empty() || only[t] < 0 || involves(*exps[e], pairs[only[t]]);
    };
    std::vector<EvalRequest> batch;
    for (std::size_t t = 0; t < thetas.size(); ++t)
      for (std::size_t e = 0; e < exps.size(); ++e)
        if (wanted(t, e))
          for (int k = 0; k < R; ++k) batch.push_back({exps[e]->id, table(thetas[t]), k, {}, own_pair(*exps[e], pairs)});
    const std::vector<Observation> obs = ctx->evaluate(batch, phase);
    std::vector<std::vector<std::vector<double>>> out(thetas.size(), std::vector<std::vector<double>>(exps.size()));
    std::size_t i = 0;
    for (std::size_t t = 0; t < thetas.size(); ++t)
      for (std::size_t e = 0; e < exps.size(); ++e)
        if (wanted(t, e))
          for (int k = 0; k < R; ++k, ++i) {
            if (!obs[i].ok) throw SimulationError(phase + ": " + exps[e]->id + " failed: " + obs[i].error);
            out[t][e].push_back(obs[i].get(ctx->settings.observable));
          }
    return out;
  }
  /// The local linear model at θ from one batch of 2n + 1 points (θ and θ ± h along each
  /// axis; one-sided at a bound): Jac by differences, sdJ the standard error of each entry from
  /// the spread of the per-replicate differences pooled over all entries (the common packing
  /// offset cancels in them; with one replicate, the bound sqrt(2)·sim_std/Δmu), `center` the
  /// raw means at θ and
  /// `level` the model's value at θ, centre and star points averaged (less noise than one run).
  struct Local {
    Eigen::MatrixXd Jac, sdJ;
    std::vector<double> center, level;
  };
  Local local_model(const std::vector<double>& theta, const std::vector<double>& lo, const std::vector<double>& hi,
                    double sim_std, const std::string& phase) {
    const std::size_t n = theta.size(), m = exps.size();
    std::vector<std::vector<double>> pts{theta};
    std::vector<double> dmu(n);
    for (std::size_t j = 0; j < n; ++j) {
      const double h = std::min(kJacobianStep, 0.25 * (hi[j] - lo[j]));
      std::vector<double> a = theta, b = theta;
      a[j] = std::min(hi[j], theta[j] + h);
      b[j] = std::max(lo[j], theta[j] - h);
      dmu[j] = a[j] - b[j];
      pts.push_back(a);
      pts.push_back(b);
    }
    std::vector<int> only{-1};
    for (std::size_t j = 0; j < n; ++j) only.insert(only.end(), {static_cast<int>(j), static_cast<int>(j)});
    // A pair acts only in experiments holding both its species: the others are not run
    // perturbed, and their entries are zero by construction, not noisy estimates of zero.
    const auto v = observe(pts, phase, only);
    Local L;
    L.Jac = Eigen::MatrixXd::Zero(m, n);
    L.sdJ = Eigen::MatrixXd::Zero(m, n);
    const std::size_t R = v[0][0].size();
    double ss = 0;  // spread of the per-replicate differences, pooled over every entry
    std::size_t entries = 0;
    for (std::size_t e = 0; e < m; ++e) {
      L.center.push_back(mean(v[0][e]));
      double level = L.center.back();
      int terms = 1;
      for (std::size_t j = 0; j < n; ++j) {
        const std::vector<double>&ya = v[1 + 2 * j][e], &yb = v[2 + 2 * j][e];
        if (ya.empty()) continue;
        std::vector<double> d(R);
        for (std::size_t k = 0; k < R; ++k) d[k] = ya[k] - yb[k];
        const double md = mean(d);
        for (double x : d) ss += (x - md) * (x - md);
        ++entries;
        L.Jac(e, j) = md / dmu[j];
        // The star pair's mean, moved back to θ along the slope.
        const double mid = 0.5 * (pts[1 + 2 * j][j] + pts[2 + 2 * j][j]);
        level += 0.5 * (mean(ya) + mean(yb)) - L.Jac(e, j) * (mid - theta[j]);
        ++terms;
      }
      L.level.push_back(level / terms);
    }
    const double sd_diff = R > 1 && entries > 0 ? std::sqrt(ss / static_cast<double>(entries * (R - 1))) : std::sqrt(2.0) * sim_std;
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t e = 0; e < m; ++e)
        if (involves(*exps[e], pairs[j])) L.sdJ(e, j) = sd_diff / std::sqrt(static_cast<double>(R)) / dmu[j];
    return L;
  }
  double chi2_of(const std::vector<double>& means) const {
    double c = 0;
    for (std::size_t e = 0; e < exps.size(); ++e) c += std::pow((means[e] - targets[e].mean) / sigma[e], 2);
    return c;
  }
  double chi2(const std::vector<std::vector<double>>& per_exp, std::vector<double>* means) const {
    double c = 0;
    for (std::size_t e = 0; e < exps.size(); ++e) {
      const double m = mean(per_exp[e]);
      if (means) means->push_back(m);
      c += std::pow((m - targets[e].mean) / sigma[e], 2);
    }
    return c;
  }
};

double joint_objective(const std::vector<double>& theta, std::vector<double>&, void* data) {
  auto* J = static_cast<Joint*>(data);
  try {
    const auto v = J->observe({theta}, "joint: evaluation " + std::to_string(++J->step));
    std::vector<double> means;
    const double c = J->chi2(v[0], &means);
    if (c < J->best_chi2) {
      J->best_chi2 = c;
      J->best_theta = theta;
      J->best_means = means;
    }
    return c;
  } catch (...) {
    J->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

}  // namespace

void run_joint(RunContext& ctx, CalibrationResult& out) {
  const CalibrationSettings& s = ctx.settings;
  Joint J;
  J.ctx = &ctx;
  J.base = out.coefficients;
  for (const Experiment& e : ctx.data.experiments)
    if (e.role == "calibration") {
      J.exps.push_back(&e);
      J.targets.push_back(target_of(ctx, e));
    }
  if (J.exps.empty()) throw InputError("measured", "the joint method needs at least one experiment with role calibration");
  for (const std::string& p : pair_names()) {
    bool used = false;
    for (const Experiment* e : J.exps) used = used || involves(*e, p);
    if (used) {
      J.pairs.push_back(p);
      J.bounds.push_back(bounds_for(s, p));
    } else {
      out.notes.push_back(p + ": no calibration experiment involves it; it keeps its fixed value " + fmt(J.base[p]));
    }
  }
  const std::size_t n = J.pairs.size(), m = J.exps.size();
  check_nlopt_algorithm(s.algorithm, static_cast<unsigned>(n), "calibration.algorithm");
  const int budget = s.max_evaluations * static_cast<int>(n);
  ctx.plan((budget + 1 + (kPolishSteps + 1) * (2 * static_cast<int>(n) + 1)) * static_cast<int>(m) * s.replicates);

  // Start point and the simulation std there (fixed weights).
  std::vector<double> theta(n);
  for (std::size_t j = 0; j < n; ++j) theta[j] = std::clamp(J.base[J.pairs[j]], J.bounds[j].lo, J.bounds[j].hi);
  const auto v0 = J.observe({theta}, "joint: start point");
  std::vector<SweepPoint> reps;
  for (const auto& v : v0[0]) reps.push_back({0, v, mean(v)});
  int dof = 0;
  const double pooled = pooled_replicate_std(reps, &dof);
  const double sim_std = std::max(pooled, s.sim_std_floor);
  out.notes.push_back("joint: simulation std " + fmt(sim_std, 3) +
                      (dof > 0 ? " pooled over replicates at the start point (dof = " + std::to_string(dof) + ")"
                               : " (one replicate: no spread to pool, the floor is used)"));
  for (std::size_t e = 0; e < m; ++e)
    J.sigma.push_back(std::sqrt(J.targets[e].se * J.targets[e].se + sim_std * sim_std / s.replicates));
  J.best_means.clear();
  J.best_chi2 = J.chi2(v0[0], &J.best_means);
  J.best_theta = theta;

  nlopt::opt opt(s.algorithm.c_str(), static_cast<unsigned>(n));
  std::vector<double> lo(n), hi(n), step(n), xtol(n);
  for (std::size_t j = 0; j < n; ++j) {
    lo[j] = J.bounds[j].lo;
    hi[j] = J.bounds[j].hi;
    step[j] = 0.25 * (hi[j] - lo[j]);
    xtol[j] = 1e-4 * (hi[j] - lo[j]);
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(joint_objective, &J);
  opt.set_maxeval(budget);
  opt.set_xtol_abs(xtol);
  opt.set_initial_step(step);
  opt.set_stopval(0.0625 * static_cast<double>(m));  // every residual about a quarter of its σ
  std::string stop;
  double f = 0;
  try {
    const nlopt::result res = opt.optimize(theta, f);
    stop = res == nlopt::MAXEVAL_REACHED ? "evaluation budget spent"
           : res == nlopt::STOPVAL_REACHED ? "residuals within a quarter of their noise"
                                           : "optimiser converged";
  } catch (const nlopt::roundoff_limited&) {
    stop = "roundoff limited";
  } catch (const std::exception&) {
    if (J.error) std::rethrow_exception(J.error);
    throw;
  }
  if (J.error) std::rethrow_exception(J.error);
  theta = J.best_theta;

  // Local linear model at θ, then Gauss–Newton steps on the determined pairs while they lower
  // the model's χ². The optimiser's best point is the luckiest of many noisy evaluations; the
  // model's level averages 2n + 1 points, so steps are judged on it, not on single runs.
  const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(J.sigma.data(), m).array().pow(-2).matrix();
  auto determined = [&](const Joint::Local& L, std::vector<bool>& ident) {
    std::vector<int> cols;
    for (std::size_t j = 0; j < n; ++j) {
      // In some experiment the change over the whole range stands out of the comparison's
      // noise and of the slope's own finite-difference noise.
      bool any = false;
      for (std::size_t e = 0; e < m; ++e) {
        const double range = hi[j] - lo[j];
        any = any || (involves(*J.exps[e], J.pairs[j]) &&
                      std::abs(L.Jac(e, j)) * range >= ctx.z * std::hypot(J.sigma[e], L.sdJ(e, j) * range));
      }
      ident[j] = any;
      if (any) cols.push_back(static_cast<int>(j));
    }
    return cols;
  };
  std::vector<bool> ident(n);
  Joint::Local L = J.local_model(theta, lo, hi, sim_std, "joint: Jacobian");
  std::vector<int> cols = determined(L, ident);
  int polished = 0;
  for (int it = 0; it < kPolishSteps && !cols.empty() && J.chi2_of(L.level) > 0.0625 * static_cast<double>(m); ++it) {
    Eigen::MatrixXd Js(m, cols.size());
    for (std::size_t c = 0; c < cols.size(); ++c) Js.col(c) = L.Jac.col(cols[c]);
    Eigen::VectorXd res(m);
    for (std::size_t e = 0; e < m; ++e) res(e) = J.targets[e].mean - L.level[e];
    const Eigen::VectorXd dx =
        pinv_symmetric(Js.transpose() * w.asDiagonal() * Js, nullptr) * (Js.transpose() * w.asDiagonal() * res);
    std::vector<double> trial = theta;
    for (std::size_t c = 0; c < cols.size(); ++c) trial[cols[c]] = std::clamp(theta[cols[c]] + dx(c), lo[cols[c]], hi[cols[c]]);
    Joint::Local Lt = J.local_model(trial, lo, hi, sim_std, "joint: Gauss-Newton step " + std::to_string(it + 1));
    if (!(J.chi2_of(Lt.level) < J.chi2_of(L.level))) break;
    theta = trial;
    L = std::move(Lt);
    cols = determined(L, ident);
    ++polished;
  }
  J.best_means = L.center;
  J.best_chi2 = J.chi2_of(L.center);
  const Eigen::MatrixXd& Jac = L.Jac;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
  if (!cols.empty()) {
    Eigen::MatrixXd Js(m, cols.size());
    for (std::size_t c = 0; c < cols.size(); ++c) Js.col(c) = Jac.col(cols[c]);
    const Eigen::MatrixXd F = Js.transpose() * w.asDiagonal() * Js;
    int rank = 0;
    const Eigen::MatrixXd Fi = pinv_symmetric(F, &rank);
    if (rank < static_cast<int>(cols.size()))
      out.notes.push_back("joint: JᵀWJ has rank " + std::to_string(rank) + " < " + std::to_string(cols.size()) +
                          ": a combination of pairs is not determined; intervals come from the pseudo-inverse");
    for (std::size_t a = 0; a < cols.size(); ++a)
      for (std::size_t b = 0; b < cols.size(); ++b) cov(cols[a], cols[b]) = Fi(a, b);
  }
  const int fit_dof = static_cast<int>(m) - static_cast<int>(cols.size());
  std::string resid;
  for (std::size_t e = 0; e < m; ++e)
    resid += (resid.empty() ? "" : ", ") + J.exps[e]->id + " " + fmt((J.best_means[e] - J.targets[e].mean) / J.sigma[e], 2);
  out.notes.push_back("joint: " + stop + " after " + std::to_string(J.step) + " evaluations" +
                      (polished ? ", then " + std::to_string(polished) + " Gauss-Newton step(s)" : std::string()) +
                      "; chi² = " + fmt(J.best_chi2, 3) + " (local model " + fmt(J.chi2_of(L.level), 3) +
                      ") with dof = " + std::to_string(fit_dof) +
                      "; residuals (sim − meas)/σ: " + resid);

  for (std::size_t j = 0; j < n; ++j) {
    CoefficientResult r;
    r.pair = J.pairs[j];
    std::size_t best_e = 0;
    std::string sens;
    for (std::size_t e = 0; e < m; ++e) {
      if (std::abs(Jac(e, j)) / J.sigma[e] > std::abs(Jac(best_e, j)) / J.sigma[best_e]) best_e = e;
      if (involves(*J.exps[e], J.pairs[j])) sens += (sens.empty() ? "" : ", ") + J.exps[e]->id + " " + fmt(Jac(e, j), 3);
    }
    r.experiment = J.exps[best_e]->id;
    r.target = J.targets[best_e].mean;
    r.target_std_error = J.targets[best_e].se;
    r.value = theta[j];
    r.sim_std = sim_std;
    r.slope = Jac(best_e, j);
    r.confirm = J.best_means[best_e];
    r.confirmed = true;
    r.fit = "joint weighted least squares over " + std::to_string(m) + " experiments (" + s.algorithm + ")";
    r.note = "sensitivities d " + s.observable + "/d mu: " + sens;
    r.identifiable = ident[j];
    if (ident[j]) {
      const double half = ctx.z * std::sqrt(std::max(0.0, cov(j, j)));
      r.lo = std::max(lo[j], theta[j] - half);
      r.hi = std::min(hi[j], theta[j] + half);
      if (r.lo == lo[j] && r.hi == hi[j]) {
        r.identifiable = false;
        r.note += "; not determined by these data: the interval covers the whole range";
      }
    } else {
      r.lo = lo[j];
      r.hi = hi[j];
      r.note += "; not determined by these data: over [" + fmt(lo[j]) + ", " + fmt(hi[j]) +
                "] its effect on every experiment stays within z noise standard deviations";
    }
    if (!r.identifiable) r.note += "; the value is where the optimiser stopped, any value in [lo, hi] fits as well";
    out.coefficients[r.pair] = r.value;
    out.steps.push_back(r);
  }
}

}  // namespace demcal::calib::detail
