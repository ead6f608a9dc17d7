// The evaluation cache: a stored evaluation comes back for the same job only, survives
// reopening the file, and lets the DEM simulator skip a finished simulation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/effects/effect.h"
#include "calibrate/simulators/dem_simulator.h"
#include "dem/contact/table.h"
#include "dem/errors.h"

namespace demcal::calib {
namespace {

namespace fs = std::filesystem;

/// The database file and SQLite's write-ahead log and shared-memory index beside it.
void remove_db(const fs::path& p) {
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(p.string() + suffix);
}

fs::path temp_db(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("demcal_" + name + "_" + std::to_string(::getpid()) + ".db");
  remove_db(p);
  return p;
}

TEST(EvalCache, RoundTripAndReopen) {
  const fs::path db = temp_db("cache");
  {
    EvalCache c(db.string());
    EXPECT_FALSE(c.find("{\"a\":1}"));
    c.store("{\"a\":1}", "E1", "{\"angle_deg\":20}", 3.5);
    const auto hit = c.find("{\"a\":1}");
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->result_json, "{\"angle_deg\":20}");
    EXPECT_EQ(hit->wall_s, 3.5);
    EXPECT_FALSE(c.find("{\"a\":2}"));
  }
  EvalCache again(db.string());
  EXPECT_EQ(again.size(), 1);
  EXPECT_TRUE(again.find("{\"a\":1}"));
  EXPECT_EQ(EvalCache::key_of("x"), EvalCache::key_of("x"));
  EXPECT_NE(EvalCache::key_of("x"), EvalCache::key_of("y"));
  remove_db(db);
}

TEST(DemSimulator, SecondRequestComesFromTheCache) {
  std::ifstream in("examples/paper/paper-maize-2020.json");
  const MeasuredDataSet data = parse_measured_data(nlohmann::json::parse(in), "paper");
  const fs::path db = temp_db("dem");
  EvalCache cache(db.string());
  DemSettings s;
  s.stiffness_scale = 0.001;
  s.count_scale = 0.06;  // 51 spheres: seconds
  DemSimulator sim(data, s, &cache);
  ParamValues p;
  for (const std::string& name : pair_names()) p[name] = 0.1;
  const EvalRequest r{"S-Al", p, 0, {}};
  const Observation first = sim.evaluate({r})[0];
  ASSERT_TRUE(first.ok) << first.error;
  EXPECT_FALSE(first.cached);
  EXPECT_EQ(sim.simulations_run(), 1);
  const Observation second = sim.evaluate({r})[0];
  EXPECT_TRUE(second.cached);
  EXPECT_EQ(sim.simulations_run(), 1);
  EXPECT_EQ(second.angle, first.angle);  // a cached observation is the fresh one, bit for bit
  EXPECT_EQ(second.angle_x, first.angle_x);
  EXPECT_EQ(second.angle_y, first.angle_y);
  EXPECT_EQ(second.pile_height, first.pile_height);
  EXPECT_EQ(second.pile_diameter, first.pile_diameter);
  // A different coefficient is a different job.
  p["S-S"] = 0.12;
  EXPECT_NE(sim.key_text(r), sim.key_text({"S-Al", p, 0, {}}));
  // The job carries the explicit stiffness scale and the scaled seed count.
  const nlohmann::json job = nlohmann::json::parse(sim.key_text(r));
  EXPECT_EQ(job["time"]["stiffness_scale"], 0.001);
  EXPECT_EQ(job["composition"]["S"], 51);
  // Another simulator with the same settings (a later run) makes the same key; threads and
  // workers are not physics.
  DemSettings s2 = s;
  s2.threads = 2;
  s2.workers = 2;
  DemSimulator again(data, s2, nullptr);
  EXPECT_EQ(again.key_text(r), sim.key_text(r));
  // Every effect of the registry changes the key when switched on away from its absent value.
  for (const Effect& e : effects_for(data.raw)) {
    const double on = e.is_switch() ? 1.0 : (e.off < e.hi ? e.off + 0.5 * (e.hi - e.off) : e.lo);
    bool changes = false;  // on some experiment: a wall effect acts where its material is
    for (const std::string id : {"S-Al", "MIX-Glass"}) {
      changes = changes || sim.key_text({id, p, 0, {{e.name, on}}}) != sim.key_text({id, p, 0, {}});
    }
    EXPECT_TRUE(changes) << e.name;
  }
  remove_db(db);
}

TEST(DemSimulator, RollingLawFromTheTable) {
  std::ifstream in("examples/paper/paper-maize-2020.json");
  const MeasuredDataSet data = parse_measured_data(nlohmann::json::parse(in), "paper");
  ParamValues p;
  for (const std::string& name : pair_names()) p[name] = 0.1;
  DemSettings s;
  s.rolling_model = "rvd";
  const DemSimulator sim(data, s, nullptr);
  const io::SimulateJob job = sim.job_for({"MIX-Al", p, 0, {}});
  const auto& it = job.def.world.interactions;
  for (int a = 0; a < it.n_species; ++a) {
    for (int b = 0; b < it.n_species; ++b) EXPECT_STREQ(it.get_pair(a, b).model_name(dem::Kind::kRolling), "rvd");
  }
  // The effect of another rolling row switches every entry, walls included.
  const io::SimulateJob epsd = sim.job_for({"MIX-Al", p, 0, {{"rolling_model:epsd", 1.0}}});
  EXPECT_STREQ(epsd.def.world.interactions.get_wall(0, epsd.def.container_material).model_name(dem::Kind::kRolling),
               "epsd");
  s.rolling_model = "lse";
  try {
    DemSimulator bad(data, s, nullptr);
    ADD_FAILURE() << "an unknown rolling law was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "dem.rolling_model");
    EXPECT_NE(e.rule.find("rvd"), std::string::npos) << e.rule;  // the table's names
  }
}

TEST(Effects, EveryOtherRollingRowIsACandidate) {
  std::ifstream in("examples/paper/paper-maize-2020.json");
  const nlohmann::json data = nlohmann::json::parse(in);
  auto names = [&](const std::string& declared) {
    std::set<std::string> out;
    for (const Effect& e : effects_for(data, declared)) {
      if (e.name.rfind("rolling_model:", 0) == 0) out.insert(e.name.substr(14));
    }
    return out;
  };
  EXPECT_EQ(names("cdt"), (std::set<std::string>{"epsd", "rvd"}));
  EXPECT_EQ(names("rvd"), (std::set<std::string>{"cdt", "epsd"}));
  EXPECT_EQ(find_effect(data, "rolling_model:rvd").verification, "rolling");
}

}  // namespace
}  // namespace demcal::calib
