// Distribution functions of the calibration's statistics: the one implementation of the normal
// and χ² tails and quantiles that the surrogate intervals, the identifiability verdict and the
// closing loop's tests all use.
//
// Accuracy: the normal quantile is found by bisection on erfc (200 halvings of [0, 40], exact to
// round-off); the χ² upper tail is the regularised incomplete gamma function Q(dof/2, x/2),
// series or continued fraction (relative error ~1e-15).
#pragma once

namespace demcal::calib {

/// Standard-normal distribution function Φ(z) = P(Z ≤ z).
double normal_cdf(double z);
/// Two-sided standard-normal quantile for a confidence level in (0, 1): z with
/// P(|Z| ≤ z) = confidence (0.95 → 1.959964).
double z_from_confidence(double confidence);
/// Two-sided normal quantile for a significance level: z with P(|Z| > z) = alpha
/// (0.05 → 1.959964); z_from_confidence(1 − alpha).
double normal_two_sided(double alpha);
/// Two-sided Student-t quantile for a confidence level in (0, 1) and a whole number of degrees
/// of freedom ≥ 1: t with P(|T| ≤ t) = confidence (0.95 and 2 → 4.302653). From the closed
/// forms of P(|T| ≤ t) for whole dof (Abramowitz & Stegun 26.7.3–4), inverted by bisection.
double t_from_confidence(double confidence, int dof);
/// Upper tail of the χ² distribution, P(X > x) with `dof` degrees of freedom (x ≤ 0 → 1).
double chi2_survival(double x, double dof);

}  // namespace demcal::calib
