// The documents of the run spec, generated from its one table
// (lfdem/spec_keys.def): the OpenAPI schema the daemon serves, the README's
// defaults table, the summary `lfdem run --help` prints and the key list of the
// API contract. Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lfdem {

// The OpenAPI 3.0 schema of a run spec: one property per key, nested by
// section, with its type, default, bounds, enum names and meaning; sections
// refuse other keys, as the parser does. lfdemd adds its own top-level keys
// (name, priority) to it.
nlohmann::json run_spec_schema();

// The README's defaults table (README.md, "The run spec"): one Markdown row per
// optional key,
// `| key | default | unit | rule | meaning |`, with the header line. A test
// compares it with the README's copy.
std::string spec_defaults_markdown();

// Every spec key with its type, default and meaning, for `lfdem run --help`.
std::string spec_summary();

// The spec keys of the API contract (GET /v1/contract, "spec_keys"): each key's
// dotted path and type ("number", "integer", "unsigned", "enum", "string"), in
// table order.
struct SpecKeyPath {
  std::string path;
  std::string type;
};
std::vector<SpecKeyPath> spec_key_paths();
// The same as JSON: [{"path": "model.kn", "type": "number", "unit":
// "F_R*/a_s"}, ...] (enum keys with their "values").
nlohmann::json spec_keys_json();

} // namespace lfdem
