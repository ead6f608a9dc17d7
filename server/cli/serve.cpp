// demcal serve: the calibration service — REST API, SQLite job store, runner, status page.
// SIGTERM / SIGINT stop it gracefully: no new requests, running jobs interrupted and left in
// the queue, so the next start on the same database resumes them (as after a crash).
//
// With --executor mpi (under mpirun, docs/mpi.md) rank 0 is the service and sends every job's
// DEM evaluations to the other ranks, which only simulate: they ignore SIGTERM / SIGINT and
// leave when rank 0 stops them, so a SIGTERM to rank 0 or to mpirun ends the launch cleanly.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "server/cli/commands.h"
#include "calibrate/io/sandbox.h"
#include "server/service/guarded_server.h"
#include "server/service/http_api.h"
#include "server/service/job_store.h"
#include "server/service/runner.h"

namespace demcal::cli {

namespace fs = std::filesystem;

namespace {

bool is_loopback(const std::string& bind) {
  return bind == "127.0.0.1" || bind == "localhost" || bind == "::1" || bind.rfind("127.", 0) == 0;
}

}  // namespace

/// The data roots as a sandbox; prints the reason and returns false when one cannot be read.
bool make_sandbox(const ServeOptions& o, io::PathSandbox& sandbox) {
  std::error_code ec;
  for (const std::string& root : o.data_roots) {
    const fs::path canonical = fs::canonical(root, ec);
    if (ec) {
      std::cerr << "error: --data-root " << root << ": " << ec.message() << "\n";
      return false;
    }
    sandbox.roots.push_back(canonical.string());
  }
  sandbox.max_file_bytes = static_cast<std::uintmax_t>(o.max_file_mib * 1024 * 1024);
  return true;
}

int run_serve(const ServeOptions& o) {
  // Signals go to one thread that stops everything; the others never see them. Blocked before
  // MPI starts its own threads, which inherit the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  // Under MPI the farm is destroyed (its workers told to stop) before the session ends MPI, and
  // after the runner and the HTTP server (declared later, destroyed first).
  std::optional<calib::MpiSession> session;
  std::optional<calib::MpiFarm> farm;
  if (o.exec.executor == "mpi") {
    try {
      session.emplace();
    } catch (const std::exception& e) {
      std::cerr << "error: --executor mpi: " << e.what() << "\n";
      return 1;
    }
    farm.emplace(*session, calib::MpiFarmSettings{o.exec.mpi_silence_s, nullptr});
    if (farm->rank() > 0) {  // a worker: the jobs' tasks, until rank 0 says stop
      io::PathSandbox sandbox;
      if (!make_sandbox(o, sandbox)) return 2;
      farm->serve(calib::failing_runner("a service task without its job"),
                  [&](const std::string& text) { return service::open_farm_job(text, &sandbox); });
      return 0;
    }
  }

  std::string token = o.token;
  if (token.empty()) {
    if (const char* t = std::getenv("DEMCAL_TOKEN")) token = t;
  }
  if (!is_loopback(o.bind) && token.empty()) {
    std::cerr << "error: --bind " << o.bind << " is reachable from other machines; give --token (or DEMCAL_TOKEN) "
              << "so that POST requests need it\n";
    return 2;
  }
  if (o.token_for_reads && token.empty()) {
    std::cerr << "error: --token-for-reads needs --token (or DEMCAL_TOKEN)\n";
    return 2;
  }
  std::error_code ec;
  const fs::path db_path = fs::absolute(o.db);
  fs::create_directories(db_path.parent_path(), ec);
  const std::string jobs_dir = o.jobs_dir.empty() ? (db_path.parent_path() / "jobs").string() : o.jobs_dir;
  fs::create_directories(jobs_dir, ec);
  if (ec) {
    std::cerr << "error: cannot create " << jobs_dir << ": " << ec.message() << "\n";
    return 2;
  }
  std::string web_root = o.web_root.empty() ? std::string(DEMCAL_WEB_ROOT) : o.web_root;
  if (!fs::is_regular_file(fs::path(web_root) / "index.html")) {
    spdlog::warn("no status page at {} (index.html missing); the API works without it", web_root);
    web_root.clear();
  }

  // One server per database: a second one is refused here, not by a locked database later.
  // The lock goes with the process (kill -9 included).
  const std::string lock_path = db_path.string() + ".lock";
  const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    std::cerr << "error: another demcal serve is using " << db_path.string() << " (its lock " << lock_path
              << " is held); stop it or give another --db\n";
    if (lock_fd >= 0) ::close(lock_fd);
    return 1;
  }
  if (::ftruncate(lock_fd, 0) == 0) {
    const std::string pid = std::to_string(::getpid()) + "\n";
    (void)!::write(lock_fd, pid.data(), pid.size());
  }

  io::PathSandbox sandbox;
  if (!make_sandbox(o, sandbox)) return 2;

  std::unique_ptr<service::JobStore> store;
  std::unique_ptr<calib::EvalCache> cache;
  try {
    store = std::make_unique<service::JobStore>(db_path.string());
    cache = std::make_unique<calib::EvalCache>(db_path.string());
  } catch (const std::exception& e) {
    std::cerr << "error: cannot open the database " << db_path << ": " << e.what() << "\n";
    return 1;
  }
  int crashed = 0, resumed = 0;
  try {
    resumed = store->requeue_interrupted(o.max_attempts, &crashed);
  } catch (const std::exception& e) {
    std::cerr << "error: cannot read the job queue in " << db_path << ": " << e.what() << "\n";
    return 1;
  }
  if (crashed > 0) {
    spdlog::warn("{} job(s) failed: the server stopped without warning while running each of them {} times", crashed,
                 o.max_attempts);
  }
  service::RunnerOptions ro;
  ro.workers = o.workers;
  ro.base_dir = fs::current_path().string();
  ro.sim_workers = o.sim_workers;
  ro.sandbox = &sandbox;
  ro.farm = farm ? &*farm : nullptr;
  service::Runner runner(*store, *cache, ro);

  service::GuardedServer server(o.connections);
  server.set_read_timeout(o.io_timeout_s);
  server.set_write_timeout(o.io_timeout_s);
  server.set_keep_alive_timeout(5);
  server.set_keep_alive_max_count(100);
  service::ApiOptions api;
  api.web_root = web_root;
  api.token = token;
  api.token_for_reads = o.token_for_reads;
  api.base_dir = fs::current_path().string();
  api.sandbox = &sandbox;
  api.jobs_dir = jobs_dir;
  api.allowed_hosts = o.allowed_hosts;
  api.cors_origins = o.cors_origins;
  api.bind = o.bind;
  api.port = o.port;
  api.limits = o.limits;
  api.limits.max_body_bytes = static_cast<std::size_t>(o.max_body_mib * 1024 * 1024);
  service::install_routes(server, *store, runner, api);
  server.set_logger([&](const httplib::Request& req, const httplib::Response& res) {
    if (!o.quiet && req.path.find("/events") == std::string::npos && req.method != "GET") {
      spdlog::info("{} {} -> {}", req.method, req.path, res.status);
    }
  });
  if (!server.bind_with_backlog(o.bind, o.port, 1024)) {
    std::cerr << "error: cannot listen on " << o.bind << ":" << o.port << "\n";
    return 1;
  }
  runner.start();
  if (farm) {
    spdlog::info("MPI task farm: {} ranks, rank 0 serves and runs the jobs, {} simulate", session->size(),
                 session->size() - 1);
  }
  std::atomic<bool> keeper_stop{false};
  std::thread keeper([&] {  // the farm's idle workers pinged while no job runs a batch
    while (farm && !keeper_stop) {
      farm->keep_alive();
      for (int k = 0; k < 10 && !keeper_stop; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  spdlog::info("demcal serving http://{}:{}/ (database {}, jobs in {}, {} job worker(s){})", o.bind, o.port,
               db_path.string(), jobs_dir, o.workers,
               resumed > 0 ? ", resuming " + std::to_string(resumed) + " interrupted job(s)" : "");
  std::thread stopper([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    spdlog::info("signal {}: stopping (running jobs stay queued for the next start)", sig);
    runner.shutdown();
    server.stop();
  });
  server.listen_after_bind();
  if (!runner.stopping()) {  // listen failed on its own: let the stopper thread go
    pthread_kill(stopper.native_handle(), SIGTERM);
  }
  stopper.join();
  keeper_stop = true;
  keeper.join();
  if (farm) farm->stop_workers();
  spdlog::info("stopped");
  return 0;
}

}  // namespace demcal::cli
