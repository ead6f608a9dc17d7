// The study job (calibrate/study): its method on the analytic simulator, whose responses and
// noise are known in closed form, so every delta and its standard error are known in advance;
// its codec against bad documents (each error names its field); its defaults from the effect
// registry and the data set; its report files.
//
// The analytic noise has two parts (analytic_simulator.h): a packing offset of std σ_p shared
// by replicate k at every point (common random numbers) and a jitter of std σ_j drawn afresh
// per point. A paired difference of two points therefore has std √2 σ_j, whatever σ_p, and
// the delta over R replicates has standard error √2 σ_j / √R.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "calibrate/effects/effect.h"
#include "calibrate/jobs/execute.h"
#include "calibrate/simulators/analytic_simulator.h"
#include "calibrate/simulators/dem_simulator.h"
#include "calibrate/study/study.h"
#include "calibrate/study/study_job.h"
#include "calibrate/study/study_report.h"
#include "dem/errors.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace demcal;

constexpr const char* kPaper = "examples/paper/paper-maize-2020.json";

json load(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

/// A study document on the paper's data: HT-Al and S-Al, angles, R replicates, these terms.
json study_doc(const json& terms, int replicates = 16) {
  return {{"kind", "study"},
          {"name", "test"},
          {"data", kPaper},
          {"coefficients", {{"*", 0.05}}},
          {"experiments", {"HT-Al", "S-Al"}},
          {"observables", {"angle", "angle_x"}},
          {"replicates", replicates},
          {"terms", terms}};
}

io::StudyJob loaded(const json& doc, calib::MeasuredDataSet* data = nullptr) {
  io::StudyJob job = io::parse_study_job(doc, ".");
  calib::MeasuredDataSet d = io::load_study_data(job);
  if (data) *data = d;
  return job;
}

// HT-Al answers to the HT-HT coefficient, to cohesion and to the rvd switch; S-Al to none of them.
constexpr double kSlopeHT = 40;          // d angle / d mu(HT-HT) (unit: deg)
constexpr double kCohesionSlope = 1e-4;  // d angle / d cohesion energy density (unit: deg per J/m^3)
constexpr double kRvdShift = -1.5;       // angle change with the rvd law (unit: deg)
constexpr double kBase = 20;             // angle with every coefficient at 0 (unit: deg)

calib::AnalyticSimulator analytic(double packing_std, double jitter_std) {
  calib::AnalyticResponse ht;
  ht.base = kBase;
  ht.slopes = {{"HT-HT", kSlopeHT}};
  ht.noise_std = packing_std;
  ht.jitter_std = jitter_std;
  ht.effect_slopes = {{"cohesion", kCohesionSlope}, {"rolling_model:rvd", kRvdShift}};
  calib::AnalyticResponse s;
  s.base = kBase + 3;
  s.noise_std = packing_std;
  s.jitter_std = jitter_std;
  return calib::AnalyticSimulator({{"HT-Al", ht}, {"S-Al", s}}, 1);
}

const calib::StudyEffect& effect(const calib::StudyResult& r, const std::string& term, const std::string& label,
                                 const std::string& experiment, const std::string& observable) {
  for (const calib::StudyTermResult& t : r.terms) {
    if (t.term.name != term) continue;
    for (const calib::StudyPoint& p : t.points) {
      if (p.label != label) continue;
      for (const calib::StudyEffect& e : p.effects) {
        if (e.experiment == experiment && e.observable == observable) return e;
      }
    }
  }
  throw std::runtime_error("no effect " + term + " " + label + " " + experiment + " " + observable);
}

TEST(Study, KnownEffectsWithinTheSeOfTheNoise) {
  const double sp = 1.0, sj = 0.3;
  const int R = 16;
  const io::StudyJob job = loaded(study_doc(json::array({
      {{"parameter", "interactions.HT-HT.rolling.mu_r"}, {"values", {0.02, 0.08}}, {"name", "HT-HT rolling"}},
      {{"effect", "cohesion"}, {"values", {0, 20000}}},
  }), R));
  calib::AnalyticSimulator sim = analytic(sp, sj);
  const calib::StudyResult r = calib::run_study(job.settings, sim);
  const double se_theory = std::sqrt(2.0) * sj / std::sqrt(static_cast<double>(R));
  struct Case {
    std::string term, label, experiment;
    double delta;
  };
  const Case cases[] = {
      {"HT-HT rolling", "low", "HT-Al", kSlopeHT * (0.02 - 0.05)},
      {"HT-HT rolling", "high", "HT-Al", kSlopeHT * (0.08 - 0.05)},
      {"HT-HT rolling", "low", "S-Al", 0.0},  // S-Al holds no HT seed
      {"cohesion", "high", "HT-Al", kCohesionSlope * 20000},
      {"cohesion", "high", "S-Al", 0.0},
  };
  for (const Case& c : cases) {
    const calib::StudyEffect& e = effect(r, c.term, c.label, c.experiment, "angle");
    EXPECT_NEAR(e.delta, c.delta, 4 * se_theory) << c.term << " " << c.label << " " << c.experiment;
    // The sample std of 16 paired differences: within [0.5, 1.6] of the truth but for ~1 % (χ², 15 dof).
    EXPECT_GT(e.se, 0.5 * se_theory) << c.term << " " << c.label << " " << c.experiment;
    EXPECT_LT(e.se, 1.6 * se_theory) << c.term << " " << c.label << " " << c.experiment;
    EXPECT_DOUBLE_EQ(e.z, e.delta / e.se);
    // angle_x = angle + a spread shared by the replicate: the same paired differences.
    EXPECT_NEAR(effect(r, c.term, c.label, c.experiment, "angle_x").delta, e.delta, 1e-9);
  }
  // cohesion's low point is the base model (absent at 0): the baseline itself, not run.
  const calib::StudyEffect& at_base = effect(r, "cohesion", "low", "HT-Al", "angle");
  EXPECT_EQ(at_base.delta, 0.0);
  EXPECT_EQ(at_base.se, 0.0);
  EXPECT_EQ(at_base.z, 0.0);
  EXPECT_EQ(r.requests, (1 + 2 + 1) * 2 * R);
  EXPECT_EQ(calib::study_evaluations(job.settings), r.requests);
  // The baseline: the closed form at the base table, spread σ_p² + σ_j² per run.
  const double run_std = std::sqrt(sp * sp + sj * sj);
  ASSERT_EQ(r.baseline.size(), 4u);
  EXPECT_EQ(r.baseline[0].experiment, "HT-Al");
  EXPECT_EQ(r.baseline[0].observable, "angle");
  EXPECT_EQ(r.baseline[0].n, R);
  EXPECT_NEAR(r.baseline[0].mean, kBase + kSlopeHT * 0.05, 4 * run_std / std::sqrt(static_cast<double>(R)));
  EXPECT_GT(r.baseline[0].std, 0.5 * run_std);
  EXPECT_LT(r.baseline[0].std, 1.6 * run_std);
  EXPECT_DOUBLE_EQ(r.baseline[0].se, r.baseline[0].std / std::sqrt(static_cast<double>(R)));
}

TEST(Study, CommonRandomNumbersCancelThePackingNoise) {
  // No jitter: replicate k's offset is the same at every point, so every paired difference is
  // the response's change itself, however large the packing noise.
  const io::StudyJob job = loaded(study_doc(json::array({
      {{"parameter", "interactions.HT-HT.rolling.mu_r"}, {"values", {0.02, 0.08}}},
  }), 4));
  calib::AnalyticSimulator sim = analytic(2.0, 0.0);
  const calib::StudyResult r = calib::run_study(job.settings, sim);
  const calib::StudyEffect& e = effect(r, "interactions.HT-HT.rolling.mu_r", "high", "HT-Al", "angle");
  EXPECT_NEAR(e.delta, kSlopeHT * (0.08 - 0.05), 1e-9);
  EXPECT_LT(e.se, 1e-9);
  EXPECT_GT(r.baseline[0].std, 0.1);  // while one run scatters by the packing noise (σ_p = 2)
}

TEST(Study, ASwitchIsOnePointOn) {
  const int R = 16;
  io::StudyJob job = loaded(study_doc(json::array({{{"effect", "rolling_model:rvd"}}}), R));
  ASSERT_EQ(job.settings.terms.size(), 1u);
  EXPECT_TRUE(job.settings.terms[0].is_switch);
  EXPECT_FALSE(job.settings.terms[0].base_value);
  calib::AnalyticSimulator sim = analytic(1.0, 0.3);
  const calib::StudyResult r = calib::run_study(job.settings, sim);
  ASSERT_EQ(r.terms[0].points.size(), 1u);
  EXPECT_EQ(r.terms[0].points[0].label, "on");
  const double se_theory = std::sqrt(2.0) * 0.3 / std::sqrt(static_cast<double>(R));
  EXPECT_NEAR(effect(r, "rolling_model:rvd", "on", "HT-Al", "angle").delta, kRvdShift, 4 * se_theory);
  EXPECT_NEAR(effect(r, "rolling_model:rvd", "on", "S-Al", "angle").delta, 0.0, 4 * se_theory);
  EXPECT_EQ(r.requests, 2 * 2 * R);
  const json j = report::study_json(job, r, calib::load_measured_data(kPaper));
  EXPECT_TRUE(j["terms"][0]["points"][0]["value"].is_null());
  EXPECT_TRUE(j["terms"][0]["base_value"].is_null());
  EXPECT_EQ(j["terms"][0]["parameter"], "");
}

TEST(Study, ASimulationThatFailsFailsTheStudy) {
  const io::StudyJob job = loaded(study_doc(json::array({{{"effect", "rolling_model:rvd"}}}), 4));
  calib::AnalyticSimulator sim({{"HT-Al", calib::AnalyticResponse{}}}, 1);  // knows no S-Al
  EXPECT_THROW(calib::run_study(job.settings, sim), SimulationError);
}

std::string field_of(const json& doc) {
  try {
    jobs::prepare_job(doc, ".");
  } catch (const InputError& e) {
    return e.field;
  }
  return "(accepted)";
}

TEST(StudyJob, BadDocumentsNameTheirField) {
  const json good = study_doc(json::array({{{"effect", "cohesion"}}}), 4);
  EXPECT_EQ(field_of(good), "(accepted)");
  auto with = [&](const std::string& key, const json& value) {
    json d = good;
    d[key] = value;
    return d;
  };
  auto term = [&](const json& t) { return with("terms", json::array({t})); };
  const std::pair<json, std::string> cases[] = {
      {with("replicates", 3), "replicates"},
      {with("replicates", 65), "replicates"},
      {with("replicate", 4), "replicate"},
      {with("observables", {"angle", "slope"}), "observables[1]"},
      {with("observables", {"angle", "angle"}), "observables[1]"},
      {with("observables", json::array()), "observables"},
      {with("experiments", {"HT-Al", "Nope"}), "experiments[1]"},
      {with("experiments", {"HT-Al", 3}), "experiments[1]"},
      {with("experiments", {"HT-Al", "S-Al", "HT-Al"}), "experiments[2]"},
      {with("coefficients", {{"HT-XX", 0.1}}), "coefficients.HT-XX"},
      {with("coefficients", {{"HT-HT", -1}}), "coefficients.HT-HT"},
      {with("coefficients", {{"HTHT", 0.1}}), "coefficients.HTHT"},
      {with("dem", {{"workers", 0}}), "dem.workers"},
      {with("dem", {{"rolling_model", "sticky"}}), "dem.rolling_model"},
      {with("data", "examples/no-such-data.json"), "data"},
      {with("terms", json::array()), "terms"},
      {with("terms", json::array({{{"effect", "cohesion"}}, {{"effect", "cohesion"}}})), "terms[1].name"},
      {term({{"effect", "magic"}}), "terms[0].effect"},
      {term({{"effect", "cohesion"}, {"values", {0, 1e9}}}), "terms[0].values[1]"},
      {term({{"effect", "cohesion"}, {"values", {100, 100}}}), "terms[0].values"},
      {term({{"effect", "cohesion"}, {"values", json::array()}}), "terms[0].values"},
      {term({{"effect", "cohesion"}, {"valeus", {1}}}), "terms[0].valeus"},
      {term({{"effect", "rolling_model:rvd"}, {"values", {1}}}), "terms[0].values"},
      {term({{"effect", "cohesion"}, {"parameter", "interactions.*-*.tangential.mu_s"}}), "terms[0]"},
      {term(json::object()), "terms[0]"},
      {term({{"parameter", "interactions.*-*.tangential.mu_s"}}), "terms[0].values"},
      {term({{"parameter", "interactions.*-*.tangential.mu_s"}, {"values", {0.1, -0.2}}}), "terms[0].values[1]"},
      {term({{"parameter", "interactions.*-*.tangential.mu_s"}, {"values", {0.1, "high"}}}), "terms[0].values[1]"},
      {term({{"parameter", "interactions.HT-plastic.tangential.mu_s"}, {"values", {0.2}}}), "terms[0].parameter"},
      {term({{"parameter", "interactions.HT-HT.tangential.mu_q"}, {"values", {0.2}}}), "terms[0].parameter"},
      {term({{"parameter", "stiffness"}, {"values", {1}}}), "terms[0].parameter"},
      {term({{"parameter", "interactions.*-*.rolling.model"}, {"values", {1}}}), "terms[0].parameter"},
      {with("kind", "studdy"), "kind"},
  };
  for (const auto& [doc, field] : cases) EXPECT_EQ(field_of(doc), field) << doc.dump();
}

TEST(StudyJob, DefaultsComeFromTheRegistryAndTheDataSet) {
  const json data = load(kPaper);
  json doc = {{"kind", "study"}, {"data", kPaper}};
  calib::MeasuredDataSet set;
  const io::StudyJob job = loaded(doc, &set);
  const calib::StudySettings& s = job.settings;
  EXPECT_EQ(s.experiments.size(), data["measured"].size());
  EXPECT_EQ(s.replicates, 4);
  for (const std::string& p : calib::pair_names()) {
    EXPECT_EQ(s.coefficients.at(p), data["calibration_results"]["detailed"][p].get<double>()) << p;
  }
  const std::vector<calib::Effect> effects = calib::effects_for(set.raw, "cdt", job.dem.stiffness_scale);
  ASSERT_EQ(s.terms.size(), effects.size());
  for (size_t k = 0; k < effects.size(); ++k) {
    EXPECT_EQ(s.terms[k].name, effects[k].name);
    EXPECT_EQ(s.terms[k].is_switch, effects[k].is_switch());
    if (!effects[k].is_switch()) {
      EXPECT_EQ(s.terms[k].values, (std::vector<double>{effects[k].lo, effects[k].hi})) << effects[k].name;
      EXPECT_EQ(*s.terms[k].base_value, effects[k].off);
    }
  }
}

TEST(StudyJob, ParameterPathsAndRollingPairs) {
  const json data = load(kPaper);
  calib::MeasuredDataSet set;
  const io::StudyJob job = loaded(study_doc(json::array({
      {{"parameter", "interactions.*-aluminum.tangential.mu_s"}, {"values", {0.2, 0.5}}},
      {{"parameter", "interactions.S-HT.rolling.mu_r"}, {"values", {0.1}}},
      {{"parameter", "interactions.*-*.tangential.mu_s"}, {"values", {0.3}}},
  }), 4), &set);
  const calib::StudyTerm& wall = job.settings.terms[0];
  EXPECT_EQ(wall.path, "interactions.*-aluminum.tangential.mu_s");
  ASSERT_TRUE(wall.base_value);
  EXPECT_EQ(*wall.base_value, data["interactions"]["maize-aluminum"]["static_friction"].get<double>());
  const calib::StudyTerm& pair = job.settings.terms[1];
  EXPECT_EQ(pair.pair, "HT-S");  // the rolling table's entry, canonical order
  EXPECT_TRUE(pair.path.empty());
  EXPECT_EQ(*pair.base_value, 0.05);
  // Seed-seed 0.2 and seed-aluminum 0.342 in the base model: no single base value.
  EXPECT_FALSE(job.settings.terms[2].base_value);
  // The DEM job of a point carries the value; the baseline's the data set's.
  const calib::DemSimulator sim(set, job.dem, nullptr);
  const std::string seeds_on_wall = "interactions.S-aluminum.tangential.mu_s";
  EXPECT_EQ(io::get_parameter(sim.job_for(calib::study_request(job.settings, "S-Al", 0, &wall, 0.5)), seeds_on_wall), 0.5);
  EXPECT_EQ(io::get_parameter(sim.job_for(calib::study_request(job.settings, "S-Al", 0)), seeds_on_wall), *wall.base_value);
  // Replicate k has the same packing seed at every point.
  EXPECT_EQ(sim.job_for(calib::study_request(job.settings, "S-Al", 3, &wall, 0.5)).def.seed,
            sim.job_for(calib::study_request(job.settings, "S-Al", 3)).def.seed);
}

TEST(StudyJob, EveryExampleParses) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator("examples/study")) {
    if (entry.path().extension() != ".json") continue;
    const json doc = load(entry.path().string());
    jobs::PreparedJob job;
    ASSERT_NO_THROW(job = jobs::prepare_job(doc, entry.path().parent_path().string())) << entry.path();
    EXPECT_EQ(job.kind, "study");
    EXPECT_GE(job.study.settings.replicates, 4);
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(StudyReport, FilesAndTheTornadoOrder) {
  calib::MeasuredDataSet set;
  const io::StudyJob job = loaded(study_doc(json::array({
      {{"effect", "cohesion"}, {"values", {0, 5000}}},                 // +0.5 deg on HT-Al
      {{"parameter", "interactions.HT-HT.rolling.mu_r"}, {"values", {0.0, 0.1}}, {"name", "HT-HT"}},  // 4 deg
      {{"effect", "rolling_model:rvd"}},                               // 1.5 deg
  }), 4), &set);
  calib::AnalyticSimulator sim = analytic(1.0, 0.0);
  const calib::StudyResult r = calib::run_study(job.settings, sim);
  const fs::path out = fs::temp_directory_path() / ("demcal_study_report_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  report::write_study_report(out.string(), job, r, set);
  const json j = load((out / "study.json").string());
  EXPECT_EQ(j["kind"], "study");
  EXPECT_EQ(j["settings"]["replicates"], 4);
  EXPECT_EQ(j["baseline"].size(), 4u);
  // HT-Al's angle is measured; the gap line is the measurement minus the baseline.
  EXPECT_EQ(j["baseline"][0]["measured"].get<double>(), set.experiment("HT-Al").observed.at("angle").mean);
  EXPECT_EQ(j["baseline"][0]["unit"], "deg");
  EXPECT_TRUE(fs::exists(out / "report.md"));
  for (const char* e : {"HT-Al", "S-Al"}) {
    for (const char* o : {"angle", "angle_x"}) EXPECT_TRUE(fs::exists(out / report::tornado_file(e, o))) << e << o;
  }
  EXPECT_EQ(report::tornado_file("HT+S-Al", "angle"), "tornado_HT_S-Al_angle.svg");
  std::ifstream in(out / "tornado_HT-Al_angle.svg");
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t ht = svg.find(">HT-HT<"), rvd = svg.find(">rolling_model:rvd<"), coh = svg.find(">cohesion<");
  ASSERT_NE(ht, std::string::npos);
  EXPECT_LT(ht, rvd);  // longest bar on top
  EXPECT_LT(rvd, coh);
  EXPECT_NE(svg.find("measured − baseline"), std::string::npos);
  fs::remove_all(out);
}

}  // namespace
