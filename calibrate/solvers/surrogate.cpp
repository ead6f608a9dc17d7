// Surrogate fits: the paper's straight line through a sweep, and two alternatives.
//
// Why a surrogate at all: one DEM angle of repose costs minutes to hours, so the paper sweeps a
// coefficient over four values, fits a line (its Eqs. 19–25) and reads the root off it. This
// file makes that step explicit and adds the uncertainty the paper leaves out.
//  * linear / quadratic: ordinary least squares on every sample (replicates separately), in a
//    centred and scaled variable t = (mu − c)/s so that X'X stays well conditioned; the
//    variance of the fitted mean is σ² x(t)'(X'X)⁻¹x(t), σ² the variance of one simulation.
//  * gp: a Gaussian process with a squared-exponential kernel, a linear mean with a flat prior
//    on its two coefficients (Rasmussen & Williams 2006, §2.7, Eqs. 2.41–2.45) so that it
//    extrapolates like the line and bends only where the data ask for it, and a noise term
//    whose variance is the estimated simulation variance (not a free hyper-parameter: with four
//    sweep points it would swallow the signal). Signal std and length scale come from a fixed
//    grid, scored by the restricted marginal likelihood: deterministic, no optimiser.
//  * Roots are bracketed on a fine grid (2000 cells) and refined by bisection, which works for
//    any of the fits and never leaves the bounds; several roots → the steepest (best
//    determined), none → the nearest point, said in the note.
//  * The inverse-prediction interval is the set of mu whose fitted value is compatible with
//    the measured target, |fit(mu) − target| ≤ z·sqrt(se_target² + var_fit(mu)); a set in
//    several pieces is reported by its hull, and the note says so.
#include "calibrate/solvers/surrogate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "dem/errors.h"

namespace demcal::calib {

namespace {

constexpr double kLog2Pi = 1.8378770664093453;  // ln(2π)

int distinct_mu(const std::vector<Sample>& s) {
  std::vector<double> mu;
  for (const Sample& x : s) mu.push_back(x.mu);
  std::sort(mu.begin(), mu.end());
  return static_cast<int>(std::unique(mu.begin(), mu.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }) -
                          mu.begin());
}

struct PolyLsq {
  Eigen::VectorXd beta;  // in t
  Eigen::MatrixXd xtx_inv;
  double center = 0, scale = 1, ssr = 0;
  int dof = 0;
};

PolyLsq poly_lsq(const std::vector<Sample>& s, int degree) {
  PolyLsq r;
  const int n = static_cast<int>(s.size()), p = degree + 1;
  double lo = s[0].mu, hi = s[0].mu, sum = 0;
  for (const Sample& x : s) {
    lo = std::min(lo, x.mu);
    hi = std::max(hi, x.mu);
    sum += x.mu;
  }
  r.center = sum / n;
  r.scale = hi > lo ? (hi - lo) / 2 : 1.0;
  Eigen::MatrixXd X(n, p);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double t = (s[i].mu - r.center) / r.scale;
    for (int j = 0; j < p; ++j) X(i, j) = std::pow(t, j);
    y(i) = s[i].value;
  }
  const Eigen::MatrixXd xtx = X.transpose() * X;
  r.xtx_inv = xtx.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  r.beta = r.xtx_inv * (X.transpose() * y);
  r.ssr = (y - X * r.beta).squaredNorm();
  r.dof = n - p;
  return r;
}

}  // namespace

double polynomial_residual_std(const std::vector<Sample>& samples, int degree, int* dof) {
  const PolyLsq r = poly_lsq(samples, degree);
  if (dof) *dof = r.dof;
  return r.dof > 0 ? std::sqrt(r.ssr / r.dof) : 0.0;
}

Eigen::VectorXd SurrogateFit::kernel_row(double mu) const {
  Eigen::VectorXd k(x_.size());
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    const double d = mu - x_(i);
    k(i) = signal_var_ * std::exp(-0.5 * d * d / (length_ * length_));
  }
  return k;
}

double SurrogateFit::predict(double mu) const {
  if (kind == "gp") return coefficients[0] + coefficients[1] * mu + kernel_row(mu).dot(alpha_);
  double y = 0, p = 1;
  for (double c : coefficients) {
    y += c * p;
    p *= mu;
  }
  return y;
}

double SurrogateFit::derivative(double mu) const {
  if (kind == "gp") {
    const Eigen::VectorXd k = kernel_row(mu);
    double d = coefficients[1];
    for (Eigen::Index i = 0; i < x_.size(); ++i) d -= alpha_(i) * k(i) * (mu - x_(i)) / (length_ * length_);
    return d;
  }
  double d = 0, p = 1;
  for (std::size_t j = 1; j < coefficients.size(); ++j) {
    d += static_cast<double>(j) * coefficients[j] * p;
    p *= mu;
  }
  return d;
}

double SurrogateFit::variance(double mu) const {
  if (kind == "gp") {
    const Eigen::VectorXd k = kernel_row(mu);
    const Eigen::VectorXd v = chol_.solve(k);
    Eigen::Vector2d R(1.0 - v.sum(), mu - x_.dot(v));  // h* − H K_y⁻¹ k*
    const double var = signal_var_ - k.dot(v) + R.dot(coef_cov_unit_ * R);
    return std::max(0.0, var);
  }
  const Eigen::Index p = coef_cov_unit_.rows();
  Eigen::VectorXd x(p);
  const double t = (mu - center_) / scale_;
  for (Eigen::Index j = 0; j < p; ++j) x(j) = std::pow(t, static_cast<double>(j));
  return std::max(0.0, noise_var * x.dot(coef_cov_unit_ * x));
}

double SurrogateFit::std_error(double mu) const { return std::sqrt(variance(mu)); }

std::string SurrogateFit::describe() const {
  if (kind == "linear") return "linear: y = " + fmt(coefficients[1], 5) + "·mu + " + fmt(coefficients[0], 5);
  if (kind == "quadratic")
    return "quadratic: y = " + fmt(coefficients[2], 5) + "·mu² + " + fmt(coefficients[1], 5) + "·mu + " +
           fmt(coefficients[0], 5);
  return "gp: linear mean " + fmt(coefficients[1], 5) + "·mu + " + fmt(coefficients[0], 5) +
         ", squared-exponential kernel (signal std " + fmt(coefficients[2], 3) + ", length " + fmt(coefficients[3], 3) +
         "), noise std " + fmt(coefficients[4], 3);
}

SurrogateFit fit_surrogate(const std::string& kind, const std::vector<Sample>& samples, double noise_var) {
  const int need = kind == "quadratic" ? 3 : 2;
  if (kind != "linear" && kind != "quadratic" && kind != "gp")
    throw InputError("fit", "unknown surrogate fit '" + kind + "' (linear, quadratic, gp)");
  if (distinct_mu(samples) < need)
    throw InputError("fit", "the " + kind + " fit needs at least " + std::to_string(need) + " distinct values of mu");
  SurrogateFit f;
  f.kind = kind;
  f.samples = static_cast<int>(samples.size());
  const int degree = kind == "quadratic" ? 2 : 1;
  const PolyLsq ls = poly_lsq(samples, degree);
  f.dof = ls.dof;
  f.residual_std = ls.dof > 0 ? std::sqrt(ls.ssr / ls.dof) : 0.0;
  f.noise_var = noise_var > 0 ? noise_var : f.residual_std * f.residual_std;
  // Coefficients back in mu: y = Σ b_j t^j with t = (mu − c)/s.
  const double c = ls.center, s = ls.scale;
  if (degree == 1) {
    f.coefficients = {ls.beta(0) - ls.beta(1) * c / s, ls.beta(1) / s};
  } else {
    const double a = ls.beta(0), b = ls.beta(1), d = ls.beta(2);
    f.coefficients = {a - b * c / s + d * c * c / (s * s), b / s - 2 * d * c / (s * s), d / (s * s)};
  }
  f.center_ = c;
  f.scale_ = s;
  f.coef_cov_unit_ = ls.xtx_inv;
  if (kind != "gp") return f;

  // Gaussian process with a linear mean (flat prior on its coefficients).
  const int n = f.samples;
  Eigen::VectorXd x(n), y(n);
  double lo = samples[0].mu, hi = samples[0].mu;
  for (int i = 0; i < n; ++i) {
    x(i) = samples[i].mu;
    y(i) = samples[i].value;
    lo = std::min(lo, x(i));
    hi = std::max(hi, x(i));
  }
  const double span = hi - lo;
  const double y_scale = std::max({f.residual_std, std::sqrt(f.noise_var), 1e-3 * (1.0 + std::abs(y.mean()))});
  const double noise = std::max(f.noise_var, 1e-10 * y_scale * y_scale);
  Eigen::MatrixXd Ht(n, 2);
  Ht.col(0).setOnes();
  Ht.col(1) = x;
  double best = -std::numeric_limits<double>::infinity();
  for (double lf : {0.1, 0.15, 0.25, 0.4, 0.6, 1.0, 1.5, 2.5, 4.0, 6.0}) {
    for (double sf : {0.03, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0}) {
      const double ell = lf * span, sv = (sf * y_scale) * (sf * y_scale);
      Eigen::MatrixXd K(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const double dd = x(i) - x(j);
          K(i, j) = sv * std::exp(-0.5 * dd * dd / (ell * ell)) + (i == j ? noise : 0.0);
        }
      Eigen::LLT<Eigen::MatrixXd> llt(K);
      if (llt.info() != Eigen::Success) continue;
      const Eigen::VectorXd Kiy = llt.solve(y);
      const Eigen::MatrixXd KiH = llt.solve(Ht);
      const Eigen::Matrix2d A = Ht.transpose() * KiH;
      const Eigen::Matrix2d Ainv = A.inverse();
      const Eigen::Vector2d Hy = Ht.transpose() * Kiy;
      const Eigen::MatrixXd L = llt.matrixL();
      const double logdetK = 2 * L.diagonal().array().log().sum();
      const double lml = -0.5 * y.dot(Kiy) + 0.5 * Hy.dot(Ainv * Hy) - 0.5 * logdetK - 0.5 * std::log(A.determinant()) -
                         0.5 * (n - 2) * kLog2Pi;
      if (!(lml > best)) continue;
      best = lml;
      const Eigen::Vector2d beta = Ainv * Hy;
      f.coefficients = {beta(0), beta(1), std::sqrt(sv), ell, std::sqrt(noise)};
      f.x_ = x;
      f.alpha_ = llt.solve(y - Ht * beta);
      f.chol_ = llt;
      f.coef_cov_unit_ = Ainv;
      f.signal_var_ = sv;
      f.length_ = ell;
    }
  }
  if (!std::isfinite(best)) throw InputError("fit", "the gp fit found no positive-definite kernel on its grid");
  return f;
}

RootResult find_root(const SurrogateFit& fit, double target, double lo, double hi, int grid) {
  RootResult r;
  std::vector<double> g(grid + 1), f(grid + 1);
  for (int i = 0; i <= grid; ++i) {
    g[i] = i == grid ? hi : lo + (hi - lo) * i / grid;
    f[i] = fit.predict(g[i]) - target;
  }
  for (int i = 0; i <= grid; ++i) {
    if (f[i] == 0) {
      r.roots.push_back(g[i]);
    } else if (i < grid && f[i] * f[i + 1] < 0) {
      double a = g[i], b = g[i + 1], fa = f[i];
      for (int k = 0; k < 80; ++k) {
        const double m = 0.5 * (a + b), fm = fit.predict(m) - target;
        if ((fm < 0) == (fa < 0)) {
          a = m;
          fa = fm;
        } else {
          b = m;
        }
      }
      r.roots.push_back(0.5 * (a + b));
    }
  }
  if (!r.roots.empty()) {
    r.found = true;
    r.mu = *std::max_element(r.roots.begin(), r.roots.end(), [&](double a, double b) {
      return std::abs(fit.derivative(a)) < std::abs(fit.derivative(b));
    });
    if (r.roots.size() > 1) {
      std::string list;
      for (double x : r.roots) list += (list.empty() ? "" : ", ") + fmt(x);
      r.note = std::to_string(r.roots.size()) + " roots in bounds (" + list + "); the steepest, " + fmt(r.mu) +
               ", is reported";
    }
    return r;
  }
  const int k = static_cast<int>(std::min_element(f.begin(), f.end(), [](double a, double b) {
                                   return std::abs(a) < std::abs(b);
                                 }) - f.begin());
  r.mu = g[k];
  const std::string where = k == 0 ? "the lower bound" : k == grid ? "the upper bound" : "mu = " + fmt(g[k]);
  r.note = "no root in bounds: the fit runs from " + fmt(f[0] + target) + " at mu = " + fmt(lo) + " to " +
           fmt(f[grid] + target) + " at mu = " + fmt(hi) + " against a target of " + fmt(target) +
           "; it comes nearest at " + where;
  return r;
}

Interval inverse_prediction_interval(const SurrogateFit& fit, double target, double target_se, double lo, double hi,
                                     double z, int grid) {
  auto excess = [&](double mu) {
    return std::abs(fit.predict(mu) - target) - z * std::sqrt(target_se * target_se + fit.variance(mu));
  };
  auto edge = [&](double out, double in) {  // bisection between an outside and an inside point
    for (int k = 0; k < 60; ++k) {
      const double m = 0.5 * (out + in);
      (excess(m) <= 0 ? in : out) = m;
    }
    return in;
  };
  std::vector<double> g(grid + 1);
  std::vector<char> inside(grid + 1);
  for (int i = 0; i <= grid; ++i) {
    g[i] = i == grid ? hi : lo + (hi - lo) * i / grid;
    inside[i] = excess(g[i]) <= 0;
  }
  std::vector<std::pair<double, double>> runs;
  for (int i = 0; i <= grid; ++i) {
    if (!inside[i]) continue;
    int j = i;
    while (j < grid && inside[j + 1]) ++j;
    runs.emplace_back(i == 0 ? g[0] : edge(g[i - 1], g[i]), j == grid ? g[grid] : edge(g[j + 1], g[j]));
    i = j;
  }
  Interval iv;
  if (runs.empty()) {
    iv.note = "no mu in [" + fmt(lo) + ", " + fmt(hi) + "] is compatible with the target at this confidence";
    return iv;
  }
  iv.empty = false;
  iv.lo = runs.front().first;
  iv.hi = runs.back().second;
  iv.covers_range = runs.size() == 1 && iv.lo == lo && iv.hi == hi;
  if (runs.size() > 1) {
    iv.hull = true;
    std::string list;
    for (const auto& [a, b] : runs) {
      if (!list.empty()) list += ", ";
      list += '[';
      list += fmt(a);
      list += ", ";
      list += fmt(b);
      list += ']';
    }
    iv.note = "the compatible set is " + std::to_string(runs.size()) + " separate intervals (" + list +
              "); their hull is reported";
  }
  return iv;
}

std::string fmt(double value, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, value);
  return buf;
}

}  // namespace demcal::calib
