// demcal serve: the calibration service — REST API, SQLite job store, runner, status page.
// SIGTERM / SIGINT stop it gracefully: no new requests, running jobs interrupted and left in
// the queue, so the next start on the same database resumes them (as after a crash).
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include <spdlog/spdlog.h>

#include "server/cli/commands.h"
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

int run_serve(const ServeOptions& o) {
  std::string token = o.token;
  if (token.empty()) {
    if (const char* t = std::getenv("DEMCAL_TOKEN")) token = t;
  }
  if (!is_loopback(o.bind) && token.empty()) {
    std::cerr << "error: --bind " << o.bind << " is reachable from other machines; give --token (or DEMCAL_TOKEN) "
              << "so that POST requests need it\n";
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

  // Signals go to one thread that stops everything; the others never see them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::unique_ptr<service::JobStore> store;
  std::unique_ptr<calib::EvalCache> cache;
  try {
    store = std::make_unique<service::JobStore>(db_path.string());
    cache = std::make_unique<calib::EvalCache>(db_path.string());
  } catch (const std::exception& e) {
    std::cerr << "error: cannot open the database " << db_path << ": " << e.what() << "\n";
    return 1;
  }
  const int resumed = store->requeue_interrupted();
  service::Runner runner(*store, *cache, {o.workers, fs::current_path().string(), o.sim_workers});

  httplib::Server server;
  server.new_task_queue = [] { return new httplib::ThreadPool(32); };  // event streams hold a thread each
  service::ApiOptions api;
  api.web_root = web_root;
  api.token = token;
  api.base_dir = fs::current_path().string();
  api.jobs_dir = jobs_dir;
  service::install_routes(server, *store, runner, api);
  server.set_logger([&](const httplib::Request& req, const httplib::Response& res) {
    if (!o.quiet && req.path.find("/events") == std::string::npos && req.method != "GET") {
      spdlog::info("{} {} -> {}", req.method, req.path, res.status);
    }
  });
  if (!server.bind_to_port(o.bind.c_str(), o.port)) {
    std::cerr << "error: cannot listen on " << o.bind << ":" << o.port << "\n";
    return 1;
  }
  runner.start();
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
  spdlog::info("stopped");
  return 0;
}

}  // namespace demcal::cli
