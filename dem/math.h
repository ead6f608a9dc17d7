// Vector and quaternion aliases over Eigen, shared by the whole DEM core.
// SI units everywhere inside dem/ (m, kg, s, Pa, rad); conversions to mm and degrees
// happen once, in the JSON codecs and reports.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace demcal::dem {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

constexpr double kPi = 3.14159265358979323846;  // pi
constexpr double kDegPerRad = 180.0 / kPi;       // degrees per radian

}  // namespace demcal::dem
