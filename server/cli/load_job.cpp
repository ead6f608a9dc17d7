// Shared by the subcommands that take a job file.
#include <fstream>
#include <iostream>

#include "calibrate/io/json_reader.h"
#include "dem/errors.h"
#include "server/cli/commands.h"

namespace demcal::cli {

bool load_job(const std::string& path, const std::vector<std::string>& sets, nlohmann::json& doc) {
  std::ifstream in(path);
  doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded()) {
    std::cerr << "error: " << path << ": not valid JSON\n";
    return false;
  }
  try {
    for (const std::string& s : sets) io::apply_override(doc, s);
  } catch (const InputError& e) {
    std::cerr << "error: " << path << ": " << e.field << ": " << e.rule << "\n";
    return false;
  }
  return true;
}

}  // namespace demcal::cli
