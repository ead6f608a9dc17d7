#include "calibrate/diagnose/synth.h"

#include <cmath>

#include "dem/errors.h"
#include "dem/random.h"

namespace demcal::calib {

using nlohmann::json;

json synthesize(const io::SynthJob& job, Simulator& sim) {
  json doc = io::synth_skeleton(job);
  const std::vector<std::string> pairs = pair_names_of(data_species(doc));
  std::vector<EvalRequest> batch;
  for (const json& e : job.experiments) {
    for (int r = 0; r < job.replicates; ++r) {
      EvalRequest req;
      req.experiment = e.at("id").get<std::string>();
      for (const std::string& p : pairs) req.params[p] = job.rolling_friction;
      req.replicate = r;
      if (!job.hidden_effect.empty()) req.effects[job.hidden_effect] = job.hidden_value;
      batch.push_back(std::move(req));
    }
  }
  const std::vector<Observation> obs = sim.evaluate(batch);
  dem::Rng rng(job.noise_seed);
  auto noisy = [&](double v, const char* what) {
    const auto it = job.noise.find(what);
    return it == job.noise.end() ? v : v + it->second * rng.normal();
  };
  size_t b = 0;
  for (json& m : doc["measured"]) {
    json ax = json::array(), ay = json::array(), h = json::array(), d = json::array();
    double sum = 0, sum2 = 0;
    for (int r = 0; r < job.replicates; ++r, ++b) {
      const Observation& o = obs[b];
      if (!o.ok) throw SimulationError("synth: " + batch[b].experiment + " replicate " + std::to_string(r) + ": " + o.error);
      const double x = noisy(o.angle_x, "angle"), y = noisy(o.angle_y, "angle");
      ax.push_back(std::round(x * 100) / 100);
      ay.push_back(std::round(y * 100) / 100);
      h.push_back(std::round(noisy(o.pile_height, "pile_height") * 100) / 100);
      d.push_back(std::round(noisy(o.pile_diameter, "pile_diameter") * 100) / 100);
      const double mean = 0.5 * (ax.back().get<double>() + ay.back().get<double>());
      sum += mean;
      sum2 += mean * mean;
    }
    const double n = job.replicates, mean = sum / n;
    m.erase("mean_deg");
    m["angle_x_deg_replicates"] = ax;
    m["angle_y_deg_replicates"] = ay;
    m["pile_height_mm_replicates"] = h;
    m["pile_diameter_mm_replicates"] = d;
    m["mean_deg"] = std::round(mean * 100) / 100;
    m["std_deg"] = std::round(std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1))) * 100) / 100;
  }
  doc["source"] = "synthetic measurements made by demcal synth";  // the job's name could give the effect away
  return doc;
}

}  // namespace demcal::calib
