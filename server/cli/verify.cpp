// demcal verify [--json]: the verification suite, one line (or JSON object) per check.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "dem/verify/verify.h"
#include "server/cli/commands.h"

namespace demcal::cli {

int run_verify(const VerifyOptions& o) {
  const auto checks = dem::verify::run_all(o.filter);
  int failed = 0;
  for (const auto& c : checks) failed += c.pass ? 0 : 1;
  if (o.json) {
    nlohmann::json tests = nlohmann::json::array();
    for (const auto& c : checks) {
      tests.push_back({{"name", c.name},
                       {"quantity", c.quantity},
                       {"expected", c.expected},
                       {"measured", c.measured},
                       {"tolerance", c.tolerance},
                       {"abs_tolerance", c.abs_tolerance},
                       {"pass", c.pass},
                       {"source", c.source}});
    }
    nlohmann::json doc = {{"tests", tests}, {"passed", checks.size() - failed}, {"failed", failed}};
    std::cout << doc.dump(2) << "\n";
  } else {
    std::printf("%-28s %-44s %14s %14s %9s  %s\n", "check", "quantity", "expected", "measured", "tol", "result");
    for (const auto& c : checks) {
      char tol[32];
      if (c.tolerance > 0) {
        std::snprintf(tol, sizeof tol, "%.2g%%", 100 * c.tolerance);
      } else {
        std::snprintf(tol, sizeof tol, "%.0e", c.abs_tolerance);
      }
      std::printf("%-28s %-44s %14.6g %14.6g %9s  %s\n", c.name.c_str(), c.quantity.c_str(), c.expected, c.measured,
                  tol, c.pass ? "pass" : "FAIL");
    }
    std::printf("%zu checks, %d failed\n", checks.size(), failed);
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace demcal::cli
