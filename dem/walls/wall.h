// Analytic walls: an infinite one-sided plane, a finite open cylinder tube (zero thickness,
// both faces and both rims active) and a finite rectangle (both faces and edges active; a box
// with a movable baffle is five of them). Every wall answers one query: the point of its surface
// closest to a sphere centre, the outward contact normal there, and the surface velocity.
//
// Normal convention: the normal points from the wall towards the sphere centre. For the plane it
// is the plane normal (the plane is one-sided: a centre behind it is still pushed out along n).
// Motion is a prescribed translation velocity, integrated by the world each step; scenarios may
// change it between steps (lift, park). Walls do not rotate.
#pragma once

#include <string>
#include <vector>

#include "dem/math.h"

namespace demcal::dem {

enum class WallKind { kPlane, kCylinderTube, kRectangle };

struct WallDef {
  std::string name;
  WallKind kind = WallKind::kPlane;
  int material = 0;                    ///< index into WorldDef::materials
  Vec3 origin = Vec3::Zero();          ///< plane point | tube axis point at its bottom rim | rectangle centre (unit: m)
  Vec3 normal = Vec3::UnitZ();         ///< plane / rectangle normal (unit: dimensionless)
  Vec3 axis_u = Vec3::UnitX();         ///< rectangle in-plane axis; the other is normal × u
  double radius = 0;                   ///< tube radius (unit: m)
  double height = 0;                   ///< tube height along +z (unit: m)
  double half_u = 0, half_v = 0;       ///< rectangle half-extents along u and normal × u (unit: m)
  Vec3 velocity = Vec3::Zero();        ///< prescribed translation velocity (unit: m/s)
};

struct WallHit {
  double distance;  ///< from the sphere centre to the surface point, signed for the plane (unit: m)
  Vec3 normal;      ///< unit, wall → sphere
  Vec3 point;       ///< closest surface point (unit: m)
};

/// Current state of a wall: its definition moved by the accumulated displacement.
struct Wall {
  WallDef def;
  Vec3 displacement = Vec3::Zero();  ///< since creation (unit: m)
  Vec3 velocity = Vec3::Zero();      ///< current prescribed velocity (unit: m/s)

  WallHit query(const Vec3& p) const;
};

/// Five rectangles of a box open at the top: floor, four sides; side `baffle_side` (0: −x,
/// 1: +x, 2: −y, 3: +y) is named "baffle" so a scenario can lift it.
std::vector<WallDef> make_box_walls(const Vec3& min_corner, const Vec3& size, int material,
                                    int baffle_side);

}  // namespace demcal::dem
