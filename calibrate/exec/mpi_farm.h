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
// All MPI calls are made from the thread that calls run() (rank 0) or serve() (the others);
// MPI is initialised MPI_THREAD_SERIALIZED, so that thread need not be the main one.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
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

class MpiFarm : public Executor {
 public:
  MpiFarm(const MpiSession& session, MpiFarmSettings settings);
  ~MpiFarm() override;  ///< rank 0: stop_workers()
  std::string name() const override { return "mpi"; }
  /// Rank 0 only.
  std::vector<EvalOutcome> run(const std::vector<EvalTask>& tasks, const ExecutorCalls& calls) override;
  /// Ranks > 0: answers tasks with `runner` until rank 0 says stop; returns the tasks answered.
  int serve(const TaskRunner& runner);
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
  MpiFarmSettings settings_;
  int rank_ = 0, size_ = 1;
  std::set<int> alive_;        ///< workers not taken for dead
  std::map<int, Busy> busy_;   ///< worker → its task
  std::uint64_t next_id_ = 1;
  int lost_ = 0;
  bool stopped_ = false;
  struct Pending;              ///< an MPI_Isend and its buffer
  std::vector<std::unique_ptr<Pending>> sends_;
};

}  // namespace demcal::calib
