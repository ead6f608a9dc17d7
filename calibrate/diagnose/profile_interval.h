// The profile interval of an effect's parameter q: the set of q whose profiled fitted χ² (the
// declared coefficient refitted at each q) stays within a threshold of its minimum, on the
// profile response surface (response_surface.h) — the loop's interval for an added effect
// (calibrate/diagnose/diagnose.h, step 4; docs/diagnose.md).
//
// χ²(q) = min over mu in [mu_lo, mu_hi] of Σ_used ((y_i − F_i(mu, q)) / σ_i)²; F is linear in mu,
// so the minimum is the clamped weighted least-squares mu. χ² is evaluated on `grid` + 1 evenly
// spaced q over the evaluated range [q_min, q_max] (the surface is not trusted beyond it), and
// the interval is the connected run of grid values around the minimum with
//     χ²(q) ≤ χ²_min + chi2_quantile · max(1, χ²_min / dof)
// (the threshold inflated when the best fit is worse than its degrees of freedom allow). Where
// the run reaches an end of the evaluated range the data do not bound q on that side, and the
// interval runs to the parameter's bound (open_lo / open_hi): a saturating response gives a
// one-sided interval.
#pragma once

#include <Eigen/Dense>

#include "calibrate/diagnose/bounded_lsq.h"
#include "calibrate/diagnose/response_surface.h"

namespace demcal::calib {

struct ProfileSpec {
  double q_min = 0, q_max = 0;    ///< evaluated range of the parameter: the grid spans it (unit: the parameter's)
  double q_lo = 0, q_hi = 0;      ///< the parameter's bounds, for an open side (unit: the parameter's)
  double mu_lo = 0, mu_hi = 0;    ///< bounds of the profiled coefficient (unit: dimensionless)
  double chi2_quantile = 3.841459;  ///< χ² quantile of one degree of freedom at the level (z²) (unit: dimensionless)
  int dof = 1;                    ///< degrees of freedom of χ²_min (fitted observables − parameters)
  int grid = 400;                 ///< grid cells over [q_min, q_max]
};

struct ProfileInterval {
  double lo = 0, hi = 0;          ///< (unit: the parameter's)
  bool open_lo = false, open_hi = false;  ///< not bounded by the evaluated points on that side
  double q_best = 0;              ///< grid value of the minimum (unit: the parameter's)
  double chi2_min = 0;            ///< profiled χ² there (unit: dimensionless)
};

/// y: the measured values per row; w: the rows' σ and which rows are fitted.
ProfileInterval profile_interval(const ProfileSurface& surface, const Eigen::VectorXd& y, const RowWeights& w,
                                 const ProfileSpec& spec);

}  // namespace demcal::calib
