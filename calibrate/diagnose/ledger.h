// The evaluation ledger of the closing loop: the record of every DEM point it evaluated — the
// model (declared, or which effect was switched on), the parameter values, every replicate's
// observables and their means — and the measured values they are compared with, one row
// ("key") per measured observable of a fitted or held-out experiment.
//
// Why one record: the loop's noise estimate is pooled over every point evaluated so far (the
// replicates of all points, common random numbers), so every fit, χ² and interval reads σ from
// here, and a point is never evaluated twice. Points are kept in evaluation order; a point is
// named by its model ("" for the declared model, else the effect's name) and its coordinates
// (declared coefficient mu, effect parameter q), and looked up by them.
//
// Uncertainty of row i: σ_i² = SE_meas,i² + s_sim,i² / R, with s_sim,i the std of one run pooled
// over the replicates of every recorded point (never below the row's floor) and R the
// replicates per point (docs/diagnose.md, "Method", step 2).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "calibrate/diagnose/bounded_lsq.h"
#include "calibrate/simulator.h"

namespace demcal::calib {

/// One measured observable of one experiment.
struct LedgerKey {
  std::string experiment, observable;
  bool fitted = true;  ///< false: held out (predicted, never fitted)
  double y = 0;        ///< measured mean (unit: deg or mm)
  double se = 0;       ///< its standard error (unit: deg or mm)
};

/// One evaluated point.
struct LedgerPoint {
  std::string model;   ///< "" = the declared model; else the effect switched on
  double mu = 0;       ///< declared coefficient (unit: dimensionless)
  double q = 0;        ///< the effect's parameter; 0 for the declared model (unit: the effect's)
  std::vector<double> coefficients;       ///< every declared coefficient (empty: mu alone) (unit: dimensionless)
  std::map<std::string, double> effects;  ///< every effect switched on → its parameter (empty: model's at q) (unit: the effect's)
  std::vector<std::vector<double>> reps;  ///< [key][replicate] (unit: deg or mm)
  Eigen::VectorXd mean;                   ///< per key, the mean over replicates (unit: deg or mm)
};

class EvaluationLedger {
 public:
  /// `std_floor`: lower bound on one run's std per observable name (others: `default_floor`);
  /// `replicates`: runs averaged per point (R).
  EvaluationLedger(std::vector<LedgerKey> keys, std::map<std::string, double> std_floor, int replicates,
                   double default_floor = 0.1);

  const std::vector<LedgerKey>& keys() const { return keys_; }
  int n_fitted() const { return n_fitted_; }
  int n_held_out() const { return n_held_; }
  int replicates() const { return replicates_; }
  /// The floor of an observable's one-run std (unit: deg or mm).
  double floor_of(const std::string& observable) const;

  /// Records a point: observation b belongs to experiment `experiment_of[b]` and is one of its
  /// replicates, in order. Every observation must be ok. `coefficients` and `effects` give
  /// the point's full coordinates where one coefficient and one effect do not (a detailed
  /// declared model, two effects). Returns the recorded point.
  const LedgerPoint& record(const std::string& model, double mu, double q, const std::vector<std::string>& experiment_of,
                            const std::vector<Observation>& observations, std::vector<double> coefficients = {},
                            std::map<std::string, double> effects = {});

  const std::vector<LedgerPoint>& points() const { return points_; }
  /// The first recorded point of `model` at (mu, q) within `tol` in each; nullptr when none.
  const LedgerPoint* find(const std::string& model, double mu, double q, double tol = 1e-12) const;
  /// Every recorded point of `model`, in evaluation order.
  std::vector<LedgerPoint> points_of(const std::string& model) const;
  /// Per key, whether the replicates of `a` and `b` differ. Two points at the same declared
  /// coefficients, one with an effect switched on, run the same jobs (same seeds, bit for bit:
  /// the DEM is deterministic) on every experiment the effect does not reach, so the keys
  /// that come back false are the observables the effect cannot move.
  std::vector<bool> differing_keys(const LedgerPoint& a, const LedgerPoint& b) const;

  Eigen::VectorXd measured() const;  ///< y per key (unit: deg or mm)
  Eigen::VectorXd sim_std() const;   ///< pooled std of one run per key, with the floor (unit: deg or mm)
  Eigen::VectorXd sigma() const;     ///< combined σ per key (unit: deg or mm)
  RowWeights weights() const;        ///< σ and the fitted rows: the weights of every fit
  /// Σ over the fitted keys of ((y − prediction) / σ)² (unit: dimensionless).
  double fitted_chi2(const Eigen::VectorXd& prediction) const;

 private:
  std::vector<LedgerKey> keys_;
  std::map<std::string, double> std_floor_;
  double default_floor_ = 0.1;
  int replicates_ = 2;
  int n_fitted_ = 0, n_held_ = 0;
  std::vector<LedgerPoint> points_;
};

}  // namespace demcal::calib
