// The service's limits: what one request, one event stream, the store and one job may take.
// Every limit is a `demcal serve` option (README, docs/security.md list them with their
// defaults); a request over one is refused before anything is stored or run — 400 naming the
// field and the limit for a job's size, 413 for a body, 429 for a full queue, 503 for a full
// store or too many streams.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace demcal::jobs {
struct PreparedJob;
}

namespace demcal::service {

/// What one connection may take (server/service/guarded_server.h).
struct ConnectionLimits {
  int max_connections = 128;             ///< connections served at once
  int max_connections_per_client = 64;   ///< from one client address
  int header_timeout_s = 10;             ///< request line and headers, from their first byte
  int body_timeout_s = 60;               ///< the body, from the end of the headers
  std::size_t max_header_bytes = 64u << 10;  ///< request line and headers together
};

struct ServiceLimits {
  // One request.
  std::size_t max_body_bytes = 16u << 20;  ///< --max-body-mib (also after any decoding: none is accepted)
  int max_json_depth = 64;                 ///< nesting of arrays and objects in a body
  int max_headers = 64;                    ///< header lines of a request
  // Event streams.
  int max_streams = 32;                    ///< open /events streams in all
  int max_streams_per_client = 8;          ///< from one client address
  // The store.
  int max_queued = 100;                    ///< jobs waiting; more → 429
  int max_jobs = 10000;                    ///< jobs stored in all; more → 503
  // One job.
  int max_particles = 20000;               ///< seeds (bodies) of one simulation
  double max_sim_s = 120;                  ///< simulated time of one simulation (unit: s)
  double max_steps = 5e7;                  ///< time steps of one simulation (max_s / dt)
  double min_dt_fraction = 1e-3;           ///< smallest dt as a fraction of the critical (Rayleigh) step
  double max_samples = 1e5;                ///< time-series samples of one simulation (max_s / sample_interval_s)
  int max_sweep_points = 64;               ///< points of one sweep list
  int max_sweep_evaluations = 512;         ///< points × replicates of one sweep list
  int max_study_simulations = 2048;        ///< (1 + term points) × experiments × replicates of one study
  int max_threads = 0;                     ///< dem.workers and dem.threads (0 = the machine's cores)
};

/// True when `text` nests arrays and objects deeper than `max_depth` (a scan of the bytes,
/// before any parsing; strings are skipped).
bool nests_deeper_than(const std::string& text, int max_depth);

/// The per-job caps and, for jobs run on the DEM, the physics of every experiment's simulation
/// built as a run would build it (materials, interactions, shapes, containers), checked at
/// submission. Throws InputError{field, rule}.
void check_job(const nlohmann::json& doc, const jobs::PreparedJob& job, const ServiceLimits& limits);

/// `text` with every byte that is not part of valid UTF-8 written as \xNN (and control
/// characters as \u00NN), at most `max_chars` long: safe to put into a JSON message.
std::string printable(const std::string& text, std::size_t max_chars = 200);

}  // namespace demcal::service
