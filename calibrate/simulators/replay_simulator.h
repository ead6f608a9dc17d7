// The paper's own simulation results as a tabulated simulator (no DEM run).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "calibrate/data/measured.h"
#include "calibrate/simulator.h"

namespace demcal::calib {

/// One tabulated sweep: the observable against the value of one free pair.
struct ReplayTable {
  std::string experiment;             ///< "HT+S-Al"
  std::string free_pair;              ///< "HT-S", or "all" (every pair equal: Table 9)
  std::string source;                 ///< "Table 4", "Eq. 19 (reconstructed)"
  std::vector<double> rolling;        ///< values of the free pair (unit: dimensionless)
  std::vector<double> mean, angle_x, angle_y;  ///< (unit: deg); x/y empty where not tabulated
  ParamValues fixed;                  ///< the other pairs as the paper held them
};

/// A fitted line the paper prints for an experiment ("y = 36.72x + 14.84 (Eq. 23)").
struct PrintedFit {
  double slope = 0, intercept = 0;    ///< (unit: deg, deg)
  std::string equation;               ///< "Eq. 23"
  std::string text;                   ///< as printed in the data file
  std::vector<double> rolling;        ///< the sweep it was fitted to
  std::string inconsistency;          ///< the data file's remark, if any
};

/// The printed fit for an experiment of the data set's `paper_simulations`, if it has one.
std::optional<PrintedFit> printed_paper_fit(const MeasuredDataSet& data, const std::string& experiment);

class ReplaySimulator : public Simulator {
 public:
  /// Reads data.raw["paper_simulations"]; throws InputError{"paper_simulations", …} if it is
  /// missing or malformed.
  explicit ReplaySimulator(const MeasuredDataSet& data);

  std::string name() const override { return "replay"; }
  /// Piecewise-linear interpolation in the free pair (linear extrapolation outside the table).
  /// Every replicate returns the tabulated value: a replay has no replicate noise.
  std::vector<Observation> evaluate(const std::vector<EvalRequest>& batch) override;
  int simulations_run() const override { return 0; }
  int requests() const override { return requests_; }

  const std::map<std::string, ReplayTable>& tables() const { return tables_; }
  /// What a reader of replayed results must know: reconstructed tables, fixed pairs that
  /// differ from the table's, paper inconsistencies. Grows as requests arrive.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  void add_note(const std::string& note);
  std::map<std::string, ReplayTable> tables_;  ///< by experiment id
  std::vector<std::string> notes_;
  std::set<std::string> noted_fixed_;          ///< tables whose fixed-pair mismatch is noted
  int requests_ = 0;
};

}  // namespace demcal::calib
