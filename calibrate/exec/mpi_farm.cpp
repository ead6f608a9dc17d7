// The MPI task farm (calibrate/exec/mpi_farm.h). Messages are text on MPI_COMM_WORLD: rank 0
// sends a task as "<id>\n<task JSON>" (the JSON names its job, 0 for none), a job's text as
// "<job id>\n<text>" before the worker's first task of it, a worker answers "<id>\n<outcome
// JSON>" and sends heartbeats "<id> <t> <t_max> <phase> <steps> <wall_s>" while it runs; rank 0
// polls with MPI_Iprobe, so no call ever waits on a rank that may be gone. Messages from one
// rank to another arrive in the order sent (MPI's non-overtaking rule; the receiver probes any
// tag), so a job's text is always there before its tasks.
#include "calibrate/exec/mpi_farm.h"

#include <mpi.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "dem/errors.h"

namespace demcal::calib {

using nlohmann::json;

namespace {

enum Tag : int { kTask = 1, kStop = 2, kPing = 3, kBeat = 4, kResult = 5, kJob = 6 };
constexpr auto kPoll = std::chrono::microseconds(100);  // sleep between polls when nothing came
constexpr auto kIdlePoll = std::chrono::milliseconds(2);  // ... and after kIdleAfter of nothing
constexpr auto kIdleAfter = std::chrono::milliseconds(20);

/// The sleep before the next poll: short while messages come (a batch's tasks and answers
/// follow each other), longer once nothing has come for a while (a worker between jobs, rank
/// 0 waiting for piles of seconds), so that an idle rank does not spin (100 µs polling takes
/// about 13 % of a core).
std::chrono::microseconds poll_sleep(std::chrono::steady_clock::time_point last_message) {
  return std::chrono::steady_clock::now() - last_message > kIdleAfter ? kIdlePoll : kPoll;
}

double seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// A probed message's text, received.
std::string receive(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_CHAR, &n);
  std::string text(static_cast<size_t>(n), '\0');
  MPI_Recv(text.data(), n, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

/// "<id>\n<body>" split.
std::uint64_t split_id(const std::string& text, std::string* body) {
  const auto nl = text.find('\n');
  if (body) *body = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  return std::strtoull(text.c_str(), nullptr, 10);
}

/// Test only (scripts/test's dead-worker case): the rank named by DEMCAL_MPI_TEST_KILL_RANK
/// kills itself with SIGKILL when its first task arrives.
void maybe_die_for_test(int rank) {
  const char* k = std::getenv("DEMCAL_MPI_TEST_KILL_RANK");
  if (k && std::atoi(k) == rank) std::raise(SIGKILL);
}

}  // namespace

MpiSession::MpiSession() {
  // Open MPI begins MPI_Finalize with a fence over every rank of the job. After a worker has
  // died (mpirun --enable-recovery) that fence can wait for it forever: rank 0 and the live
  // workers were seen blocked in it with the results already written (tests/mpi, DeadWorker,
  // in one of two runs beside a busy core). The farm needs no such barrier: rank 0 stops only
  // after every answer it waits for has come, and each rank completes or cancels its own sends
  // before it finalizes (drain_sends). So the fence is skipped, unless the user set the
  // parameter; other MPI libraries ignore the variable.
  setenv("OMPI_MCA_async_mpi_finalize", "1", 0);
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed");
  }
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("this MPI library does not provide MPI_THREAD_SERIALIZED");
  }
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);  // a failed call returns; the farm decides
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

struct MpiFarm::Pending {
  std::string text;
  MPI_Request request = MPI_REQUEST_NULL;
  int to = 0;
};

MpiFarm::MpiFarm(const MpiSession& session, MpiFarmSettings settings)
    : settings_(settings), rank_(session.rank()), size_(session.size()) {
  for (int w = 1; w < size_; ++w) alive_.insert(w);
}

MpiFarm::~MpiFarm() {
  if (rank_ == 0) stop_workers();
}

void MpiFarm::send(int to, int tag, std::string text) {
  auto p = std::make_unique<Pending>();
  p->text = std::move(text);
  p->to = to;
  MPI_Isend(p->text.data(), static_cast<int>(p->text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD, &p->request);
  sends_.push_back(std::move(p));
  reap_sends(false);
}

/// Frees the buffers of finished sends; `cancel_all`: also gives up on the unfinished ones
/// (sends to workers that are gone never finish).
void MpiFarm::reap_sends(bool cancel_all) {
  std::vector<std::unique_ptr<Pending>> keep;
  for (auto& p : sends_) {
    int done = 0;
    MPI_Test(&p->request, &done, MPI_STATUS_IGNORE);
    if (done) continue;
    if (cancel_all) {
      MPI_Cancel(&p->request);
      MPI_Request_free(&p->request);
      p.release();  // MPI may still read the buffer of a freed request: leaked on purpose
      continue;
    }
    keep.push_back(std::move(p));
  }
  sends_ = std::move(keep);
}

void MpiFarm::lose(int worker, const std::string& why) {
  alive_.erase(worker);
  ++lost_;
  std::fprintf(stderr, "demcal: MPI worker rank %d %s; taken for dead (%d of %d workers left)\n", worker,
               why.c_str(), static_cast<int>(alive_.size()), size_ - 1);
}

std::uint64_t MpiFarm::new_job_id() { return next_job_++; }

void MpiFarm::send_task(int w, size_t k, const EvalTask& task, const FarmJob* job) {
  const std::uint64_t job_id = job ? job->id : 0;
  if (job_id != 0) {
    auto& known = known_[w];
    if (std::find(known.begin(), known.end(), job_id) == known.end()) {
      send(w, kJob, std::to_string(job_id) + "\n" + job->text);
      known.push_back(job_id);
      if (known.size() > kJobsKept) known.pop_front();  // the worker forgets the same one
    }
  }
  const std::uint64_t id = next_id_++;
  const json t = {{"request", task.request}, {"key", task.key}, {"want_files", task.want_files}, {"job", job_id}};
  send(w, kTask, std::to_string(id) + "\n" + t.dump());
  busy_[w] = {id, k, Clock::now()};
}

void MpiFarm::drop_silent(Clock::time_point now, std::deque<size_t>* queue) {
  for (auto b = busy_.begin(); b != busy_.end();) {
    if (seconds(now - b->second.heard) <= settings_.silence_s) {
      ++b;
      continue;
    }
    const int w = b->first;
    const size_t k = b->second.task;
    const bool requeue = queue && k != kStale;
    char why[160];
    std::snprintf(why, sizeof why, "sent nothing for %.0f s%s", settings_.silence_s,
                  requeue ? "; its task goes back to the queue" : "");
    if (requeue) queue->push_front(k);
    b = busy_.erase(b);
    lose(w, why);
  }
}

void MpiFarm::ping_idle(Clock::time_point now) {
  if (seconds(now - last_ping_) <= settings_.silence_s / 4) return;
  for (int w : alive_) {
    if (!busy_.count(w)) send(w, kPing, "0\n");
  }
  last_ping_ = now;
}

std::vector<EvalOutcome> MpiFarm::run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) {
  return run(tasks, calls, nullptr, settings_.stop);
}

void MpiFarm::keep_alive() {
  if (rank_ != 0) return;
  std::unique_lock<std::timed_mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || stopped_) return;  // a run pings on its own
  int flag = 0;
  MPI_Status st;
  while (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st) == MPI_SUCCESS && flag) {
    const int w = st.MPI_SOURCE;
    const std::uint64_t id = split_id(receive(st), nullptr);
    auto b = busy_.find(w);
    if (b == busy_.end() || b->second.id != id) continue;
    b->second.heard = Clock::now();
    if (st.MPI_TAG == kResult) busy_.erase(b);  // a task of a cancelled run: nobody waits for it
  }
  const auto now = Clock::now();
  drop_silent(now, nullptr);
  ping_idle(now);
  reap_sends(false);
}

std::vector<EvalOutcome> MpiFarm::run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls,
                                      const FarmJob* job, const std::atomic<bool>* stop) {
  if (rank_ != 0) throw std::logic_error("MpiFarm::run is for rank 0");
  std::unique_lock<std::timed_mutex> lock(mutex_, std::defer_lock);
  while (!lock.try_lock_for(std::chrono::milliseconds(50))) {  // another job's batch holds the farm
    if (stop && stop->load()) throw Cancelled();
  }
  if (stopped_) throw std::runtime_error("the MPI task farm has been stopped");
  std::vector<EvalOutcome> out(tasks.size());
  for (auto& [w, b] : busy_) b.task = kStale;  // from a cancelled run: their answers are dropped
  std::deque<size_t> queue;
  for (size_t k = 0; k < tasks.size(); ++k) queue.push_back(k);
  size_t remaining = tasks.size();
  auto last_message = Clock::now();
  while (remaining > 0) {
    if (stop && stop->load()) throw Cancelled();
    if (alive_.empty()) {  // nobody (left) to ask: rank 0 runs the rest itself, one at a time
      if (lost_ > 0) {
        std::fprintf(stderr, "demcal: no MPI worker left; rank 0 runs the remaining %zu tasks itself\n", queue.size());
      }
      for (size_t k : queue) {
        out[k] = calls.run(tasks[k], calls.on_step);
        if (calls.done) calls.done(k, out[k]);
      }
      return out;
    }
    for (int w : alive_) {  // hand out work to the free workers, in rank order
      if (queue.empty()) break;
      if (busy_.count(w)) continue;
      const size_t k = queue.front();
      queue.pop_front();
      send_task(w, k, tasks[k], job);
    }
    bool heard = false;
    int flag = 0;
    MPI_Status st;
    while (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st) == MPI_SUCCESS && flag) {
      heard = true;
      const int w = st.MPI_SOURCE;
      std::string body;
      const std::uint64_t id = split_id(receive(st), &body);
      auto b = busy_.find(w);
      if (b == busy_.end() || b->second.id != id || !alive_.count(w)) continue;  // late or stale
      b->second.heard = Clock::now();
      if (st.MPI_TAG == kBeat) {
        if (b->second.task == kStale || !calls.on_step) continue;
        std::istringstream in(body);
        dem::Progress p;
        in >> p.t >> p.t_max >> p.phase >> p.steps >> p.wall_s;
        if (in && p.t_max > 0) calls.on_step(p);  // not the task's arrival (all zero): a run's clock
        continue;
      }
      if (st.MPI_TAG != kResult) continue;
      const size_t k = b->second.task;
      busy_.erase(b);
      if (k == kStale) continue;
      try {
        out[k] = decode_outcome(body);
      } catch (const std::exception& e) {
        out[k] = {};
        out[k].error = std::string("rank ") + std::to_string(w) + ": " + e.what();
      }
      if (out[k].cancelled) out[k] = {false, "", "cancelled on its worker", 0, {}, false};
      --remaining;
      if (calls.done) calls.done(k, out[k]);
    }
    const auto now = Clock::now();
    drop_silent(now, &queue);
    ping_idle(now);
    if (heard) last_message = Clock::now();
    else std::this_thread::sleep_for(poll_sleep(last_message));
  }
  reap_sends(false);
  return out;
}

void MpiFarm::stop_workers() {
  if (rank_ != 0) return;
  std::lock_guard<std::timed_mutex> lock(mutex_);
  if (stopped_) return;
  stopped_ = true;
  for (int w = 1; w < size_; ++w) send(w, kStop, "0\n");
  drain_sends(2);
}

/// Gives the unfinished sends `s` seconds to leave, then stops waiting on the ones that cannot
/// (to ranks that are gone).
void MpiFarm::drain_sends(double s) {
  const auto until = Clock::now() + std::chrono::duration<double>(s);
  while (!sends_.empty() && Clock::now() < until) {
    reap_sends(false);
    std::this_thread::sleep_for(kPoll);
  }
  reap_sends(true);
}

int MpiFarm::serve(const TaskRunner& runner, const JobOpener& open) {
  if (rank_ == 0) throw std::logic_error("MpiFarm::serve is for ranks > 0");
  int answered = 0;
  std::deque<std::pair<std::uint64_t, TaskRunner>> jobs;  // the last kJobsKept jobs, oldest first
  auto job_runner = [&](std::uint64_t job_id) -> const TaskRunner* {
    if (job_id == 0) return &runner;
    for (const auto& [id, r] : jobs) {
      if (id == job_id) return &r;
    }
    return nullptr;
  };
  auto heard = Clock::now();
  while (true) {
    int flag = 0;
    MPI_Status st;
    if (MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st) != MPI_SUCCESS) {
      std::fprintf(stderr, "demcal: MPI rank %d cannot reach rank 0; leaving\n", rank_);
      drain_sends(0);
      return answered;
    }
    if (!flag) {
      if (seconds(Clock::now() - heard) > 4 * settings_.silence_s) {
        std::fprintf(stderr, "demcal: MPI rank %d heard nothing from rank 0 for %.0f s; leaving\n", rank_,
                     4 * settings_.silence_s);
        drain_sends(0);
        return answered;
      }
      std::this_thread::sleep_for(poll_sleep(heard));
      continue;
    }
    heard = Clock::now();
    std::string body;
    const std::uint64_t id = split_id(receive(st), &body);
    if (st.MPI_TAG == kStop) {
      drain_sends(2);
      return answered;
    }
    if (st.MPI_TAG == kJob) {
      TaskRunner r;
      try {
        if (!open) throw std::runtime_error("this worker serves one job only");
        r = open(body);
      } catch (const std::exception& e) {  // every task of the job gets the reason
        const std::string why = std::string("MPI rank ") + std::to_string(rank_) + ": cannot run the job: " + e.what();
        r = failing_runner(why);
      }
      jobs.emplace_back(id, std::move(r));
      if (jobs.size() > kJobsKept) jobs.pop_front();
      continue;
    }
    if (st.MPI_TAG != kTask) continue;
    maybe_die_for_test(rank_);
    const std::string sid = std::to_string(id);
    auto beat = [&](const dem::Progress& p) {
      char line[160];
      std::snprintf(line, sizeof line, "%s %.17g %.17g %d %lld %.17g", sid.c_str(), p.t, p.t_max, p.phase,
                    static_cast<long long>(p.steps), p.wall_s);
      send(0, kBeat, line);
      int stop = 0;  // rank 0 is leaving: this run's result would go unread
      MPI_Status s;
      if (MPI_Iprobe(0, kStop, MPI_COMM_WORLD, &stop, &s) == MPI_SUCCESS && stop) throw Cancelled();
    };
    EvalOutcome o;
    try {
      beat({});  // the task arrived
      const json t = json::parse(body);
      EvalTask task{t.at("request").get<std::string>(), t.at("key").get<std::string>(), t.value("want_files", false)};
      const TaskRunner* r = job_runner(t.value("job", std::uint64_t{0}));
      if (!r) throw std::runtime_error("a task of a job this rank was not sent");
      o = (*r)(task, beat);
    } catch (const Cancelled&) {
      continue;  // the stop is still queued: the loop reads it and leaves
    } catch (const std::exception& e) {
      o.ok = false;
      o.error = std::string("MPI rank ") + std::to_string(rank_) + ": " + e.what();
    }
    send(0, kResult, sid + "\n" + encode_outcome(o));
    ++answered;
    heard = Clock::now();
  }
}

}  // namespace demcal::calib
