// libFuzzer target: the job codec as the service runs it on a submitted body — the depth scan,
// JSON parsing, jobs::prepare_job (simulate, calibrate, diagnose, study documents, inline data sets)
// inside a sandbox with no data roots, then the service's limits and the physics check. Bad
// input must end as InputError (or another std::exception, answered 400); a crash, a sanitizer
// report, a hang or runaway memory is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "calibrate/io/sandbox.h"
#include "calibrate/jobs/execute.h"
#include "dem/errors.h"
#include "server/service/limits.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const demcal::service::ServiceLimits limits;
  if (demcal::service::nests_deeper_than(text, limits.max_json_depth)) return 0;
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return 0;
  static const demcal::io::PathSandbox no_files;  // inline data only, as over HTTP by default
  const demcal::io::SandboxScope scope(&no_files);
  try {
    const demcal::jobs::PreparedJob job = demcal::jobs::prepare_job(doc, ".");
    demcal::service::check_job(doc, job, limits);
    (void)demcal::service::printable(job.name);
  } catch (const demcal::InputError& e) {
    (void)demcal::service::printable(e.rule);
  } catch (const std::exception&) {
  }
  return 0;
}
