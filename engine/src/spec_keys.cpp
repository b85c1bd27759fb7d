// The rows of spec_keys.def as KeyInfo values, and the messages of their rules.
// Comparisons are written as !(x > lo) rather than x <= lo so that NaN fails
// every bound instead of slipping through.
#include "lfdem/spec_keys.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace lfdem {

std::string NameList::joined(const char *quote) const {
  std::string s;
  for (int i = 0; i < count; ++i)
    s += (i ? ", " : "") + std::string(quote) + names[i] + quote;
  return s;
}

const char *key_type_name(KeyType t) {
  switch (t) {
  case KeyType::kNumber:
    return "number";
  case KeyType::kInteger:
    return "integer";
  case KeyType::kUnsigned:
    return "unsigned";
  case KeyType::kEnum:
    return "enum";
  case KeyType::kString:
    return "string";
  case KeyType::kBool:
    return "bool";
  }
  return "?";
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string KeyRule::text() const {
  if (names.count > 0)
    return "one of " + names.joined();
  if (interval)
    return std::string("in ") + (lower == Bound::kOpen ? "(" : "[") +
           format_number(lo) + ", " + format_number(hi) +
           (upper == Bound::kOpen ? ")" : "]");
  std::string s;
  if (lower != Bound::kNone)
    s = (lower == Bound::kOpen ? "> " : ">= ") + format_number(lo);
  if (upper != Bound::kNone)
    s += (s.empty() ? "" : ", ") +
         std::string(upper == Bound::kOpen ? "< " : "<= ") + format_number(hi);
  if (s.empty() && finite)
    s = "finite";
  return s;
}

Status check_key(const KeyInfo &k, double v) {
  const KeyRule &r = k.rule;
  const bool integral =
      k.type == KeyType::kInteger || k.type == KeyType::kUnsigned;
  const std::string got = " (got " +
                          (integral ? std::to_string(static_cast<long long>(v))
                                    : format_number(v)) +
                          ")";
  const std::string why = *r.why ? std::string(": ") + r.why : std::string();
  if (k.type == KeyType::kEnum) {
    if (v >= 0 && v < r.names.count)
      return {};
    return Error::invalid(k.path, "must be one of " + r.names.joined());
  }
  using Bound = KeyRule::Bound;
  const bool above = r.lower == Bound::kNone ||
                     (r.lower == Bound::kOpen ? v > r.lo : v >= r.lo);
  const bool below = r.upper == Bound::kNone ||
                     (r.upper == Bound::kOpen ? v < r.hi : v <= r.hi);
  if (r.interval) {
    if (above && below)
      return {};
    return Error::invalid(k.path, "must be " + r.text() + why + got);
  }
  if (r.lower != Bound::kNone && (!above || !std::isfinite(v)))
    return Error::invalid(k.path, std::string("must be ") +
                                      (r.lower == Bound::kOpen ? "> " : ">= ") +
                                      format_number(r.lo) + why + got);
  if (r.lower == Bound::kNone && r.finite && !std::isfinite(v))
    return Error::invalid(k.path, "must be finite" + got);
  if (!below)
    return Error::invalid(k.path, std::string("must be ") +
                                      (r.upper == Bound::kOpen ? "< " : "<= ") +
                                      format_number(r.hi) + why + got);
  return {};
}

double default_kn_of(const RunConfig &c) { return default_kn(c.control); }
double default_kt_of(const RunConfig &c) { return default_kt(c.model.kn); }
std::string default_seed_rule() {
  return "configuration.generate.seed with generate, else 1";
}

const std::vector<KeyInfo> &key_table() {
  static const std::vector<KeyInfo> rows = {
#define LFDEM_SPEC_KEY(owner, path, member, type, dflt, unit, rule, meaning)   \
  KeyInfo{path,   KeyOwner::k##owner, KeyType::k##type, dflt, unit, rule,      \
          meaning},
#include "lfdem/spec_keys.def"
#undef LFDEM_SPEC_KEY
  };
  return rows;
}

const KeyInfo *find_key(const std::string &path) {
  const std::vector<KeyInfo> &rows = key_table();
  const auto it = std::find_if(rows.begin(), rows.end(), [&](const KeyInfo &k) {
    return path == k.path;
  });
  return it == rows.end() ? nullptr : &*it;
}

} // namespace lfdem
