#include "calibrate/io/result_files.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace demcal::io {

using nlohmann::json;
using dem::kDegPerRad;

namespace {

constexpr double kMmPerM = 1e3;  // mm per m

json flank_json(const dem::FlankFit& f) {
  return {{"ok", f.ok},
          {"angle_deg", f.angle * kDegPerRad},
          {"angle_stderr_deg", f.angle_stderr * kDegPerRad},
          {"slope", f.slope},
          {"intercept_mm", f.intercept * kMmPerM},
          {"r2", f.r2},
          {"n_points", f.n_points},
          {"from_mm", f.s_from * kMmPerM},
          {"to_mm", f.s_to * kMmPerM}};
}

}  // namespace

json measurement_json(const dem::ReposeMeasurement& m) {
  json j;
  j["angle_deg"] = m.angle * kDegPerRad;
  j["angle_xy_deg"] = m.angle_xy * kDegPerRad;
  json views = json::array();
  for (double a : m.view_angles) views.push_back(a * kDegPerRad);
  j["view_angles_deg"] = views;
  j["view_angles_std_deg"] = m.view_angles_std * kDegPerRad;
  j["azimuths"] = m.used.azimuths;
  j["angle_x_deg"] = m.angle_x * kDegPerRad;
  j["angle_y_deg"] = m.angle_y * kDegPerRad;
  j["angle_stderr_deg"] = m.angle_stderr * kDegPerRad;
  j["angle_fallback_to_cone"] = m.fallback;
  j["cone_angle_deg"] = m.cone_angle * kDegPerRad;
  j["cone_angle_stderr_deg"] = m.cone_angle_stderr * kDegPerRad;
  j["pile_height_mm"] = m.height * kMmPerM;
  j["pile_diameter_mm"] = m.base_diameter * kMmPerM;
  j["flanks"] = {{"x_view_left", flank_json(m.along_x.left)},
                 {"x_view_right", flank_json(m.along_x.right)},
                 {"y_view_left", flank_json(m.along_y.left)},
                 {"y_view_right", flank_json(m.along_y.right)}};
  return j;
}

json repose_result_json(const SimulateJob& job, const dem::ReposeTestResult& r) {
  json j = measurement_json(r.measurement);
  if (r.box) {
    // The box's angle is the slope left in the box, seen along y; the pile that flowed out
    // onto the plate is kept under "outflow_pile".
    json outflow = j;
    const dem::BoxSlopeMeasurement& b = r.box_slope;
    j = json::object();
    j["angle_deg"] = b.angle * kDegPerRad;
    j["angle_y_deg"] = b.angle * kDegPerRad;
    j["angle_xy_deg"] = b.angle * kDegPerRad;
    j["angle_x_deg"] = nullptr;
    j["angle_stderr_deg"] = b.angle_stderr * kDegPerRad;
    j["box_slope"] = flank_json(b.fit);
    j["sub_spheres_left_in_box"] = b.n_inside;
    j["pile_height_mm"] = outflow["pile_height_mm"];
    j["pile_diameter_mm"] = outflow["pile_diameter_mm"];
    j["outflow_pile"] = outflow;
  }
  j["name"] = job.name;
  j["scenario"] = job.scenario;
  j["seed"] = job.def.seed;
  j["n_particles"] = r.n_bodies;
  j["n_sub_spheres"] = r.n_subs;
  j["dt_s"] = r.dt;
  j["rayleigh_time_s"] = r.rayleigh_time;
  j["stiffness_scale"] = job.stiffness_scale;
  j["steps"] = r.steps;
  j["neighbour_rebuilds"] = r.rebuilds;
  j["simulated_s"] = r.simulated_s;
  j["settle_end_s"] = r.settle_end_s;
  j["lift_end_s"] = r.lift_end_s;
  j["settled"] = r.settled;
  j["wall_s"] = r.wall_s;
  j["setup_s"] = r.setup_s;
  j["threads"] = r.threads;
  j["sub_sphere_steps_per_s"] = r.sub_sphere_steps_per_s;
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(r.state_hash));
  j["state_hash"] = hash;
  return j;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string timeseries_csv(const dem::ReposeTestResult& r) {
  std::string out =
      "t_s,phase,lifted_wall_z_mm,plate_contacts,contacts,ke_translation_j,ke_rotation_j,"
      "potential_j,max_speed_m_s\n";
  char line[256];
  for (const dem::TimeSample& s : r.series) {
    std::snprintf(line, sizeof line, "%.6f,%d,%.4f,%d,%d,%.9e,%.9e,%.9e,%.6e\n", s.t, s.phase,
                  s.wall_z * kMmPerM, s.plate_contacts, s.contacts, s.ke_trans, s.ke_rot, s.pe,
                  s.max_speed);
    out += line;
  }
  return out;
}

void write_timeseries_csv(const std::filesystem::path& path, const dem::ReposeTestResult& r) {
  write_text(path, timeseries_csv(r));
}

void write_dump(const std::filesystem::path& path, const dem::ReposeTestResult& r) {
  std::ofstream out(path);
  const dem::VtuPoints& p = r.points;
  out << "ITEM: TIMESTEP\n" << r.steps << "\nITEM: NUMBER OF ATOMS\n" << p.position.size()
      << "\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\nITEM: ATOMS id type mol radius x y z vx vy vz\n";
  char line[320];
  for (size_t k = 0; k < p.position.size(); ++k) {
    std::snprintf(line, sizeof line, "%zu %d %d %.9e %.9e %.9e %.9e %.6e %.6e %.6e\n", k + 1, p.species[k] + 1,
                  p.body[k] + 1, p.radius[k], p.position[k].x(), p.position[k].y(), p.position[k].z(),
                  p.velocity[k].x(), p.velocity[k].y(), p.velocity[k].z());
    out << line;
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string silhouette_csv(const dem::ReposeMeasurement& m) {
  std::string out = "view,s_mm,h_mm\n";
  char line[96];
  for (const auto* view : {&m.along_x, &m.along_y}) {
    const char* name = view == &m.along_x ? "x" : "y";
    for (size_t k = 0; k < view->s.size(); ++k) {
      std::snprintf(line, sizeof line, "%s,%.4f,%.4f\n", name, view->s[k] * kMmPerM, view->h[k] * kMmPerM);
      out += line;
    }
  }
  return out;
}

void write_silhouette_csv(const std::filesystem::path& path, const dem::ReposeMeasurement& m) {
  write_text(path, silhouette_csv(m));
}

json write_simulation_files(const std::filesystem::path& dir, const SimulateJob& job, const dem::ReposeTestResult& r) {
  const json result = repose_result_json(job, r);
  write_text(dir / "result.json", result.dump(2) + "\n");
  write_timeseries_csv(dir / "timeseries.csv", r);
  write_silhouette_csv(dir / "silhouette.csv", r.measurement);
  dem::write_vtu((dir / "final.vtu").string(), r.points);
  write_dump(dir / "final.dump", r);
  return result;
}

}  // namespace demcal::io
