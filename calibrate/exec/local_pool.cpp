// The local executor: a pool of threads over the tasks, each thread taking the next task.
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "calibrate/exec/executor.h"
#include "dem/errors.h"

namespace demcal::calib {

using nlohmann::json;

std::vector<EvalOutcome> LocalPool::run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) {
  std::vector<EvalOutcome> out(tasks.size());
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    while (true) {
      const size_t k = next++;
      if (k >= tasks.size()) return;
      try {
        out[k] = calls.run(tasks[k], calls.on_step);
        if (calls.done) calls.done(k, out[k]);
      } catch (const Cancelled&) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        failure = std::current_exception();
        next = tasks.size();
      }
    }
  };
  const int n = std::max(1, std::min<int>(workers_, static_cast<int>(tasks.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return out;
}

std::string encode_outcome(const EvalOutcome& o) {
  json files = json::object();
  for (const auto& [name, text] : o.files) files[name] = text;
  return json{{"ok", o.ok}, {"result", o.result}, {"error", o.error}, {"wall_s", o.wall_s},
              {"files", files}, {"cancelled", o.cancelled}}
      .dump();
}

EvalOutcome decode_outcome(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::runtime_error("malformed evaluation outcome from a worker");
  EvalOutcome o;
  o.ok = j.value("ok", false);
  o.result = j.value("result", std::string());
  o.error = j.value("error", std::string());
  o.wall_s = j.value("wall_s", 0.0);
  o.cancelled = j.value("cancelled", false);
  const auto files = j.find("files");  // absent or not an object: a hostile or broken worker
  if (files != j.end() && files->is_object()) {
    for (auto it = files->begin(); it != files->end(); ++it) o.files.emplace_back(it.key(), it.value().get<std::string>());
  }
  return o;
}

}  // namespace demcal::calib
