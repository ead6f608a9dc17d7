// Strict reading of JSON objects at the input boundary (docs/style.md rule 10).
//
// A JsonReader wraps one object and its path ("container", "species.S.shape"). Every required()
// or optional() marks a key as read; finish() then rejects any key that was not, naming it, so
// a typo ("rolling_frction") is an error instead of a silent default. Type and range problems
// throw demcal::InputError{path, rule}.
#pragma once

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

#include "dem/errors.h"

namespace demcal::io {

using nlohmann::json;

class JsonReader {
 public:
  JsonReader(const json& j, std::string path);

  const std::string& path() const { return path_; }
  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return j_.contains(key); }

  double number(const std::string& key);                  ///< required
  double number(const std::string& key, double fallback);  ///< optional
  std::int64_t integer(const std::string& key);
  std::int64_t integer(const std::string& key, std::int64_t fallback);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  bool boolean(const std::string& key, bool fallback);
  const json& object(const std::string& key);  ///< required JSON object
  const json& array(const std::string& key);   ///< required JSON array
  const json* optional_value(const std::string& key);  ///< nullptr when absent
  /// Required array of strings; an element of another type is named by its index ("key[2]").
  std::vector<std::string> strings(const std::string& key);

  /// Range checks that name the field.
  double positive(const std::string& key, double value) const;
  double in_range(const std::string& key, double value, double lo, double hi) const;

  void finish() const;  ///< throws on unknown keys

 private:
  const json& get(const std::string& key);
  const json& j_;
  std::string path_;
  std::set<std::string> seen_;
};

/// `p` taken from `base` when relative (paths inside job files are relative to the job file).
std::string resolve_path(const std::string& p, const std::string& base);

/// Apply "a.b.c=value" to a JSON document; value is parsed as JSON when it parses, else taken
/// as a string. Missing intermediate objects are created; a misspelt key is then caught by
/// the strict reader as an unknown key.
void apply_override(json& doc, const std::string& assignment);

}  // namespace demcal::io
