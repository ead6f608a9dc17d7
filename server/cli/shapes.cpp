// demcal shapes [--out DIR]: the seed templates against the paper's solids (volume error, IoU),
// and each template as VTU (sub-sphere centres with radii) and STL (tessellated sub-spheres).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "dem/measure/vtu_writer.h"
#include "dem/shapes/seed_shapes.h"
#include "server/cli/commands.h"

namespace demcal::cli {

namespace fs = std::filesystem;

namespace {

constexpr double kMm3 = 1e9;  // mm³ per m³

void write_stl(const fs::path& path, const dem::ParticleTemplate& t) {
  std::ofstream out(path);
  out << "solid template\n";
  const int n_lat = 12, n_lon = 24;
  auto point = [](const dem::Vec3& c, double r, int i, int j) {
    const double th = dem::kPi * i / n_lat, ph = 2 * dem::kPi * j / n_lon;
    return dem::Vec3(c.x() + r * std::sin(th) * std::cos(ph), c.y() + r * std::sin(th) * std::sin(ph),
                     c.z() + r * std::cos(th));
  };
  auto facet = [&](const dem::Vec3& a, const dem::Vec3& b, const dem::Vec3& c) {
    dem::Vec3 n = (b - a).cross(c - a);
    if (n.norm() == 0) return;
    n.normalize();
    out << "facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n outer loop\n";
    for (const dem::Vec3* p : {&a, &b, &c}) out << "  vertex " << p->x() * 1e3 << " " << p->y() * 1e3 << " " << p->z() * 1e3 << "\n";
    out << " endloop\nendfacet\n";
  };
  for (size_t k = 0; k < t.radii.size(); ++k) {
    for (int i = 0; i < n_lat; ++i) {
      for (int j = 0; j < n_lon; ++j) {
        const dem::Vec3 a = point(t.offsets[k], t.radii[k], i, j), b = point(t.offsets[k], t.radii[k], i + 1, j);
        const dem::Vec3 c = point(t.offsets[k], t.radii[k], i + 1, j + 1), d = point(t.offsets[k], t.radii[k], i, j + 1);
        facet(a, b, c);
        facet(a, c, d);
      }
    }
  }
  out << "endsolid template\n";
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int run_shapes(const ShapesOptions& o) {
  const dem::GeneratedShape shapes[] = {dem::horse_tooth_shape({}, o.horse_tooth_spheres),
                                        dem::spherical_cone_shape({}, o.spherical_cone_spheres),
                                        dem::sphere_shape(7.02e-3)};
  const double paper_mean[] = {311.11, 269.75, 181.37};  // mm³, the paper's mean seed volumes
  nlohmann::json rows = nlohmann::json::array();
  std::printf("%-15s %3s %12s %12s %12s %11s %10s %7s %9s\n", "template", "N", "solid mm3", "paper eq mm3",
              "union mm3", "paper mean", "vol err", "IoU", "r_min mm");
  for (int k = 0; k < 3; ++k) {
    const dem::ShapeReport& r = shapes[k].report;
    std::printf("%-15s %3d %12.2f %12.2f %12.2f %11.2f %+9.2f%% %7.3f %9.3f\n", r.name.c_str(), r.n_spheres,
                r.solid_volume * kMm3, r.paper_volume * kMm3, r.union_volume * kMm3, paper_mean[k],
                100 * r.volume_error, r.iou, r.min_radius * 1e3);
    rows.push_back({{"template", r.name},
                    {"n_spheres", r.n_spheres},
                    {"solid_volume_mm3", r.solid_volume * kMm3},
                    {"paper_formula_volume_mm3", r.paper_volume * kMm3},
                    {"union_volume_mm3", r.union_volume * kMm3},
                    {"paper_mean_volume_mm3", paper_mean[k]},
                    {"volume_error", r.volume_error},
                    {"union_vs_paper_mean", r.union_volume * kMm3 / paper_mean[k] - 1.0},
                    {"iou", r.iou},
                    {"min_radius_mm", r.min_radius * 1e3},
                    {"extent_mm", {r.extent.x() * 1e3, r.extent.y() * 1e3, r.extent.z() * 1e3}}});
    if (!o.out_dir.empty()) {
      fs::create_directories(o.out_dir);
      dem::VtuPoints p;
      for (size_t s = 0; s < shapes[k].tmpl.radii.size(); ++s) {
        p.position.push_back(shapes[k].tmpl.offsets[s]);
        p.radius.push_back(shapes[k].tmpl.radii[s]);
      }
      dem::write_vtu((fs::path(o.out_dir) / (r.name + ".vtu")).string(), p);
      write_stl(fs::path(o.out_dir) / (r.name + ".stl"), shapes[k].tmpl);
    }
  }
  if (!o.out_dir.empty()) {
    std::ofstream(fs::path(o.out_dir) / "shapes.json") << rows.dump(2) << "\n";
    std::printf("wrote %s/{horse_tooth,spherical_cone,sphere}.{vtu,stl} and shapes.json\n", o.out_dir.c_str());
  }
  return 0;
}

}  // namespace demcal::cli
