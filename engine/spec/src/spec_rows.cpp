// spec_keys.def expanded against RunSpec: each row's member, reached from the
// RunSpec by its owner, with a setter and a getter generated from the member's
// C++ type.
#include "spec_rows.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "json_fields.hpp"

namespace lfdem::spec_detail {

using nlohmann::json;

namespace {

template <class T> void assign(T &member, const json &v) {
  if constexpr (std::is_enum_v<T>) {
    member = static_cast<T>(v.get<int>());
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    member = v.get<double>();
  } else {
    member = v.get<T>();
  }
}

template <class T> json as_json(const T &member) {
  if constexpr (std::is_enum_v<T>) {
    return enum_name(member);
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    return member ? json(*member) : json(nullptr);
  } else {
    return member;
  }
}

// A row bound to the member `at` reaches (a captureless lambda from the owner's
// expression).
template <class At> SpecRow bind(const KeyInfo *info, At at) {
  return {
      info, [at](RunSpec &s, const json &v) { assign(at(s), v); },
      [at](const RunSpec &s) { return as_json(at(const_cast<RunSpec &>(s))); }};
}

SpecRow unbound(const KeyInfo *info) { return {info, nullptr, nullptr}; }

// The owner struct of each kind of row, reached from a RunSpec. An Until row is
// read only after the parser has emplaced the until section, and written only
// when it is there.
#define LFDEM_AT_Run(member)                                                   \
  [](RunSpec & s) -> auto & { return s.run.member; }
#define LFDEM_AT_Generate(member)                                              \
  [](RunSpec & s) -> auto & { return s.configuration.generate.member; }
#define LFDEM_AT_Spec(member)                                                  \
  [](RunSpec & s) -> auto & { return s.member; }
#define LFDEM_AT_Until(member)                                                 \
  [](RunSpec & s) -> auto & { return s.until->member; }
#define LFDEM_AT_Source(member)                                                \
  [](RunSpec & s) -> auto & { return s.configuration.member; }
#define LFDEM_BIND_Run(i, member) bind(&table[i], LFDEM_AT_Run(member))
#define LFDEM_BIND_Generate(i, member)                                         \
  bind(&table[i], LFDEM_AT_Generate(member))
#define LFDEM_BIND_Spec(i, member) bind(&table[i], LFDEM_AT_Spec(member))
#define LFDEM_BIND_Until(i, member) bind(&table[i], LFDEM_AT_Until(member))
#define LFDEM_BIND_Source(i, member) bind(&table[i], LFDEM_AT_Source(member))
#define LFDEM_BIND_Engine(i, member) unbound(&table[i])

std::vector<SpecRow> build_rows() {
  const std::vector<KeyInfo> &table = key_table();
  std::vector<SpecRow> rows;
  std::size_t i = 0;
#define LFDEM_SPEC_KEY(owner, path, member, ...)                               \
  rows.push_back(LFDEM_BIND_##owner(i, member)), ++i;
#include "lfdem/spec_keys.def"
#undef LFDEM_SPEC_KEY
  return rows;
}

bool spec_owned(KeyOwner o) {
  return o == KeyOwner::kSpec || o == KeyOwner::kUntil ||
         o == KeyOwner::kSource;
}

} // namespace

std::string SpecRow::key() const {
  const std::string p = path();
  const auto dot = p.rfind('.');
  return dot == std::string::npos ? p : p.substr(dot + 1);
}

std::string SpecRow::section() const {
  const std::string p = path();
  const auto dot = p.rfind('.');
  return dot == std::string::npos ? std::string() : p.substr(0, dot);
}

const std::vector<SpecRow> &spec_rows() {
  static const std::vector<SpecRow> rows = build_rows();
  return rows;
}

const SpecRow &spec_row(const std::string &path) {
  for (const SpecRow &r : spec_rows()) {
    if (r.path() == path)
      return r;
  }
  throw std::out_of_range("no spec key " + path);
}

std::vector<std::string> section_keys(const std::string &section) {
  const std::string prefix = section.empty() ? std::string() : section + ".";
  std::vector<std::string> keys;
  for (const SpecRow &r : spec_rows()) {
    const std::string p = r.path();
    if (!r.info->in_spec() || p.rfind(prefix, 0) != 0)
      continue;
    const std::string next =
        p.substr(prefix.size(), p.find('.', prefix.size()) - prefix.size());
    if (std::find(keys.begin(), keys.end(), next) == keys.end())
      keys.push_back(next);
  }
  return keys;
}

void read_row(const Fields &f, const SpecRow &row, RunSpec &spec) {
  const KeyInfo &k = *row.info;
  const std::string key = row.key();
  if (!f.has(key)) {
    if (k.dflt.kind == KeyDefault::Kind::kRequired)
      fail(f.field(key), "is required");
    if (k.dflt.kind == KeyDefault::Kind::kDerived && k.dflt.derive)
      row.set(spec, k.dflt.derive(spec.run));
    return;
  }
  json v;
  switch (k.type) {
  case KeyType::kNumber:
    v = *f.number(key);
    break;
  case KeyType::kUnsigned:
    v = *f.unsigned_integer(key);
    break;
  case KeyType::kEnum:
    v = *f.choice(key, k.rule.names);
    break;
  case KeyType::kInteger: {
    const std::int64_t n = *f.integer(key);
    // The count as given, before it is narrowed, so the message quotes it
    // exactly.
    if (k.rule.integer) {
      if (const Status st = k.rule.integer(k.path, n); !st.ok())
        throw SpecFailure{st.error()};
    }
    v = n;
    break;
  }
  case KeyType::kBool:
    v = *f.boolean(key);
    break;
  case KeyType::kString:
    throw std::logic_error(std::string("read_row: no generic reader for ") +
                           k.path);
  }
  row.set(spec, v);
  if (spec_owned(k.owner) && v.is_number()) {
    if (const Status st = check_key(k, v.get<double>()); !st.ok())
      throw SpecFailure{st.error()};
  }
}

json default_json(const SpecRow &row) {
  if (row.info->dflt.kind != KeyDefault::Kind::kMember || !row.get)
    return nullptr;
  RunSpec fresh;
  fresh.until.emplace();
  return row.get(fresh);
}

std::string default_text(const SpecRow &row) {
  switch (row.info->dflt.kind) {
  case KeyDefault::Kind::kRequired:
    return "required";
  case KeyDefault::Kind::kChoice:
    return "one of a choice";
  case KeyDefault::Kind::kDerived:
    return row.info->dflt.text();
  case KeyDefault::Kind::kMember:
    break;
  }
  const json d = default_json(row);
  if (d.is_null())
    return "none";
  return d.is_string() ? '"' + d.get<std::string>() + '"' : d.dump();
}

json &at_path(json &doc, const std::string &path) {
  json *node = &doc;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    node = &(*node)[path.substr(start, dot - start)];
    if (dot == std::string::npos)
      return *node;
    start = dot + 1;
  }
}

} // namespace lfdem::spec_detail
