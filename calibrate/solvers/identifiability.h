// "Not determined by these data": the verdict on one coefficient from its fit and the noise.
#pragma once

#include <string>
#include <vector>

#include "calibrate/solvers/surrogate.h"

namespace demcal::calib {

struct IdentifiabilityInput {
  double fit_lo = 0, fit_hi = 0;    ///< fitted observable at the two bounds (unit: deg)
  double lo = 0, hi = 0;            ///< allowed range of the coefficient (unit: dimensionless)
  double target = 0, target_se = 0; ///< measured mean and its standard error (unit: deg)
  double sim_std = 0;               ///< std of one simulation (unit: deg)
  int replicates = 1;               ///< simulations averaged per value
  double z = 1.96;                  ///< two-sided normal quantile of the confidence level
  Interval interval;                ///< inverse-prediction interval
  std::vector<double> mus, values;  ///< simulated means and where (for the "outside" note)
  std::string observable = "angle";
};

struct Identifiability {
  bool identifiable = true;
  double lo = 0, hi = 0;    ///< the interval the data allow (unit: dimensionless)
  double change = 0;        ///< |fit(hi) − fit(lo)| (unit: deg)
  double threshold = 0;     ///< z·sqrt(target_se² + sim_std²/replicates) (unit: deg)
  std::string note;
};

/// Not identifiable when the change over the range is within the noise threshold, or when the
/// inverse-prediction interval covers the whole range or is empty. [lo, hi] is then the
/// interval the data allow: the inverse-prediction interval, or the whole range if it is empty.
Identifiability assess_identifiability(const IdentifiabilityInput& in);

/// Sentence for a target outside every simulated value ("" when it is inside their range).
std::string outside_note(double target, const std::vector<double>& mus, const std::vector<double>& values,
                         const std::string& observable);

}  // namespace demcal::calib
