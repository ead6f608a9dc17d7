#include "dem/verify/verify.h"

#include <cmath>

namespace demcal::dem::verify {

CheckResult make_check(std::string name, std::string quantity, double expected, double measured,
                       double rel_tol, double abs_tol, std::string source) {
  CheckResult c;
  c.name = std::move(name);
  c.quantity = std::move(quantity);
  c.expected = expected;
  c.measured = measured;
  c.tolerance = rel_tol;
  c.abs_tolerance = abs_tol;
  c.source = std::move(source);
  c.pass = std::isfinite(measured) &&
           std::abs(measured - expected) <= rel_tol * std::abs(expected) + abs_tol;
  return c;
}

std::vector<CheckResult> run_all(const std::string& filter) {
  std::vector<CheckResult> all;
  for (auto* group : {&contact_checks, &rolling_checks, &system_checks, &clump_checks}) {
    for (CheckResult& c : (*group)()) {
      if (filter.empty() || c.name.find(filter) != std::string::npos) all.push_back(std::move(c));
    }
  }
  return all;
}

}  // namespace demcal::dem::verify
