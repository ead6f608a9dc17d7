// The evaluation cache: every DEM evaluation stored in SQLite under a hash of everything that
// determines it — the complete simulate job it ran (scenario, materials, shapes, the rolling
// table, stiffness scale, seed, time settings) and the physics revision of the code — so that a
// rerun or a resumed calibration repeats no finished simulation.
//
// One connection, WAL mode, guarded by a mutex (evaluations take seconds, look-ups
// microseconds). A hit compares the stored job text with the requested one, so a hash collision
// cannot return a foreign result.
#pragma once

#include <SQLiteCpp/Database.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace demcal::calib {

/// Bump when a change to the DEM core changes results, so old cache entries are not reused.
constexpr int kPhysicsRevision = 5;

struct CachedEvaluation {
  std::string result_json;  ///< result.json of the run
  double wall_s = 0;        ///< what the run cost when it ran (unit: s)
};

class EvalCache {
 public:
  /// Opens (creating if needed) the database file; ":memory:" for tests.
  explicit EvalCache(const std::string& path);
  static std::string key_of(const std::string& job_text);

  std::optional<CachedEvaluation> find(const std::string& job_text);
  void store(const std::string& job_text, const std::string& experiment, const std::string& result_json,
             double wall_s);
  int size();

 private:
  std::mutex mutex_;
  std::unique_ptr<SQLite::Database> db_;
};

}  // namespace demcal::calib
