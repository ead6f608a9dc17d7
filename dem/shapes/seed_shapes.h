// The paper's three maize seed models as analytic solids and as multi-sphere templates.
//
// Solids (paper Figure 4 and Eqs. 16–18; all lengths in m):
//  - horse-tooth (H, W1, W2, T): a flat tooth of thickness T — the set of points within T/2 of a
//    plane trapezoid of height H − T whose parallel sides are W1 − T (top) and W2 − T (bottom).
//    Its outline is then H long, W1 and W2 wide at the two ends, T thick, with fully rounded
//    edges. Volume (Steiner): T·A + π T² L / 8 + π T³ / 6 of the trapezoid's area A and perimeter L.
//    Eq. 16, read with its last term as π T³/12, describes nearly the same tooth (its terms are a
//    slab, two half-cylinder edges and a corner term) and is reported beside it.
//  - spherical cone (D1, D2, H): hemispheres of diameters D1 and D2 joined by a frustum, H long
//    in all: exactly Eq. 17.
//  - sphere (D): Eq. 18.
// Templates: N sub-spheres fitted to the solid. Horse-tooth: N spheres of radius T/2 (so the
// thickness is exact) centred in the trapezoid, placed by Lloyd iterations over the solid's
// footprint and refined by coordinate search on the IoU. Spherical cone: the two end spheres
// are the hemispheres' spheres; N − 2 spheres evenly between them, with radii of the frustum
// there times one factor chosen for the best IoU. Volume error and IoU are measured on a voxel
// grid (dem/body/mass_properties.h).
#pragma once

#include <string>

#include "dem/body/mass_properties.h"
#include "dem/body/particle_template.h"

namespace demcal::dem {

struct HorseToothDims {
  double H = 12.56e-3, W1 = 6.02e-3, W2 = 8.44e-3, T = 4.51e-3;  ///< (unit: m)
};
struct SphericalConeDims {
  double D1 = 5.22e-3, D2 = 6.98e-3, H = 10.96e-3;  ///< (unit: m)
};

struct ShapeReport {
  std::string name;
  int n_spheres = 0;
  double solid_volume = 0;    ///< closed form of the analytic solid (unit: m^3)
  double paper_volume = 0;    ///< the paper's Eq. 16/17/18 at the same dimensions (unit: m^3)
  double union_volume = 0;    ///< sub-sphere union, overlaps once (unit: m^3)
  double volume_error = 0;    ///< union / solid − 1 (unit: dimensionless)
  double iou = 0;             ///< |union ∩ solid| / |union ∪ solid| (unit: dimensionless)
  double min_radius = 0;      ///< smallest sub-sphere (sets the time step) (unit: m)
  Vec3 extent = Vec3::Zero(); ///< bounding box of the union in the principal frame (unit: m)
};

struct GeneratedShape {
  SphereSet spheres;      ///< in the solid's own frame
  ParticleTemplate tmpl;  ///< principal frame, centre of mass at the origin
  ShapeReport report;
};

GeneratedShape horse_tooth_shape(const HorseToothDims& d, int n_spheres = 11);
GeneratedShape spherical_cone_shape(const SphericalConeDims& d, int n_spheres = 3);
GeneratedShape sphere_shape(double diameter);

/// Inside tests of the analytic solids, in their own frames (used for IoU and by tests).
bool inside_horse_tooth(const HorseToothDims& d, const Vec3& p);
bool inside_spherical_cone(const SphericalConeDims& d, const Vec3& p);
double horse_tooth_volume(const HorseToothDims& d);
double horse_tooth_paper_volume(const HorseToothDims& d);
double spherical_cone_volume(const SphericalConeDims& d);

}  // namespace demcal::dem
