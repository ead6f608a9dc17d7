// The MPI task farm's own cost per task: rank 0 hands out tasks whose runner does nothing but
// return a result document of the size a DEM run's has (about 2 KB), so the time per task is
// the scheduling alone: the task message, the heartbeat, the answer and rank 0's polling.
//
//   mpirun -np R build/tests/mpi_farm_overhead [TASKS [BATCH]]
//
// prints the tasks, the ranks and the microseconds per task; exits 1 when an outcome is missing
// or out of order (a smoke test of the farm without the DEM).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "calibrate/exec/mpi_farm.h"

using namespace demcal::calib;

int main(int argc, char** argv) {
  const int tasks = argc > 1 ? std::atoi(argv[1]) : 2000;
  const int batch = argc > 2 ? std::atoi(argv[2]) : 100;
  MpiSession session;
  MpiFarm farm(session, MpiFarmSettings{30, nullptr});
  const std::string filler(2000, 'x');
  TaskRunner echo = [&](const EvalTask& t, const std::function<void(const demcal::dem::Progress&)>&) {
    EvalOutcome o;
    o.ok = true;
    o.result = "{\"request\":\"" + t.request + "\",\"filler\":\"" + filler + "\"}";
    return o;
  };
  if (session.rank() > 0) {
    farm.serve(echo);
    return 0;
  }
  int bad = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int done = 0; done < tasks; done += batch) {
    std::vector<EvalTask> b;
    for (int k = 0; k < batch; ++k) b.push_back({std::to_string(done + k), std::string(4000, 'k'), false});
    ExecutorCalls calls;
    calls.run = echo;
    const std::vector<EvalOutcome> out = farm.run(b, calls);
    for (int k = 0; k < batch; ++k) {
      if (!out[k].ok || out[k].result.find("\"request\":\"" + std::to_string(done + k) + "\"") == std::string::npos) ++bad;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  farm.stop_workers();
  std::printf("tasks %d, ranks %d (workers %d), batch %d: %.1f us per task%s\n", tasks, session.size(),
              session.size() - 1, batch, s / tasks * 1e6, bad ? ", OUTCOMES WRONG" : "");
  return bad ? 1 : 0;
}
