#include "calibrate/io/calibrate_job.h"

#include "calibrate/io/json_reader.h"
#include "calibrate/io/simulate_job.h"

namespace demcal::io {

namespace {

calib::Bounds parse_bounds(const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) {
    throw InputError(field, "must be [lo, hi]");
  }
  calib::Bounds b{j[0].get<double>(), j[1].get<double>()};
  if (!(b.lo >= 0 && b.hi > b.lo && b.hi <= 10)) throw InputError(field, "needs 0 <= lo < hi <= 10");
  return b;
}

}  // namespace

CalibrateJob parse_calibrate_job(const json& doc, const std::string& base_dir) {
  JsonReader top(doc, "");
  CalibrateJob job;
  const std::string kind = top.string("kind", "calibrate");
  if (kind != "calibrate") throw InputError("kind", "must be 'calibrate' for demcal calibrate (got '" + kind + "')");
  job.name = top.string("name", "");
  if (top.has("data") && doc["data"].is_object()) {
    job.data_inline = top.object("data");  // the data set itself (the service accepts it inline)
  } else {
    job.data_path = resolve_path(top.string("data"), base_dir);
  }
  job.simulator = top.string("simulator", "dem");
  if (job.simulator != "dem" && job.simulator != "replay") {
    throw InputError("simulator", "must be dem or replay (got '" + job.simulator + "')");
  }
  calib::CalibrationSettings& s = job.settings;
  s.method = top.string("method", "detailed");
  if (s.method != "detailed" && s.method != "unified" && s.method != "joint") {
    throw InputError("method", "must be detailed, unified or joint (got '" + s.method + "')");
  }
  const std::int64_t reps = top.integer("replicates", 2);
  if (reps < 1 || reps > 64) throw InputError("replicates", "must be a whole number in [1, 64]");
  s.replicates = static_cast<int>(reps);
  s.confidence = top.in_range("confidence", top.number("confidence", 0.95), 0.5, 0.999);
  s.observable = top.string("observable", "angle");
  if (s.observable != "angle" && s.observable != "angle_xy" && s.observable != "angle_x" && s.observable != "angle_y") {
    throw InputError("observable", "must be angle, angle_xy, angle_x or angle_y");
  }
  s.sim_std_floor = top.positive("sim_std_floor_deg", top.number("sim_std_floor_deg", 0.1));
  s.interval_tolerance = top.number("interval_tolerance", 0.0);
  if (!(s.interval_tolerance >= 0)) throw InputError("interval_tolerance", "must be >= 0 (0 = a fixed design)");
  const std::int64_t max_reps = top.integer("max_replicates", std::max<std::int64_t>(8, reps));
  if (max_reps < reps || max_reps > 64) throw InputError("max_replicates", "must be a whole number in [replicates, 64]");
  s.max_replicates = static_cast<int>(max_reps);
  const std::string confirm = top.string("confirm", "determined");
  if (confirm != "determined" && confirm != "always") throw InputError("confirm", "must be determined or always");
  s.confirm_always = confirm == "always";

  if (const json* sol = top.optional_value("solver")) {
    JsonReader r(*sol, "solver");
    s.solver = r.string("name", "surrogate");
    if (s.solver != "surrogate" && s.solver != "nlopt") throw InputError("solver.name", "must be surrogate or nlopt");
    s.fit = r.string("fit", "linear");
    if (s.fit != "linear" && s.fit != "quadratic" && s.fit != "gp") {
      throw InputError("solver.fit", "must be linear, quadratic or gp");
    }
    if (const json* sw = r.optional_value("sweep")) {
      if (!sw->is_array()) throw InputError("solver.sweep", "must be an array of coefficients");
      for (size_t k = 0; k < sw->size(); ++k) {
        if (!(*sw)[k].is_number()) throw InputError("solver.sweep[" + std::to_string(k) + "]", "must be a number");
        s.sweep.push_back((*sw)[k].get<double>());
      }
      if (!s.sweep.empty() && s.sweep.size() < 2) throw InputError("solver.sweep", "needs at least 2 points");
    }
    if (const json* sws = r.optional_value("sweeps")) {
      if (!sws->is_object()) throw InputError("solver.sweeps", "must map pairs (or \"all\") to coefficient lists");
      for (auto it = sws->begin(); it != sws->end(); ++it) {
        const std::string f = "solver.sweeps." + it.key();
        std::string key = it.key();
        if (key != "all") {
          const auto dash = key.find('-');
          if (dash == std::string::npos) throw InputError(f, "must name a pair like HT-S, or all");
          key = calib::canonical_pair(key.substr(0, dash), key.substr(dash + 1));
        }
        if (!it.value().is_array() || it.value().size() < 2) throw InputError(f, "needs at least 2 coefficients");
        for (size_t k = 0; k < it.value().size(); ++k) {
          if (!it.value()[k].is_number()) throw InputError(f + "[" + std::to_string(k) + "]", "must be a number");
          s.sweeps[key].push_back(it.value()[k].get<double>());
        }
      }
    }
    s.algorithm = r.string("algorithm", "LN_BOBYQA");
    const std::int64_t me = r.integer("max_evaluations", 12);
    if (me < 3 || me > 1000) throw InputError("solver.max_evaluations", "must be in [3, 1000]");
    s.max_evaluations = static_cast<int>(me);
    r.finish();
  }
  if (const json* b = top.optional_value("bounds")) {
    JsonReader r(*b, "bounds");
    for (auto it = b->begin(); it != b->end(); ++it) {
      r.optional_value(it.key());
      const calib::Bounds bb = parse_bounds(it.value(), "bounds." + it.key());
      if (it.key() == "default") {
        s.default_bounds = bb;
      } else if (it.key() == "all") {
        s.bounds["all"] = bb;
      } else {
        const auto dash = it.key().find('-');
        if (dash == std::string::npos) throw InputError("bounds." + it.key(), "must name a pair like HT-S, or default/all");
        s.bounds[calib::canonical_pair(it.key().substr(0, dash), it.key().substr(dash + 1))] = bb;
      }
    }
    r.finish();
  }
  if (const json* f = top.optional_value("fixed")) {
    JsonReader r(*f, "fixed");
    for (auto it = f->begin(); it != f->end(); ++it) {
      r.optional_value(it.key());
      if (!it.value().is_number()) throw InputError("fixed." + it.key(), "must be a number");
      const auto dash = it.key().find('-');
      if (dash == std::string::npos) throw InputError("fixed." + it.key(), "must name a pair like HT-S");
      s.fixed[calib::canonical_pair(it.key().substr(0, dash), it.key().substr(dash + 1))] = it.value().get<double>();
    }
    r.finish();
  }
  if (const json* v = top.optional_value("validate")) {
    if (!v->is_array()) throw InputError("validate", "must be an array of experiment ids");
    for (size_t k = 0; k < v->size(); ++k) {
      if (!(*v)[k].is_string()) throw InputError("validate[" + std::to_string(k) + "]", "must be an experiment id");
      s.validate.push_back((*v)[k].get<std::string>());
    }
  }
  if (const json* d = top.optional_value("dem")) job.dem = parse_dem_settings(*d);
  if (const json* f = top.optional_value("fidelity")) {
    JsonReader r(*f, "fidelity");
    calib::FidelitySettings& fs = s.fidelity;
    fs.stiffness_scale = r.in_range("stiffness_scale", r.number("stiffness_scale"), 1e-6, 1.0);
    if (!(fs.stiffness_scale < job.dem.stiffness_scale))
      throw InputError("fidelity.stiffness_scale", "must be below dem.stiffness_scale (" +
                                                       std::to_string(job.dem.stiffness_scale) + "): the cheap runs are the softer ones");
    const std::int64_t rr = r.integer("reference_replicates", reps);
    if (rr < 1 || rr > reps) throw InputError("fidelity.reference_replicates", "must be a whole number in [1, replicates]");
    fs.reference_replicates = static_cast<int>(rr);
    r.finish();
    if (job.simulator != "dem") throw InputError("fidelity", "needs the dem simulator");
    if (s.solver != "surrogate") throw InputError("fidelity", "needs the surrogate solver");
    if (s.method == "joint") throw InputError("fidelity", "applies to the detailed and unified methods, not joint");
  }
  job.cache_path = top.string("cache", "");  // relative to the working directory, like --out
  top.finish();
  return job;
}

calib::DemSettings parse_dem_settings(const json& d) {
  JsonReader r(d, "dem");
  calib::DemSettings ds;
  ds.stiffness_scale = r.in_range("stiffness_scale", r.number("stiffness_scale", 0.01), 1e-6, 1.0);
  ds.count_scale = r.in_range("count_scale", r.number("count_scale", 1.0), 0.01, 1.0);
  ds.rayleigh_fraction = r.in_range("rayleigh_fraction", r.number("rayleigh_fraction", 0.2), 1e-4, 1.0);
  ds.max_s = r.positive("max_s", r.number("max_s", 10.0));
  const std::int64_t seed = r.integer("seed", 1);
  if (seed < 0) throw InputError("dem.seed", "must be >= 0");
  ds.base_seed = static_cast<std::uint64_t>(seed);
  ds.rolling_model = r.string("rolling_model", "cdt");
  io::model_index_or_throw(dem::Kind::kRolling, ds.rolling_model, "dem.rolling_model");
  io::parse_lever_arm(ds.lever_arm, "dem.lever_arm");
  ds.lever_arm = r.string("lever_arm", "centre_of_mass");
  const std::int64_t w = r.integer("workers", 1);
  if (w < 1 || w > 256) throw InputError("dem.workers", "must be in [1, 256]");
  ds.workers = static_cast<int>(w);
  const std::int64_t th = r.integer("threads", 1);
  if (th < 1 || th > 256) throw InputError("dem.threads", "must be in [1, 256]");
  ds.threads = static_cast<int>(th);
  r.finish();
  return ds;
}

calib::MeasuredDataSet load_job_data(const CalibrateJob& job) {
  calib::MeasuredDataSet data = job.data_path.empty() ? calib::parse_measured_data(job.data_inline, "data")
                                                      : calib::load_measured_data(job.data_path);
  for (const std::string& id : job.settings.validate) data.experiment(id);
  return data;
}

}  // namespace demcal::io
