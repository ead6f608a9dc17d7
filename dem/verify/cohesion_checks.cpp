// Cohesion (sjkr, dem/contact/cohesion_sjkr.h) checks: static equilibria against the force
// balance solved here by bisection, energy conservation with the cohesion potential, the Coulomb
// limit with and without the cohesive force (tangential_reduce), and k = 0 against the contact
// law without cohesion.
//
// The sphere is the JKU one of the rolling checks (R 5 mm, E 40 MPa, ν 0.49, ρ 1056 kg/m³), on a
// rigid floor or against an equal sphere. The k values make the cohesive pull comparable to the
// weight (k = 1e5 J/m³: k 2πRδ ≈ 0.6 m g at the Hertz overlap) and several times it (5e5 J/m³).
// The expected values are written out from the formulas of LIGGGHTS' `cohesion sjkr`, not taken
// from the kernel under test.
#include <cmath>
#include <functional>
#include <sstream>

#include "dem/contact/model.h"
#include "dem/random.h"
#include "dem/verify/single_body.h"
#include "dem/verify/verify.h"

namespace demcal::dem::verify {

namespace {

constexpr double kG = 9.81;  // (unit: m/s^2)
const TestMaterial kJku{40e6, 0.49, 1056};
constexpr double kR = 0.005;  // (unit: m)

// Tolerance of the settled overlaps. The expected value is the static equilibrium of the very
// same force law, and at rest the damping vanishes, so the simulated overlap differs from it
// only by the decayed transient and round-off: with e = 0.5 the damping ratio is ≥ 0.24 at
// these overlaps and 0.2 s are > 50 oscillation periods (measured: ≤ 1e-11 of δ). 0.5 % is the
// ceiling the verification contract uses for Hertz overlaps (docs/verification.md, Tests 1–2; the
// hertz_* checks); a wrong contact area is far outside it: on the floor at k = 1e5 J/m³ the
// Hertz circle π R* δ instead of the intersection circle gives a δ 21 % smaller, sjkr2's
// 4π R* δ one 66 % larger.
constexpr double kOverlapTol = 0.005;
constexpr double kSettleS = 0.2;  // (unit: s)

double sphere_mass(double R, double rho) { return rho * 4.0 / 3.0 * kPi * R * R * R; }

/// Root of f in [lo, hi], given f(lo) < 0 < f(hi), by bisection to 1e-15 relative.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// First hi = lo·2^n with f(hi) > 0.
double bracket_above(const std::function<double(double)>& f, double lo) {
  double hi = 2.0 * lo;
  while (f(hi) <= 0.0) hi *= 2.0;
  return hi;
}

InteractionDef damped(double k, double e) {
  InteractionDef d;
  d.set("damping.restitution", e);
  d.set("tangential.mu_s", 0.5);
  d.set("rolling.mu_r", 0.0);
  d.set("cohesion.k", k);
  return d;
}

/// Sphere on the rigid floor under gravity: Hertz(δ) = m g + k π (2Rδ − δ²).
void wall_rest(std::vector<CheckResult>& out, const std::string& name, double k) {
  const double m = sphere_mass(kR, kJku.rho);
  const double c = 4.0 / 3.0 * E_star_wall(kJku) * std::sqrt(kR);  // Hertz F = c δ^{3/2}
  auto f = [&](double d) { return c * d * std::sqrt(d) - m * kG - k * kPi * (2.0 * kR * d - d * d); };
  const double delta_hertz = std::pow(m * kG / c, 2.0 / 3.0);  // k = 0: (3 m g / (4 E* √R))^{2/3}
  const double expected = k == 0.0 ? delta_hertz : bisect(f, 0.0, bracket_above(f, delta_hertz));

  World w(test_world(kJku, damped(k, 0.5), {floor_plane()}, 0.2, Vec3(0, 0, -kG)));
  w.add_body(sphere_body(0, kR, kJku.rho, Vec3(0, 0, kR - delta_hertz)));
  w.finalize();
  w.run(kSettleS);
  const double measured = kR - w.position(0).z();
  std::ostringstream src;
  if (k == 0.0) {
    src << "Hertz static overlap (3 m g / (4 E* sqrt R))^(2/3), as without cohesion";
  } else {
    src << "bisection of (4/3) E* sqrt(R) d^1.5 = m g + k pi (2 R d - d^2), k = " << k << " J/m^3";
  }
  out.push_back(make_check(name, "settled overlap on the floor (m)", expected, measured, kOverlapTol, 0, src.str()));
}

/// Two equal spheres without gravity: Hertz(δ) = k π δ (4R − δ) / 4 (the intersection circle of
/// two spheres of radius R at centre distance 2R − δ has a² = δ (4R − δ) / 4).
void pair_rest(std::vector<CheckResult>& out, const std::string& name, double k) {
  const double c = 4.0 / 3.0 * E_star_pair(kJku) * std::sqrt(0.5 * kR);
  auto f = [&](double d) { return c * d * std::sqrt(d) - k * kPi * d * (4.0 * kR - d) / 4.0; };
  // δ = 0 is a root too; below the non-trivial one f < 0, since δ^{3/2} ≪ δ.
  const double lo = 1e-9 * (k * kPi * kR / c) * (k * kPi * kR / c);
  const double expected = bisect(f, lo, bracket_above(f, lo));

  World w(test_world(kJku, damped(k, 0.5), {}, 0.2, Vec3::Zero()));
  const double gap = 2.0 * kR - 0.5 * expected;  // placed in contact, at half the overlap
  w.add_body(sphere_body(0, kR, kJku.rho, Vec3(-0.5 * gap, 0, 0)));
  w.add_body(sphere_body(0, kR, kJku.rho, Vec3(0.5 * gap, 0, 0)));
  w.finalize();
  w.run(kSettleS);
  const double measured = 2.0 * kR - (w.position(1) - w.position(0)).norm();
  std::ostringstream src;
  src << "bisection of (4/3) E* sqrt(R*) d^1.5 = k pi d (4R - d) / 4, k = " << k << " J/m^3";
  out.push_back(make_check(name, "settled overlap of two spheres (m)", expected, measured, kOverlapTol, 0, src.str()));
  out.push_back(make_check(name, "speed at rest (m/s)", 0.0, (w.velocity(1) - w.velocity(0)).norm(), 0, 1e-9,
                           "no external force: the pair comes to rest"));
}

/// The Coulomb limit on an incline (gravity tilted by θ over the floor): a sphere held by
/// cohesion, its spin frozen by a 10⁶ times larger moment of inertia so that it slides instead of
/// rolling (rolling friction off). At rest on the incline the elastic force F_n^s balances the
/// load N = m g cos θ plus F_coh(δ), δ solving (4/3) E* √R δ^{3/2} = N + k π (2Rδ − δ²). The limit
/// is μ_s F_n^s = μ_s (N + F_coh) with tangential_reduce 0, μ_s N with 1. A held sphere moves by
/// no more than its tangential spring's stretch (m g sin θ / S_t ≈ 0.3 µm here; sliding would take
/// it ½ a t² ≈ 10 mm in 0.2 s); a sliding one accelerates at a = g sin θ − μ_s F_limit / m, and
/// since the sphere starts at its normal equilibrium and the cap acts on the total tangential
/// force, a is exact but for the frozen spin (ω̇ r / a ≈ 1e-6): the contract's 0.5 % is ample.
/// e = 0.1 keeps the tangential overshoot of the first load below the limit (peak 1.13× the
/// static load), so a held sphere does not slip even once.
void coulomb_incline(std::vector<CheckResult>& out, const std::string& name, double k, double reduce,
                     double tan_theta) {
  constexpr double kMu = 0.3;
  const double theta = std::atan(tan_theta);
  const double m = sphere_mass(kR, kJku.rho);
  const double N = m * kG * std::cos(theta);
  const double c = 4.0 / 3.0 * E_star_wall(kJku) * std::sqrt(kR);
  auto f = [&](double d) { return c * d * std::sqrt(d) - N - k * kPi * (2.0 * kR * d - d * d); };
  const double delta = bisect(f, 0.0, bracket_above(f, std::pow(N / c, 2.0 / 3.0)));
  const double F_coh = k * kPi * (2.0 * kR * delta - delta * delta);
  const double F_limit = kMu * (reduce == 0.0 ? N + F_coh : N);
  const double F_down = m * kG * std::sin(theta);

  InteractionDef d = damped(k, 0.1);
  d.set("tangential.mu_s", kMu);
  d.set("cohesion.tangential_reduce", reduce);
  World w(test_world(kJku, d, {floor_plane()}, 0.2, Vec3(kG * std::sin(theta), 0, -kG * std::cos(theta))));
  BodyDef b = sphere_body(0, kR, kJku.rho, Vec3(0, 0, kR - delta));
  b.inertia *= 1e6;  // spin frozen: the sphere slides
  w.add_body(b);
  w.finalize();
  std::ostringstream src;
  src << "tan(theta) = " << tan_theta << ", mu_s = " << kMu << ", k = " << k << " J/m^3, tangential_reduce "
      << reduce << ": limit mu_s " << (reduce == 0.0 ? "(N + F_coh)" : "N") << " = " << F_limit / F_down
      << " x the slope load";
  if (F_limit > F_down) {
    w.run(kSettleS);
    out.push_back(make_check(name, "distance moved along the slope in 0.2 s (m)", 0.0, w.position(0).x(), 0, 1e-5,
                             src.str() + ": the sphere holds"));
    return;
  }
  constexpr double kT1 = 0.05, kT2 = 0.2;  // (unit: s) after the spring's first loading
  w.run(kT1);
  const double v1 = w.velocity(0).x(), t1 = w.time();
  w.run(kT2 - kT1);
  const double a = (w.velocity(0).x() - v1) / (w.time() - t1);
  out.push_back(make_check(name, "sliding acceleration along the slope (m/s^2)", (F_down - F_limit) / m, a, 0.005, 0,
                           src.str() + ": a = g sin(theta) - F_limit / m"));
}

/// Undamped, frictionless: a sphere held against the floor (no gravity) or against another
/// sphere by cohesion oscillates in the well; kinetic + Hertz + cohesion energy is conserved up
/// to the integrator's O(dt²) error, relative to the kinetic energy exchanged. At dt = 0.05 T_R
/// that is 1.5e-4 and it falls 4× per halving of dt (0.2 T_R: 2.4e-3), so the potential is the
/// work of the force; a potential off by O(δ/R), e.g. without the −δ³/3 term, leaves a floor
/// near the tolerance.
void energy_check(std::vector<CheckResult>& out, const std::string& name, bool pair, double k) {
  InteractionDef d = damped(k, 1.0);
  d.set("tangential.mu_s", 0.0);
  std::vector<WallDef> walls;
  if (!pair) walls.push_back(floor_plane());
  World w(test_world(kJku, d, walls, 0.05, Vec3::Zero()));
  const double delta0 = 2e-6;  // (unit: m) inside the well: the cohesive pull exceeds Hertz here
  if (pair) {
    const double gap = 2.0 * kR - delta0;
    w.add_body(sphere_body(0, kR, kJku.rho, Vec3(-0.5 * gap, 0, 0)));
    w.add_body(sphere_body(0, kR, kJku.rho, Vec3(0.5 * gap, 0, 0)));
  } else {
    w.add_body(sphere_body(0, kR, kJku.rho, Vec3(0, 0, kR - delta0)));
  }
  w.finalize();
  auto total = [&] {
    const Energies e = w.energies();
    return e.kinetic_translation + e.kinetic_rotation + e.potential + e.elastic + e.cohesion;
  };
  const double E0 = total();
  double worst = 0, ke_max = 0, delta_min = delta0;
  while (w.time() < 0.1) {
    w.step();
    worst = std::max(worst, std::abs(total() - E0));
    ke_max = std::max(ke_max, w.energies(false).kinetic_translation);
    delta_min = std::min(delta_min, pair ? 2.0 * kR - (w.position(1) - w.position(0)).norm() : kR - w.position(0).z());
  }
  out.push_back(make_check(name, "max |E(t) - E(0)| / max KE over 0.1 s", 0.0, worst / ke_max, 0, 1e-3,
                           "energy conservation with the cohesion potential -k int A (e = 1, no friction)"));
  // The pair must stay in contact (the check is about the potential, not about pull-off).
  out.push_back(make_check(name, "smallest overlap over 0.1 s (m)", delta0, delta_min, 0.01, 0,
                           "undamped oscillation in the cohesion well turns at the starting overlap"));
}

/// k = 0 switches the cohesion row off: compute_contact returns the same bits as with the sjkr
/// kernel run at k = 0 (F_n − 0), for sampled pair and wall geometries, histories and every
/// rolling row of the table.
void off_is_identical(std::vector<CheckResult>& out) {
  MaterialDef a;
  a.shear_modulus = 1.37e8;
  a.poisson = 0.4;
  MaterialDef wall;
  wall.shear_modulus = 2.5e10;
  wall.poisson = 0.34;
  Rng rng(3);
  double worst = 0;
  int samples = 0;
  for (const SubModelInfo* row : rows(Kind::kRolling)) {
    InteractionDef d = damped(0.0, 0.37);
    d.set("tangential.mu_s", 0.2);
    d.set("rolling.mu_r", 0.13);
    d.set_model(Kind::kRolling, row->name);
    for (bool is_wall : {false, true}) {
      const ContactConstants cc = make_contact_constants(a, is_wall ? wall : a, d);
      ContactConstants cc_on = cc;  // the sjkr row forced on, at k = 0
      cc_on[Kind::kCohesion].model = model_index(Kind::kCohesion, "sjkr");
      cc_on[Kind::kCohesion].k[0] = 0.0;
      for (int s = 0; s < 200; ++s) {
        Vec3 w_i, w_j;
        const ContactGeometry g = sample_contact(rng, is_wall, w_i, w_j);
        ContactHistory h1;
        h1.delta_t = Vec3(rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-5, 1e-5));
        h1.m_roll = Vec3(rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-5, 1e-5));
        ContactHistory h2 = h1;
        const ContactResult r1 = compute_contact(cc, g, h1, 1e-5);
        const ContactResult r2 = compute_contact(cc_on, g, h2, 1e-5);
        worst = std::max({worst, (r1.force - r2.force).cwiseAbs().maxCoeff(),
                          (r1.torque_roll_i - r2.torque_roll_i).cwiseAbs().maxCoeff(),
                          (r1.torque_roll_j - r2.torque_roll_j).cwiseAbs().maxCoeff(),
                          std::abs(r1.F_n_elastic - r2.F_n_elastic), (h1.delta_t - h2.delta_t).cwiseAbs().maxCoeff(),
                          (h1.m_roll - h2.m_roll).cwiseAbs().maxCoeff()});
        ++samples;
      }
    }
  }
  std::ostringstream q;
  q << "max |difference| of forces, torques and history over " << samples << " contacts";
  out.push_back(make_check("cohesion_off_contact_law", q.str(), 0.0, worst, 0, 0,
                           "k = 0 skips the cohesion row: bit-identical to running it at k = 0"));
}

}  // namespace

std::vector<CheckResult> cohesion_checks() {
  std::vector<CheckResult> out;
  wall_rest(out, "cohesion_wall_k1e5", 1e5);
  wall_rest(out, "cohesion_wall_k5e5", 5e5);
  pair_rest(out, "cohesion_pair_k1e5", 1e5);
  pair_rest(out, "cohesion_pair_k5e5", 5e5);
  energy_check(out, "cohesion_energy_wall", false, 5e5);
  energy_check(out, "cohesion_energy_pair", true, 5e5);
  // tan θ = 0.4 lies between μ_s N and μ_s (N + F_coh) per unit weight: held with the cohesive
  // force in the limit, sliding without; 0.8 exceeds both, 0.25 neither.
  coulomb_incline(out, "cohesion_coulomb_full_holds", 1e5, 0.0, 0.4);
  coulomb_incline(out, "cohesion_coulomb_full_slides", 1e5, 0.0, 0.8);
  coulomb_incline(out, "cohesion_coulomb_reduced_slides", 1e5, 1.0, 0.4);
  coulomb_incline(out, "cohesion_coulomb_reduced_holds", 1e5, 1.0, 0.25);
  wall_rest(out, "cohesion_off_wall", 0.0);
  off_is_identical(out);
  return out;
}

}  // namespace demcal::dem::verify
