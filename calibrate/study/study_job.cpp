#include "calibrate/study/study_job.h"

#include <algorithm>
#include <set>

#include "calibrate/effects/effect.h"
#include "calibrate/io/calibrate_job.h"
#include "calibrate/io/json_reader.h"
#include "calibrate/io/simulate_job.h"
#include "calibrate/solvers/surrogate.h"
#include "dem/contact/table.h"
#include "dem/errors.h"

namespace demcal::io {

using nlohmann::json;

namespace {

constexpr int kMinReplicates = 4;   // paired differences need a spread to estimate: at least 4 packings
constexpr int kMaxReplicates = 64;  // as a diagnose or synth job

std::string at(const std::string& field, size_t k) { return field + "[" + std::to_string(k) + "]"; }

/// The contact table's rolling coefficient: its bounds and the value a job without one gets.
const dem::ParamSpec& rolling_mu_r() {
  return dem::kind_params(dem::Kind::kRolling)[dem::param_slot(dem::Kind::kRolling, "mu_r")];
}

/// Species codes of the interchange format (the DEM simulator names its species by them).
bool is_species(const std::string& code) { return code == "HT" || code == "SC" || code == "S"; }

/// interactions.<a>-<b>.<kind>.<leaf>, split (the path has that shape: is_parameter_path).
/// Species codes and material names hold no '-', so the first one splits a from b.
struct PathParts {
  std::string a, b, kind, leaf;
};

PathParts split_path(const std::string& path) {
  const size_t d1 = path.find('.'), d2 = path.find('.', d1 + 1), d3 = path.find('.', d2 + 1);
  const std::string ab = path.substr(d1 + 1, d2 - d1 - 1);
  return {ab.substr(0, ab.find('-')), ab.substr(ab.find('-') + 1), path.substr(d2 + 1, d3 - d2 - 1), path.substr(d3 + 1)};
}

StudyTermSpec parse_term(const json& j, const std::string& field) {
  JsonReader r(j, field);
  StudyTermSpec t;
  t.effect = r.string("effect", "");
  t.parameter = r.string("parameter", "");
  if (t.effect.empty() == t.parameter.empty()) throw InputError(field, "needs exactly one of effect and parameter");
  t.name = r.string("name", "");
  if (const json* v = r.optional_value("values")) {
    if (!v->is_array() || v->empty()) throw InputError(field + ".values", "must be a non-empty array of numbers");
    for (size_t k = 0; k < v->size(); ++k) {
      if (!(*v)[k].is_number()) throw InputError(at(field + ".values", k), "must be a number");
      t.values.push_back((*v)[k].get<double>());
    }
    std::vector<double> sorted = t.values;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      throw InputError(field + ".values", "must not repeat a value");
    }
    t.has_values = true;
  }
  if (!t.parameter.empty() && !t.has_values) throw InputError(field + ".values", "is required for a parameter path");
  r.finish();
  return t;
}

/// The base model's rolling table: the data set's detailed calibration when it has one, else
/// its declared seed-seed value, else the contact table's default; then the job's entries
/// ("*" for every pair it does not name).
calib::ParamValues base_coefficients(const json& raw, const std::map<std::string, double>& given) {
  double all = rolling_mu_r().fallback;
  const std::string entry = calib::seed_entry(raw, "");
  const json* seeds = raw.contains("interactions") && raw["interactions"].is_object() && !entry.empty() &&
                              raw["interactions"].contains(entry)
                          ? &raw["interactions"][entry]
                          : nullptr;
  if (seeds && seeds->is_object() && seeds->contains("rolling_friction") && (*seeds)["rolling_friction"].is_number()) {
    all = (*seeds)["rolling_friction"].get<double>();
  }
  calib::ParamValues table;
  const json* detailed = raw.contains("calibration_results") && raw["calibration_results"].is_object() &&
                                 raw["calibration_results"].contains("detailed")
                             ? &raw["calibration_results"]["detailed"]
                             : nullptr;
  for (const std::string& p : calib::pair_names()) {
    table[p] = detailed && detailed->is_object() && detailed->contains(p) && (*detailed)[p].is_number()
                   ? (*detailed)[p].get<double>()
                   : all;
  }
  if (const auto star = given.find("*"); star != given.end()) {
    for (auto& [p, v] : table) v = star->second;
  }
  for (const auto& [p, v] : given) {
    if (p != "*") table[p] = v;
  }
  return table;
}

/// The values a parameter path has in the base jobs, over the entries a run uses (seed pairs
/// and seeds against the container's material); one value if they all agree, else none.
std::optional<double> base_value_of(const calib::DemSimulator& sim, const calib::StudySettings& s,
                                    const std::string& path) {
  const PathParts p = split_path(path);
  std::set<double> seen;
  for (const std::string& id : s.experiments) {
    const SimulateJob job = sim.job_for(calib::study_request(s, id, 0));
    std::vector<std::string> right = job.species_names();
    right.push_back(job.def.world.materials[static_cast<size_t>(job.def.container_material)].name);
    for (const std::string& l : job.species_names()) {
      for (const std::string& r : right) {
        if ((p.a != "*" && p.a != l) || (p.b != "*" && p.b != r)) continue;
        seen.insert(get_parameter(job, "interactions." + l + "-" + r + "." + p.kind + "." + p.leaf));
      }
    }
  }
  if (seen.size() == 1) return *seen.begin();
  return std::nullopt;
}

/// A registry effect as a term: its values (default its bounds) checked against them.
calib::StudyTerm effect_term(const calib::Effect& e, const StudyTermSpec& spec, const std::string& field) {
  calib::StudyTerm t;
  t.name = spec.name.empty() ? e.name : spec.name;
  t.description = e.description;
  t.parameter = e.parameter;
  t.unit = e.unit;
  t.effect = e.name;
  t.is_switch = e.is_switch();
  if (t.is_switch) {
    if (spec.has_values) throw InputError(field + ".values", "'" + e.name + "' is a switch: it takes no values");
    return t;
  }
  t.base_value = e.off;
  t.values = spec.has_values ? spec.values : std::vector<double>{e.lo, e.hi};
  for (size_t k = 0; k < t.values.size(); ++k) {
    if (t.values[k] < e.lo || t.values[k] > e.hi) {
      throw InputError(at(field + ".values", k), "must lie within the effect's bounds [" + calib::fmt(e.lo) + ", " +
                                                     calib::fmt(e.hi) + "]");
    }
  }
  return t;
}

/// A parameter path as a term: a rolling-table pair, or any other path checked on every
/// experiment's base job (it must name an entry, and each value lie in the table's bounds).
calib::StudyTerm parameter_term(const calib::DemSimulator& sim, const calib::StudySettings& s,
                                const StudyTermSpec& spec, const std::string& field) {
  const std::string pf = field + ".parameter";
  if (!is_parameter_path(spec.parameter)) {
    throw InputError(pf, "must be a parameter path interactions.<a>-<b>.<kind>.<parameter> (got '" + spec.parameter + "')");
  }
  const PathParts p = split_path(spec.parameter);
  const std::string& leaf = p.leaf;
  dem::Kind kind = dem::Kind::kRolling;
  dem::kind_from_name(p.kind, kind);
  if (leaf == "model") throw InputError(pf, "names a sub-model; switch a law on with the effect rolling_model:<name>");
  const int slot = dem::param_slot(kind, leaf);
  if (slot < 0) throw InputError(pf, "'" + leaf + "' is no parameter of the " + dem::kind_name(kind) + " kind");
  const dem::ParamSpec& ps = dem::kind_params(kind)[static_cast<size_t>(slot)];
  calib::StudyTerm t;
  t.name = spec.name.empty() ? spec.parameter : spec.name;
  t.parameter = spec.parameter;
  t.unit = ps.unit;
  t.description = ps.meaning;
  t.values = spec.values;
  for (size_t k = 0; k < t.values.size(); ++k) {
    if (!(t.values[k] >= ps.lo && t.values[k] <= ps.hi)) {
      throw InputError(at(field + ".values", k), "must lie in [" + calib::fmt(ps.lo) + ", " + calib::fmt(ps.hi) + "]");
    }
  }
  if (kind == dem::Kind::kRolling && leaf == "mu_r" && is_species(p.a) && is_species(p.b)) {
    t.pair = calib::canonical_pair(p.a, p.b);  // the rolling table's own entry: every simulator knows it
    t.base_value = s.coefficients.at(t.pair);
    return t;
  }
  t.path = spec.parameter;
  for (const std::string& id : s.experiments) {
    try {
      sim.job_for(calib::study_request(s, id, 0, &t, t.values.front()));
    } catch (const InputError& e) {
      throw InputError(pf, "experiment " + id + ": " + e.rule);
    }
  }
  t.base_value = base_value_of(sim, s, spec.parameter);
  return t;
}

}  // namespace

StudyJob parse_study_job(const json& doc, const std::string& base_dir) {
  JsonReader top(doc, "");
  StudyJob job;
  const std::string kind = top.string("kind", "study");
  if (kind != "study") throw InputError("kind", "must be 'study' (got '" + kind + "')");
  job.name = top.string("name", "");
  if (top.has("data") && doc["data"].is_object()) {
    job.data_inline = top.object("data");
  } else {
    job.data_path = resolve_path(top.string("data"), base_dir);
  }
  if (const json* d = top.optional_value("dem")) job.dem = parse_dem_settings(*d);
  calib::StudySettings& s = job.settings;
  s.seed = job.dem.base_seed;
  if (const json* c = top.optional_value("coefficients")) {
    JsonReader r(*c, "coefficients");
    const dem::ParamSpec& mu = rolling_mu_r();
    for (auto it = c->begin(); it != c->end(); ++it) {
      const std::string f = "coefficients." + it.key();
      const double v = r.in_range(it.key(), r.number(it.key()), mu.lo, mu.hi);
      if (it.key() == "*") {
        job.coefficients["*"] = v;
        continue;
      }
      const auto dash = it.key().find('-');
      if (dash == std::string::npos) throw InputError(f, "must name a pair like HT-S, or *");
      try {
        job.coefficients[calib::canonical_pair(it.key().substr(0, dash), it.key().substr(dash + 1))] = v;
      } catch (const InputError& e) {
        throw InputError(f, e.rule);
      }
    }
    r.finish();
  }
  if (top.has("experiments")) {
    s.experiments = top.strings("experiments");
    if (s.experiments.empty()) throw InputError("experiments", "must list at least one experiment (or be left out: all)");
  }
  if (top.has("observables")) {
    s.observables = top.strings("observables");
    if (s.observables.empty()) throw InputError("observables", "must list at least one observable");
  }
  for (size_t k = 0; k < s.observables.size(); ++k) {
    try {
      calib::Observation().get(s.observables[k]);
    } catch (const InputError& e) {
      throw InputError(at("observables", k), e.rule);
    }
    if (std::find(s.observables.begin(), s.observables.begin() + static_cast<std::ptrdiff_t>(k), s.observables[k]) !=
        s.observables.begin() + static_cast<std::ptrdiff_t>(k)) {
      throw InputError(at("observables", k), "is listed twice");
    }
  }
  const std::int64_t reps = top.integer("replicates", kMinReplicates);
  if (reps < kMinReplicates || reps > kMaxReplicates) {
    throw InputError("replicates", "must be a whole number in [" + std::to_string(kMinReplicates) + ", " +
                                       std::to_string(kMaxReplicates) + "]");
  }
  s.replicates = static_cast<int>(reps);
  if (const json* t = top.optional_value("terms")) {
    if (!t->is_array() || t->empty()) throw InputError("terms", "must be a non-empty array (or be left out: every effect)");
    for (size_t k = 0; k < t->size(); ++k) job.term_specs.push_back(parse_term((*t)[k], at("terms", k)));
  }
  job.cache_path = top.string("cache", "");
  top.finish();
  return job;
}

calib::MeasuredDataSet load_study_data(StudyJob& job) {
  calib::MeasuredDataSet data = job.data_path.empty() ? calib::parse_measured_data(job.data_inline, "data")
                                                      : calib::load_measured_data(job.data_path);
  calib::StudySettings& s = job.settings;
  if (s.experiments.empty()) {
    for (const calib::Experiment& e : data.experiments) s.experiments.push_back(e.id);
  }
  for (size_t k = 0; k < s.experiments.size(); ++k) {
    try {
      data.experiment(s.experiments[k]);
    } catch (const InputError& e) {
      throw InputError(at("experiments", k), e.rule);
    }
    if (std::find(s.experiments.begin(), s.experiments.begin() + static_cast<std::ptrdiff_t>(k), s.experiments[k]) !=
        s.experiments.begin() + static_cast<std::ptrdiff_t>(k)) {
      throw InputError(at("experiments", k), "is listed twice");
    }
  }
  s.coefficients = base_coefficients(data.raw, job.coefficients);
  const calib::DemSimulator sim(data, job.dem, nullptr);  // builds every experiment's job: no run
  s.terms.clear();
  if (job.term_specs.empty()) {
    for (const calib::Effect& e : calib::effects_for(data.raw, job.dem.rolling_model, job.dem.stiffness_scale)) {
      s.terms.push_back(effect_term(e, {}, "terms"));
    }
  }
  for (size_t k = 0; k < job.term_specs.size(); ++k) {
    const StudyTermSpec& spec = job.term_specs[k];
    const std::string field = at("terms", k);
    calib::StudyTerm t = spec.effect.empty()
                             ? parameter_term(sim, s, spec, field)
                             : effect_term(calib::find_effect(data.raw, spec.effect, field + ".effect", job.dem.rolling_model, job.dem.stiffness_scale),
                                           spec, field);
    std::sort(t.values.begin(), t.values.end());
    for (const calib::StudyTerm& other : s.terms) {
      if (other.name == t.name) throw InputError(field + ".name", "'" + t.name + "' names two terms; give each a name");
    }
    s.terms.push_back(std::move(t));
  }
  return data;
}

}  // namespace demcal::io
