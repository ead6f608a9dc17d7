#include "calibrate/simulators/dem_simulator.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "calibrate/data/protocol.h"
#include "calibrate/effects/effect.h"
#include "calibrate/io/result_files.h"
#include "calibrate/io/simulate_job.h"
#include "dem/contact/table.h"
#include "dem/errors.h"

namespace demcal::calib {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kMm = 1e-3;  // m per mm

const json& at(const json& j, const std::string& key, const std::string& field) {
  if (!j.is_object() || !j.contains(key)) throw InputError(field + "." + key, "is required to build a DEM job");
  return j[key];
}

double number_at(const json& j, const std::string& key, const std::string& field) {
  const json& v = at(j, key, field);
  if (!v.is_number()) throw InputError(field + "." + key, "must be a number to build a DEM job");
  return v.get<double>();
}

/// The template of a species from its `shapes` entry, by the builder the entry names
/// (Species::builder; its dimension keys are the builder's).
io::ShapeSpec shape_spec(const json& shapes, const Species& species) {
  const std::string f = "shapes." + species.shape;
  const json& s = at(shapes, species.shape, "shapes");
  const json& d = at(s, "dimensions_mm", f);
  io::ShapeSpec spec;
  spec.type = species.builder;
  if (species.builder == "horse_tooth") {
    spec.horse_tooth = {number_at(d, "H", f) * kMm, number_at(d, "W1_upper_base", f) * kMm,
                        number_at(d, "W2_lower_base", f) * kMm, number_at(d, "T_thickness", f) * kMm};
    spec.n_spheres = s.value("sub_spheres_in_paper_model", 11);
  } else if (species.builder == "spherical_cone") {
    spec.spherical_cone = {number_at(d, "D1_upper", f) * kMm, number_at(d, "D2_lower", f) * kMm,
                           number_at(d, "H_length", f) * kMm};
    spec.n_spheres = s.value("sub_spheres_in_paper_model", 3);
  } else if (species.builder == "sphere") {
    spec.diameter = number_at(d, "D", f) * kMm;
  } else {
    throw InputError(f + ".template", "must be sphere, horse_tooth or spherical_cone to build a DEM job");
  }
  return spec;
}

/// Restitution, sliding and rolling friction of one interaction of the data set.
dem::InteractionDef declared_interaction(const json& inter, const std::string& key, bool with_rolling,
                                         const std::string& rolling_model) {
  const json& e = at(inter, key, "interactions");
  const std::string f = "interactions." + key;
  dem::InteractionDef d;
  d.set_model(dem::Kind::kRolling, rolling_model);
  d.set("damping.restitution", number_at(e, "restitution", f));
  d.set("tangential.mu_s", number_at(e, "static_friction", f));
  if (with_rolling) d.set("rolling.mu_r", number_at(e, "rolling_friction", f));
  return d;
}

/// The simulate job of one experiment of the data set, without its rolling table.
io::SimulateJob experiment_job(const MeasuredDataSet& data, const Experiment& e, const DemSettings& st) {
  const json& raw = data.raw;
  const json& containers = at(raw, "containers", "");
  const json& cont = at(containers, e.container, "containers");
  const json& inter = at(raw, "interactions", "");
  const json& mats = at(raw, "materials", "");
  const json& shapes = at(raw, "shapes", "");
  io::SimulateJob job = io::simulate_job_defaults();
  dem::ReposeTestDef& def = job.def;
  for (auto it = mats.begin(); it != mats.end(); ++it) {
    const std::string f = "materials." + it.key();
    dem::MaterialDef m;
    m.name = it.key();
    m.shear_modulus = number_at(it.value(), "shear_modulus_pa", f);
    m.poisson = number_at(it.value(), "poisson", f);
    m.density = number_at(it.value(), "density_kg_m3", f);
    def.world.materials.push_back(m);
  }
  auto material = [&](const std::string& name, const std::string& field) {
    for (size_t m = 0; m < def.world.materials.size(); ++m) {
      if (def.world.materials[m].name == name) return static_cast<int>(m);
    }
    throw InputError(field, "names no material of the data set ('" + name + "')");
  };
  std::vector<const Species*> species;
  for (const auto& [code, count] : e.composition) {
    const Species& spc = data.species_by_code(code);
    if (spc.material.empty()) {
      throw InputError("shapes." + spc.shape + ".material",
                       "is required to build a DEM job (the data set has no single self-interaction '<m>-<m>')");
    }
    io::SpeciesSpec sp;
    sp.name = code;
    sp.material = material(spc.material, "shapes." + spc.shape + ".material");
    sp.shape = shape_spec(shapes, spc);
    sp.volume_std_fraction = at(shapes, spc.shape, "shapes").value("volume_std_fraction", 0.0);
    sp.count = std::max(1, static_cast<int>(std::lround(count * st.count_scale)));
    def.world.species.push_back({sp.name, sp.material});
    job.species.push_back(std::move(sp));
    species.push_back(&spc);
  }
  const std::string wall_material = at(cont, "material", "containers." + e.container).get<std::string>();
  const int wm = material(wall_material, "containers." + e.container + ".material");
  const int ns = static_cast<int>(job.species.size());
  def.world.interactions.resize(ns, static_cast<int>(def.world.materials.size()));
  for (int a = 0; a < ns; ++a) {
    const std::string& ma = species[static_cast<size_t>(a)]->material;
    for (int b = a; b < ns; ++b) {
      const std::string& mb = species[static_cast<size_t>(b)]->material;
      def.world.interactions.set_pair(a, b, declared_interaction(inter, interaction_key(inter, ma, mb), false, st.rolling_model));
    }
    def.world.interactions.set_wall(a, wm, declared_interaction(inter, interaction_key(inter, ma, wall_material), true,
                                                                st.rolling_model));
  }
  def.world.lever_arm = io::parse_lever_arm(st.lever_arm, "dem.lever_arm");
  def.container_material = def.plate_material = wm;
  if (cont.contains("inner_diameter_mm")) {
    job.scenario = "cylinder_lift";
    def.container = dem::ContainerKind::kCylinder;
    def.tube_inner_diameter = number_at(cont, "inner_diameter_mm", "containers." + e.container) * kMm;
    def.tube_height = number_at(cont, "height_mm", "containers." + e.container) * kMm;
  } else {
    job.scenario = "box_baffle";
    def.container = dem::ContainerKind::kBox;
    const std::string f = "containers." + e.container;
    def.box_size = dem::Vec3(number_at(cont, "length_mm", f) * kMm, number_at(cont, "width_mm", f) * kMm,
                             number_at(cont, "height_mm", f) * kMm);
  }
  apply_protocol(read_protocol(containers, e.container), def);
  def.world.rayleigh_fraction = st.rayleigh_fraction;
  job.stiffness_scale = st.stiffness_scale;
  def.max_time_s = st.max_s;
  io::check_simulate_job(job);
  return job;
}

}  // namespace

Observation observation_from_result(const json& r) {
  Observation o;
  o.ok = true;
  o.angle = r.value("angle_deg", 0.0);
  o.angle_x = r["angle_x_deg"].is_number() ? r["angle_x_deg"].get<double>() : o.angle;
  o.angle_y = r["angle_y_deg"].is_number() ? r["angle_y_deg"].get<double>() : o.angle;
  o.angle_xy = r["angle_xy_deg"].is_number() ? r["angle_xy_deg"].get<double>() : o.angle;
  o.pile_height = r.value("pile_height_mm", 0.0);
  o.pile_diameter = r.value("pile_diameter_mm", 0.0);
  o.settled = r.value("settled", false);
  return o;
}

Observation observation_of(const dem::ReposeTestResult& r) {
  Observation o;
  o.ok = true;
  const dem::ReposeMeasurement& m = r.measurement;
  if (r.box) {  // the slope left in the box, seen along y (io::repose_result_json)
    o.angle = o.angle_xy = o.angle_x = o.angle_y = r.box_slope.angle * dem::kDegPerRad;
  } else {
    o.angle = m.angle * dem::kDegPerRad;
    o.angle_xy = m.angle_xy * dem::kDegPerRad;
    o.angle_x = m.angle_x * dem::kDegPerRad;
    o.angle_y = m.angle_y * dem::kDegPerRad;
  }
  // The same arithmetic as io::repose_result_json (a cached result must equal a fresh one).
  constexpr double kMmPerM = 1e3;
  o.pile_height = m.height * kMmPerM;
  o.pile_diameter = m.base_diameter * kMmPerM;
  o.settled = r.settled;
  return o;
}

DemSimulator::DemSimulator(const MeasuredDataSet& data, DemSettings settings, EvalCache* cache,
                           const std::atomic<bool>* stop)
    : data_(data), settings_(std::move(settings)), cache_(cache), stop_(stop) {
  io::model_index_or_throw(dem::Kind::kRolling, settings_.rolling_model, "dem.rolling_model");
  for (const Experiment& e : data_.experiments) base_.emplace(e.id, experiment_job(data_, e, settings_));
  effects_ = effects_for(data_.raw, settings_.rolling_model, settings_.stiffness_scale);
}

json DemSimulator::protocols() const {
  json out = json::object();
  const json containers = data_.raw.value("containers", json::object());
  for (const Experiment& e : data_.experiments) {
    if (out.contains(e.container)) continue;
    out[e.container] = describe_protocol(read_protocol(containers, e.container), base_.at(e.id).def);
  }
  return out;
}

io::SimulateJob DemSimulator::job_for(const EvalRequest& r) const {
  auto it = base_.find(r.experiment);
  if (it == base_.end()) throw InputError("experiment", "no experiment '" + r.experiment + "' in the data set");
  io::SimulateJob job = it->second;
  job.name = r.experiment + " replicate " + std::to_string(r.replicate);
  job.def.seed = settings_.base_seed + static_cast<std::uint64_t>(r.replicate);
  const Experiment& e = data_.experiment(r.experiment);
  for (auto a = e.composition.begin(); a != e.composition.end(); ++a) {
    for (auto b = a; b != e.composition.end(); ++b) {
      const std::string name = data_.canonical_pair(a->first, b->first);
      auto p = r.params.find(name);
      if (p == r.params.end()) throw InputError("params." + name, "the rolling table lacks this pair");
      io::set_parameter(job, "interactions." + a->first + "-" + b->first + ".rolling.mu_r", p->second);
    }
  }
  for (const auto& [name, value] : r.effects) {
    if (io::is_parameter_path(name)) {  // a parameter of the contact table, not a registry effect
      io::set_parameter(job, name, value);
      continue;
    }
    const Effect* found = nullptr;
    for (const Effect& eff : effects_) found = eff.name == name ? &eff : found;
    if (!found) throw InputError("effects", "unknown effect '" + name + "'");
    found->apply(job, value);
  }
  return job;
}

std::string DemSimulator::key_text(const EvalRequest& r) const { return io::encode_simulate_job(job_for(r)).dump(); }

Observation DemSimulator::run_one(const EvalRequest& r) {
  Observation o = simulate_or_look_up(r);
  if (hooks_.on_result) hooks_.on_result(r, o);
  return o;
}

Observation DemSimulator::simulate_or_look_up(const EvalRequest& r) {
  ++requests_;
  const io::SimulateJob job = job_for(r);
  const std::string text = io::encode_simulate_job(job).dump();  // the cache key's text
  if (cache_) {
    if (auto hit = cache_->find(text)) {
      Observation o = observation_from_result(json::parse(hit->result_json));
      o.cached = true;
      if (!settings_.runs_dir.empty()) o.artifact = (fs::path(settings_.runs_dir) / EvalCache::key_of(text)).string();
      return o;
    }
  }
  dem::ReposeTestDef def = job.run_def();
  def.world.threads = settings_.threads;  // does not change the result (docs/architecture.md)
  const auto t0 = std::chrono::steady_clock::now();
  const dem::ReposeTestResult res = dem::run_repose_test(def, hooks_.on_step, stop_);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++simulations_;
  Observation o = observation_of(res);
  o.wall_s = wall;
  if (cache_ || !settings_.runs_dir.empty()) {
    const json result = io::repose_result_json(job, res);  // the files and the cache: the edge
    if (!settings_.runs_dir.empty()) {
      const fs::path dir = fs::path(settings_.runs_dir) / EvalCache::key_of(text);
      fs::create_directories(dir);
      io::write_text(dir / "job.json", io::encode_simulate_job(job).dump(2) + "\n");
      io::write_text(dir / "result.json", result.dump(2) + "\n");
      io::write_timeseries_csv(dir / "timeseries.csv", res);
      io::write_silhouette_csv(dir / "silhouette.csv", res.measurement);
      o.artifact = dir.string();
    }
    if (cache_) cache_->store(text, r.experiment, result.dump(), wall);
  }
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
