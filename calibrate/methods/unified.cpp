// The unified method (the paper's §4.2): one rolling coefficient for every pair.
//
// The rule for its experiment: the one whose composition holds every species of the data set
// (HT, SC and S for the paper) and whose container is the aluminium cylinder
// ("aluminum_cylinder" in the interchange format), whatever its role. For the paper that is
// MIX-Al, which the detailed method holds out for validation; the unified method fits on it
// and leaves MIX-Glass as its only held-out check, and the validation rows say so. The
// coefficient is named "all" in bounds, sweeps and the result; it is fitted by the same
// one-coefficient step as the detailed method, and every pair of the table gets its value.
#include "calibrate/methods/method.h"
#include "calibrate/solvers/surrogate.h"
#include "dem/errors.h"

namespace demcal::calib::detail {

namespace {
constexpr const char* kUnifiedContainer = "aluminum_cylinder";  // the paper's §4.2 container
}

const Experiment* unified_experiment(const MeasuredDataSet& data, std::string* note) {
  std::set<std::string> all;
  for (const Experiment& e : data.experiments)
    for (const std::string& s : species_of(e)) all.insert(s);
  const Experiment* found = nullptr;
  for (const Experiment& e : data.experiments) {
    if (species_of(e) != all || e.container != kUnifiedContainer) continue;
    if (!found) {
      found = &e;
    } else if (note) {
      *note = "unified: several experiments hold every species in the aluminium cylinder; " + found->id +
              " is used, " + e.id + " is not";
    }
  }
  return found;
}

void run_unified(RunContext& ctx, CalibrationResult& out) {
  std::string several;
  const Experiment* e = unified_experiment(ctx.data, &several);
  if (!e)
    throw InputError("measured", "the unified method needs an experiment holding every species of the data set in the "
                                 "aluminium cylinder (container 'aluminum_cylinder')");
  if (!several.empty()) out.notes.push_back(several);
  ctx.plan(planned_requests(ctx.settings, "all"));
  CoefficientResult r = calibrate_coefficient(ctx, "all", *e, out.coefficients, "unified: all pairs on " + e->id);
  const double v = table_value(r);
  out.coefficients = with_value(out.coefficients, "all", v);
  if (!r.identifiable) r.note += "; every pair of the table gets the middle of the allowed interval, " + fmt(v);
  out.steps.push_back(r);
}

}  // namespace demcal::calib::detail
