// The run spec's documents, each a walk over the rows of spec_keys.def
// (spec_rows.hpp).
#include "lfdem/spec_docs.hpp"

#include <algorithm>
#include <cstdio>

#include "spec_rows.hpp"

namespace lfdem {

using nlohmann::json;
using spec_detail::spec_rows;
using spec_detail::SpecRow;

namespace {

bool documented(const SpecRow &row) { return row.info->in_spec(); }

bool optional_with_default(const SpecRow &row) {
  const KeyDefault::Kind k = row.info->dflt.kind;
  return documented(row) && ((k == KeyDefault::Kind::kMember &&
                              !spec_detail::default_json(row).is_null()) ||
                             k == KeyDefault::Kind::kDerived);
}

// The rule as the documents say it: the bounds and the note of rules across
// keys.
std::string rule_text(const KeyRule &r) {
  std::string s = r.text();
  if (*r.note)
    s += (s.empty() ? "" : "; ") + std::string(r.note);
  if (*r.why)
    s += (s.empty() ? "" : "; ") + std::string(r.why);
  return s;
}

json property_schema(const SpecRow &row) {
  const KeyInfo &k = *row.info;
  const KeyRule &r = k.rule;
  json p;
  switch (k.type) {
  case KeyType::kNumber:
    p["type"] = "number";
    break;
  case KeyType::kInteger:
    p["type"] = "integer";
    break;
  case KeyType::kUnsigned:
    p = {{"type", "integer"}, {"minimum", 0}};
    break;
  case KeyType::kString:
    p["type"] = "string";
    break;
  case KeyType::kBool:
    p["type"] = "boolean";
    break;
  case KeyType::kEnum: {
    p["type"] = "string";
    p["enum"] = json::array();
    for (int i = 0; i < r.names.count; ++i)
      p["enum"].push_back(r.names.names[i]);
    break;
  }
  }
  if (k.type == KeyType::kNumber) {
    if (r.lower != KeyRule::Bound::kNone) {
      p["minimum"] = r.lo;
      if (r.lower == KeyRule::Bound::kOpen)
        p["exclusiveMinimum"] = true;
    }
    if (r.upper != KeyRule::Bound::kNone) {
      p["maximum"] = r.hi;
      if (r.upper == KeyRule::Bound::kOpen)
        p["exclusiveMaximum"] = true;
    }
  }
  std::string d = k.meaning;
  if (*k.unit)
    d += " (" + std::string(k.unit) + ")";
  const std::string rule = rule_text(r);
  if (!rule.empty() && k.type != KeyType::kEnum)
    d += ". Rule: " + rule;
  if (k.dflt.kind == KeyDefault::Kind::kDerived)
    d += ". Default: " + spec_detail::default_text(row);
  p["description"] = d;
  const json dflt = spec_detail::default_json(row);
  if (!dflt.is_null())
    p["default"] = dflt;
  return p;
}

// The schema node of a section ("" for the document), created as an object on
// first use.
json &section_node(json &root, const std::string &section) {
  json *node = &root;
  std::size_t start = 0;
  while (start < section.size()) {
    const std::size_t dot = section.find('.', start);
    json &props = (*node)["properties"];
    node = &props[section.substr(
        start, dot == std::string::npos ? std::string::npos : dot - start)];
    if (!node->contains("type"))
      *node = {{"type", "object"}, {"additionalProperties", false}};
    if (dot == std::string::npos)
      break;
    start = dot + 1;
  }
  return *node;
}

} // namespace

json run_spec_schema() {
  json root = {{"type", "object"},
               {"additionalProperties", false},
               {"description",
                "A run spec (README.md, \"The run spec\"). Every key, its "
                "default and rule come "
                "from one table, engine/include/lfdem/spec_keys.def. "
                "configuration gives exactly "
                "one of generate, file, inline or from_job; control exactly "
                "one of stress or rate; "
                "integrator at most one of disp_max or fixed_dt."}};
  for (const SpecRow &row : spec_rows()) {
    if (!documented(row))
      continue;
    json &node = section_node(root, row.section());
    node["properties"][row.key()] = property_schema(row);
    if (row.info->dflt.kind == KeyDefault::Kind::kRequired)
      node["required"].push_back(row.key());
  }
  json &control = root["properties"]["control"];
  control["minProperties"] = 1;
  control["maxProperties"] = 1;
  root["properties"]["configuration"]["minProperties"] = 1;
  root["required"] = json::array({"configuration", "control", "strain"});
  return root;
}

std::string spec_defaults_markdown() {
  std::string s =
      "| key | default | unit | rule | meaning |\n|---|---|---|---|---|\n";
  for (const SpecRow &row : spec_rows()) {
    if (!optional_with_default(row))
      continue;
    const KeyInfo &k = *row.info;
    s += "| `" + row.path() + "` | " + spec_detail::default_text(row) + " | " +
         k.unit + " | " + rule_text(k.rule) + " | " + k.meaning + " |\n";
  }
  return s;
}

std::string spec_summary() {
  std::size_t width = 0;
  for (const SpecRow &row : spec_rows()) {
    if (documented(row))
      width = std::max(width, row.path().size());
  }
  std::string s = "Run spec keys (README.md, \"The run spec\"): key, type, "
                  "default; meaning.\n";
  for (const SpecRow &row : spec_rows()) {
    if (!documented(row))
      continue;
    const KeyInfo &k = *row.info;
    std::string line = "  " + row.path();
    line.resize(width + 4, ' ');
    line += std::string(key_type_name(k.type)) + ", " +
            spec_detail::default_text(row) + "; " + k.meaning;
    if (*k.unit)
      line += " (" + std::string(k.unit) + ")";
    const std::string rule = rule_text(k.rule);
    if (!rule.empty())
      line += "; " + rule;
    s += line + "\n";
  }
  return s;
}

std::vector<SpecKeyPath> spec_key_paths() {
  std::vector<SpecKeyPath> keys;
  for (const SpecRow &row : spec_rows()) {
    if (documented(row))
      keys.push_back({row.path(), key_type_name(row.info->type)});
  }
  return keys;
}

json spec_keys_json() {
  json keys = json::array();
  for (const SpecRow &row : spec_rows()) {
    if (!documented(row))
      continue;
    const KeyInfo &k = *row.info;
    json key = {{"path", row.path()},
                {"type", key_type_name(k.type)},
                {"unit", k.unit}};
    if (k.type == KeyType::kEnum) {
      key["values"] = json::array();
      for (int i = 0; i < k.rule.names.count; ++i)
        key["values"].push_back(k.rule.names.names[i]);
    }
    keys.push_back(key);
  }
  return keys;
}

} // namespace lfdem
