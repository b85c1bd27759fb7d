// Strict, path-aware access to one JSON object of the run spec. Private to lfdem_spec.
//
// Inside the library a bad field throws SpecFailure, which parse_run_spec turns into an Error
// value at the boundary (its one conversion); this keeps each field's parsing to one line.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/run_spec.hpp"

namespace lfdem::spec_detail {

struct SpecFailure {
  Error error;
};

[[noreturn]] inline void fail(const std::string& field, const std::string& reason) {
  throw SpecFailure{Error::invalid(field, reason)};
}

inline std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// Names of the JSON value types, for "must be a number (got a string)".
inline std::string type_name(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

// One JSON object at a spec path, with the set of keys it may hold.
class Fields {
 public:
  // Fails unless v is an object whose keys are all in `known`.
  Fields(const nlohmann::json& v, std::string path, std::vector<std::string> known)
      : v_(v), path_(std::move(path)) {
    if (!v.is_object()) fail(path_, "must be an object (got " + type_name(v) + ")");
    for (const auto& item : v.items()) {
      bool ok = false;
      for (const std::string& k : known) ok = ok || k == item.key();
      if (!ok) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(join(path_, item.key()), "is not a known key (expected one of: " + list + ")");
      }
    }
  }

  bool has(const std::string& key) const { return v_.contains(key); }
  std::string field(const std::string& key) const { return join(path_, key); }
  const nlohmann::json& at(const std::string& key) const { return v_.at(key); }
  const std::string& path() const { return path_; }

  std::optional<double> number(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    const nlohmann::json& x = at(key);
    if (!x.is_number()) fail(field(key), "must be a number (got " + type_name(x) + ")");
    return x.get<double>();
  }

  std::optional<bool> boolean(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    const nlohmann::json& x = at(key);
    if (!x.is_boolean()) fail(field(key), "must be true or false (got " + type_name(x) + ")");
    return x.get<bool>();
  }

  double number_or(const std::string& key, double fallback) const {
    return number(key).value_or(fallback);
  }

  double required_number(const std::string& key) const {
    if (!has(key)) fail(field(key), "is required");
    return *number(key);
  }

  std::optional<std::int64_t> integer(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    const nlohmann::json& x = at(key);
    if (!x.is_number_integer())
      fail(field(key), "must be an integer (got " + (x.is_number() ? x.dump() : type_name(x)) + ")");
    if (x.is_number_unsigned() && x.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
      fail(field(key), "is too large (got " + x.dump() + ")");
    return x.get<std::int64_t>();
  }

  std::optional<std::uint64_t> unsigned_integer(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    const nlohmann::json& x = at(key);
    // JSON text gives "unsigned" for 5, but a document built in C++ from an int is "integer".
    if (x.is_number_unsigned()) return x.get<std::uint64_t>();
    if (x.is_number_integer() && x.get<std::int64_t>() >= 0)
      return static_cast<std::uint64_t>(x.get<std::int64_t>());
    fail(field(key), "must be a non-negative integer (got " +
                         (x.is_number() ? x.dump() : type_name(x)) + ")");
  }

  // A string from an enum's spec names (config.hpp), as its index.
  std::optional<int> choice(const std::string& key, NameList names) const {
    if (!has(key)) return std::nullopt;
    const nlohmann::json& x = at(key);
    const std::string list = names.joined("\"");
    if (!x.is_string()) fail(field(key), "must be one of " + list + " (got " + type_name(x) + ")");
    for (int i = 0; i < names.count; ++i) {
      if (x.get<std::string>() == names.names[i]) return i;
    }
    fail(field(key), "must be one of " + list + " (got " + x.dump() + ")");
  }

 private:
  const nlohmann::json& v_;
  std::string path_;
};

// The spec's "configuration" (configuration_source.cpp): parses and checks the source into
// spec.configuration, building the configuration once so that a spec that parses can run. Its
// canonical form is written with the other sections' (run_spec.cpp).
void parse_configuration(const Fields& top, const SpecParseOptions& opts, RunSpec& spec);

}  // namespace lfdem::spec_detail
