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
#include "server/service/guarded_server.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <map>
#include <memory>
#include <mutex>

namespace demcal::service {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kJson = "application/json";

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  // Never throws: a byte that is not UTF-8 (none should reach here) is replaced.
  res.set_content(body.dump(2, ' ', false, json::error_handler_t::replace) + "\n", kJson);
}

void send_error(httplib::Response& res, int status, const std::string& raw_field, const std::string& raw_rule) {
  const std::string field = printable(raw_field, 300), rule = printable(raw_rule, 1000);
  json e = {{"message", field.empty() ? rule : field + ": " + rule}};
  if (!field.empty()) e["field"] = field;
  e["rule"] = rule;
  send_json(res, status, {{"error", e}});
}

using Handler = httplib::Server::Handler;

/// Every handler answers JSON whatever it meets: bad input 400, anything else 500 with the
/// reason (escaped); nothing escapes to the server's threads.
Handler guarded(Handler h) {
  return [h = std::move(h)](const httplib::Request& req, httplib::Response& res) {
    try {
      h(req, res);
    } catch (const InputError& e) {
      res.set_content("", kJson);
      send_error(res, 400, e.field, e.rule);
    } catch (const std::exception& e) {
      send_error(res, 500, "", std::string("internal error: ") + e.what());
    } catch (...) {
      send_error(res, 500, "", "internal error");
    }
  };
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_loopback_bind(const std::string& bind) {
  return bind == "127.0.0.1" || bind == "localhost" || bind == "::1" || bind.rfind("127.", 0) == 0;
}

/// The Host values the server answers to; empty = any (bound to a wildcard address).
std::vector<std::string> host_names(const ApiOptions& o) {
  std::vector<std::string> names;
  if (!o.allowed_hosts.empty()) {
    names = o.allowed_hosts;
  } else if (is_loopback_bind(o.bind)) {
    names = {"127.0.0.1", "localhost", "[::1]", o.bind};
  } else if (o.bind != "0.0.0.0" && o.bind != "::" && !o.bind.empty()) {
    names = {o.bind.find(':') != std::string::npos ? "[" + o.bind + "]" : o.bind};
  }
  for (std::string& n : names) n = lower(n);
  return names;
}

bool host_allowed(const std::string& host_header, const std::vector<std::string>& names, int port) {
  if (names.empty()) return true;
  const std::string h = lower(host_header);
  for (const std::string& n : names) {
    if (h == n || h == n + ":" + std::to_string(port)) return true;
  }
  return false;
}

/// Open /events streams, in all and per client address.
class StreamSlots {
 public:
  StreamSlots(int total, int per_client) : total_(total), per_client_(per_client) {}
  std::shared_ptr<void> acquire(const std::string& client) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (open_ >= total_ || by_client_[client] >= per_client_) return nullptr;
    ++open_;
    ++by_client_[client];
    return std::shared_ptr<void>(static_cast<void*>(this), [this, client](void*) { release(client); });
  }

 private:
  void release(const std::string& client) {
    std::lock_guard<std::mutex> lock(mutex_);
    --open_;
    if (--by_client_[client] <= 0) by_client_.erase(client);
  }
  std::mutex mutex_;
  int total_, per_client_, open_ = 0;
  std::map<std::string, int> by_client_;
};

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
  const ServiceLimits& limits = options.limits;
  server.set_payload_max_length(limits.max_body_bytes);
  auto slots = std::make_shared<StreamSlots>(limits.max_streams, limits.max_streams_per_client);
  const std::vector<std::string> hosts = host_names(options);

  auto authorised = [options](const httplib::Request& req, httplib::Response& res) {
    if (options.token.empty()) return true;
    if (constant_time_equal(req.get_header_value("Authorization"), "Bearer " + options.token)) return true;
    send_error(res, 401, "Authorization",
               options.token_for_reads ? "this server needs 'Authorization: Bearer <token>' on every API request"
                                       : "this server needs 'Authorization: Bearer <token>' on POST requests");
    return false;
  };

  // Before routing, with the headers in and the body not yet read: the connection rules, the
  // browser rules, the body's framing and size, the token.
  server.set_pre_routing_handler([options, hosts, limits, authorised](const httplib::Request& req, httplib::Response& res) {
    using R = httplib::Server::HandlerResponse;
    try {
      const bool api = req.path.rfind("/api/", 0) == 0;
      const bool has_te = req.has_header("Transfer-Encoding");
      const std::size_t length = req.has_header("Content-Length")
                                     ? static_cast<std::size_t>(std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10))
                                     : 0;
      auto refuse = [&](int status, const std::string& field, const std::string& rule) {
        GuardedServer::close_after_response();  // any body is left unread
        send_error(res, status, field, rule);
        return R::Handled;
      };
      if (req.headers.size() > static_cast<std::size_t>(limits.max_headers)) {
        return refuse(431, "(headers)", "at most " + std::to_string(limits.max_headers) + " header lines (--max-headers)");
      }
      if (req.has_header("Host") && !host_allowed(req.get_header_value("Host"), hosts, options.port)) {
        return refuse(403, "Host", "names another server than this one (add it with --allowed-host)");
      }
      const std::string origin = req.get_header_value("Origin");
      bool cors = false;
      if (!origin.empty()) {
        cors = std::find(options.cors_origins.begin(), options.cors_origins.end(), origin) != options.cors_origins.end();
        const bool same = lower(origin) == "http://" + lower(req.get_header_value("Host"));
        if (!cors && !same) return refuse(403, "Origin", "requests from other sites are refused (allow one with --cors-origin)");
      }
      if (cors) {
        res.set_header("Access-Control-Allow-Origin", origin);
        res.set_header("Vary", "Origin");
        if (req.method == "OPTIONS") {
          res.set_header("Access-Control-Allow-Methods", "GET, POST");
          res.set_header("Access-Control-Allow-Headers", "Content-Type, Authorization");
          res.set_header("Access-Control-Max-Age", "600");
          res.status = 204;
          return R::Handled;
        }
      }
      if (has_te) {
        return refuse(411, "Transfer-Encoding", "chunked bodies are not accepted; send a Content-Length");
      }
      const std::string encoding = lower(req.get_header_value("Content-Encoding"));
      if (!encoding.empty() && encoding != "identity") {
        return refuse(415, "Content-Encoding", "compressed bodies are not accepted; send the JSON as it is");
      }
      if (length > 2 * limits.max_body_bytes) {
        return refuse(413, "(body)", "the request body is larger than the limit of " +
                                         std::to_string(limits.max_body_bytes) + " bytes (--max-body-mib)");
      }
      if (length > limits.max_body_bytes) {  // httplib reads it past and answers 413: the client gets the answer
        GuardedServer::close_after_response();
        GuardedServer::allow_body(length);
        return R::Unhandled;
      }
      const bool writes = req.method != "GET" && req.method != "HEAD" && req.method != "OPTIONS";
      if (api && writes) {
        if (!req.has_header("Content-Length")) {
          return refuse(411, "Content-Length", "a POST needs a Content-Length header (with curl: -d '' for an empty body)");
        }
        const std::string type = lower(req.get_header_value("Content-Type"));
        if (type.rfind("application/json", 0) != 0 || (type.size() > 16 && type[16] != ';' && type[16] != ' ')) {
          return refuse(415, "Content-Type", "a POST needs 'Content-Type: application/json'");
        }
      }
      if (api && (writes || options.token_for_reads) && !authorised(req, res)) {
        GuardedServer::close_after_response();
        return R::Handled;
      }
      if (!writes && length > 0) GuardedServer::close_after_response();  // a body nobody reads
      GuardedServer::allow_body(length);
      return R::Unhandled;
    } catch (...) {
      GuardedServer::close_after_response();
      send_error(res, 400, "(headers)", "cannot be read");
      return R::Handled;
    }
  });

  auto job_id = [](const httplib::Request& req, httplib::Response& res) -> std::optional<std::int64_t> {
    const std::string text = req.matches[1].str();
    std::int64_t id = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (ec != std::errc() || end != text.data() + text.size()) {
      send_error(res, 404, "id", "no job " + text.substr(0, 40));
      return std::nullopt;
    }
    return id;
  };
  auto find_job = [&store, job_id](const httplib::Request& req, httplib::Response& res) -> std::optional<JobRecord> {
    const std::optional<std::int64_t> id = job_id(req, res);
    if (!id) return std::nullopt;
    std::optional<JobRecord> r = store.get(*id);
    if (!r) send_error(res, 404, "id", "no job " + std::to_string(*id));
    return r;
  };

  server.Get("/api/v1/health", guarded([&store, &runner](const httplib::Request&, httplib::Response& res) {
    const JobCounts c = store.counts();
    send_json(res, 200,
              {{"status", runner.stopping() ? "stopping" : "ok"},
               {"version", DEMCAL_VERSION},
               {"workers", runner.workers()},
               {"jobs",
                {{"queued", c.queued}, {"running", c.running}, {"succeeded", c.succeeded}, {"failed", c.failed},
                 {"cancelled", c.cancelled}}}});
  }));

  server.Get("/api/v1/openapi.json", guarded([](const httplib::Request&, httplib::Response& res) {
    res.set_content(openapi_text(), kJson);
  }));

  server.Post("/api/v1/jobs", guarded([&store, &runner, options, limits](const httplib::Request& req, httplib::Response& res) {
    if (nests_deeper_than(req.body, limits.max_json_depth)) {
      send_error(res, 400, "(body)", "nests arrays and objects deeper than " + std::to_string(limits.max_json_depth) + " levels");
      return;
    }
    json doc;
    try {
      doc = json::parse(req.body);
    } catch (const json::exception& e) {  // syntax, bytes that are not UTF-8, numbers out of range (1e999)
      send_error(res, 400, "(body)", std::string("is not valid JSON: ") + e.what());
      return;
    }
    const JobCounts counts = store.counts();
    if (counts.queued >= limits.max_queued) {
      res.set_header("Retry-After", "60");
      send_error(res, 429, "(queue)", std::to_string(counts.queued) + " jobs are waiting; at most " +
                                          std::to_string(limits.max_queued) + " (--max-queued)");
      return;
    }
    const int stored = counts.queued + counts.running + counts.succeeded + counts.failed + counts.cancelled;
    if (stored >= limits.max_jobs) {
      send_error(res, 503, "(store)", "the store holds " + std::to_string(stored) + " jobs; at most " +
                                          std::to_string(limits.max_jobs) + " (--max-jobs)");
      return;
    }
    jobs::PreparedJob job;
    try {
      const io::SandboxScope scope(options.sandbox);
      if (options.sandbox && doc.is_object()) {  // the path fields, named (resolve_path checks any other)
        const std::string kind = doc.value("kind", "");
        if ((kind == "calibrate" || kind == "diagnose" || kind == "study") && doc.contains("data") && doc["data"].is_string()) {
          io::sandboxed_path(*options.sandbox, doc["data"].get<std::string>(), "data");
        }
        if (kind == "simulate" && doc.contains("initial_state") && doc["initial_state"].is_object() &&
            doc["initial_state"].contains("lammps_data") && doc["initial_state"]["lammps_data"].is_string()) {
          io::sandboxed_path(*options.sandbox, doc["initial_state"]["lammps_data"].get<std::string>(),
                             "initial_state.lammps_data");
        }
      }
      job = jobs::prepare_job(doc, options.base_dir);
      check_job(doc, job, limits);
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
  }));

  server.Get("/api/v1/jobs", guarded([&store, &runner](const httplib::Request& req, httplib::Response& res) {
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
  }));

  server.Get(R"(/api/v1/jobs/(\d+))", guarded([&, find_job](const httplib::Request& req, httplib::Response& res) {
    if (auto r = find_job(req, res)) send_json(res, 200, job_json(*r, runner, true));
  }));

  server.Get(R"(/api/v1/jobs/(\d+)/evaluations)", guarded([&, find_job](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(req, res);
    if (!r) return;
    json list = json::array();
    for (const EvaluationRecord& e : store.evaluations(r->id)) {
      json row = e.row;
      row["index"] = e.index;
      list.push_back(row);
    }
    send_json(res, 200, {{"job", r->id}, {"evaluations", list}});
  }));

  server.Post(R"(/api/v1/jobs/(\d+)/cancel)", guarded([&, find_job](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(req, res);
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
  }));

  server.Get(R"(/api/v1/jobs/(\d+)/result)", guarded([&, find_job](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(req, res);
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
  }));

  server.Get(R"(/api/v1/jobs/(\d+)/artifacts)", guarded([&, find_job](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(req, res);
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
  }));

  server.Get(R"(/api/v1/jobs/(\d+)/artifacts/(.+))", guarded([&, find_job](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(req, res);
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
  }));

  server.Get(R"(/api/v1/jobs/(\d+)/events)", guarded([&, find_job, slots, limits](const httplib::Request& req, httplib::Response& res) {
    auto r = find_job(req, res);
    if (!r) return;
    std::shared_ptr<void> slot = slots->acquire(req.remote_addr);
    if (!slot) {
      res.set_header("Retry-After", "5");
      send_error(res, 503, "(events)", "too many open event streams: at most " + std::to_string(limits.max_streams) +
                                           " in all and " + std::to_string(limits.max_streams_per_client) +
                                           " per client (--max-streams, --max-streams-per-client); poll GET /jobs/{id}");
      return;
    }
    struct Stream {
      std::uint64_t seen = 0;
      std::string last;
      bool first = true;
      std::shared_ptr<void> slot;  // released when the stream ends
    };
    auto st = std::make_shared<Stream>();
    st->slot = std::move(slot);
    const std::int64_t id = r->id;
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider("text/event-stream", [&store, &runner, id, st](size_t, httplib::DataSink& sink) {
     try {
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
      const std::string data = job_json(*rec, runner, false).dump(-1, ' ', false, json::error_handler_t::replace);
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
     } catch (...) {  // the store failing: end this stream, not the server
      return false;
     }
    });
  }));

  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    try {
      if (req.path.rfind("/api/", 0) == 0 && res.body.empty()) {
        // The path is the client's: send_error escapes what is not UTF-8.
        send_error(res, res.status, "", res.status == 404 ? "no such endpoint: " + req.method + " " + req.path.substr(0, 200)
                                                           : res.status == 413 ? "the request body is larger than the limit (--max-body-mib)"
                       : res.status == 400 && req.method == "POST" && !req.has_header("Content-Length")
                           ? "a POST needs a Content-Length header (with curl: -d '' for an empty body)"
                           : "HTTP " + std::to_string(res.status));
      }
    } catch (...) {
      res.set_content("{\"error\": {\"message\": \"HTTP error\", \"rule\": \"HTTP error\"}}\n", kJson);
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
    try {
      send_error(res, 500, "", "internal error: " + what);
    } catch (...) {
      res.status = 500;
    }
  });

  // The status page: static files under web_root (cpp-httplib refuses paths that climb out of
  // it). Its scripts are ES modules, which a browser runs only when served as JavaScript; the
  // type is named here so that it does not depend on the library version's table.
  if (!options.web_root.empty()) {
    server.set_file_extension_and_mimetype_mapping("js", "text/javascript; charset=utf-8");
    server.set_file_extension_and_mimetype_mapping("css", "text/css; charset=utf-8");
    server.set_mount_point("/", options.web_root);
  }
}

}  // namespace demcal::service
