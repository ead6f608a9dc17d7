// A closed-form stand-in for the DEM, for tests: known responses, known roots, known noise.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "calibrate/simulator.h"

namespace demcal::calib {

/// angle = base + Σ_pairs term(slope_p, mu_p) + noise, term = slope·mu (linear) or
/// slope·s·(1 − exp(−mu/s)) (saturating with scale s: slope at 0, levelling off past s).
struct AnalyticResponse {
  double base = 20;                      ///< angle with every pair at zero (unit: deg)
  std::map<std::string, double> slopes;  ///< d angle / d mu at mu = 0, per pair (unit: deg)
  double saturation = 0;                 ///< 0: linear; > 0: the scale s (unit: dimensionless)
  double noise_std = 0;                  ///< per replicate, the same for every parameter value (unit: deg)
  double jitter_std = 0;                 ///< per replicate and parameter value, not common (unit: deg)
  double xy_half_spread = 0.2;           ///< std of (angle_x − angle_y)/2 per replicate (unit: deg)
  /// Stand-ins for effects (EvalRequest::effects): angle += slope · value of each effect the
  /// request switches on (absent at 0; a switch carries 1) (unit: deg per unit of the effect).
  std::map<std::string, double> effect_slopes;
  /// Effects whose response depends on the coefficients: angle += slope · value · Σ mu over the
  /// pairs of `slopes` (a fidelity whose shift is not constant, for instance) (unit: deg).
  std::map<std::string, double> effect_mu_slopes;
};

class AnalyticSimulator : public Simulator {
 public:
  /// `seed` plays the packing seed's part: replicate k draws its noise with index seed + k.
  explicit AnalyticSimulator(std::map<std::string, AnalyticResponse> responses, std::uint64_t seed = 0);

  std::string name() const override { return "analytic"; }
  std::vector<Observation> evaluate(const std::vector<EvalRequest>& batch) override;
  int simulations_run() const override { return runs_; }
  int requests() const override { return runs_; }

  /// The noise-free angle (unit: deg); throws InputError for an unknown experiment.
  double expected(const std::string& experiment, const ParamValues& params) const;
  /// Throws demcal::Cancelled from evaluate() once `requests` requests have been answered.
  void cancel_after(int requests) { cancel_after_ = requests; }
  /// Batches received so far (a method should send a whole sweep in one).
  int batches() const { return batches_; }

 private:
  std::map<std::string, AnalyticResponse> responses_;
  std::uint64_t seed_ = 0;
  int runs_ = 0, batches_ = 0, cancel_after_ = -1;
};

/// Standard-normal deviate fixed by (key, index): the pseudo-noise of the analytic simulator.
double pseudo_normal(const std::string& key, std::uint64_t index);

}  // namespace demcal::calib
