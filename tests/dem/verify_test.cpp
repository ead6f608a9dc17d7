// Every check of `demcal verify` must pass: the same functions, run under ctest.
#include <gtest/gtest.h>

#include "dem/verify/verify.h"

namespace demcal::dem::verify {
namespace {

void expect_all_pass(const std::vector<CheckResult>& checks) {
  ASSERT_FALSE(checks.empty());
  for (const CheckResult& c : checks) {
    EXPECT_TRUE(c.pass) << c.name << ": " << c.quantity << " expected " << c.expected << " measured "
                        << c.measured << " (rel tol " << c.tolerance << ", abs tol " << c.abs_tolerance
                        << "; " << c.source << ")";
  }
}

TEST(Verify, ContactChecksPass) { expect_all_pass(contact_checks()); }
TEST(Verify, RollingChecksPass) { expect_all_pass(rolling_checks()); }
TEST(Verify, SystemChecksPass) { expect_all_pass(system_checks()); }
TEST(Verify, ClumpChecksPass) { expect_all_pass(clump_checks()); }
TEST(Verify, CohesionChecksPass) { expect_all_pass(cohesion_checks()); }
TEST(Verify, PopulationChecksPass) { expect_all_pass(population_checks()); }

TEST(Verify, ToleranceContract) {
  // The 1 % (contact time, peak force) and 2 % (restitution, rebound) ceilings of the contract.
  for (const CheckResult& c : contact_checks()) {
    if (c.quantity.find("contact duration") != std::string::npos ||
        c.quantity.find("maximum normal force") != std::string::npos) {
      EXPECT_LE(c.tolerance, 0.01) << c.name;
    }
    if (c.name.rfind("restitution", 0) == 0 || c.name.rfind("oblique", 0) == 0) {
      EXPECT_LE(c.tolerance, 0.02) << c.name;
    }
  }
}

}  // namespace
}  // namespace demcal::dem::verify
