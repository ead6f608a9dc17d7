#include "calibrate/diagnose/diagnose_job.h"

#include <fstream>

#include "calibrate/effects/effect.h"
#include "calibrate/io/calibrate_job.h"
#include "calibrate/io/json_reader.h"
#include "dem/errors.h"

namespace demcal::io {

using nlohmann::json;

namespace {

std::vector<std::string> strings(const json& j, const std::string& field) {
  if (!j.is_array()) throw InputError(field, "must be an array of strings");
  std::vector<std::string> out;
  for (size_t k = 0; k < j.size(); ++k) {
    if (!j[k].is_string()) throw InputError(field + "[" + std::to_string(k) + "]", "must be a string");
    out.push_back(j[k].get<std::string>());
  }
  return out;
}

json read_json_file(const std::string& path, const std::string& field) {
  std::ifstream in(path);
  if (!in) throw InputError(field, "cannot open '" + path + "'");
  json doc = json::parse(in, nullptr, false);
  if (doc.is_discarded()) throw InputError(field, "'" + path + "' is not valid JSON");
  return doc;
}

}  // namespace

DiagnoseJob parse_diagnose_job(const json& doc, const std::string& base_dir) {
  JsonReader top(doc, "");
  DiagnoseJob job;
  const std::string kind = top.string("kind", "diagnose");
  if (kind != "diagnose") throw InputError("kind", "must be 'diagnose' (got '" + kind + "')");
  job.name = top.string("name", "");
  if (top.has("data") && doc["data"].is_object()) {
    job.data_inline = top.object("data");
  } else {
    job.data_path = resolve_path(top.string("data"), base_dir);
  }
  calib::DiagnoseSettings& s = job.settings;
  if (const json* d = top.optional_value("declared")) {
    JsonReader r(*d, "declared");
    s.start = r.in_range("start", r.number("start", 0.05), 0.0, 10.0);
    if (const json* b = r.optional_value("bounds")) {
      if (!b->is_array() || b->size() != 2 || !(*b)[0].is_number() || !(*b)[1].is_number()) {
        throw InputError("declared.bounds", "must be [lo, hi]");
      }
      s.bounds = {(*b)[0].get<double>(), (*b)[1].get<double>()};
      if (!(s.bounds.lo >= 0 && s.bounds.hi > s.bounds.lo)) throw InputError("declared.bounds", "needs 0 <= lo < hi");
    }
    s.step = r.positive("step", r.number("step", 0.04));
    s.declared = r.string("model", "unified");
    if (s.declared != "unified" && s.declared != "detailed") {
      throw InputError("declared.model", "must be unified (one coefficient for every pair) or detailed (one per pair "
                                         "the fitted experiments constrain)");
    }
    r.finish();
  }
  if (const json* f = top.optional_value("fitted")) s.fitted = strings(*f, "fitted");
  if (const json* h = top.optional_value("held_out")) s.held_out = strings(*h, "held_out");
  if (const json* o = top.optional_value("observables")) {
    s.observables = strings(*o, "observables");
    for (size_t k = 0; k < s.observables.size(); ++k) {
      const std::string& v = s.observables[k];
      if (v != "angle" && v != "angle_x" && v != "angle_y" && v != "pile_height" && v != "pile_diameter") {
        throw InputError("observables[" + std::to_string(k) + "]",
                         "must be angle, angle_x, angle_y, pile_height or pile_diameter");
      }
    }
  }
  if (const json* c = top.optional_value("candidates")) s.candidates = strings(*c, "candidates");
  const std::int64_t reps = top.integer("replicates", 2);
  if (reps < 2 || reps > 64) throw InputError("replicates", "must be a whole number in [2, 64]");
  s.replicates = static_cast<int>(reps);
  s.significance = top.in_range("significance", top.number("significance", 0.05), 1e-6, 0.5);
  s.confidence = top.in_range("confidence", top.number("confidence", 0.95), 0.5, 0.999);
  s.min_delta_bic = top.in_range("min_delta_bic", top.number("min_delta_bic", 2.0), 0.0, 100.0);
  const std::int64_t it = top.integer("max_iterations", 3);
  if (it < 1 || it > 20) throw InputError("max_iterations", "must be in [1, 20]");
  s.max_iterations = static_cast<int>(it);
  if (const json* d = top.optional_value("dem")) job.dem = parse_dem_settings(*d);
  s.rolling_model = job.dem.rolling_model;
  s.stiffness_scale = job.dem.stiffness_scale;
  if (job.dem.count_scale < 1.0) {
    for (const std::string& o : s.observables) {
      if (o == "pile_height" || o == "pile_diameter") {
        throw InputError("observables", "pile_height and pile_diameter need dem.count_scale = 1: the size of a pile "
                                        "scales with its seed count (list only angles for a reduced profile)");
      }
    }
  }
  job.cache_path = top.string("cache", "");
  top.finish();
  return job;
}

calib::MeasuredDataSet load_diagnose_data(const DiagnoseJob& job) {
  calib::MeasuredDataSet data = job.data_path.empty() ? calib::parse_measured_data(job.data_inline, "data")
                                                      : calib::load_measured_data(job.data_path);
  for (size_t k = 0; k < job.settings.fitted.size(); ++k) data.experiment(job.settings.fitted[k]);
  for (size_t k = 0; k < job.settings.held_out.size(); ++k) data.experiment(job.settings.held_out[k]);
  for (size_t k = 0; k < job.settings.candidates.size(); ++k) {
    calib::find_effect(data.raw, job.settings.candidates[k], "candidates[" + std::to_string(k) + "]",
                       job.settings.rolling_model, job.settings.stiffness_scale);
  }
  return data;
}

SynthJob parse_synth_job(const json& doc, const std::string& base_dir) {
  JsonReader top(doc, "");
  SynthJob job;
  const std::string kind = top.string("kind", "synth");
  if (kind != "synth") throw InputError("kind", "must be 'synth' (got '" + kind + "')");
  job.name = top.string("name", "");
  job.base = read_json_file(resolve_path(top.string("base"), base_dir), "base");
  if (const json* c = top.optional_value("containers")) {
    if (!c->is_object()) throw InputError("containers", "must map container ids to containers");
    for (auto it = c->begin(); it != c->end(); ++it) job.base["containers"][it.key()] = it.value();
  }
  job.experiments = top.array("experiments");
  if (job.experiments.empty()) throw InputError("experiments", "must list at least one experiment");
  job.rolling_friction = top.in_range("rolling_friction", top.number("rolling_friction"), 0.0, 10.0);
  if (const json* h = top.optional_value("hidden"); h && !h->is_null()) {
    JsonReader r(*h, "hidden");
    job.hidden_effect = r.string("effect");
    job.hidden_value = r.number("value", 1.0);
    r.finish();
  }
  if (const json* n = top.optional_value("noise")) {
    JsonReader r(*n, "noise");
    for (const char* k : {"angle", "pile_height", "pile_diameter"}) {
      job.noise[k] = r.in_range(k, r.number(k, 0.0), 0.0, 100.0);
    }
    r.finish();
  }
  const std::int64_t reps = top.integer("replicates", 4);
  if (reps < 2 || reps > 64) throw InputError("replicates", "must be a whole number in [2, 64]");
  job.replicates = static_cast<int>(reps);
  const std::int64_t seed = top.integer("noise_seed", 1);
  if (seed < 0) throw InputError("noise_seed", "must be >= 0");
  job.noise_seed = static_cast<std::uint64_t>(seed);
  if (const json* d = top.optional_value("dem")) job.dem = parse_dem_settings(*d);
  job.cache_path = top.string("cache", "");
  top.finish();
  // Check the skeleton as a data set, and the hidden effect against it, before any run.
  const json skeleton = synth_skeleton(job);
  calib::parse_measured_data(skeleton, "synth");
  if (!job.hidden_effect.empty()) {
    const calib::Effect e =
        calib::find_effect(skeleton, job.hidden_effect, "hidden.effect", job.dem.rolling_model, job.dem.stiffness_scale);
    if (!e.is_switch() && (job.hidden_value < e.lo || job.hidden_value > e.hi)) {
      throw InputError("hidden.value", "must lie within the effect's bounds [" + std::to_string(e.lo) + ", " +
                                           std::to_string(e.hi) + "]");
    }
  }
  return job;
}

json synth_skeleton(const SynthJob& job) {
  json doc = job.base;
  for (const char* k : {"measured", "paper_simulations", "calibration_results", "source", "seed_variety"}) doc.erase(k);
  json measured = json::array();
  for (size_t k = 0; k < job.experiments.size(); ++k) {
    const json& e = job.experiments[k];
    json m = e;
    m["mean_deg"] = 0.0;  // filled in by synth
    measured.push_back(m);
  }
  doc["measured"] = measured;
  return doc;
}

}  // namespace demcal::io
