#include "dem/walls/wall.h"

#include <algorithm>
#include <cmath>

namespace demcal::dem {

namespace {

WallHit point_hit(const Vec3& p, const Vec3& c, const Vec3& fallback_normal) {
  const Vec3 d = p - c;
  const double dist = d.norm();
  return {dist, dist > 0.0 ? Vec3(d / dist) : fallback_normal, c};
}

}  // namespace

WallHit Wall::query(const Vec3& p) const {
  const Vec3 o = def.origin + displacement;
  switch (def.kind) {
    case WallKind::kPlane: {
      const double dist = (p - o).dot(def.normal);
      return {dist, def.normal, p - dist * def.normal};
    }
    case WallKind::kCylinderTube: {
      const double dx = p.x() - o.x();
      const double dy = p.y() - o.y();
      const double rho = std::sqrt(dx * dx + dy * dy);
      const double ux = rho > 0.0 ? dx / rho : 1.0;
      const double uy = rho > 0.0 ? dy / rho : 0.0;
      const double z = std::clamp(p.z(), o.z(), o.z() + def.height);
      const Vec3 c(o.x() + def.radius * ux, o.y() + def.radius * uy, z);
      // Inside the tube the fallback normal points inwards, outside outwards.
      const Vec3 radial(ux, uy, 0.0);
      return point_hit(p, c, rho < def.radius ? Vec3(-radial) : radial);
    }
    case WallKind::kRectangle: {
      const Vec3 v_axis = def.normal.cross(def.axis_u);
      const Vec3 d = p - o;
      const double s = std::clamp(d.dot(def.axis_u), -def.half_u, def.half_u);
      const double t = std::clamp(d.dot(v_axis), -def.half_v, def.half_v);
      const Vec3 c = o + s * def.axis_u + t * v_axis;
      const Vec3 side = d.dot(def.normal) >= 0.0 ? def.normal : Vec3(-def.normal);
      return point_hit(p, c, side);
    }
  }
  return {1e300, Vec3::UnitZ(), p};
}

std::vector<WallDef> make_box_walls(const Vec3& lo, const Vec3& size, int material,
                                    int baffle_side) {
  const Vec3 c = lo + 0.5 * size;
  auto rect = [&](std::string name, Vec3 centre, Vec3 normal, Vec3 u, double hu, double hv) {
    WallDef w;
    w.name = std::move(name);
    w.kind = WallKind::kRectangle;
    w.material = material;
    w.origin = centre;
    w.normal = normal;
    w.axis_u = u;
    w.half_u = hu;
    w.half_v = hv;
    return w;
  };
  std::vector<WallDef> walls;
  walls.push_back(rect("floor", {c.x(), c.y(), lo.z()}, Vec3::UnitZ(), Vec3::UnitX(),
                       0.5 * size.x(), 0.5 * size.y()));
  const char* names[4] = {"side_xmin", "side_xmax", "side_ymin", "side_ymax"};
  for (int s = 0; s < 4; ++s) {
    const bool along_x = s < 2;
    const double sign = (s % 2 == 0) ? 1.0 : -1.0;  // normals point into the box
    Vec3 centre = c;
    if (along_x) {
      centre.x() = s == 0 ? lo.x() : lo.x() + size.x();
    } else {
      centre.y() = s == 2 ? lo.y() : lo.y() + size.y();
    }
    const Vec3 normal = along_x ? Vec3(sign, 0, 0) : Vec3(0, sign, 0);
    // u is vertical; v = normal × u lies along the wall horizontally.
    const double h_along = along_x ? 0.5 * size.y() : 0.5 * size.x();
    walls.push_back(rect(s == baffle_side ? "baffle" : names[s], centre, normal, Vec3::UnitZ(),
                         0.5 * size.z(), h_along));
  }
  return walls;
}

}  // namespace demcal::dem
