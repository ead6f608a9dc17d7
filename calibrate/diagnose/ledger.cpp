// See calibrate/diagnose/ledger.h.
#include "calibrate/diagnose/ledger.h"

#include <algorithm>
#include <cmath>

#include "dem/errors.h"

namespace demcal::calib {

EvaluationLedger::EvaluationLedger(std::vector<LedgerKey> keys, std::map<std::string, double> std_floor, int replicates,
                                   double default_floor)
    : keys_(std::move(keys)), std_floor_(std::move(std_floor)), default_floor_(default_floor), replicates_(replicates) {
  for (const LedgerKey& k : keys_) (k.fitted ? n_fitted_ : n_held_) += 1;
}

double EvaluationLedger::floor_of(const std::string& observable) const {
  auto it = std_floor_.find(observable);
  return it != std_floor_.end() ? it->second : default_floor_;
}

const LedgerPoint& EvaluationLedger::record(const std::string& model, double mu, double q,
                                            const std::vector<std::string>& experiment_of,
                                            const std::vector<Observation>& observations,
                                            std::vector<double> coefficients, std::map<std::string, double> effects) {
  DEMCAL_ASSERT(experiment_of.size() == observations.size(), "record: one experiment per observation");
  LedgerPoint p;
  p.model = model;
  p.mu = mu;
  p.q = q;
  p.coefficients = std::move(coefficients);
  p.effects = std::move(effects);
  p.reps.assign(keys_.size(), {});
  p.mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(keys_.size()));
  for (size_t b = 0; b < observations.size(); ++b) {
    DEMCAL_ASSERT(observations[b].ok, "record: failed observations are reported by the caller");
    for (size_t k = 0; k < keys_.size(); ++k) {
      if (keys_[k].experiment == experiment_of[b]) p.reps[k].push_back(observations[b].get(keys_[k].observable));
    }
  }
  for (size_t k = 0; k < keys_.size(); ++k) {
    double m = 0;
    for (double v : p.reps[k]) m += v;
    p.mean[static_cast<Eigen::Index>(k)] = m / static_cast<double>(p.reps[k].size());
  }
  points_.push_back(std::move(p));
  return points_.back();
}

const LedgerPoint* EvaluationLedger::find(const std::string& model, double mu, double q, double tol) const {
  for (const LedgerPoint& p : points_) {
    if (p.model == model && std::abs(p.mu - mu) <= tol && std::abs(p.q - q) <= tol) return &p;
  }
  return nullptr;
}

std::vector<LedgerPoint> EvaluationLedger::points_of(const std::string& model) const {
  std::vector<LedgerPoint> out;
  for (const LedgerPoint& p : points_) {
    if (p.model == model) out.push_back(p);
  }
  return out;
}

std::vector<bool> EvaluationLedger::differing_keys(const LedgerPoint& a, const LedgerPoint& b) const {
  DEMCAL_ASSERT(a.reps.size() == keys_.size() && b.reps.size() == keys_.size(), "differing_keys: points of this ledger");
  std::vector<bool> out(keys_.size());
  for (size_t k = 0; k < keys_.size(); ++k) out[k] = a.reps[k] != b.reps[k];
  return out;
}

Eigen::VectorXd EvaluationLedger::measured() const {
  Eigen::VectorXd y(static_cast<Eigen::Index>(keys_.size()));
  for (size_t k = 0; k < keys_.size(); ++k) y[static_cast<Eigen::Index>(k)] = keys_[k].y;
  return y;
}

Eigen::VectorXd EvaluationLedger::sim_std() const {
  Eigen::VectorXd s(static_cast<Eigen::Index>(keys_.size()));
  for (size_t k = 0; k < keys_.size(); ++k) {
    double ss = 0;
    int dof = 0;
    for (const LedgerPoint& p : points_) {
      const double m = p.mean[static_cast<Eigen::Index>(k)];
      for (double v : p.reps[k]) ss += (v - m) * (v - m);
      dof += static_cast<int>(p.reps[k].size()) - 1;
    }
    const double floor = floor_of(keys_[k].observable);
    s[static_cast<Eigen::Index>(k)] = std::max(floor, dof > 0 ? std::sqrt(ss / dof) : floor);
  }
  return s;
}

Eigen::VectorXd EvaluationLedger::sigma() const {
  const Eigen::VectorXd s = sim_std();
  Eigen::VectorXd out(s.size());
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    const double se = keys_[static_cast<size_t>(k)].se;
    out[k] = std::sqrt(se * se + s[k] * s[k] / replicates_);
  }
  return out;
}

RowWeights EvaluationLedger::weights() const {
  RowWeights w;
  w.sigma = sigma();
  for (const LedgerKey& k : keys_) w.use.push_back(k.fitted);
  return w;
}

double EvaluationLedger::fitted_chi2(const Eigen::VectorXd& prediction) const {
  const Eigen::VectorXd sig = sigma();
  double chi2 = 0;
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (!keys_[i].fitted) continue;
    const auto e = static_cast<Eigen::Index>(i);
    const double z = (keys_[i].y - prediction[e]) / sig[e];
    chi2 += z * z;
  }
  return chi2;
}

}  // namespace demcal::calib
