// Eigen (through the job code) comes before httplib.h: glibc's <resolv.h>, which httplib
// includes, defines the macro _res, a parameter name inside Eigen.
#include "calibrate/jobs/execute.h"
#include "server/service/http_api.h"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "calibrate/jobs/execute.h"
#include "dem/errors.h"
#include "server/generated/openapi_text.h"

namespace demcal::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kJson = "application/json";

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(2) + "\n", kJson);
}

void send_error(httplib::Response& res, int status, const std::string& field, const std::string& rule) {
  json e = {{"message", field.empty() ? rule : field + ": " + rule}};
  if (!field.empty()) e["field"] = field;
  e["rule"] = rule;
  send_json(res, status, {{"error", e}});
}

double seconds_between(const std::string& a, const std::string& b) {
  auto parse = [](const std::string& s) -> std::time_t {
    std::tm tm{};
    if (s.empty() || !strptime(s.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm)) return 0;
    return timegm(&tm);
  };
  const std::time_t ta = parse(a), tb = parse(b);
  return ta && tb ? std::difftime(tb, ta) : 0.0;
}

json job_json(const JobRecord& r, Runner& runner, bool with_document) {
  json progress = r.progress;
  if (r.state == "running") {
    json live = runner.live_progress(r.id);
    if (!live.is_null() && !live.empty()) progress = live;
  }
  if (progress.empty()) {
    progress = {{"phase", r.state}, {"done", 0}, {"planned", 0}, {"fraction", 0.0}, {"simulations", 0},
                {"cached", 0}, {"sim_time_s", 0.0}, {"sim_end_s", 0.0}};
  }
  if (r.state == "succeeded") progress["fraction"] = 1.0;
  const std::string end = r.finished_at.empty() ? utc_now() : r.finished_at;
  json j = {{"id", r.id},
            {"kind", r.kind},
            {"name", r.name},
            {"state", r.state},
            {"created_at", r.created_at},
            {"started_at", r.started_at.empty() ? json() : json(r.started_at)},
            {"finished_at", r.finished_at.empty() ? json() : json(r.finished_at)},
            {"elapsed_s", r.started_at.empty() ? 0.0 : seconds_between(r.started_at, end)},
            {"attempts", r.attempts},
            {"cancel_requested", r.cancel_requested},
            {"error", r.error.empty() ? json() : json(r.error)},
            {"progress", progress},
            {"links",
             {{"self", "/api/v1/jobs/" + std::to_string(r.id)},
              {"events", "/api/v1/jobs/" + std::to_string(r.id) + "/events"},
              {"result", "/api/v1/jobs/" + std::to_string(r.id) + "/result"},
              {"artifacts", "/api/v1/jobs/" + std::to_string(r.id) + "/artifacts"}}}};
  if (with_document) j["job"] = r.document;
  return j;
}

std::string content_type(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".json") return kJson;
  if (ext == ".csv") return "text/csv; charset=utf-8";
  if (ext == ".md") return "text/markdown; charset=utf-8";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".vtu") return "application/xml";
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".png") return "image/png";
  return "text/plain; charset=utf-8";
}

bool read_file(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return true;
}

/// The artifact's path when `name` stays inside `dir` (no "..", no absolute path, no link out).
std::optional<fs::path> artifact_path(const std::string& dir, const std::string& name) {
  if (name.empty() || name.find('\0') != std::string::npos || name.find('\\') != std::string::npos) return std::nullopt;
  const fs::path rel(name);
  if (rel.is_absolute()) return std::nullopt;
  for (const fs::path& part : rel) {
    if (part == ".." || part == ".") return std::nullopt;
  }
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(dir, ec);
  if (ec) return std::nullopt;
  const fs::path full = fs::weakly_canonical(root / rel, ec);
  if (ec) return std::nullopt;
  const std::string r = root.string() + "/", f = full.string();
  if (f.compare(0, r.size(), r) != 0) return std::nullopt;
  return full;
}

}  // namespace

const std::string& openapi_text() {
  static const std::string text = kOpenApiJson;
  return text;
}

void install_routes(httplib::Server& server, JobStore& store, Runner& runner, const ApiOptions& options) {
  server.set_payload_max_length(options.max_body_bytes);

  auto authorised = [options](const httplib::Request& req, httplib::Response& res) {
    if (options.token.empty()) return true;
    if (req.get_header_value("Authorization") == "Bearer " + options.token) return true;
    send_error(res, 401, "Authorization", "this server needs 'Authorization: Bearer <token>' on POST requests");
    return false;
  };
  auto job_id = [](const httplib::Request& req) { return std::stoll(req.matches[1].str()); };
  auto find_job = [&store](std::int64_t id, httplib::Response& res) -> std::optional<JobRecord> {
    std::optional<JobRecord> r = store.get(id);
    if (!r) send_error(res, 404, "id", "no job " + std::to_string(id));
    return r;
  };

  server.Get("/api/v1/health", [&store, &runner](const httplib::Request&, httplib::Response& res) {
    const JobCounts c = store.counts();
    send_json(res, 200,
              {{"status", runner.stopping() ? "stopping" : "ok"},
               {"version", DEMCAL_VERSION},
               {"workers", runner.workers()},
               {"jobs",
                {{"queued", c.queued}, {"running", c.running}, {"succeeded", c.succeeded}, {"failed", c.failed},
                 {"cancelled", c.cancelled}}}});
  });

  server.Get("/api/v1/openapi.json", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(openapi_text(), kJson);
  });

  server.Post("/api/v1/jobs", [&store, &runner, options, authorised](const httplib::Request& req, httplib::Response& res) {
    if (!authorised(req, res)) return;
    json doc;
    try {
      doc = json::parse(req.body);
    } catch (const json::parse_error& e) {
      send_error(res, 400, "(body)", std::string("is not valid JSON: ") + e.what());
      return;
    }
    jobs::PreparedJob job;
    try {
      job = jobs::prepare_job(doc, options.base_dir);
    } catch (const InputError& e) {
      send_error(res, 400, e.field, e.rule);
      return;
    } catch (const std::exception& e) {
      send_error(res, 400, "(document)", e.what());
      return;
    }
    const std::string name = job.name.empty() ? job.kind + " job" : job.name;
    const std::int64_t id = store.insert(job.kind, name, doc, options.jobs_dir);
    runner.wake();
    const std::string location = "/api/v1/jobs/" + std::to_string(id);
    res.set_header("Location", location);
    send_json(res, 201, {{"id", id}, {"location", location}, {"state", "queued"}});
  });

  server.Get("/api/v1/jobs", [&store, &runner](const httplib::Request& req, httplib::Response& res) {
    const std::string state = req.get_param_value("state");
    if (!state.empty() && state != "queued" && state != "running" && state != "succeeded" && state != "failed" &&
        state != "cancelled") {
      send_error(res, 400, "state", "must be queued, running, succeeded, failed or cancelled");
      return;
    }
    int offset = 0, limit = 50;
    try {
      if (req.has_param("offset")) offset = std::stoi(req.get_param_value("offset"));
      if (req.has_param("limit")) limit = std::stoi(req.get_param_value("limit"));
    } catch (const std::exception&) {
      send_error(res, 400, "offset/limit", "must be whole numbers");
      return;
    }
    if (offset < 0 || limit < 1 || limit > 500) {
      send_error(res, 400, "offset/limit", "needs offset >= 0 and 1 <= limit <= 500");
      return;
    }
    int total = 0;
    json list = json::array();
    for (const JobRecord& r : store.list(state, offset, limit, total)) list.push_back(job_json(r, runner, false));
    send_json(res, 200, {{"jobs", list}, {"total", total}, {"offset", offset}, {"limit", limit}});
  });

  server.Get(R"(/api/v1/jobs/(\d+))", [&, find_job, job_id](const httplib::Request& req, httplib::Response& res) {
    if (auto r = find_job(job_id(req), res)) send_json(res, 200, job_json(*r, runner, true));
  });

  server.Get(R"(/api/v1/jobs/(\d+)/evaluations)", [&, find_job, job_id](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(job_id(req), res);
    if (!r) return;
    json list = json::array();
    for (const EvaluationRecord& e : store.evaluations(r->id)) {
      json row = e.row;
      row["index"] = e.index;
      list.push_back(row);
    }
    send_json(res, 200, {{"job", r->id}, {"evaluations", list}});
  });

  server.Post(R"(/api/v1/jobs/(\d+)/cancel)", [&, find_job, job_id, authorised](const httplib::Request& req, httplib::Response& res) {
    if (!authorised(req, res)) return;
    auto r = find_job(job_id(req), res);
    if (!r) return;
    if (is_terminal(r->state)) {
      send_error(res, 409, "state", "job " + std::to_string(r->id) + " has already " +
                                        (r->state == "succeeded" ? "succeeded" : "ended (" + r->state + ")"));
      return;
    }
    store.request_cancel(r->id);
    runner.cancel(r->id);
    runner.wake();
    send_json(res, 202, job_json(*store.get(r->id), runner, false));
  });

  server.Get(R"(/api/v1/jobs/(\d+)/result)", [&, find_job, job_id](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(job_id(req), res);
    if (!r) return;
    if (r->state != "succeeded") {
      send_error(res, 409, "state", "job " + std::to_string(r->id) + " is " + r->state + "; its result exists once it has succeeded");
      return;
    }
    std::string text;
    if (!read_file(fs::path(r->out_dir) / jobs::result_file_name(r->kind), text)) {
      send_error(res, 500, "", "the result file of job " + std::to_string(r->id) + " is missing");
      return;
    }
    res.set_content(text, kJson);
  });

  server.Get(R"(/api/v1/jobs/(\d+)/artifacts)", [&, find_job, job_id](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(job_id(req), res);
    if (!r) return;
    json list = json::array();
    std::error_code ec;
    if (fs::is_directory(r->out_dir, ec)) {
      std::vector<std::pair<std::string, std::uintmax_t>> files;
      for (auto it = fs::recursive_directory_iterator(r->out_dir, ec); !ec && it != fs::recursive_directory_iterator();
           it.increment(ec)) {
        if (it->is_regular_file(ec)) {
          files.emplace_back(it->path().lexically_relative(r->out_dir).string(), it->file_size(ec));
        }
      }
      std::sort(files.begin(), files.end());
      for (const auto& [name, size] : files) {
        list.push_back({{"name", name}, {"size", size},
                        {"href", "/api/v1/jobs/" + std::to_string(r->id) + "/artifacts/" + name}});
      }
    }
    send_json(res, 200, {{"job", r->id}, {"artifacts", list}});
  });

  server.Get(R"(/api/v1/jobs/(\d+)/artifacts/(.+))", [&, find_job, job_id](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(job_id(req), res);
    if (!r) return;
    const std::string name = req.matches[2].str();
    const std::optional<fs::path> path = artifact_path(r->out_dir, name);
    std::string text;
    if (!path) {
      send_error(res, 400, "name", "must name a file inside the job's folder");
      return;
    }
    if (!fs::is_regular_file(*path) || !read_file(*path, text)) {
      send_error(res, 404, "name", "job " + std::to_string(r->id) + " has no artifact '" + name + "'");
      return;
    }
    res.set_content(text, content_type(*path).c_str());
  });

  server.Get(R"(/api/v1/jobs/(\d+)/events)", [&, find_job, job_id](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(job_id(req), res);
    if (!r) return;
    struct Stream {
      std::uint64_t seen = 0;
      std::string last;
      bool first = true;
    };
    auto st = std::make_shared<Stream>();
    const std::int64_t id = r->id;
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider("text/event-stream", [&store, &runner, id, st](size_t, httplib::DataSink& sink) {
      if (!st->first) {
        const std::uint64_t c = runner.wait_change(st->seen, 15000);
        if (runner.stopping()) return false;
        if (c == st->seen) {
          const std::string ping = ": keep-alive\n\n";
          return sink.write(ping.data(), ping.size());
        }
      }
      st->first = false;
      st->seen = runner.change_counter();
      const std::optional<JobRecord> rec = store.get(id);
      if (!rec) return false;
      const std::string data = job_json(*rec, runner, false).dump();
      const bool end = is_terminal(rec->state);
      if (data != st->last || end) {
        st->last = data;
        const std::string msg = std::string("event: ") + (end ? "end" : "status") + "\ndata: " + data + "\n\n";
        if (!sink.write(msg.data(), msg.size())) return false;
      }
      if (end) {
        sink.done();
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));  // at most four events a second
      return true;
    });
  });

  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.path.rfind("/api/", 0) == 0 && res.body.empty()) {
      send_error(res, res.status, "", res.status == 404 ? "no such endpoint: " + req.method + " " + req.path
                                                         : res.status == 413 ? "the request body is larger than the limit"
                     : res.status == 400 && req.method == "POST" && !req.has_header("Content-Length")
                         ? "a POST needs a Content-Length header (with curl: -d '' for an empty body)"
                         : "HTTP " + std::to_string(res.status));
    }
  });
  server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_error(res, 500, "", what);
  });

  if (!options.web_root.empty()) server.set_mount_point("/", options.web_root);
}

}  // namespace demcal::service
