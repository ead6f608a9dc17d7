// Seed-population checks: the drawn seed volumes follow the requested distribution — a normal
// of the given relative std truncated at ±3 std — whose std is σ·sqrt(1 − 6φ(3)/(2Φ(3) − 1))
// = 0.98658 σ. The size-distribution effect of the closing loop (calibrate/effects/size_width)
// scales this std, so this is the check behind it.
#include <cmath>

#include "dem/body/particle_template.h"
#include "dem/scenarios/repose_test.h"
#include "dem/verify/verify.h"

namespace demcal::dem::verify {

std::vector<CheckResult> population_checks() {
  std::vector<CheckResult> out;
  const double pi = 3.14159265358979323846;
  const double phi3 = std::exp(-4.5) / std::sqrt(2 * pi), Phi3_two_sided = std::erf(3 / std::sqrt(2.0));
  const double truncation = std::sqrt(1 - 6 * phi3 / Phi3_two_sided);
  for (double sigma : {0.1, 0.19, 0.3}) {
    ReposeTestDef def;
    MaterialDef m;
    m.shear_modulus = 1e7;
    m.poisson = 0.3;
    m.density = 1000;
    def.world.materials = {m};
    def.world.species = {{"seed", 0}};
    def.population.push_back({0, 3000, sphere_template(0.004), sigma});
    def.tube_inner_diameter = 0.2;
    def.tube_height = 0.5;
    def.seed = 11;
    const std::vector<BodyDef> bodies = insert_population(def);
    const double m0 = m.density * 4.0 / 3.0 * pi * std::pow(0.002, 3);
    double s = 0, s2 = 0;
    for (const BodyDef& b : bodies) {
      const double v = b.mass / m0;  // relative volume
      s += v;
      s2 += v * v;
    }
    const double n = static_cast<double>(bodies.size());
    const double mean = s / n, sd = std::sqrt((s2 - n * mean * mean) / (n - 1));
    const std::string name = "population_volume_std_" + std::to_string(sigma).substr(0, 4);
    const std::string src = "normal truncated at ±3 std; 3000 draws";
    // Sampling tolerances: 4 standard errors of the mean (σ/√n) and of the std (σ/√(2n)).
    out.push_back(make_check(name, "mean relative volume", 1.0, mean, 0, 4 * sigma / std::sqrt(n), src));
    out.push_back(make_check(name, "relative volume std", sigma * truncation, sd, 4 / std::sqrt(2 * n), 0, src));
  }
  return out;
}

}  // namespace demcal::dem::verify
