// Root finding on the simulator itself: NLopt minimises the squared residual of the mean.
//
// The objective is (mean over replicates of observable(mu) − target)², with replicate k run
// at packing seed k for every mu (common random numbers), so that the optimiser sees a
// deterministic function whose packing noise is the same offset everywhere instead of a
// different draw at every step. Any derivative-free NLopt algorithm can be named; the default,
// BOBYQA, builds a quadratic model, which fits a squared near-linear residual well.
//
// Stopping is tied to the noise, not to machine precision: once |mean − target| is below
// tolerance_factor·sqrt(se_target² + sim_std²/replicates), further steps only chase packing
// noise. The objective then raises nlopt::forced_stop itself. The NLopt C++ wrapper
// (nlopt.hpp, myvfunc) catches every exception thrown from an objective, maps unknown types to
// NLOPT_FAILURE and rethrows only a generic std::runtime_error, so an exception of the
// caller's own (demcal::Cancelled above all) would lose its type. It is therefore caught here,
// kept in an exception_ptr, turned into nlopt::forced_stop, and rethrown after optimize().
//
// An optimiser's last points crowd around the root, too close together to give a slope. The
// interval therefore comes from a local linear fit of the nearest points, widened by one extra
// batch at ±10 % of the range when they span less than that.
#include "calibrate/solvers/root_nlopt.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include <nlopt.hpp>

#include "dem/errors.h"

namespace demcal::calib {

namespace {

struct Context {
  const NloptRootProblem* problem;
  const std::function<std::vector<std::vector<double>>(const std::vector<double>&)>* observe;
  NloptRootResult* result;
  std::exception_ptr error;
  double best_abs = std::numeric_limits<double>::infinity();
};

SweepPoint make_point(double mu, std::vector<double> values) {
  SweepPoint p;
  p.mu = mu;
  p.values = std::move(values);
  double sum = 0;
  for (double v : p.values) sum += v;
  p.mean = p.values.empty() ? 0 : sum / static_cast<double>(p.values.size());
  return p;
}

double current_tolerance(const Context& c) {
  int dof = 0;
  const double s = std::max(pooled_replicate_std(c.result->points, &dof), c.problem->sim_std_floor);
  const double se = c.problem->target_se;
  return c.problem->tolerance_factor * std::sqrt(se * se + s * s / std::max(1, c.problem->replicates));
}

double objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    const std::vector<std::vector<double>> values = (*c->observe)({x[0]});
    c->result->points.push_back(make_point(x[0], values.at(0)));
    c->result->evaluations++;
    const double residual = c->result->points.back().mean - c->problem->target;
    if (std::abs(residual) < c->best_abs) {
      c->best_abs = std::abs(residual);
      c->result->value = x[0];
      c->result->best_mean = c->result->points.back().mean;
    }
    if (std::abs(residual) <= current_tolerance(*c)) {
      c->result->converged = true;
      throw nlopt::forced_stop();
    }
    return residual * residual;
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (...) {
    c->error = std::current_exception();
    throw nlopt::forced_stop();
  }
}

}  // namespace

double pooled_replicate_std(const std::vector<SweepPoint>& points, int* dof) {
  double ss = 0;
  int d = 0;
  for (const SweepPoint& p : points) {
    if (p.values.size() < 2) continue;
    for (double v : p.values) ss += (v - p.mean) * (v - p.mean);
    d += static_cast<int>(p.values.size()) - 1;
  }
  if (dof) *dof = d;
  return d > 0 ? std::sqrt(ss / d) : 0.0;
}

void check_nlopt_algorithm(const std::string& name, unsigned dimension, const std::string& field) {
  const nlopt_algorithm a = nlopt_algorithm_from_string(name.c_str());
  if (static_cast<int>(a) < 0) throw InputError(field, "unknown NLopt algorithm '" + name + "' (e.g. LN_BOBYQA)");
  if (name.rfind("LN_", 0) != 0 && name.rfind("GN_", 0) != 0)
    throw InputError(field, "'" + name + "' needs gradients; use a derivative-free algorithm (LN_… or GN_…)");
  try {  // a three-evaluation run on a bowl: NLopt checks the dimension only in optimize()
    nlopt::opt probe(name.c_str(), dimension);
    probe.set_lower_bounds(std::vector<double>(dimension, 0.0));
    probe.set_upper_bounds(std::vector<double>(dimension, 1.0));
    probe.set_min_objective(
        [](const std::vector<double>& v, std::vector<double>&, void*) {
          double s = 0;
          for (double e : v) s += (e - 0.3) * (e - 0.3);
          return s;
        },
        nullptr);
    probe.set_maxeval(3);
    std::vector<double> x0(dimension, 0.5);
    double f0 = 0;
    probe.optimize(x0, f0);
  } catch (const std::invalid_argument& e) {
    throw InputError(field, "NLopt refuses '" + name + "' with " + std::to_string(dimension) + " parameters: " + e.what());
  } catch (const std::exception&) {  // any other early stop of the probe is no objection to the algorithm
  }
}

NloptRootResult nlopt_root(const NloptRootProblem& problem,
                           const std::function<std::vector<std::vector<double>>(const std::vector<double>&)>& observe) {
  check_nlopt_algorithm(problem.algorithm, 1, "algorithm");
  NloptRootResult r;
  Context c{&problem, &observe, &r, nullptr};
  const double range = problem.hi - problem.lo;
  nlopt::opt opt(problem.algorithm.c_str(), 1);
  opt.set_lower_bounds({problem.lo});
  opt.set_upper_bounds({problem.hi});
  opt.set_min_objective(objective, &c);
  opt.set_maxeval(std::max(1, problem.max_evaluations));
  opt.set_xtol_abs(1e-4 * range);
  opt.set_initial_step(0.25 * range);
  std::vector<double> x{problem.start >= problem.lo && problem.start <= problem.hi ? problem.start
                                                                                   : 0.5 * (problem.lo + problem.hi)};
  double f = 0;
  try {
    const nlopt::result res = opt.optimize(x, f);
    r.stop = res == nlopt::MAXEVAL_REACHED ? "evaluation budget spent" : "optimiser converged in mu (xtol)";
  } catch (const nlopt::forced_stop&) {
    if (c.error) std::rethrow_exception(c.error);
    r.stop = r.converged ? "residual below the noise tolerance" : "forced stop";
  } catch (const nlopt::roundoff_limited&) {
    r.stop = "roundoff limited";
  } catch (const std::exception&) {
    if (c.error) std::rethrow_exception(c.error);
    throw;
  }
  if (r.points.empty()) throw SimulationError("nlopt: the optimiser stopped before evaluating any value");
  r.tolerance = current_tolerance(c);

  // Local linear fit around the best value, widened where the points crowd together.
  auto nearest = [&]() {
    std::vector<SweepPoint> pts = r.points;
    std::stable_sort(pts.begin(), pts.end(), [&](const SweepPoint& a, const SweepPoint& b) {
      return std::abs(a.mu - r.value) < std::abs(b.mu - r.value);
    });
    std::vector<SweepPoint> out;
    for (const SweepPoint& p : pts) {
      const bool dup = std::any_of(out.begin(), out.end(), [&](const SweepPoint& q) { return std::abs(q.mu - p.mu) < 1e-12; });
      if (!dup) out.push_back(p);
      if (out.size() == 4) break;
    }
    return out;
  };
  std::vector<SweepPoint> local = nearest();
  auto spread = [](const std::vector<SweepPoint>& v) {
    auto [a, b] = std::minmax_element(v.begin(), v.end(), [](const SweepPoint& p, const SweepPoint& q) { return p.mu < q.mu; });
    return b->mu - a->mu;
  };
  if (local.size() < 2 || spread(local) < 0.1 * range) {
    const double d = 0.1 * range;
    double m1 = r.value - d, m2 = r.value + d;
    if (m1 < problem.lo) m1 = std::min(problem.hi, r.value + 2 * d);
    if (m2 > problem.hi) m2 = std::max(problem.lo, r.value - 2 * d);
    const std::vector<std::vector<double>> extra = observe({m1, m2});
    r.points.push_back(make_point(m1, extra.at(0)));
    r.points.push_back(make_point(m2, extra.at(1)));
    local.push_back(r.points[r.points.size() - 2]);
    local.push_back(r.points.back());
    r.note = "two extra values (" + fmt(m1) + ", " + fmt(m2) + ") were simulated for the local slope";
  }
  std::vector<Sample> samples;
  for (const SweepPoint& p : local)
    for (double v : p.values) samples.push_back({p.mu, v});
  int dof = 0;
  double s = pooled_replicate_std(r.points, &dof);
  if (dof == 0) s = polynomial_residual_std(samples, 1, &dof);
  r.sim_std = std::max(s, problem.sim_std_floor);
  r.local_fit = fit_surrogate("linear", samples, r.sim_std * r.sim_std);
  // Every value shares replicate k's packing offset: the fitted level carries sim_std²/replicates.
  const double se_eff = std::sqrt(problem.target_se * problem.target_se + r.sim_std * r.sim_std / std::max(1, problem.replicates));
  r.interval = inverse_prediction_interval(r.local_fit, problem.target, se_eff, problem.lo, problem.hi, problem.z);
  if (!r.converged) {
    const std::string miss = "stopped (" + r.stop + ") after " + std::to_string(r.evaluations) +
                             " evaluations with the best mean " + fmt(r.best_mean) + " against the target " +
                             fmt(problem.target) + ", outside the tolerance " + fmt(r.tolerance, 3);
    r.note = r.note.empty() ? miss : miss + "; " + r.note;
  }
  return r;
}

}  // namespace demcal::calib
