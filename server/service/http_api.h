// The HTTP face of the service (cpp-httplib): the JSON API under /api/v1 (openapi.json
// describes it) and the status page's files at /.
//
// Input rules: a submitted job is checked completely (jobs::prepare_job) before it is stored;
// a bad one is answered 400 with the field and the rule, and nothing is stored. Bodies over
// `max_body_bytes` are answered 413. When a token is set, every POST needs
// "Authorization: Bearer <token>". Artifact names are resolved inside the job's folder only.
#pragma once

#include <httplib.h>

#include <string>

#include "server/service/job_store.h"
#include "server/service/runner.h"

namespace demcal::service {

struct ApiOptions {
  std::string web_root;          ///< folder served at / ("" = none)
  std::string token;             ///< required on POST when not empty
  std::string base_dir = ".";    ///< relative paths in job documents
  std::string jobs_dir = "var/jobs";  ///< each job's files go to jobs_dir/<id>
  std::size_t max_body_bytes = 16u << 20;
};

void install_routes(httplib::Server& server, JobStore& store, Runner& runner, const ApiOptions& options);

/// The OpenAPI 3 description of the API (server/openapi.json, built in).
const std::string& openapi_text();

}  // namespace demcal::service
