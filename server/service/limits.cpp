#include "server/service/limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include "calibrate/jobs/execute.h"
#include "calibrate/simulators/dem_simulator.h"
#include "dem/errors.h"

namespace demcal::service {

using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

int thread_cap(const ServiceLimits& l) {
  if (l.max_threads > 0) return l.max_threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

/// A raw JSON count: a whole number in [0, cap] (checked before any conversion to int).
void check_count(const json& v, const std::string& field, double cap, const std::string& option) {
  if (!v.is_number_integer()) return;  // the job's own parser names the type
  const bool too_big = v.is_number_unsigned() ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(cap)
                                              : v.get<std::int64_t>() > static_cast<std::int64_t>(cap);
  if (too_big) throw InputError(field, "must be at most " + num(cap) + " (" + option + ")");
}

/// Caps of one simulation as it would run; `where` prefixes the fields ("" for a simulate job).
void check_simulation(const io::SimulateJob& sj, const ServiceLimits& l, const std::string& where) {
  const dem::ReposeTestDef def = sj.run_def();  // the population as it will be drawn
  auto field = [&](const std::string& f) { return where.empty() ? f : where; };
  auto rule = [&](const std::string& f, const std::string& r) { return where.empty() ? r : f + ": " + r; };
  long long bodies = 0;
  for (const auto& pe : def.population) bodies += pe.count;
  bodies += static_cast<long long>(def.initial_bodies.size());
  if (bodies > l.max_particles) {
    throw InputError(field("composition"), rule("composition", "holds " + std::to_string(bodies) + " seeds; at most " +
                                                                   std::to_string(l.max_particles) + " (--max-particles)"));
  }
  if (def.max_time_s > l.max_sim_s) {
    throw InputError(field("time.max_s"), rule("time.max_s", "must be at most " + num(l.max_sim_s) + " s (--max-sim-s)"));
  }
  if (def.max_time_s / def.sample_interval_s > l.max_samples) {
    throw InputError(field("time.sample_interval_s"),
                     rule("time.sample_interval_s", "gives more than " + num(l.max_samples) +
                                                        " samples over time.max_s (--max-samples)"));
  }
  // The critical step of the smallest sub-sphere (a seed can be up to 3 volume std smaller).
  double t_r = std::numeric_limits<double>::infinity();
  auto rayleigh = [&](int species, double r) {
    if (species < 0 || species >= static_cast<int>(def.world.species.size())) return;
    const int m = def.world.species[species].material;
    if (m < 0 || m >= static_cast<int>(def.world.materials.size())) return;
    const dem::MaterialDef& mat = def.world.materials[m];
    t_r = std::min(t_r, kPi * r * std::sqrt(mat.density / mat.shear_modulus) / (0.1631 * mat.poisson + 0.8766));
  };
  for (const auto& pe : def.population) {
    const double shrink = std::cbrt(std::max(0.01, 1.0 - 3.0 * pe.volume_std_fraction));
    for (double r : pe.shape.radii) rayleigh(pe.species, r * shrink);
  }
  for (const auto& b : def.initial_bodies) {
    for (double r : b.radii) rayleigh(b.species, r);
  }
  if (!std::isfinite(t_r) || !(t_r > 0)) return;
  double dt = def.world.dt > 0 ? def.world.dt : def.world.rayleigh_fraction * t_r;
  if (def.world.dt > 0 && def.world.dt < l.min_dt_fraction * t_r) {
    throw InputError(field("time.dt_s"), rule("time.dt_s", "must be at least " + num(l.min_dt_fraction) +
                                                               " of the critical step " + num(t_r) + " s (--min-dt-fraction)"));
  }
  if (def.world.dt <= 0 && def.world.rayleigh_fraction < l.min_dt_fraction) {
    throw InputError(field("time.rayleigh_fraction"),
                     rule("time.rayleigh_fraction", "must be at least " + num(l.min_dt_fraction) + " (--min-dt-fraction)"));
  }
  const double steps = def.max_time_s / dt;
  if (steps > l.max_steps) {
    throw InputError(field("time.max_s"), rule("time.max_s", "takes " + num(steps) + " steps of " + num(dt) +
                                                                 " s; at most " + num(l.max_steps) + " (--max-steps)"));
  }
}

void check_dem_settings(const calib::DemSettings& dem, const ServiceLimits& l) {
  const int cap = thread_cap(l);
  if (dem.workers > cap) throw InputError("dem.workers", "must be at most " + std::to_string(cap) + " (--max-threads)");
  if (dem.threads > cap) throw InputError("dem.threads", "must be at most " + std::to_string(cap) + " (--max-threads)");
  if (dem.max_s > l.max_sim_s) throw InputError("dem.max_s", "must be at most " + num(l.max_sim_s) + " s (--max-sim-s)");
}

void check_sweep(std::size_t points, int replicates, const std::string& field, const ServiceLimits& l) {
  if (points > static_cast<std::size_t>(l.max_sweep_points)) {
    throw InputError(field, "has " + std::to_string(points) + " points; at most " + std::to_string(l.max_sweep_points) +
                                " (--max-sweep-points)");
  }
  if (static_cast<double>(points) * replicates > l.max_sweep_evaluations) {
    throw InputError(field, "× replicates gives " + std::to_string(points * replicates) + " runs; at most " +
                                std::to_string(l.max_sweep_evaluations) + " (--max-sweep-evaluations)");
  }
}

/// Every experiment of the data set as the DEM simulator would run it: its simulate job parsed
/// (the physics ranges) and capped. The field is data.<...> where the job's field maps onto the
/// data set one to one (materials), else "data" with the experiment and the job's field.
void check_dem_experiments(const calib::MeasuredDataSet& data, const calib::DemSettings& dem, const ServiceLimits& l) {
  std::unique_ptr<calib::DemSimulator> built;  // builds every experiment's job (throws InputError)
  try {
    built = std::make_unique<calib::DemSimulator>(data, dem, nullptr);
  } catch (const InputError& err) {
    if (err.field.rfind("dem.", 0) == 0) throw;
    // The builder names the data set's own keys for its containers, materials and shapes; the
    // contact parameters it names by the job's paths.
    for (const char* key : {"containers.", "materials.", "shapes."}) {
      if (err.field.rfind(key, 0) == 0) throw InputError("data." + err.field, err.rule);
    }
    throw InputError("data", "as a DEM job: " + err.field + ": " + err.rule);
  }
  const calib::DemSimulator& sim = *built;
  for (const calib::Experiment& e : data.experiments) {
    calib::EvalRequest r;
    r.experiment = e.id;
    for (auto a = e.composition.begin(); a != e.composition.end(); ++a) {
      for (auto b = a; b != e.composition.end(); ++b) r.params[data.canonical_pair(a->first, b->first)] = 0.05;
    }
    const std::string where = "data (experiment " + e.id + " as a DEM job)";
    io::SimulateJob sj;
    try {
      // The codec's checks of every field (materials, shapes, ranges) on the job's canonical document.
      sj = io::parse_simulate_job(io::encode_simulate_job(sim.job_for(r)));
    } catch (const InputError& err) {
      if (err.field.rfind("materials.", 0) == 0) throw InputError("data." + err.field, err.rule);
      throw InputError("data", "experiment " + e.id + " as a DEM job: " + err.field + ": " + err.rule);
    }
    check_simulation(sj, l, where);
  }
}

/// A study's size and every point's simulation as it would run (a term can change the
/// population, e.g. the size distribution's width, and with it the critical step).
void check_study(const jobs::PreparedJob& job, const ServiceLimits& l) {
  const calib::StudySettings& s = job.study.settings;
  for (size_t t = 0; t < s.terms.size(); ++t) {
    check_sweep(s.terms[t].values.size(), s.replicates, "terms[" + std::to_string(t) + "].values", l);
  }
  const int runs = calib::study_evaluations(s);
  if (runs > l.max_study_simulations) {
    throw InputError("terms", "(1 + points) × experiments × replicates gives " + std::to_string(runs) +
                                  " simulations; at most " + std::to_string(l.max_study_simulations) +
                                  " (--max-study-simulations)");
  }
  const calib::DemSimulator sim(job.data, job.study.dem, nullptr);
  for (size_t t = 0; t < s.terms.size(); ++t) {
    const calib::StudyTerm& term = s.terms[t];
    std::vector<double> values = term.values;
    if (term.is_switch) values = {1.0};
    for (double v : values) {
      for (const std::string& id : s.experiments) {
        check_simulation(sim.job_for(calib::study_request(s, id, 0, &term, v)), l,
                         "terms[" + std::to_string(t) + "] (" + term.name + " at " + num(v) + ", experiment " + id + ")");
      }
    }
  }
}

}  // namespace

bool nests_deeper_than(const std::string& text, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return true;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return false;
}

void check_job(const json& doc, const jobs::PreparedJob& job, const ServiceLimits& l) {
  if (job.kind == "simulate") {
    if (const auto it = doc.find("composition"); it != doc.end() && it->is_object()) {
      for (auto c = it->begin(); c != it->end(); ++c) {
        check_count(c.value(), "composition." + c.key(), l.max_particles, "--max-particles");
      }
    }
    check_simulation(job.simulate, l, "");
    return;
  }
  if (job.kind == "calibrate") {
    const io::CalibrateJob& cj = job.calibrate;
    // A sequential design may run up to max_replicates packings per sweep value.
    const int reps = cj.settings.interval_tolerance > 0 ? cj.settings.max_replicates : cj.settings.replicates;
    check_sweep(cj.settings.sweep.size(), reps, "solver.sweep", l);
    for (const auto& [pair, list] : cj.settings.sweeps) {
      check_sweep(list.size(), reps, "solver.sweeps." + pair, l);
    }
    if (cj.simulator == "dem") {
      check_dem_settings(cj.dem, l);
      check_dem_experiments(job.data, cj.dem, l);
    }
    return;
  }
  if (job.kind == "diagnose") {
    check_dem_settings(job.diagnose.dem, l);
    check_dem_experiments(job.data, job.diagnose.dem, l);
  }
  if (job.kind == "study") {
    check_dem_settings(job.study.dem, l);
    check_dem_experiments(job.data, job.study.dem, l);
    check_study(job, l);
  }
}

std::string printable(const std::string& text, std::size_t max_chars) {
  std::string out;
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  auto hex = [&](unsigned char b) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02X", b);
    out += buf;
  };
  for (std::size_t i = 0; i < n && out.size() < max_chars;) {
    const unsigned char c = s[i];
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= n;
    for (std::size_t k = 1; ok && k < len; ++k) ok = (s[i + k] & 0xC0) == 0x80;
    if (ok && len == 2) ok = c >= 0xC2;
    if (ok && len == 3) {
      const unsigned cp = ((c & 0x0Fu) << 12) | ((s[i + 1] & 0x3Fu) << 6) | (s[i + 2] & 0x3Fu);
      ok = cp >= 0x800 && (cp < 0xD800 || cp > 0xDFFF);
    }
    if (ok && len == 4) {
      const unsigned cp = ((c & 0x07u) << 18) | ((s[i + 1] & 0x3Fu) << 12) | ((s[i + 2] & 0x3Fu) << 6) | (s[i + 3] & 0x3Fu);
      ok = cp >= 0x10000 && cp <= 0x10FFFF;
    }
    if (!ok) {
      hex(c);
      ++i;
    } else if (len == 1 && (c < 0x20 || c == 0x7F)) {
      hex(c);
      ++i;
    } else {
      out.append(text, i, len);
      i += len;
    }
  }
  if (out.size() >= max_chars) out += "…";
  return out;
}

}  // namespace demcal::service
