#include "calibrate/io/json_reader.h"

#include "calibrate/io/sandbox.h"

#include <filesystem>

#include <cmath>
#include <cstdint>
#include <sstream>

namespace demcal::io {

JsonReader::JsonReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
  if (!j_.is_object()) throw InputError(path_.empty() ? "(document)" : path_, "must be a JSON object");
}

const json& JsonReader::get(const std::string& key) {
  seen_.insert(key);
  auto it = j_.find(key);
  if (it == j_.end()) throw InputError(field(key), "is required");
  return *it;
}

const json* JsonReader::optional_value(const std::string& key) {
  seen_.insert(key);
  auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

double JsonReader::number(const std::string& key) {
  const json& v = get(key);
  if (!v.is_number()) throw InputError(field(key), "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(field(key), "must be finite");
  return d;
}

double JsonReader::number(const std::string& key, double fallback) {
  return has(key) ? number(key) : (seen_.insert(key), fallback);
}

std::int64_t JsonReader::integer(const std::string& key) {
  const json& v = get(key);
  if (!v.is_number_integer()) throw InputError(field(key), "must be an integer");
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
    throw InputError(field(key), "must be at most 9223372036854775807");
  }
  return v.get<std::int64_t>();
}

std::int64_t JsonReader::integer(const std::string& key, std::int64_t fallback) {
  return has(key) ? integer(key) : (seen_.insert(key), fallback);
}

std::string JsonReader::string(const std::string& key) {
  const json& v = get(key);
  if (!v.is_string()) throw InputError(field(key), "must be a string");
  return v.get<std::string>();
}

std::string JsonReader::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (seen_.insert(key), fallback);
}

bool JsonReader::boolean(const std::string& key, bool fallback) {
  if (!has(key)) {
    seen_.insert(key);
    return fallback;
  }
  const json& v = get(key);
  if (!v.is_boolean()) throw InputError(field(key), "must be true or false");
  return v.get<bool>();
}

std::vector<std::string> JsonReader::strings(const std::string& key) {
  const json& v = get(key);
  if (!v.is_array()) throw InputError(field(key), "must be an array of strings");
  std::vector<std::string> out;
  for (size_t k = 0; k < v.size(); ++k) {
    if (!v[k].is_string()) throw InputError(field(key) + "[" + std::to_string(k) + "]", "must be a string");
    out.push_back(v[k].get<std::string>());
  }
  return out;
}

const json& JsonReader::object(const std::string& key) {
  const json& v = get(key);
  if (!v.is_object()) throw InputError(field(key), "must be a JSON object");
  return v;
}

const json& JsonReader::array(const std::string& key) {
  const json& v = get(key);
  if (!v.is_array()) throw InputError(field(key), "must be a JSON array");
  return v;
}

double JsonReader::positive(const std::string& key, double value) const {
  if (!(value > 0)) throw InputError(field(key), "must be > 0");
  return value;
}

double JsonReader::in_range(const std::string& key, double value, double lo, double hi) const {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream rule;
    rule << "must lie in [" << lo << ", " << hi << "]";
    throw InputError(field(key), rule.str());
  }
  return value;
}

void JsonReader::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (!seen_.count(it.key())) throw InputError(field(it.key()), "unknown key");
  }
}

void apply_override(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set " + assignment, "must look like key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  json value = json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;
  json* node = &doc;
  std::string walked;
  size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    walked += (walked.empty() ? "" : ".") + key;
    if (!node->is_object()) throw InputError(walked, "is not an object, cannot --set inside it");
    if (dot == std::string::npos) {
      (*node)[key] = value;
      return;
    }
    if (!node->contains(key)) (*node)[key] = json::object();
    node = &(*node)[key];
    start = dot + 1;
  }
}

std::string resolve_path(const std::string& p, const std::string& base) {
  if (const PathSandbox* sandbox = active_sandbox()) return sandboxed_path(*sandbox, p, "(path)");
  const std::filesystem::path path(p);
  return path.is_relative() ? (std::filesystem::path(base) / path).string() : p;
}

}  // namespace demcal::io
