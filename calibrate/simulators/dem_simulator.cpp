#include "calibrate/simulators/dem_simulator.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "calibrate/effects/effect.h"
#include "calibrate/io/result_files.h"
#include "calibrate/io/simulate_job.h"
#include "dem/errors.h"

namespace demcal::calib {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const json& at(const json& j, const std::string& key, const std::string& field) {
  if (!j.is_object() || !j.contains(key)) throw InputError(field + "." + key, "is required to build a DEM job");
  return j[key];
}

json shape_json(const json& shapes, const std::string& shape_name) {
  const std::string f = "shapes." + shape_name;
  const json& s = at(shapes, shape_name, "shapes");
  const json& d = at(s, "dimensions_mm", f);
  if (shape_name == "horse_tooth") {
    return {{"type", "horse_tooth"}, {"H_mm", at(d, "H", f)}, {"W1_mm", at(d, "W1_upper_base", f)},
            {"W2_mm", at(d, "W2_lower_base", f)}, {"T_mm", at(d, "T_thickness", f)},
            {"n_spheres", s.value("sub_spheres_in_paper_model", 11)}};
  }
  if (shape_name == "spherical_cone") {
    return {{"type", "spherical_cone"}, {"D1_mm", at(d, "D1_upper", f)}, {"D2_mm", at(d, "D2_lower", f)},
            {"H_mm", at(d, "H_length", f)}, {"n_spheres", s.value("sub_spheres_in_paper_model", 3)}};
  }
  return {{"type", "sphere"}, {"diameter_mm", at(d, "D", f)}};
}

std::string shape_of(const std::string& code) {
  if (code == "HT") return "horse_tooth";
  if (code == "SC") return "spherical_cone";
  return "spherical";
}

}  // namespace

Observation observation_from_result(const json& r) {
  Observation o;
  o.ok = true;
  o.angle = r.value("angle_deg", 0.0);
  o.angle_x = r["angle_x_deg"].is_number() ? r["angle_x_deg"].get<double>() : o.angle;
  o.angle_y = r["angle_y_deg"].is_number() ? r["angle_y_deg"].get<double>() : o.angle;
  o.pile_height = r.value("pile_height_mm", 0.0);
  o.pile_diameter = r.value("pile_diameter_mm", 0.0);
  o.settled = r.value("settled", false);
  return o;
}

DemSimulator::DemSimulator(const MeasuredDataSet& data, DemSettings settings, EvalCache* cache,
                           const std::atomic<bool>* stop)
    : data_(data), settings_(std::move(settings)), cache_(cache), stop_(stop) {}

json DemSimulator::job_for(const EvalRequest& r) const {
  const Experiment& e = data_.experiment(r.experiment);
  const json& raw = data_.raw;
  const json& containers = at(raw, "containers", "");
  const json& cont = at(containers, e.container, "containers");
  const json& inter = at(raw, "interactions", "");
  const json& mats = at(raw, "materials", "");
  json job;
  job["kind"] = "simulate";
  job["name"] = e.id + " replicate " + std::to_string(r.replicate);
  job["seed"] = settings_.base_seed + static_cast<std::uint64_t>(r.replicate);
  json materials = json::object();
  for (auto it = mats.begin(); it != mats.end(); ++it) {
    materials[it.key()] = {{"shear_modulus_pa", at(it.value(), "shear_modulus_pa", "materials." + it.key())},
                           {"poisson", at(it.value(), "poisson", "materials." + it.key())},
                           {"density_kg_m3", at(it.value(), "density_kg_m3", "materials." + it.key())}};
  }
  job["materials"] = materials;
  json species = json::object(), composition = json::object();
  for (const auto& [code, count] : e.composition) {
    const std::string shape = shape_of(code);
    species[code] = {{"material", "maize"},
                     {"shape", shape_json(at(raw, "shapes", ""), shape)},
                     {"volume_std_fraction", at(at(raw, "shapes", ""), shape, "shapes").value("volume_std_fraction", 0.0)}};
    composition[code] = std::max(1, static_cast<int>(std::lround(count * settings_.count_scale)));
  }
  job["species"] = species;
  job["composition"] = composition;
  const json& mm = at(inter, "maize-maize", "interactions");
  json pairs = json::array();
  for (auto a = e.composition.begin(); a != e.composition.end(); ++a) {
    for (auto b = a; b != e.composition.end(); ++b) {
      const std::string name = canonical_pair(a->first, b->first);
      auto it = r.params.find(name);
      if (it == r.params.end()) throw InputError("params." + name, "the rolling table lacks this pair");
      pairs.push_back({{"between", {a->first, b->first}},
                       {"restitution", at(mm, "restitution", "interactions.maize-maize")},
                       {"static_friction", at(mm, "static_friction", "interactions.maize-maize")},
                       {"rolling_friction", it->second}});
    }
  }
  const std::string wall_material = at(cont, "material", "containers." + e.container);
  const json& mw = at(inter, "maize-" + wall_material, "interactions");
  json walls = json::array();
  for (const auto& [code, count] : e.composition) {
    walls.push_back({{"species", code},
                     {"material", wall_material},
                     {"restitution", at(mw, "restitution", "interactions")},
                     {"static_friction", at(mw, "static_friction", "interactions")},
                     {"rolling_friction", at(mw, "rolling_friction", "interactions")}});
  }
  job["interactions"] = {{"rolling_model", settings_.rolling_model}, {"lever_arm", settings_.lever_arm},
                         {"pairs", pairs}, {"walls", walls}};
  const double lift = containers.value("lift_speed_mm_s", 20.0);
  if (cont.contains("inner_diameter_mm")) {
    job["scenario"] = "cylinder_lift";
    job["container"] = {{"type", "cylinder"}, {"material", wall_material}, {"plate_material", wall_material},
                        {"inner_diameter_mm", cont["inner_diameter_mm"]}, {"height_mm", cont["height_mm"]},
                        {"lift_speed_mm_s", lift}};
  } else {
    job["scenario"] = "box_baffle";
    job["container"] = {{"type", "box"}, {"material", wall_material}, {"plate_material", wall_material},
                        {"length_mm", at(cont, "length_mm", "containers")}, {"width_mm", at(cont, "width_mm", "containers")},
                        {"height_mm", at(cont, "height_mm", "containers")}, {"lift_speed_mm_s", lift}};
  }
  job["time"] = {{"rayleigh_fraction", settings_.rayleigh_fraction},
                 {"stiffness_scale", settings_.stiffness_scale},
                 {"max_s", settings_.max_s}};
  for (const auto& [name, value] : r.effects) find_effect(raw, name, "effects").apply(job, value);
  return job;
}

Observation DemSimulator::run_one(const EvalRequest& r) {
  Observation o = simulate_or_look_up(r);
  if (hooks_.on_result) hooks_.on_result(r, o);
  return o;
}

Observation DemSimulator::simulate_or_look_up(const EvalRequest& r) {
  ++requests_;
  const json job = job_for(r);
  const std::string text = job.dump();
  if (cache_) {
    if (auto hit = cache_->find(text)) {
      Observation o = observation_from_result(json::parse(hit->result_json));
      o.cached = true;
      if (!settings_.runs_dir.empty()) o.artifact = (fs::path(settings_.runs_dir) / EvalCache::key_of(text)).string();
      return o;
    }
  }
  io::SimulateJob sj = io::parse_simulate_job(job);
  sj.def.world.threads = settings_.threads;  // does not change the result (docs/architecture.md)
  const auto t0 = std::chrono::steady_clock::now();
  const dem::ReposeTestResult res = dem::run_repose_test(sj.def, hooks_.on_step, stop_);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++simulations_;
  const json result = io::repose_result_json(sj, res);
  Observation o = observation_from_result(result);
  o.wall_s = wall;
  if (!settings_.runs_dir.empty()) {
    const fs::path dir = fs::path(settings_.runs_dir) / EvalCache::key_of(text);
    fs::create_directories(dir);
    io::write_text(dir / "job.json", job.dump(2) + "\n");
    io::write_text(dir / "result.json", result.dump(2) + "\n");
    io::write_timeseries_csv(dir / "timeseries.csv", res);
    io::write_silhouette_csv(dir / "silhouette.csv", res.measurement);
    o.artifact = dir.string();
  }
  if (cache_) cache_->store(text, r.experiment, result.dump(), wall);
  return o;
}

std::vector<Observation> DemSimulator::evaluate(const std::vector<EvalRequest>& batch) {
  std::vector<Observation> out(batch.size());
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    while (true) {
      const size_t k = next++;
      if (k >= batch.size()) return;
      try {
        out[k] = run_one(batch[k]);
      } catch (const Cancelled&) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        failure = std::current_exception();
        next = batch.size();
      } catch (const std::exception& ex) {
        out[k].ok = false;
        out[k].error = ex.what();
      }
    }
  };
  const int n = std::max(1, std::min<int>(settings_.workers, static_cast<int>(batch.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return out;
}

}  // namespace demcal::calib
