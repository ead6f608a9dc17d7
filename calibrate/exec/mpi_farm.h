// The MPI task farm: rank 0 runs the method and hands each evaluation task to a worker rank as
// it becomes free; the worker ranks build the same simulate job from the task's request, run it
// single-threaded and send back the result document (calibrate/exec/executor.h). Only rank 0
// touches the evaluation cache and the output folder.
//
// A worker that dies or stops answering: a busy worker sends a heartbeat at least once per wall
// second of its run (the DEM's progress callback), and one that stays silent for `silence_s`
// is taken for dead, its task goes back to the queue and to the next free worker; when no
// worker is left, rank 0 runs the remaining tasks itself. A late answer from a worker taken for
// dead is ignored, so a task's outcome is always one complete result. Whether the survivors
// live on at all is up to the launcher: Open MPI's mpirun ends the whole job when one rank dies
// unless it is started with --enable-recovery (docs/mpi.md, with what was measured).
//
// Threads: MPI is initialised MPI_THREAD_SERIALIZED, and every MPI call of rank 0 is made under
// the farm's lock, so run(), keep_alive() and stop_workers() may be called from any threads at
// once: the runs are serialized onto the farm one batch at a time (a batch holds every worker
// until its last task is back; two jobs' batches alternate). A run waiting for the lock still
// watches its stop flag. A worker makes its MPI calls from the thread that calls serve().
//
// Jobs (the service, docs/mpi.md): a run may name a FarmJob, the text from which a worker builds
// the job's task runner (serve's `open`); rank 0 sends it to a worker before that worker's first
// task of the job, and both sides remember the last kJobsKept jobs per worker, so the text
// crosses the wire once per job and worker. A run without a job uses serve's `runner` (the CLI,
// where every rank read the same job file).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "calibrate/exec/executor.h"

namespace demcal::calib {

/// MPI_Init_thread on construction, MPI_Finalize on destruction; one per process.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

struct MpiFarmSettings {
  /// A busy worker silent for this long is taken for dead; an idle worker that hears nothing
  /// from rank 0 for 4 × this long leaves (rank 0 pings idle workers while it waits) (unit: s).
  double silence_s = 120;
  const std::atomic<bool>* stop = nullptr;  ///< rank 0: set → run() throws Cancelled
};

/// A job whose tasks a worker runs with a runner built from `text` (MpiFarm::serve's `open`).
struct FarmJob {
  std::uint64_t id = 0;  ///< MpiFarm::new_job_id(); 0 = none
  std::string text;
};

/// A worker's runner for a job's text; throws (std::exception) when the text names no runnable
/// job: every task of that job is then answered with the reason.
using JobOpener = std::function<TaskRunner(const std::string& text)>;

class MpiFarm : public Executor {
 public:
  static constexpr size_t kJobsKept = 4;  ///< jobs a worker keeps a runner of
  MpiFarm(const MpiSession& session, MpiFarmSettings settings);
  ~MpiFarm() override;  ///< rank 0: stop_workers()
  std::string name() const override { return "mpi"; }
  /// Rank 0 only: run(tasks, calls, nullptr, settings.stop).
  std::vector<EvalOutcome> run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) override;
  /// Rank 0 only; thread-safe (runs are serialized). `job`: the job the workers run the tasks
  /// of (null: serve's `runner`); `stop` set → throws Cancelled, also while waiting for the farm.
  std::vector<EvalOutcome> run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls, const FarmJob* job,
                               const std::atomic<bool>* stop);
  /// Ranks > 0: answers tasks with `runner` (or, for a task of a job, the runner `open` made of
  /// the job's text) until rank 0 says stop; returns the tasks answered. A stop that comes
  /// while a task runs ends that run (at its next heartbeat) and is obeyed.
  int serve(const TaskRunner& runner, const JobOpener& open = {});
  /// Rank 0, between runs (the service's idle time): reads what the workers sent and pings the
  /// idle ones, so that they do not leave; does nothing while a run holds the farm.
  void keep_alive();
  /// Rank 0: a new job id (thread-safe).
  std::uint64_t new_job_id();
  /// Rank 0: tells every worker to leave its serve() loop (once; later calls do nothing).
  void stop_workers();
  int rank() const { return rank_; }
  int workers_alive() const { return static_cast<int>(alive_.size()); }
  /// Rank 0: how many workers were taken for dead so far.
  int workers_lost() const { return lost_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Busy {
    std::uint64_t id = 0;
    size_t task = 0;          ///< index in the current run(); kStale for an earlier, cancelled run
    Clock::time_point heard;  ///< last message from the worker
  };
  static constexpr size_t kStale = static_cast<size_t>(-1);
  void send(int to, int tag, std::string text);
  void reap_sends(bool cancel_all);
  void drain_sends(double s);
  void lose(int worker, const std::string& why);
  void send_task(int worker, size_t k, const EvalTask& task, const FarmJob* job);
  /// Busy workers silent for longer than the silence: taken for dead; with `queue`, their
  /// tasks (not a cancelled run's) go back to its front.
  void drop_silent(Clock::time_point now, std::deque<size_t>* queue);
  void ping_idle(Clock::time_point now);
  MpiFarmSettings settings_;
  std::timed_mutex mutex_;     ///< held by every rank-0 call that touches MPI
  std::atomic<std::uint64_t> next_job_{1};
  std::map<int, std::deque<std::uint64_t>> known_;  ///< worker → the jobs it keeps, oldest first
  Clock::time_point last_ping_ = Clock::now();
  int rank_ = 0, size_ = 1;
  std::set<int> alive_;        ///< workers not taken for dead
  std::map<int, Busy> busy_;   ///< worker → its task
  std::uint64_t next_id_ = 1;
  int lost_ = 0;
  bool stopped_ = false;
  struct Pending;              ///< an MPI_Isend and its buffer
  std::vector<std::unique_ptr<Pending>> sends_;
};

/// One job's view of a shared farm (the service: every job its own): runs name the job and
/// watch the job's stop flag.
class MpiFarmJob : public Executor {
 public:
  MpiFarmJob(MpiFarm& farm, std::string text, const std::atomic<bool>* stop)
      : farm_(farm), job_{farm.new_job_id(), std::move(text)}, stop_(stop) {}
  std::string name() const override { return "mpi"; }
  std::vector<EvalOutcome> run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) override {
    return farm_.run(tasks, calls, &job_, stop_);
  }

 private:
  MpiFarm& farm_;
  FarmJob job_;
  const std::atomic<bool>* stop_;
};

}  // namespace demcal::calib
