#include "calibrate/cache/eval_cache.h"

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

#include <cstdint>
#include <cstdio>

namespace demcal::calib {

EvalCache::EvalCache(const std::string& path)
    : db_(std::make_unique<SQLite::Database>(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE)) {
  // The service's job store writes to the same file from another connection: wait for its
  // lock instead of failing (its transactions last milliseconds).
  db_->setBusyTimeout(10000);
  db_->exec("PRAGMA journal_mode=WAL");
  db_->exec("PRAGMA synchronous=NORMAL");
  db_->exec(
      "CREATE TABLE IF NOT EXISTS evaluations ("
      " key TEXT PRIMARY KEY, experiment TEXT NOT NULL, job TEXT NOT NULL, result TEXT NOT NULL,"
      " wall_s REAL NOT NULL, created TEXT NOT NULL DEFAULT (datetime('now')))");
}

std::string EvalCache::key_of(const std::string& job_text) {
  // FNV-1a over the job text and the physics revision, twice with different offsets: 128 bits.
  auto fnv = [&](std::uint64_t h) {
    const std::string salted = job_text + "|physics-revision-" + std::to_string(kPhysicsRevision);
    for (unsigned char c : salted) {
      h ^= c;
      h *= 1099511628211ull;
    }
    return h;
  };
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(fnv(1469598103934665603ull)),
                static_cast<unsigned long long>(fnv(0x84222325cbf29ce4ull)));
  return buf;
}

std::optional<CachedEvaluation> EvalCache::find(const std::string& job_text) {
  std::lock_guard<std::mutex> lock(mutex_);
  SQLite::Statement q(*db_, "SELECT job, result, wall_s FROM evaluations WHERE key = ?");
  q.bind(1, key_of(job_text));
  if (!q.executeStep()) return std::nullopt;
  if (q.getColumn(0).getString() != job_text) return std::nullopt;
  return CachedEvaluation{q.getColumn(1).getString(), q.getColumn(2).getDouble()};
}

void EvalCache::store(const std::string& job_text, const std::string& experiment, const std::string& result_json,
                      double wall_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  SQLite::Transaction txn(*db_);
  SQLite::Statement ins(*db_,
                        "INSERT OR REPLACE INTO evaluations (key, experiment, job, result, wall_s) VALUES (?, ?, ?, ?, ?)");
  ins.bind(1, key_of(job_text));
  ins.bind(2, experiment);
  ins.bind(3, job_text);
  ins.bind(4, result_json);
  ins.bind(5, wall_s);
  ins.exec();
  txn.commit();
}

int EvalCache::size() {
  std::lock_guard<std::mutex> lock(mutex_);
  return db_->execAndGet("SELECT COUNT(*) FROM evaluations").getInt();
}

}  // namespace demcal::calib
