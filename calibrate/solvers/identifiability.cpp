// Identifiability of one coefficient: whether the data determine it at all.
//
// The paper's Eq. 22 (HT–S: 1.85° per unit of mu, over a range where the angle moves 0.3°)
// shows the failure this guards against: a straight line always has a root, but when the
// observable hardly moves over the allowed range, the root is set by packing noise and by the
// measurement's own scatter, not by the coefficient. Two tests, either of which means "not
// determined by these data":
//  1. the fitted change over the whole range, |fit(hi) − fit(lo)|, is below the noise one
//     comparison carries, z·sqrt(se_target² + sim_std²/replicates);
//  2. the inverse-prediction interval is empty: no value reproduces the target within its
//     uncertainty, which points at the model (or another coefficient), not at this one.
// When the observable does move by more than the noise but the interval still reaches both
// bounds (the paper's HT–SC, Eq. 24, at 95 %), the root stands as the best value and is called
// "weakly determined": the interval says how little the data exclude.
// The interval the data allow is then reported instead of a root: the compatible set where
// there is one, the whole range where nothing in it is compatible (nothing singles out a part
// of it). A target outside every simulated value is said in words, with the nearest one.
#include "calibrate/solvers/identifiability.h"

#include <algorithm>
#include <cmath>

namespace demcal::calib {

std::string outside_note(double target, const std::vector<double>& mus, const std::vector<double>& values,
                         const std::string& observable) {
  if (values.empty()) return "";
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  const double eps = 1e-9 * std::max(1.0, std::abs(target));  // a run that hits the target exactly is not "outside"
  if (target >= *mn - eps && target <= *mx + eps) return "";
  const bool below = target < *mn;
  const auto nearest = below ? mn : mx;
  const std::size_t k = static_cast<std::size_t>(nearest - values.begin());
  return "the measured " + observable + " " + fmt(target) + " lies " + (below ? "below" : "above") +
         " every simulated value (" + fmt(*mn) + " to " + fmt(*mx) + "); the nearest is " + fmt(*nearest) +
         " at mu = " + fmt(mus[k]);
}

Identifiability assess_identifiability(const IdentifiabilityInput& in) {
  Identifiability r;
  r.change = std::abs(in.fit_hi - in.fit_lo);
  const double reps = std::max(1, in.replicates);
  r.threshold = in.z * std::sqrt(in.target_se * in.target_se + in.sim_std * in.sim_std / reps);
  const bool flat = r.change < r.threshold;
  std::vector<std::string> why;
  if (flat)
    why.push_back("over [" + fmt(in.lo) + ", " + fmt(in.hi) + "] the fitted " + in.observable + " changes by " +
                  fmt(r.change, 3) + ", less than the noise threshold " + fmt(r.threshold, 3) +
                  " (z·sqrt(se_target² + sim_std²/replicates))");
  if (in.interval.empty) why.push_back("no value in [" + fmt(in.lo) + ", " + fmt(in.hi) + "] reproduces the target within its uncertainty");
  r.identifiable = why.empty();
  if (in.interval.empty) {
    r.lo = in.lo;
    r.hi = in.hi;
  } else {
    r.lo = in.interval.lo;
    r.hi = in.interval.hi;
  }
  std::string note;
  if (!r.identifiable) {
    note = "not determined by these data: ";
    for (std::size_t i = 0; i < why.size(); ++i) note += (i ? "; " : "") + why[i];
    note += "; the data allow [" + fmt(r.lo) + ", " + fmt(r.hi) + "]";
  }
  if (r.identifiable && in.interval.covers_range) {
    note = "weakly determined: the fitted " + in.observable + " moves by " + fmt(r.change, 3) +
           " over the range, more than the noise threshold " + fmt(r.threshold, 3) +
           ", but every value in [" + fmt(in.lo) + ", " + fmt(in.hi) + "] stays compatible with the target";
  }
  const std::string outside = outside_note(in.target, in.mus, in.values, in.observable);
  if (!outside.empty()) note += (note.empty() ? "" : "; ") + outside;
  if (in.interval.hull) note += (note.empty() ? "" : "; ") + in.interval.note;
  r.note = note;
  return r;
}

}  // namespace demcal::calib
