// The detailed method (the paper's §4.1) and the one-coefficient step every 1-D method uses.
//
// Order: the three self pairs first, each on its single-shape experiment (HT-HT on HT-Al,
// SC-SC on SC-Al, S-S on S-Al), then the three cross pairs on the two-shape experiments with
// the self coefficients fixed at the values just found (HT-S on HT+S, SC-S on SC+S, HT-SC on
// HT+SC). Experiments are found by composition and role, not by name, so any data set in the
// interchange format works; a pair with no such experiment keeps its fixed value, and a pair
// the data do not determine passes the middle of its allowed interval on to the later steps
// (a root picked out of noise would bias every step after it). Both are said in the notes.
//
// One coefficient step (calibrate_coefficient):
//  * surrogate: the whole sweep (values × replicates) in one batch, the simulation std pooled
//    over replicates (or, with one replicate, from the fit residuals with dof = n − p), floored
//    at settings.sim_std_floor; the fit, its root, the inverse-prediction interval and the
//    identifiability verdict; then a confirming batch at the value found. The interval's band
//    is z·sqrt(se_target² + sim_std²/replicates + var_fit(mu)): the middle term is the packing
//    offset that common random numbers put on every sweep value alike, which the regression
//    variance of iid samples would leave out;
//  * multi-fidelity (settings.fidelity, surrogate only): the sweep and its sequential design
//    run at a cheaper fidelity (softer seeds); the reference fidelity runs at the sweep's two
//    ends on the same packings; a shift that is constant over the sweep within its noise is
//    added to every cheap run and its standard error to the interval's band, one that is not
//    sends the sweep back to the reference fidelity (multi_fidelity below). The confirming
//    run is always at the reference, with the reference packings;
//  * nlopt: NLopt on the simulator itself (solvers/root_nlopt.cpp), the interval from a local
//    linear fit of the points it evaluated.
// Where the data set carries the paper's printed fit for the experiment, the step's note
// compares it with this fit (this is how the Eq. 23 intercept typo shows up).
#include <algorithm>
#include <cmath>
#include <functional>

#include "calibrate/methods/method.h"
#include "calibrate/simulators/replay_simulator.h"
#include "calibrate/solvers/identifiability.h"
#include "calibrate/solvers/root_nlopt.h"
#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/distributions.h"
#include "calibrate/stats/summary.h"
#include "dem/errors.h"

namespace demcal::calib::detail {

namespace {

void add(std::string& note, const std::string& more) {
  if (!more.empty()) note += (note.empty() ? "" : "; ") + more;
}

using Effects = std::map<std::string, double>;

/// Simulates `mus` × replicates k0 .. k1 − 1 in one batch, with `effects` on every request (the
/// cheap fidelity of a multi-fidelity step; empty: the reference); points with no successful
/// run are dropped (k1 = −1: k1 = settings.replicates).
std::vector<SweepPoint> observe(RunContext& ctx, const std::string& pair, const Experiment& e, const ParamValues& base,
                                const std::vector<double>& mus, const std::string& phase, std::string& note,
                                int k0 = 0, int k1 = -1, const Effects& effects = {}) {
  if (k1 < 0) k1 = ctx.settings.replicates;
  const int R = k1 - k0;
  std::vector<EvalRequest> batch;
  for (double mu : mus)
    for (int k = k0; k < k1; ++k) batch.push_back({e.id, with_value(base, pair, mu), k, effects, pair});
  const std::vector<Observation> obs = ctx.evaluate(batch, phase);
  std::vector<SweepPoint> pts;
  int failed = 0, unsettled = 0;
  std::string first_error;
  for (std::size_t i = 0; i < mus.size(); ++i) {
    SweepPoint p;
    p.mu = mus[i];
    for (int k = 0; k < R; ++k) {
      const Observation& o = obs[i * R + k];
      if (o.ok) {
        p.values.push_back(o.get(ctx.settings.observable));
        unsettled += o.settled ? 0 : 1;
      } else {
        ++failed;
        if (first_error.empty()) first_error = o.error;
      }
    }
    if (p.values.empty()) continue;
    p.mean = mean(p.values);
    pts.push_back(p);
  }
  if (unsettled > 0)
    add(note, std::to_string(unsettled) + " of " + std::to_string(batch.size()) +
                  " runs had not come to rest at their time limit; their angles are used as measured");
  if (failed > 0) add(note, std::to_string(failed) + " of " + std::to_string(batch.size()) + " runs failed (" + first_error + ")");
  if (pts.empty()) throw SimulationError(phase + ": every run failed: " + first_error);
  return pts;
}

/// Replicates until determined: doubles the packings at every sweep value (replicate k keeps
/// seed base + k, so the new runs share their packings across values) until the coefficient's
/// interval is narrower than settings.interval_tolerance, or the numbers show that more runs
/// cannot get there: the measured mean lies outside what the fit reaches over the bounds
/// ("out of reach"), or its standard error alone, through the slope, spans more than the
/// tolerance ("measurement-limited"); else it stops at settings.max_replicates. `analyse`
/// refits from r.sweep and updates fit, iv and value. The new runs carry `effects` (the sweep's
/// fidelity). Returns the verdict; the note says it with numbers.
std::string sequential_design(RunContext& ctx, CoefficientResult& r, const Experiment& e, const ParamValues& base,
                              const Bounds& b, const Target& t, const std::string& phase, std::string& note,
                              const SurrogateFit& fit, const Interval& iv, const double& value,
                              const std::function<void()>& analyse, const Effects& effects) {
  const CalibrationSettings& s = ctx.settings;
  const double tol = s.interval_tolerance;
  std::vector<double> mus;
  for (const SweepPoint& p : r.sweep) mus.push_back(p.mu);
  const int start = r.replicates;
  for (;;) {
    const bool closed = !iv.empty && !iv.covers_range;
    const double width = closed ? iv.hi - iv.lo : b.hi - b.lo;
    const std::string runs = std::to_string(r.replicates) + " packings per value (started with " +
                             std::to_string(start) + ")";
    if (closed && width <= tol) {
      add(note, "determined: interval width " + fmt(width, 3) + " <= tolerance " + fmt(tol, 3) + " with " + runs);
      return "determined";
    }
    // What the model reaches over the bounds, with the fit's own uncertainty at each end.
    const double at_lo = fit.predict(b.lo), at_hi = fit.predict(b.hi);
    const double reach_lo = std::min(at_lo, at_hi) - ctx.z * std::max(fit.std_error(b.lo), fit.std_error(b.hi));
    const double reach_hi = std::max(at_lo, at_hi) + ctx.z * std::max(fit.std_error(b.lo), fit.std_error(b.hi));
    if (t.mean + ctx.z * t.se < reach_lo || t.mean - ctx.z * t.se > reach_hi) {
      add(note, "out of reach: the measured " + fmt(t.mean) + " ± " + fmt(ctx.z * t.se, 3) + " lies outside [" +
                    fmt(reach_lo) + ", " + fmt(reach_hi) + "], what the fit reaches over [" + fmt(b.lo) + ", " +
                    fmt(b.hi) + "] with its own uncertainty, after " + runs + "; more packings narrow that range, they do not move it");
      return "out of reach";
    }
    const double slope = std::abs(fit.derivative(value));
    const double floor = slope > 0 ? 2.0 * ctx.z * t.se / slope : b.hi - b.lo;
    if (floor > tol) {
      add(note, "measurement-limited: the measured mean's standard error " + fmt(t.se, 3) + " alone, through the slope " +
                    fmt(slope, 3) + ", gives an interval at least " + fmt(floor, 3) + " wide, over the tolerance " +
                    fmt(tol, 3) + " whatever the number of packings (width now " + fmt(width, 3) + " with " + runs + ")");
      return "measurement-limited";
    }
    if (r.replicates >= s.max_replicates) {
      add(note, "at max_replicates: interval width " + fmt(width, 3) + " > tolerance " + fmt(tol, 3) + " with " + runs);
      return "at max_replicates";
    }
    const int next = std::min(2 * r.replicates, s.max_replicates);
    ctx.plan(static_cast<int>(mus.size()) * (next - r.replicates));
    std::string failures;
    const std::vector<SweepPoint> more =
        observe(ctx, r.pair, e, base, mus,
                phase + ": replicates " + std::to_string(r.replicates + 1) + "-" + std::to_string(next), failures,
                r.replicates, next, effects);
    add(note, failures);
    for (const SweepPoint& m : more) {
      for (SweepPoint& p : r.sweep) {
        if (p.mu != m.mu) continue;
        p.values.insert(p.values.end(), m.values.begin(), m.values.end());
        p.mean = mean(p.values);
      }
    }
    r.replicates = next;
    analyse();
  }
}

/// The packings a multi-fidelity step runs at the reference fidelity (R): reference_replicates,
/// or the job's replicates.
int reference_packings(const CalibrationSettings& s) {
  return s.fidelity.reference_replicates > 0 ? s.fidelity.reference_replicates : s.replicates;
}

/// Multi-fidelity (settings.fidelity): r.sweep holds the cheap runs. Runs the reference
/// fidelity at the sweep's two end values with packings 0 .. R − 1 (R = reference_replicates;
/// the cheap runs there share those packings), measures the shift reference − cheap at each
/// end, and decides whether it is constant over the sweep: |Δ| <= t·se(Δ), with the std of the
/// paired differences pooled over both ends and t Student's quantile of the job's confidence
/// for dof 2(R − 1) (with one packing per end: √2·sim_std, the std of a difference of two
/// independent runs, and the normal z). If it is, the record carries
/// the mean shift and its standard error, which the fit adds to every cheap run. If not, or if a
/// run failed so that packings cannot be paired, the sweep is rerun at the reference fidelity
/// (keeping the reference runs made) and r.sweep then holds reference runs only.
void multi_fidelity(RunContext& ctx, CoefficientResult& r, const Experiment& e, const ParamValues& base,
                    const std::string& phase, std::string& note, double sim_std) {
  const CalibrationSettings& s = ctx.settings;
  FidelityRecord& f = r.fidelity;
  const int R = reference_packings(s);
  const auto [lo_it, hi_it] = std::minmax_element(r.sweep.begin(), r.sweep.end(),
                                                  [](const SweepPoint& a, const SweepPoint& b) { return a.mu < b.mu; });
  const SweepPoint low_ends[2] = {*lo_it, *hi_it};
  for (const SweepPoint& p : r.sweep) f.low_runs += static_cast<int>(p.values.size());
  const std::vector<SweepPoint> ref =
      observe(ctx, r.pair, e, base, {low_ends[0].mu, low_ends[1].mu}, phase + ": reference fidelity", note, 0, R);
  f.reference_runs += 2 * R;
  bool paired = ref.size() == 2;
  for (int j = 0; j < 2 && paired; ++j)
    paired = static_cast<int>(ref[j].values.size()) == R && static_cast<int>(low_ends[j].values.size()) >= R;
  double ss = 0;
  for (int j = 0; j < 2 && paired; ++j) {
    FidelityShift p;
    p.mu = low_ends[j].mu;
    p.reference = ref[j].values;
    p.low.assign(low_ends[j].values.begin(), low_ends[j].values.begin() + R);
    for (int k = 0; k < R; ++k) p.shift += (p.reference[k] - p.low[k]) / R;
    for (int k = 0; k < R; ++k) ss += std::pow(p.reference[k] - p.low[k] - p.shift, 2);
    f.points.push_back(p);
  }
  if (paired) {
    const double sd = R > 1 ? std::sqrt(ss / (2.0 * (R - 1))) : std::sqrt(2.0) * sim_std;
    for (FidelityShift& p : f.points) p.se = sd / std::sqrt(static_cast<double>(R));
    f.difference = f.points[1].shift - f.points[0].shift;
    f.difference_se = sd * std::sqrt(2.0 / R);
    // The std comes from 2(R − 1) degrees of freedom: Student's t, not the normal z.
    f.threshold = R > 1 ? t_from_confidence(s.confidence, 2 * (R - 1)) : ctx.z;
    f.constant = std::abs(f.difference) <= f.threshold * f.difference_se;
  }
  const std::string shifts = paired ? "shift reference − cheap " + fmt(f.points[0].shift, 3) + " ± " + fmt(f.points[0].se, 2) +
                                          " at " + fmt(f.points[0].mu) + ", " + fmt(f.points[1].shift, 3) + " ± " +
                                          fmt(f.points[1].se, 2) + " at " + fmt(f.points[1].mu) + " (" + std::to_string(R) +
                                          " common packings each)"
                                    : "a reference or cheap run failed, so packings cannot be paired";
  if (f.constant) {
    f.shift = 0.5 * (f.points[0].shift + f.points[1].shift);
    f.shift_se = f.points[0].se / std::sqrt(2.0);
    f.verdict = "constant shift";
    add(note, "multi-fidelity: sweep at stiffness scale " + fmt(f.low_stiffness_scale) + "; " + shifts +
                  ": constant within " + fmt(f.threshold, 3) + "·se (difference " + fmt(f.difference, 3) + " ± " + fmt(f.difference_se, 2) +
                  "); the cheap runs are shifted by " + fmt(f.shift, 3) + " ± " + fmt(f.shift_se, 2));
    return;
  }
  f.verdict = "shift not constant: the sweep rerun at the reference fidelity";
  add(note, "multi-fidelity: sweep at stiffness scale " + fmt(f.low_stiffness_scale) + "; " + shifts +
                (paired ? ": not constant (difference " + fmt(f.difference, 3) + " ± " + fmt(f.difference_se, 2) + ")" : "") +
                "; the sweep is rerun at the reference fidelity and the cheap runs are not used");
  // The reference runs still missing: the inner values at every packing, the ends beyond R
  // (and the confirming run at every packing instead of R).
  std::vector<double> inner;
  for (const SweepPoint& p : r.sweep)
    if (p.mu != low_ends[0].mu && p.mu != low_ends[1].mu) inner.push_back(p.mu);
  ctx.plan(static_cast<int>(inner.size()) * s.replicates + 3 * (s.replicates - R));
  std::vector<SweepPoint> full = observe(ctx, r.pair, e, base, inner, phase + ": sweep at the reference fidelity", note);
  f.reference_runs += static_cast<int>(inner.size()) * s.replicates;
  std::vector<SweepPoint> ends = ref;
  if (R < s.replicates) {
    const std::vector<SweepPoint> more = observe(ctx, r.pair, e, base, {low_ends[0].mu, low_ends[1].mu},
                                                 phase + ": reference fidelity, more packings", note, R, s.replicates);
    f.reference_runs += 2 * (s.replicates - R);
    for (SweepPoint& p : ends)
      for (const SweepPoint& m : more)
        if (m.mu == p.mu) p.values.insert(p.values.end(), m.values.begin(), m.values.end());
  }
  for (SweepPoint& p : ends) {
    p.mean = mean(p.values);
    full.push_back(p);
  }
  std::sort(full.begin(), full.end(), [](const SweepPoint& a, const SweepPoint& b) { return a.mu < b.mu; });
  r.sweep = full;
}

std::string paper_comparison(const RunContext& ctx, const Experiment& e, const SurrogateFit* fit,
                             const std::vector<SweepPoint>& pts, double target) {
  const std::optional<PrintedFit> pf = printed_paper_fit(ctx.data, e.id);
  if (!pf || pf->slope == 0) return "";
  const double printed_root = (target - pf->intercept) / pf->slope;
  std::string n = "the paper's printed fit (" + pf->equation + "), y = " + fmt(pf->slope, 5) + "x + " +
                  fmt(pf->intercept, 5) + ", gives mu = " + fmt(printed_root, 3) + " at " + fmt(target);
  bool same_points = fit && fit->kind == "linear" && pf->rolling.size() == pts.size();
  for (std::size_t i = 0; same_points && i < pts.size(); ++i) same_points = std::abs(pts[i].mu - pf->rolling[i]) < 1e-9;
  if (same_points) {
    const double a = fit->coefficients[0], b = fit->coefficients[1];
    const double root = (target - a) / b;
    const bool intercept_off = std::abs(pf->intercept - a) > 0.05, slope_off = std::abs(pf->slope - b) > 0.01 * std::abs(b);
    if (intercept_off || slope_off) {
      n += std::string("; its ") + (intercept_off ? (slope_off ? "slope and intercept disagree" : "intercept disagrees")
                                                  : "slope disagrees") +
           " with the least-squares line through the same points, y = " + fmt(b, 5) + "x + " + fmt(a, 5) +
           " (root " + fmt(root, 4) + ")";
    } else {
      n += ", as the least-squares line through the same points does";
    }
  }
  if (!pf->inconsistency.empty()) n += "; data file: " + pf->inconsistency;
  return n;
}

}  // namespace

int planned_requests(const CalibrationSettings& s, const std::string& pair) {
  if (s.solver == "nlopt") return (s.max_evaluations + 2) * s.replicates;
  const int sweep = static_cast<int>(sweep_for(s, pair, bounds_for(s, pair)).size());
  if (!s.fidelity.enabled()) return (sweep + 1) * s.replicates;
  // Cheap sweep, the two reference ends and the confirming run on the reference packings.
  const int R = reference_packings(s);
  return sweep * s.replicates + 3 * R;
}

CoefficientResult calibrate_coefficient(RunContext& ctx, const std::string& pair, const Experiment& e,
                                        const ParamValues& base, const std::string& phase) {
  const CalibrationSettings& s = ctx.settings;
  const Bounds b = bounds_for(s, pair);
  const Target t = target_of(ctx, e);
  const int requests0 = ctx.requests_made(), simulations0 = ctx.simulations_made();
  CoefficientResult r;
  r.pair = pair;
  r.experiment = e.id;
  r.target = t.mean;
  r.target_std_error = t.se;
  r.replicates = s.replicates;
  r.design = "fixed design";
  std::string note = t.note;

  SurrogateFit fit;
  Interval iv;
  double value = 0;
  bool root_found = false;
  if (s.solver == "surrogate") {
    std::vector<double> sweep = sweep_for(s, pair, b);
    // A replay answers exactly only at its table's own values: sweep those unless told otherwise.
    const auto* replay = dynamic_cast<const ReplaySimulator*>(&ctx.sim);
    if (replay && !has_explicit_sweep(s, pair) && replay->tables().count(e.id)) {
      sweep = replay->tables().at(e.id).rolling;
      add(note, "sweep = the replayed table's own values (" + replay->tables().at(e.id).source + ")");
    }
    for (double mu : sweep)
      if (mu < b.lo || mu > b.hi) {
        add(note, "sweep value " + fmt(mu) + " lies outside the bounds [" + fmt(b.lo) + ", " + fmt(b.hi) + "]; it informs the fit only");
        break;
      }
    // Multi-fidelity: the sweep's runs at the cheap fidelity, until a shift that is not
    // constant sends them back to the reference.
    Effects sweep_effects;
    if (s.fidelity.enabled()) {
      r.fidelity.used = true;
      r.fidelity.low_stiffness_scale = s.fidelity.stiffness_scale;
      sweep_effects["stiffness_scale"] = s.fidelity.stiffness_scale;
    }
    r.sweep = observe(ctx, pair, e, base, sweep, phase + (r.fidelity.used ? ": sweep at the cheap fidelity" : ": sweep"),
                      note, 0, -1, sweep_effects);
    const std::size_t need = s.fit == "quadratic" ? 3 : 2;
    if (r.sweep.size() < need)
      throw SimulationError(phase + ": only " + std::to_string(r.sweep.size()) + " sweep values gave a result, the " +
                            s.fit + " fit needs " + std::to_string(need) + " (" + note + ")");
    if (r.fidelity.used) {
      int dof = 0;
      const double sd = std::max(pooled_replicate_std(r.sweep, &dof), s.sim_std_floor);
      multi_fidelity(ctx, r, e, base, phase, note, sd);
      if (!r.fidelity.constant) sweep_effects.clear();
    }
    const double shift = r.fidelity.shift, shift_se = r.fidelity.shift_se;
    // The fit, root and interval from the sweep so far; `say` adds its words to the note
    // (the sequential design below repeats this silently and reports the last round).
    std::string fit_note;
    auto analyse = [&] {
      fit_note.clear();
      std::vector<Sample> samples;
      for (const SweepPoint& p : r.sweep)
        for (double v : p.values) samples.push_back({p.mu, v + shift});
      int dof = 0;
      double sd = pooled_replicate_std(r.sweep, &dof);
      std::string how = "pooled over the replicates of " + std::to_string(r.sweep.size()) + " values";
      if (dof == 0) {
        sd = polynomial_residual_std(samples, s.fit == "quadratic" ? 2 : 1, &dof);
        how = "from the fit residuals, dof = " + std::to_string(std::max(dof, 0));
      }
      if (sd < s.sim_std_floor) how += ", raised to the floor " + fmt(s.sim_std_floor, 3) + " from " + fmt(sd, 3);
      r.sim_std = std::max(sd, s.sim_std_floor);
      add(fit_note, "simulation std " + fmt(r.sim_std, 3) + " (" + how + ")");
      fit = fit_surrogate(s.fit, samples, r.sim_std * r.sim_std);
      const RootResult root = find_root(fit, t.mean, b.lo, b.hi);
      add(fit_note, root.note);
      root_found = root.found;
      value = root.mu;
      // Common random numbers: every sweep value shares replicate k's packing offset, so the
      // fitted level carries sim_std²/replicates beyond the regression variance; a
      // multi-fidelity shift adds its own standard error to the level.
      const double se_eff = std::sqrt(t.se * t.se + r.sim_std * r.sim_std / r.replicates + shift_se * shift_se);
      iv = inverse_prediction_interval(fit, t.mean, se_eff, b.lo, b.hi, ctx.z);
    };
    analyse();
    if (s.interval_tolerance > 0) {
      r.design = sequential_design(ctx, r, e, base, b, t, phase, note, fit, iv, value, analyse, sweep_effects);
    }
    add(note, fit_note);
  } else {
    NloptRootProblem p;
    p.algorithm = s.algorithm;
    p.lo = b.lo;
    p.hi = b.hi;
    p.target = t.mean;
    p.target_se = t.se;
    p.replicates = s.replicates;
    p.max_evaluations = s.max_evaluations;
    p.sim_std_floor = s.sim_std_floor;
    p.z = ctx.z;
    int step = 0;
    const NloptRootResult res = nlopt_root(p, [&](const std::vector<double>& mus) {
      std::string failures;
      const std::vector<SweepPoint> pts =
          observe(ctx, pair, e, base, mus, phase + ": nlopt evaluation " + std::to_string(++step), failures);
      if (pts.size() != mus.size()) throw SimulationError(phase + ": a value gave no successful run: " + failures);
      std::vector<std::vector<double>> v;
      for (const SweepPoint& q : pts) v.push_back(q.values);
      return v;
    });
    r.sweep = res.points;
    r.sim_std = res.sim_std;
    fit = res.local_fit;
    iv = res.interval;
    value = res.value;
    root_found = res.converged;
    r.confirm = res.best_mean;
    r.confirmed = true;
    add(note, "NLopt " + s.algorithm + ": " + res.stop + " after " + std::to_string(res.evaluations) +
                  " values; tolerance " + fmt(res.tolerance, 3) + "; the confirming value is the optimiser's best run");
    add(note, res.note);
  }

  IdentifiabilityInput in;
  in.fit_lo = fit.predict(b.lo);
  in.fit_hi = fit.predict(b.hi);
  in.lo = b.lo;
  in.hi = b.hi;
  in.target = t.mean;
  in.target_se = t.se;
  in.sim_std = r.sim_std;
  in.replicates = r.replicates;
  in.z = ctx.z;
  in.interval = iv;
  in.observable = s.observable;
  for (const SweepPoint& p : r.sweep) {
    in.mus.push_back(p.mu);
    in.values.push_back(p.mean + r.fidelity.shift);
  }
  const Identifiability id = assess_identifiability(in);
  r.identifiable = id.identifiable;
  r.lo = id.lo;
  r.hi = id.hi;
  r.value = root_found || id.identifiable ? value : 0.5 * (id.lo + id.hi);
  r.one_sided = r.identifiable && !root_found && (r.lo <= b.lo || r.hi >= b.hi);
  if (r.one_sided)
    add(note, "bounded on one side only: no root in bounds, and the interval reaches the " +
                  std::string(r.lo <= b.lo ? "lower" : "upper") + " bound; the data say only mu " +
                  (r.lo <= b.lo ? "<= " + fmt(r.hi) : ">= " + fmt(r.lo)));
  r.slope = fit.derivative(r.value);
  r.fit = fit.describe();
  r.fit_coefficients = fit.coefficients;
  add(note, id.note);
  std::string held;
  for (const auto& [p, v] : base)
    if (p != pair && pair != "all" && involves(e, p)) held += (held.empty() ? "" : ", ") + p + " = " + fmt(v);
  if (!held.empty())
    add(note, "the interval is conditional on " + held + " as fixed; their own uncertainty is not propagated (the "
              "joint method does that)");
  if (iv.hull && id.note.find(iv.note) == std::string::npos) add(note, iv.note);

  if (s.solver == "surrogate" && !r.identifiable && !s.confirm_always) {
    // The value passed on is the middle of the allowed range, not a root: there is nothing for a
    // run to confirm, and the runs planned for it (planned_requests, multi_fidelity's fallback)
    // are taken off the plan.
    ctx.plan(-(r.fidelity.used && r.fidelity.constant ? reference_packings(s) : s.replicates));
    add(note, "no confirming run: the data do not determine the coefficient, so its value is the middle of the "
              "allowed range, not a root (\"confirm\": \"always\" runs one anyway)");
  } else if (s.solver == "surrogate") {
    std::string failures;
    // A multi-fidelity step confirms with its reference packings: the few runs at the reference.
    const int confirm_runs = r.fidelity.used && r.fidelity.constant && !r.fidelity.points.empty()
                                 ? static_cast<int>(r.fidelity.points.front().reference.size())
                                 : r.replicates;
    r.confirmed = true;
    const std::vector<SweepPoint> c =
        observe(ctx, pair, e, base, {r.value}, phase + ": confirming run", failures, 0, confirm_runs);
    add(note, failures);
    r.confirm = c.front().mean;
    if (r.fidelity.used) r.fidelity.reference_runs += confirm_runs;
    const double band = ctx.z * std::sqrt(t.se * t.se + r.sim_std * r.sim_std / confirm_runs);
    if (r.identifiable && std::abs(r.confirm - t.mean) > band)
      add(note, "the confirming run gives " + fmt(r.confirm) + ", off the target " + fmt(t.mean) +
                    " by more than the noise band " + fmt(band, 3) + ": the surrogate does not hold near the root");
  }
  if (r.fidelity.used && r.fidelity.constant) {  // the sequential design may have added cheap runs
    int low = 0;
    for (const SweepPoint& p : r.sweep) low += static_cast<int>(p.values.size());
    r.fidelity.low_runs = low;
  }
  add(note, paper_comparison(ctx, e, r.fidelity.used ? nullptr : &fit, r.sweep, t.mean));
  r.note = note;
  r.requests = ctx.requests_made() - requests0;
  r.simulations = ctx.simulations_made() - simulations0;
  return r;
}

void run_detailed(RunContext& ctx, CalibrationResult& out) {
  struct Step {
    std::string pair;
    std::set<std::string> species;
  };
  // Every pair of the data set's species, self pairs first (MeasuredDataSet::pair_names), each on
  // the experiment with exactly its species.
  std::vector<Step> steps;
  for (const std::string& pair : ctx.data.pair_names()) {
    const size_t dash = pair.find('-');
    steps.push_back({pair, {pair.substr(0, dash), pair.substr(dash + 1)}});
  }
  std::vector<const Experiment*> exps;
  for (const Step& st : steps) {
    std::string several;
    exps.push_back(find_experiment(ctx.data, st.species, "calibration", &several));
    if (!several.empty()) out.notes.push_back(st.pair + ": " + several);
    if (!exps.back()) continue;
    target_of(ctx, *exps.back());  // a missing observable is an input error before any run
    ctx.plan(planned_requests(ctx.settings, st.pair));
  }
  // The self pairs' steps are independent of one another (each experiment holds one species),
  // and so are the cross pairs' once the self values are set (A+B involves only A-A, B-B and
  // A-B): each group runs side by side, its results taken in pair order.
  std::vector<CoefficientResult> results(steps.size());
  auto in_group = [&](std::size_t i, bool self) { return exps[i] && (steps[i].species.size() == 1) == self; };
  for (const bool self : {true, false}) {
    std::vector<std::function<void()>> jobs;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      if (!in_group(i, self)) continue;
      const ParamValues base = out.coefficients;
      jobs.push_back([&, i, base] {
        results[i] = calibrate_coefficient(ctx, steps[i].pair, *exps[i], base,
                                           "detailed: " + steps[i].pair + " on " + exps[i]->id);
      });
    }
    ctx.side_by_side(jobs);
    for (std::size_t i = 0; i < steps.size(); ++i)
      if (in_group(i, self)) out.coefficients[steps[i].pair] = table_value(results[i]);
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string& pair = steps[i].pair;
    if (!exps[i]) {
      std::string sp;
      for (const std::string& x : steps[i].species) sp += (sp.empty() ? "" : "+") + x;
      out.notes.push_back(pair + ": the data set has no calibration experiment of " + sp +
                          " alone; the pair keeps its fixed value " + fmt(out.coefficients[pair]));
      continue;
    }
    CoefficientResult& r = results[i];
    if (!r.identifiable)
      r.note += "; the later steps and the table keep the middle of the allowed interval, " + fmt(out.coefficients[pair]);
    out.steps.push_back(r);
  }
}

}  // namespace demcal::calib::detail
