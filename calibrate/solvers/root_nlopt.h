// Root finding directly on the simulator with a derivative-free NLopt algorithm.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calibrate/calibration.h"
#include "calibrate/solvers/surrogate.h"

namespace demcal::calib {

struct NloptRootProblem {
  std::string algorithm = "LN_BOBYQA";  ///< any derivative-free NLopt name (LN_…, GN_…)
  double lo = 0.005, hi = 0.18;         ///< bounds (unit: dimensionless)
  double start = -1;                    ///< first value; < 0: the middle of the bounds
  double target = 0, target_se = 0;     ///< (unit: deg)
  int replicates = 1;                   ///< runs per value, seeds 0 … replicates−1 every time
  int max_evaluations = 12;             ///< values of mu tried by the optimiser
  double sim_std_floor = 0.1;           ///< (unit: deg)
  double tolerance_factor = 0.25;       ///< stop at |mean − target| ≤ factor·sqrt(se² + sim_std²/replicates)
  double z = 1.96;                      ///< for the interval
};

struct NloptRootResult {
  double value = 0;                 ///< best mu (unit: dimensionless)
  double best_mean = 0;             ///< simulated mean there (unit: deg)
  bool converged = false;           ///< residual below the tolerance
  std::string stop;                 ///< why it stopped
  std::vector<SweepPoint> points;   ///< every value tried, in order (interval points last)
  double sim_std = 0;               ///< (unit: deg)
  double tolerance = 0;             ///< (unit: deg)
  SurrogateFit local_fit;           ///< linear fit of the points nearest the best value
  Interval interval;                ///< inverse prediction from the local fit
  int evaluations = 0;              ///< values of mu evaluated
  std::string note;
};

/// observe(mus) returns, per mu, the observable of each replicate (one simulator batch).
/// Exceptions from observe (demcal::Cancelled among them) stop the optimiser and propagate.
/// Throws InputError{"algorithm", …} for an unknown or gradient-based algorithm.
NloptRootResult nlopt_root(const NloptRootProblem& problem,
                           const std::function<std::vector<std::vector<double>>(const std::vector<double>&)>& observe);

/// Checks an NLopt algorithm name for use without derivatives with `dimension` parameters.
void check_nlopt_algorithm(const std::string& name, unsigned dimension, const std::string& field);

/// Pooled std of the replicates of every point; dof = Σ (n_i − 1), 0 when no point has two.
double pooled_replicate_std(const std::vector<SweepPoint>& points, int* dof);

}  // namespace demcal::calib
