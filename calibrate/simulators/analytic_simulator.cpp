// Analytic simulator: closed-form angle responses with deterministic pseudo-noise.
//
// It exists so that the methods and solvers can be tested against answers known in advance:
// each experiment's angle is a linear or saturating function of the pair coefficients it
// involves, so the root of any one of them, the joint optimum and the slope are exact. Noise
// follows the DEM's structure: replicate k's packing offset is one normal draw fixed by the
// experiment id and k, the same for every parameter value (common random numbers, as with a
// packing seed), plus an optional jitter that also depends on the parameter values (the part
// of DEM noise that common seeds do not remove; effects switched on count as parameter values
// here). Draws come from a hash (FNV-1a of the key, SplitMix64 of the index, Box–Muller), never
// from a global generator, so results do not depend on request order or batching. A pair with
// a zero or tiny slope is the non-identifiable case. Effects have linear stand-in responses
// (AnalyticResponse::effect_slopes), so that a study of them has known answers too.
#include "calibrate/simulators/analytic_simulator.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "dem/errors.h"

namespace demcal::calib {

namespace {

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a offset basis
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;  // FNV-1a prime
  }
  return h;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double unit(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)

std::string params_key(const ParamValues& p) {
  std::string k;
  char buf[40];
  for (const auto& [name, v] : p) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    k += name + "=" + buf + ";";
  }
  return k;
}

}  // namespace

double pseudo_normal(const std::string& key, std::uint64_t index) {
  const std::uint64_t h = fnv1a(key) ^ splitmix64(index);
  const double u1 = unit(splitmix64(h)), u2 = unit(splitmix64(h + 1));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);  // Box–Muller
}

AnalyticSimulator::AnalyticSimulator(std::map<std::string, AnalyticResponse> responses, std::uint64_t seed)
    : responses_(std::move(responses)), seed_(seed) {
  for (const auto& [id, r] : responses_)
    for (const auto& [pair, slope] : r.slopes) {
      bool known = false;
      for (const std::string& p : pair_names()) known = known || p == pair;
      if (!known) throw InputError("analytic." + id + ".slopes." + pair, "unknown pair");
      (void)slope;
    }
}

double AnalyticSimulator::expected(const std::string& experiment, const ParamValues& params) const {
  const auto it = responses_.find(experiment);
  if (it == responses_.end()) throw InputError("experiment", "the analytic simulator has no experiment '" + experiment + "'");
  const AnalyticResponse& r = it->second;
  double a = r.base;
  for (const auto& [pair, slope] : r.slopes) {
    const auto q = params.find(pair);
    const double mu = q == params.end() ? 0.0 : q->second;
    a += r.saturation > 0 ? slope * r.saturation * (1 - std::exp(-mu / r.saturation)) : slope * mu;
  }
  return a;
}

std::vector<Observation> AnalyticSimulator::evaluate(const std::vector<EvalRequest>& batch) {
  ++batches_;
  std::vector<Observation> out;
  out.reserve(batch.size());
  for (const EvalRequest& q : batch) {
    if (cancel_after_ >= 0 && runs_ >= cancel_after_) throw Cancelled();
    ++runs_;
    Observation o;
    const auto it = responses_.find(q.experiment);
    if (it == responses_.end()) {
      o.error = "analytic: no experiment '" + q.experiment + "'";
      out.push_back(o);
      continue;
    }
    const AnalyticResponse& r = it->second;
    const std::uint64_t k = seed_ + static_cast<std::uint64_t>(q.replicate);
    double a = expected(q.experiment, q.params) + r.noise_std * pseudo_normal(q.experiment, k);
    for (const auto& [effect, value] : q.effects) {
      const auto slope = r.effect_slopes.find(effect);
      if (slope != r.effect_slopes.end()) a += slope->second * value;
      const auto cross = r.effect_mu_slopes.find(effect);
      if (cross == r.effect_mu_slopes.end()) continue;
      for (const auto& [pair, unused] : r.slopes) {
        const auto mu = q.params.find(pair);
        if (mu != q.params.end()) a += cross->second * value * mu->second;
      }
    }
    if (r.jitter_std > 0) {
      a += r.jitter_std * pseudo_normal(q.experiment + "|" + params_key(q.params) + params_key(q.effects), k);
    }
    const double half = r.xy_half_spread * pseudo_normal(q.experiment + "|xy", k);
    o.ok = true;
    o.angle = a;
    o.angle_x = a + half;
    o.angle_y = a - half;
    o.pile_diameter = 170;  // a fixed base, the cone height following the angle (unit: mm)
    o.pile_height = 0.5 * o.pile_diameter * std::tan(a * std::numbers::pi / 180);
    out.push_back(o);
  }
  return out;
}

}  // namespace demcal::calib
