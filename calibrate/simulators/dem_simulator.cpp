#include "calibrate/simulators/dem_simulator.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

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

namespace {

/// A number of a result document: null (a NaN when it was written) → NaN, absent → `fallback`.
double number_or(const json& r, const char* key, double fallback) {
  auto it = r.find(key);
  if (it == r.end()) return fallback;
  return it->is_number() ? it->get<double>() : std::numeric_limits<double>::quiet_NaN();
}

/// A view's angle: null (the box has no x view) or absent → the pile's angle.
double view_or(const json& r, const char* key, double angle) {
  auto it = r.find(key);
  return it != r.end() && it->is_number() ? it->get<double>() : angle;
}

}  // namespace

// Every observation, a fresh run's as a cached one's, is read from the run's result document:
// the numbers survive the text exactly (nlohmann writes the shortest decimal that reads back
// to the same double), so the executor that ran the task cannot change a bit of it.
Observation observation_from_result(const json& r) {
  Observation o;
  o.ok = true;
  o.angle = number_or(r, "angle_deg", 0.0);
  o.angle_x = view_or(r, "angle_x_deg", o.angle);
  o.angle_y = view_or(r, "angle_y_deg", o.angle);
  o.angle_xy = view_or(r, "angle_xy_deg", o.angle);
  o.pile_height = number_or(r, "pile_height_mm", 0.0);
  o.pile_diameter = number_or(r, "pile_diameter_mm", 0.0);
  o.settled = r.value("settled", false);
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

std::string DemSimulator::request_text(const EvalRequest& r) {
  json params = json::object(), effects = json::object();
  for (const auto& [k, v] : r.params) params[k] = v;
  for (const auto& [k, v] : r.effects) effects[k] = v;
  return json{{"experiment", r.experiment}, {"params", params}, {"replicate", r.replicate},
              {"effects", effects}, {"varied", r.varied}}
      .dump();
}

EvalRequest DemSimulator::request_from_text(const std::string& text) {
  const json j = json::parse(text);
  EvalRequest r;
  r.experiment = j.at("experiment").get<std::string>();
  for (auto it = j.at("params").begin(); it != j.at("params").end(); ++it) r.params[it.key()] = it.value().get<double>();
  r.replicate = j.at("replicate").get<int>();
  for (auto it = j.at("effects").begin(); it != j.at("effects").end(); ++it) r.effects[it.key()] = it.value().get<double>();
  r.varied = j.value("varied", std::string());
  return r;
}

EvalOutcome DemSimulator::run_task(const EvalTask& task, const std::function<void(const dem::Progress&)>& on_step) const {
  EvalOutcome out;
  try {
    const io::SimulateJob job = job_for(request_from_text(task.request));
    if (io::encode_simulate_job(job).dump() != task.key) {
      throw std::runtime_error("the job built here differs from the one the request was made for "
                               "(every MPI rank must read the same job file with the same demcal)");
    }
    dem::ReposeTestDef def = job.run_def();
    def.world.threads = settings_.threads;  // does not change the result (docs/architecture.md)
    const auto t0 = std::chrono::steady_clock::now();
    const dem::ReposeTestResult res = dem::run_repose_test(def, on_step, stop_);
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.result = io::repose_result_json(job, res).dump();
    if (task.want_files) {
      out.files = {{"timeseries.csv", io::timeseries_csv(res)}, {"silhouette.csv", io::silhouette_csv(res.measurement)}};
    }
    out.ok = true;
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& ex) {
    out.error = ex.what();
  }
  return out;
}

/// Looks a request up in the cache; `key` receives its cache key's text.
std::optional<Observation> DemSimulator::look_up(const EvalRequest& r, std::string& key) {
  ++requests_;
  key = key_text(r);
  if (!cache_) return std::nullopt;
  auto hit = cache_->find(key);
  if (!hit) return std::nullopt;
  Observation o = observation_from_result(json::parse(hit->result_json));
  o.cached = true;
  if (!settings_.runs_dir.empty()) o.artifact = (fs::path(settings_.runs_dir) / EvalCache::key_of(key)).string();
  return o;
}

/// The observation of a finished task; its files and cache entry (complete results only).
Observation DemSimulator::finish(const EvalRequest& r, const EvalTask& task, const EvalOutcome& done) {
  Observation o;
  if (!done.ok) {
    o.error = done.error;
    return o;
  }
  ++simulations_;
  const json result = json::parse(done.result);
  o = observation_from_result(result);
  o.wall_s = done.wall_s;
  if (!settings_.runs_dir.empty()) {
    const fs::path dir = fs::path(settings_.runs_dir) / EvalCache::key_of(task.key);
    fs::create_directories(dir);
    io::write_text(dir / "job.json", json::parse(task.key).dump(2) + "\n");
    io::write_text(dir / "result.json", result.dump(2) + "\n");
    for (const auto& [name, text] : done.files) io::write_text(dir / name, text);
    o.artifact = dir.string();
  }
  if (cache_) cache_->store(task.key, r.experiment, done.result, done.wall_s);
  return o;
}

std::vector<Observation> DemSimulator::evaluate(const std::vector<EvalRequest>& batch) {
  std::vector<Observation> out(batch.size());
  std::vector<EvalTask> tasks;
  std::vector<size_t> where;  // task → request
  for (size_t k = 0; k < batch.size(); ++k) {
    std::string key;
    try {
      if (auto hit = look_up(batch[k], key)) {
        out[k] = *hit;
        if (hooks_.on_result) hooks_.on_result(batch[k], out[k]);
        continue;
      }
    } catch (const std::exception& ex) {  // a request that names no job
      out[k].ok = false;
      out[k].error = ex.what();
      if (hooks_.on_result) hooks_.on_result(batch[k], out[k]);
      continue;
    }
    tasks.push_back({request_text(batch[k]), key, !settings_.runs_dir.empty()});
    where.push_back(k);
  }
  if (tasks.empty()) return out;
  ExecutorCalls calls;
  calls.run = [this](const EvalTask& t, const std::function<void(const dem::Progress&)>& step) { return run_task(t, step); };
  calls.on_step = hooks_.on_step;
  calls.done = [&](size_t i, const EvalOutcome& done) {
    const size_t k = where[i];
    try {
      out[k] = finish(batch[k], tasks[i], done);
    } catch (const std::exception& ex) {  // the files could not be written
      out[k] = {};
      out[k].error = ex.what();
    }
    if (hooks_.on_result) hooks_.on_result(batch[k], out[k]);
  };
  LocalPool pool(settings_.workers);
  (executor_ ? *executor_ : static_cast<Executor&>(pool)).run(tasks, calls);
  return out;
}

}  // namespace demcal::calib
