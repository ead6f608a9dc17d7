// The demcal binary end to end: a small pile through `demcal simulate`, and bad job files
// rejected with exit code 2 and a message naming the field.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CmdResult {
  int rc;
  std::string output;
};

CmdResult run(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("demcal_cli_test_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(DEMCAL_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WEXITSTATUS(status), ss.str()};
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("demcal_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Cli, SimulateSmallPileWritesResults) {
  const fs::path out = temp_dir("sim");
  // 120 spheres in a narrower tube at G/1000: the full protocol in a few seconds.
  const CmdResult r = run("simulate examples/paper/S-Al.json --out " + out.string() +
                    " --quiet --set composition.S=120 --set container.inner_diameter_mm=30"
                    " --set time.stiffness_scale=0.001 --threads 2");
  ASSERT_EQ(r.rc, 0) << r.output;
  std::ifstream in(out / "result.json");
  const json res = json::parse(in);
  for (const char* key : {"angle_deg", "angle_x_deg", "angle_y_deg", "pile_height_mm", "pile_diameter_mm",
                          "n_particles", "n_sub_spheres", "dt_s", "steps", "simulated_s", "settled", "wall_s",
                          "sub_sphere_steps_per_s"}) {
    EXPECT_TRUE(res.contains(key)) << key;
  }
  EXPECT_EQ(res["n_particles"], 120);
  EXPECT_TRUE(res["settled"].get<bool>());
  // Contract: steps × dt is the simulated time.
  EXPECT_NEAR(res["steps"].get<double>() * res["dt_s"].get<double>(), res["simulated_s"].get<double>(),
              1e-9 * res["simulated_s"].get<double>());
  // The pile is lower than the column it came from and at least one seed high.
  EXPECT_GT(res["pile_height_mm"].get<double>(), 0.5 * 7.02 * 0.8);
  EXPECT_GT(res["pile_diameter_mm"].get<double>(), 30.0);
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "final.vtu"));
  fs::remove_all(out);
}

TEST(Cli, BadJobExitsTwoNamingTheField) {
  const fs::path dir = temp_dir("bad");
  std::ifstream in("examples/paper/S-Al.json");
  json doc = json::parse(in);
  doc["interactions"]["pairs"][0]["static_friction"] = -1;
  std::ofstream(dir / "bad.json") << doc.dump();
  CmdResult r = run("simulate " + (dir / "bad.json").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.output.find("interactions.pairs[0].static_friction"), std::string::npos) << r.output;

  std::ofstream(dir / "broken.json") << "{ not json";
  r = run("simulate " + (dir / "broken.json").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.output.find("not valid JSON"), std::string::npos) << r.output;

  r = run("simulate examples/paper/S-Al.json --out " + (dir / "o").string() + " --set time.max_s=-3");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.output.find("time.max_s"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Cli, VerifyJsonListsPassingChecks) {
  const CmdResult r = run("verify --json --filter hertz_wall");
  ASSERT_EQ(r.rc, 0) << r.output;
  const json doc = json::parse(r.output);
  ASSERT_GE(doc["tests"].size(), 4u);
  for (const auto& t : doc["tests"]) {
    for (const char* key : {"name", "quantity", "expected", "measured", "tolerance", "pass"}) {
      EXPECT_TRUE(t.contains(key)) << key;
    }
    EXPECT_TRUE(t["pass"].get<bool>());
  }
}

}  // namespace

namespace {

// `demcal calibrate` on the replay jobs reproduces the paper's arithmetic: least-squares roots
// of Tables 8, 6 and 9 at the measured angles, and HT–S not determined (Eq. 22).
TEST(Cli, CalibrateReplayReproducesThePaper) {
  const fs::path out = temp_dir("replay");
  CmdResult r = run("calibrate examples/calibrate/replay-detailed.json --quiet --out " + (out / "d").string());
  ASSERT_EQ(r.rc, 0) << r.output;
  std::ifstream in(out / "d" / "calibration.json");
  const json d = json::parse(in);
  std::map<std::string, json> by_pair;
  for (const json& c : d["coefficients"]) by_pair[c["pair"]] = c;
  // Least squares through Table 8 at the mean of the five (x + y)/2 replicates (23.673 deg).
  const double x8[] = {0.01, 0.05, 0.10, 0.15}, y8[] = {23.31, 23.61, 23.89, 24.07};
  double xm = 0, ym = 0, sxy = 0, sxx = 0;
  for (int k = 0; k < 4; ++k) xm += x8[k] / 4, ym += y8[k] / 4;
  for (int k = 0; k < 4; ++k) sxy += (x8[k] - xm) * (y8[k] - ym), sxx += (x8[k] - xm) * (x8[k] - xm);
  const double target = (22.88 + 23.02 + 23.88 + 24.49 + 22.42 + 23.17 + 24.48 + 23.96 + 24.10 + 24.33) / 10;
  EXPECT_NEAR(by_pair["HT-SC"]["value"].get<double>(), xm + (target - ym) / (sxy / sxx), 1e-6);
  EXPECT_NEAR(by_pair["HT-SC"]["value"].get<double>(), 0.0683, 0.001);
  EXPECT_NEAR(by_pair["SC-S"]["value"].get<double>(), 0.1695, 0.001);
  EXPECT_FALSE(by_pair["HT-S"]["identifiable"].get<bool>());
  EXPECT_EQ(d["simulations"], 0);

  r = run("calibrate examples/calibrate/replay-unified.json --quiet --out " + (out / "u").string());
  ASSERT_EQ(r.rc, 0) << r.output;
  std::ifstream in2(out / "u" / "calibration.json");
  const json u = json::parse(in2);
  // Eq. 25's least-squares line through Table 9 at 27.16 deg.
  EXPECT_NEAR(u["coefficients"][0]["value"].get<double>(), (27.16 - 20.50625) / 71.875, 1e-4);
  fs::remove_all(out);
}

}  // namespace

namespace {

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// `demcal study` on a tiny version of the example (one experiment at 4 % of the seeds, one
// switch): the baseline and the switch, 4 replicates each. Run again on the same evaluation
// cache, every simulation comes from it and the study is the same.
TEST(Cli, StudyTinyExampleAndItsCache) {
  const fs::path out = temp_dir("study");
  const std::string tiny =
      " --quiet --set 'experiments=[\"S-Al\"]' --set 'observables=[\"angle\"]'"
      " --set 'terms=[{\"effect\": \"rolling_model:rvd\"}]' --set dem.count_scale=0.04 --set dem.max_s=4"
      " --set dem.workers=2 --set cache=" + (out / "cache.db").string();
  CmdResult r = run("study examples/study/paper-terms.json --out " + (out / "a").string() + tiny);
  ASSERT_EQ(r.rc, 0) << r.output;
  const json a = read_json(out / "a" / "study.json");
  EXPECT_EQ(a["simulations"], 2 * 4);
  EXPECT_EQ(a["cached"], 0);
  ASSERT_EQ(a["terms"].size(), 1u);
  EXPECT_EQ(a["terms"][0]["points"][0]["label"], "on");
  EXPECT_TRUE(fs::exists(out / "a" / "report.md"));
  EXPECT_TRUE(fs::exists(out / "a" / "tornado_S-Al_angle.svg"));

  r = run("study examples/study/paper-terms.json --out " + (out / "b").string() + tiny);
  ASSERT_EQ(r.rc, 0) << r.output;
  const json b = read_json(out / "b" / "study.json");
  EXPECT_EQ(b["simulations"], 0);
  EXPECT_EQ(b["cached"], 2 * 4);
  EXPECT_EQ(b["baseline"], a["baseline"]);
  EXPECT_EQ(b["terms"], a["terms"]);

  r = run("study examples/study/paper-terms.json --out " + (out / "c").string() + tiny + " --set replicates=2");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("replicates"), std::string::npos) << r.output;
  fs::remove_all(out);
}

}  // namespace
