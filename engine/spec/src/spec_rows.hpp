// The rows of lfdem/spec_keys.def bound to RunSpec: how each key's value is
// read from JSON into a RunSpec and written back. Private to lfdem_spec; the
// parser, the canonical form and the documents (spec_docs.cpp) walk these rows
// instead of naming keys.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/run_spec.hpp"
#include "lfdem/spec_keys.hpp"

namespace lfdem::spec_detail {

class Fields;

struct SpecRow {
  const KeyInfo *info;
  // Sets the member from a JSON value of the row's type (an enum as its index).
  std::function<void(RunSpec &, const nlohmann::json &)> set;
  // The member as JSON (an enum as its name; an absent optional as null).
  std::function<nlohmann::json(const RunSpec &)> get;

  std::string path() const { return info->path; }
  // The last segment of the path: the key inside its section's object.
  std::string key() const;
  // The path without its last segment ("" for a top-level key).
  std::string section() const;
};

// Every row of the table, in its order (the Engine rows too, with no
// accessors).
const std::vector<SpecRow> &spec_rows();
const SpecRow &
spec_row(const std::string &path); // throws std::out_of_range if unknown

// The keys a section's object may hold, in table order: the next segment of
// every in-spec row below it ("" for the top level), e.g. "configuration" ->
// generate, file, inline, ...
std::vector<std::string> section_keys(const std::string &section);

// Reads the row's key from f (its section's object) into spec: fails "is
// required" when a required key is missing, fills a derived default, checks the
// type and, for the spec's own keys (Spec, Until and Source rows; the engine's
// check() has the others), the rule.
void read_row(const Fields &f, const SpecRow &row, RunSpec &spec);

// The default of a row as JSON: the member of a default-constructed owner, null
// when required, a choice or derived (derived_text then says the rule).
nlohmann::json default_json(const SpecRow &row);
std::string default_text(const SpecRow &row);

// doc[a][b][c] for the path "a.b.c", creating objects on the way.
nlohmann::json &at_path(nlohmann::json &doc, const std::string &path);

} // namespace lfdem::spec_detail
