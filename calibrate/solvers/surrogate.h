// Surrogate fits of an observable against one coefficient, their roots and inverse-prediction
// intervals.
//
// A fit is built from (mu, value) samples, one per simulation (replicates are separate samples
// at the same mu). Kinds: "linear" and "quadratic" (least squares) and "gp" (Gaussian process,
// squared-exponential kernel, a linear mean with a flat prior, noise variance fixed at the
// estimated simulation variance, hyper-parameters by a deterministic grid search).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace demcal::calib {

struct Sample {
  double mu = 0;     ///< (unit: dimensionless)
  double value = 0;  ///< observable of one simulation (unit: deg)
};

class SurrogateFit {
 public:
  double predict(double mu) const;     ///< fitted mean (unit: deg)
  double variance(double mu) const;    ///< variance of the fitted mean at mu (unit: deg²)
  double std_error(double mu) const;   ///< sqrt(variance) (unit: deg)
  double derivative(double mu) const;  ///< d fit / d mu (unit: deg)
  std::string describe() const;        ///< "linear: angle = 36.72·mu + 13.835"

  std::string kind;                    ///< linear | quadratic | gp
  /// linear: {intercept, slope}; quadratic: {c0, c1, c2}; gp: {intercept, slope, signal std,
  /// length scale, noise std} (units: deg, deg, deg, dimensionless, deg)
  std::vector<double> coefficients;
  double noise_var = 0;                ///< variance of one sample used by the fit (unit: deg²)
  double residual_std = 0;             ///< std of the residuals with dof = n − p (unit: deg)
  int dof = 0;                         ///< samples minus fitted polynomial coefficients
  int samples = 0;

 private:
  friend SurrogateFit fit_surrogate(const std::string&, const std::vector<Sample>&, double);
  Eigen::MatrixXd coef_cov_unit_;      ///< (XᵀX)⁻¹ in scaled t for polynomials; A⁻¹ = (H K_y⁻¹ Hᵀ)⁻¹ for gp
  double center_ = 0, scale_ = 1;      ///< polynomials: t = (mu − center) / scale
  // gp only
  Eigen::VectorXd x_, alpha_;          ///< training mu; K_y⁻¹ (y − Hᵀβ)
  Eigen::LLT<Eigen::MatrixXd> chol_{Eigen::MatrixXd::Identity(1, 1)};  ///< of K_y = K + σn² I (initialised: a default LLT leaves its info unset)
  double signal_var_ = 0, length_ = 1;
  Eigen::VectorXd kernel_row(double mu) const;
};

/// Fits `kind` to the samples. noise_var is the variance of one sample; ≤ 0 means "estimate it
/// from the residuals" (dof = n − p; the linear fit's residuals for gp). Throws
/// InputError{"fit", ...} for an unknown kind or too few distinct mu.
SurrogateFit fit_surrogate(const std::string& kind, const std::vector<Sample>& samples, double noise_var);

/// Residual std of a least-squares polynomial of `degree` (1 or 2); dof returned through `dof`.
double polynomial_residual_std(const std::vector<Sample>& samples, int degree, int* dof);

struct RootResult {
  bool found = false;        ///< a root of fit(mu) = target lies in [lo, hi]
  double mu = 0;             ///< the root, or where the fit comes nearest the target (unit: dimensionless)
  std::vector<double> roots;  ///< every root found in bounds
  std::string note;
};

/// Root of fit(mu) = target in [lo, hi]: sign changes on a fine grid, refined by bisection.
/// Several roots: the steepest is reported. None: "no root in bounds" and the nearest point.
RootResult find_root(const SurrogateFit& fit, double target, double lo, double hi, int grid = 2000);

struct Interval {
  bool empty = true;
  double lo = 0, hi = 0;       ///< (unit: dimensionless)
  bool covers_range = false;   ///< every mu in the bounds is compatible with the target
  bool hull = false;           ///< the compatible set is not one interval; [lo, hi] is its hull
  std::string note;
};

/// The set of mu in [lo, hi] where |fit(mu) − target| ≤ z·sqrt(target_se² + var_fit(mu)); z is
/// the two-sided normal quantile of the level (z_from_confidence, calibrate/stats/distributions.h).
/// target_se is every uncertainty not in var_fit: the measured mean's standard error, combined
/// by the caller with any offset shared by all samples (common random numbers).
Interval inverse_prediction_interval(const SurrogateFit& fit, double target, double target_se, double lo, double hi,
                                     double z, int grid = 2000);

/// Shortest decimal rendering for notes ("0.0683", "13.835").
std::string fmt(double value, int significant = 4);

}  // namespace demcal::calib
