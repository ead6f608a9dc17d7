#include "dem/body/particle_template.h"

#include <algorithm>
#include <cmath>

namespace demcal::dem {

double ParticleTemplate::bounding_radius() const {
  double r = 0;
  for (size_t k = 0; k < radii.size(); ++k) r = std::max(r, offsets[k].norm() + radii[k]);
  return r;
}

double ParticleTemplate::equivalent_diameter() const {
  return std::cbrt(6.0 * volume / kPi);
}

ParticleTemplate sphere_template(double diameter) {
  const double r = 0.5 * diameter;
  ParticleTemplate t;
  t.offsets = {Vec3::Zero()};
  t.radii = {r};
  t.volume = (4.0 / 3.0) * kPi * r * r * r;
  t.inertia_per_mass = Vec3::Constant(0.4 * r * r);  // solid sphere: I = 2/5 m r²
  return t;
}

ParticleTemplate clump_template(const SphereSet& spheres, double cells_per_min_radius) {
  if (spheres.radii.size() == 1) return sphere_template(2.0 * spheres.radii[0]);
  const MassProperties mp = union_mass_properties(spheres, cells_per_min_radius);
  ParticleTemplate t;
  for (size_t k = 0; k < spheres.radii.size(); ++k) {
    t.offsets.push_back(mp.axes.transpose() * (spheres.centres[k] - mp.centre));
    t.radii.push_back(spheres.radii[k]);
  }
  t.volume = mp.volume;
  t.inertia_per_mass = mp.principal / mp.volume;
  return t;
}

BodyDef make_body(const ParticleTemplate& t, int species, double scale, double density,
                  const Vec3& position, const Quat& orientation) {
  BodyDef b;
  b.species = species;
  b.position = position;
  b.orientation = orientation;
  b.offsets.clear();
  for (const Vec3& o : t.offsets) b.offsets.push_back(scale * o);
  for (double r : t.radii) b.radii.push_back(scale * r);
  b.mass = density * t.volume * scale * scale * scale;
  b.inertia = b.mass * scale * scale * t.inertia_per_mass;
  return b;
}

}  // namespace demcal::dem
