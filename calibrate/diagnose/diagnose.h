// Closing the loop: after calibrating the declared model, compare it with every measured
// observable of every experiment, test whether the misfit exceeds noise, trace the residual to
// a candidate effect (calibrate/effects) and add the best one — reporting the error before and
// after, fitted and held-out experiments apart.
//
// Method (docs/diagnose.md):
//  1. Declared model: one rolling-friction coefficient for every pair (`declared` = "unified",
//     the unified method's parameter) or one per pair the fitted experiments constrain
//     ("detailed"), fitted by weighted least squares to all observables of the fitted
//     experiments with Gauss-Newton steps on DEM runs with common random numbers (replicate k
//     packs with seed base + k at every parameter value); m = the number of coefficients.
//  2. Residuals r_i = (measured_i − simulated_i) / σ_i with σ_i² = SE_meas,i² + s_sim,i² / R,
//     s_sim,i pooled over the replicates of every evaluated point, and for a held-out
//     observable (a prediction) + J_i C J_iᵀ, the variance its prediction takes from the
//     fitted parameters' linearised covariance C; χ² over all observables,
//     dof = n − m, and its p-value. p ≥ α: no significant misfit, nothing is added.
//  3. Each candidate's signature: the change of every observable when the effect is switched
//     on at one step from its "absent" value (same seeds). Linearised refit of the declared
//     coefficients together with the effect's parameter (bounded); its χ² on the fitted
//     experiments and BIC = χ² + k ln n (k = m declared + 1 per effect, a switch counting as
//     one). Ranked by BIC; the best must improve the declared model's BIC by `min_delta_bic`.
//     The signature's runs also say which experiments the effect reaches: where they equal
//     the declared optimum's runs (same coefficients, same seeds), the effect leaves the job
//     unchanged, and every surface of its model gives those observables no term in its
//     parameter (response_surface.h).
//     Two-term additions: when the best single one leaves the fitted χ² above noise (p < α
//     after its linearised refit), every pair of the best `pair_pool` candidates is refitted
//     the same way from the two signatures (k = m + 2); the best pair is refined instead when
//     it improves the best single's BIC by `min_delta_bic`.
//  4. The best effect (or pair) is refined (Gauss-Newton on an affine fit to its points, one
//     DEM point per iteration) and its final point's DEM runs give the residuals "after". The
//     parameter's interval comes from the linearised covariance, inflated by sqrt(χ²/dof) when
//     that is > 1, widened to the profile interval for one effect on the unified model. The
//     refined model must beat the declared model's BIC by `min_delta_bic` (a pair also the best
//     single's linearised BIC); a pair that fails falls back to the best single.
//
// The pieces, each with its own contract and unit test: the record of every evaluated point
// and the pooled noise (ledger.h), the bounded weighted least squares (bounded_lsq.h), the
// response surfaces (response_surface.h), the profile interval (profile_interval.h) and the
// distributions (calibrate/stats/distributions.h). This file only sequences them.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "calibrate/calibration.h"
#include "calibrate/data/measured.h"
#include "calibrate/effects/effect.h"
#include "calibrate/simulator.h"

namespace demcal::calib {

struct DiagnoseSettings {
  std::vector<std::string> observables = {"angle", "pile_height", "pile_diameter"};
  std::vector<std::string> fitted;     ///< experiments fitted on (empty: role "calibration")
  std::vector<std::string> held_out;   ///< experiments only predicted (empty: role "validation")
  double start = 0.05;                 ///< declared coefficient's first value (unit: dimensionless)
  std::string declared = "unified";   ///< "unified": one coefficient for every pair; "detailed": one per pair the fitted experiments constrain
  Bounds bounds{0.005, 0.3};
  double step = 0.04;                  ///< its finite-difference step (unit: dimensionless)
  std::vector<std::string> candidates; ///< effect names (empty: every effect that applies)
  std::string rolling_model = "cdt";   ///< the declared model's rolling row (its alternatives are candidates)
  double stiffness_scale = 1.0;        ///< the runs' stiffness scale (the stiffness effect is absent there) (unit: dimensionless)
  int replicates = 2;                  ///< packing seeds per point
  double significance = 0.05;          ///< α of the χ² test and of the per-observable check
  double confidence = 0.95;            ///< level of the parameter intervals
  double min_delta_bic = 2.0;          ///< "positive evidence" on the BIC scale
  int max_iterations = 3;              ///< DEM points per refinement
  int pair_pool = 4;                   ///< two-term additions: pairs of this many best single candidates
  std::map<std::string, double> std_floor = {{"angle", 0.1}, {"angle_x", 0.1}, {"angle_y", 0.1},
                                             {"pile_height", 0.1}, {"pile_diameter", 0.2}};  ///< (unit: deg, mm)
};

struct ResidualRow {
  std::string experiment, observable;
  bool fitted = true;
  double measured = 0, measured_se = 0;
  double simulated = 0, sim_std = 0;   ///< mean over replicates and the pooled std of one run
  double param_sd = 0;                 ///< a held-out prediction's std from the fitted parameters' uncertainty (0 when fitted)
  double sigma = 0;                    ///< combined uncertainty of the difference
  double z = 0;                        ///< (measured − simulated) / sigma
};

struct FitSummary {
  double mu = 0;                       ///< declared coefficient (detailed: the first) (unit: dimensionless)
  std::vector<double> coefficients;    ///< every declared coefficient, as DiagnosisResult::coefficient_pairs (unit: dimensionless)
  double value = 0;                    ///< effect parameter (switch: 1) (unit: the effect's)
  double lo = 0, hi = 0;               ///< its interval (unit: the effect's)
  double value2 = 0;                   ///< a two-term model's second effect parameter (switch: 1) (unit: the effect's)
  double lo2 = 0, hi2 = 0;             ///< its interval (unit: the effect's)
  double chi2_fitted = 0, chi2_held_out = 0, chi2 = 0;
  int n_fitted = 0, n_held_out = 0, k = 1;
  double p_value = 1;                  ///< χ² over all observables, dof = n − k
  double p_fitted = 1;                 ///< χ² of the fitted experiments, dof = n_fitted − k
  double bic = 0;                      ///< on the fitted experiments
  std::vector<ResidualRow> rows;
};

struct CandidateResult {
  std::string effect, description, parameter, unit, verification;
  std::string second;                  ///< a pair's second effect ("" for a single one); predicted.value2 is its parameter
  bool identifiable = true;            ///< false: no signature on the fitted experiments
  std::string note;
  double off = 0;
  double sensitivity_norm = 0;         ///< |W^(1/2) signature| per step, fitted observables
  FitSummary predicted;                ///< linearised refit (BIC, χ²)
  double delta_bic = 0;                ///< vs the declared model (negative = better)
};

struct PathPoint {
  std::string model;                   ///< "declared", the effect's name, or "a+b" for a pair
  double mu = 0, value = 0;            ///< declared coefficient, effect parameter
  double chi2_fitted = 0, chi2 = 0;    ///< of the point's DEM runs
};

struct DiagnosisResult {
  FitSummary declared;                 ///< after the declared calibration (DEM)
  bool misfit = false;                 ///< p < α
  double threshold_z = 0;              ///< per-observable |z| bound (family-wise α)
  std::string declared_model = "unified";  ///< DiagnoseSettings::declared
  std::vector<std::string> coefficient_pairs;  ///< the declared coefficients: {"all"} (unified) or one pair each
  std::vector<CandidateResult> ranking;  ///< best first
  std::vector<CandidateResult> pairs;  ///< two-term candidates (pairs of the best singles), best first; empty when not tried
  std::string added;                   ///< effect added ("" = none)
  std::string added_second;            ///< second effect of a two-term addition ("" = none); after.value2 is its value
  std::string rejected;                ///< best candidate whose DEM refinement did not confirm it
  FitSummary rejected_fit;             ///< its refined model (DEM), when rejected
  FitSummary after;                    ///< with the added effect (DEM); = declared when none
  bool within_noise_after = false;     ///< every |z| <= threshold after
  std::vector<PathPoint> path;         ///< every DEM point evaluated, in order
  int points = 0, requests = 0, simulations = 0;
  double wall_s = 0;
  std::vector<std::string> notes;
};

struct DiagnoseProgress {
  std::string phase;
  int done = 0, planned = 0;
};

DiagnosisResult run_diagnosis(const DiagnoseSettings& settings, const MeasuredDataSet& data, Simulator& sim,
                              const std::function<void(const DiagnoseProgress&)>& progress = {});

}  // namespace demcal::calib
