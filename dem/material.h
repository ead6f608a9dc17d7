// Materials and species–pair interaction parameters.
//
// A material carries the elastic constants of the bulk solid; an interaction carries what the
// paper calls interaction parameters (restitution, static and rolling friction, and optionally a
// cohesion energy density) for one pair of species, or for one species against one wall
// material. The table is symmetric, so the paper's six shape-pair rolling coefficients are six
// entries of it, not one number.
#pragma once

#include <string>
#include <vector>

namespace demcal::dem {

struct MaterialDef {
  std::string name;
  double shear_modulus = 1e8;  ///< G (unit: Pa)
  double poisson = 0.3;        ///< ν (unit: dimensionless)
  double density = 1000.0;     ///< ρ (unit: kg/m^3)
  bool rigid = false;          ///< infinitely stiff: adds nothing to 1/E*, 1/G* (verification walls)

  double youngs_modulus() const { return 2.0 * shear_modulus * (1.0 + poisson); }  // E = 2G(1+ν)
};

enum class RollingModel { kNone, kCdt, kEpsd };

/// How the rolling lever arm r_con of a contact is taken (DESIGN.md, "Rolling resistance"):
/// the distance from the contact point to each body's centre of mass (the paper's reading of
/// Eq. 6, the default), each touching sub-sphere's radius, or the effective radius R* of the
/// contact for both bodies (what LIGGGHTS' cdt and most codes use; R for a wall contact).
enum class LeverArm { kCentreOfMass, kSubSphereRadius, kEffectiveRadius };

struct InteractionDef {
  double restitution = 0.5;       ///< e (unit: dimensionless)
  double static_friction = 0.5;   ///< μ_s (unit: dimensionless)
  double rolling_friction = 0.0;  ///< μ_r (unit: dimensionless)
  RollingModel rolling_model = RollingModel::kCdt;
  double epsd_damping = 0.3;      ///< η_r, fraction of critical rolling damping (unit: dimensionless)
  /// k of the sjkr cohesion F = k A while in contact (dem/contact/cohesion_sjkr.h); 0 = no
  /// cohesion, the default (unit: J/m^3)
  double cohesion_energy_density = 0.0;
};

/// Effective contact constants of one interaction, derived once at world creation.
struct ContactConstants {
  double E_star = 0;    ///< 1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂ (unit: Pa), paper Eq. 11
  double G_star = 0;    ///< 1/G* = (2−ν₁)/G₁ + (2−ν₂)/G₂ (unit: Pa), paper Eq. 13
  double beta = 0;      ///< |ln e| / sqrt(ln² e + π²) (unit: dimensionless)
  double mu_s = 0;      ///< (unit: dimensionless)
  double mu_r = 0;      ///< (unit: dimensionless)
  RollingModel rolling_model = RollingModel::kNone;
  double eta_r = 0;     ///< EPSD damping ratio (unit: dimensionless)
  double k_coh = 0;     ///< sjkr cohesion energy density, 0 = off (unit: J/m^3)
};

ContactConstants make_contact_constants(const MaterialDef& a, const MaterialDef& b,
                                        const InteractionDef& inter);

/// β from e for EDEM's damping (paper Eqs. 14–15): |ln e| / sqrt(ln² e + π²); 0 for e = 1.
double damping_beta(double restitution);

}  // namespace demcal::dem
