// Angle-of-repose measurement of a settled pile of spheres.
//
// The lifting-cylinder test photographs the pile from two orthogonal horizontal directions and
// fits a straight line to each of the four flanks of the two outlines. This module does the same
// on the final DEM state: it projects the spheres orthographically along x and along y, samples
// the upper outline, fits each flank between a cap cut and a toe cut, and combines the four flank
// angles (angle_xy, the lab's reading of one pile). The simulated estimate of the lab's expected
// angle is the mean over N views at azimuths k*180/N degrees (angle): a pile's flank varies
// around it, and two views sample that variation only twice. docs/measurement.md defines every
// quantity precisely.
#pragma once

#include <vector>

#include "dem/math.h"

namespace demcal::dem {

/// Cold copy of the final state: one entry per sphere (a multi-sphere particle is several).
struct PileSpheres {
  std::vector<Vec3> center;     ///< sphere centres (unit: m)
  std::vector<double> radius;   ///< sphere radii (unit: m)
  std::vector<int> body;        ///< owning particle index; empty = every sphere its own particle
};

/// Knobs of the measurement. A zero length means "derive from the mean particle diameter".
struct ReposeSettings {
  double plate_z = 0.0;           ///< height of the bottom plate (unit: m)
  double bin_width = 0.0;         ///< silhouette sampling step (unit: m); 0 = d_mean/4
  double cap_drop = 0.0;          ///< flank window top = H_view - cap_drop (unit: m); 0 = 0.5*d_mean
  double toe_height = 0.0;        ///< flank window bottom above plate (unit: m); 0 = 1.25*d_mean
  double base_fraction = 0.98;    ///< fraction of footprint sphere extents inside the base diameter (unit: dimensionless)
  double footprint_height = 0.0;  ///< spheres whose bottom is within this of the plate form the footprint (unit: m); 0 = 0.5*d_mean
  long max_samples = 20'000'000;  ///< refuse (std::length_error) a silhouette needing more samples than this
  int azimuths = 16;              ///< views over half a turn for `angle`, at k*pi/azimuths; >= 2 (2 = the x and y views)
};

/// Least-squares line through the outline samples of one flank.
struct FlankFit {
  double angle = 0;         ///< atan(|slope|) of the fitted line (unit: rad)
  double angle_stderr = 0;  ///< standard error of the angle from the slope's OLS standard error (unit: rad)
  double slope = 0;         ///< dh/ds of the fitted line h = slope*s + intercept (unit: dimensionless)
  double intercept = 0;     ///< h of the fitted line at s = 0, the pile centre (unit: m)
  double r2 = 0;            ///< coefficient of determination; 0 when the samples have no spread in h (unit: dimensionless)
  int n_points = 0;         ///< samples inside the window
  double s_from = 0;        ///< smallest profile coordinate inside the window (unit: m)
  double s_to = 0;          ///< largest profile coordinate inside the window (unit: m)
  bool ok = false;          ///< false when fewer than 3 samples lie in the window
};

/// Outline seen looking along one horizontal axis.
struct Silhouette {
  std::vector<double> s;  ///< profile coordinate across the view, measured from the pile centre (unit: m)
  std::vector<double> h;  ///< outline height above the plate at s (unit: m); 0 where no sphere is seen
  double height = 0;      ///< H_view, the highest sample of h (unit: m)
  FlankFit left;          ///< fit on the flank at s below the highest sample
  FlankFit right;         ///< fit on the flank at s above the highest sample
  int n_ok = 0;           ///< number of flank fits that are ok (0, 1 or 2)
  bool fallback = false;  ///< true when no flank is ok and angle is the cone angle
  double angle = 0;       ///< mean of the ok flank angles, else the cone angle (unit: rad)
};

struct ReposeMeasurement {
  Silhouette along_x;         ///< seen looking along +x: the profile runs over y
  Silhouette along_y;         ///< seen looking along +y: the profile runs over x
  double angle_x = 0;         ///< along_x.angle (unit: rad)
  double angle_y = 0;         ///< along_y.angle (unit: rad)
  double angle_xy = 0;        ///< mean of angle_x and angle_y: what the lab reads from one pile (unit: rad)
  double angle = 0;           ///< mean of the view angles over `used.azimuths` azimuths (unit: rad)
  std::vector<double> view_angles;  ///< angle of the view at azimuth k*pi/azimuths, k = 0.. (unit: rad); [0] = angle_x
  double view_angles_std = 0; ///< sample std of view_angles (unit: rad)
  double angle_stderr = 0;    ///< error of angle_xy from the fits and the four flanks' spread (unit: rad), docs/measurement.md
  int n_flanks_ok = 0;        ///< ok flank fits out of four
  bool fallback = false;      ///< true when either view fell back to the cone angle
  double height = 0;          ///< pile height above plate = highest sphere top (unit: m)
  double base_diameter = 0;   ///< diameter of the circle about the centre holding base_fraction of footprint extents (unit: m)
  double cone_angle = 0;      ///< atan(2*height/base_diameter) (unit: rad)
  double cone_angle_stderr = 0;  ///< cone angle error for height ± d_mean/2 and base ± d_mean (unit: rad)
  double fit_stderr_inflation = 1;  ///< sqrt(d_mean/bin_width) applied to flank stderrs, samples being correlated (unit: dimensionless)
  Vec3 centre = Vec3::Zero(); ///< pile centre: median x, median y of sphere centres, z = plate (unit: m)
  double d_mean = 0;          ///< mean particle volume-equivalent diameter (unit: m)
  int n_bodies = 0;           ///< number of distinct particles
  ReposeSettings used;        ///< the settings with every default resolved
};

/// Measures the pile. Throws std::invalid_argument for mismatched array sizes, non-finite
/// input or negative settings, and std::length_error when a silhouette would exceed
/// settings.max_samples. An empty pile gives an all-zero measurement.
ReposeMeasurement measure_repose(const PileSpheres& pile, const ReposeSettings& settings = {});

/// Outline of the spheres seen looking along one horizontal axis: h(s) = max over spheres
/// with |u - u_c| <= r (the projected disc is closed) of (z_c - plate_z + sqrt(r^2 - (u - u_c)^2)), floored at 0, where
/// u = y for view_axis 0 (looking along x) and u = x for view_axis 1 (looking along y), and
/// s = u - centre_u. Samples lie at s = k*bin_width for every integer k from
/// floor(min(s_c - r)/bin_width) - 1 to ceil(max(s_c + r)/bin_width) + 1, so the first and
/// last samples lie outside every sphere and are 0. Flank fits are left empty.
Silhouette silhouette(const PileSpheres& pile, int view_axis, double centre_u, double plate_z,
                      double bin_width, long max_samples = 20'000'000);

/// The same outline seen looking along the horizontal direction (cos phi, sin phi): the profile
/// coordinate is u = -x sin(phi) + y cos(phi), s = u - centre_u. phi = 0 is the view along x;
/// phi = pi/2 sees the view along y mirrored (s -> -s).
Silhouette silhouette_at(const PileSpheres& pile, double phi, double centre_u, double plate_z,
                         double bin_width, long max_samples = 20'000'000);

enum class Flank { kLeft, kRight };

/// Least-squares fit of one flank of an outline (s, h), windowed as docs/measurement.md
/// describes: outward from the highest sample, from the first sample below
/// max(h) - cap_drop to the last sample before the first one below toe_height.
FlankFit fit_flank(const std::vector<double>& s, const std::vector<double>& h, Flank side,
                   double cap_drop, double toe_height);

}  // namespace demcal::dem
