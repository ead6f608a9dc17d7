// Particle templates: the shape of one species at its mean size, as sub-spheres about the
// centre of mass in principal axes, with the volume and the inertia per unit mass of the solid.
// A seed of volume V is the template scaled by s = (V / V_mean)^(1/3): offsets and radii × s,
// volume × s³, inertia per mass × s² (the density is the material's).
#pragma once

#include <vector>

#include "dem/body/mass_properties.h"
#include "dem/math.h"
#include "dem/world.h"

namespace demcal::dem {

struct ParticleTemplate {
  std::vector<Vec3> offsets;          ///< sub-sphere centres, principal body frame (unit: m)
  std::vector<double> radii;          ///< (unit: m)
  double volume = 0;                  ///< solid volume (unit: m^3)
  Vec3 inertia_per_mass = Vec3::Zero();  ///< principal moments / mass (unit: m^2)

  /// Radius of the sphere about the centre of mass that encloses every sub-sphere (unit: m).
  double bounding_radius() const;
  /// Diameter of the sphere of the same volume (unit: m).
  double equivalent_diameter() const;
};

ParticleTemplate sphere_template(double diameter);

/// A rigid clump of the given spheres: mass properties of their union by voxel integration
/// (dem/body/mass_properties.h), sub-spheres moved into the principal frame about the centre
/// of mass.
ParticleTemplate clump_template(const SphereSet& spheres, double cells_per_min_radius = 60.0);

/// A body of this template scaled by `scale`, with the given material density.
BodyDef make_body(const ParticleTemplate& t, int species, double scale, double density,
                  const Vec3& position, const Quat& orientation);

}  // namespace demcal::dem
