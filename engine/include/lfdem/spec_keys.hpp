// The run-spec schema table: what one row of lfdem/spec_keys.def says about one
// key (its path, type, default, unit, rule and meaning), and the one function
// that turns a rule into its message. The engine's check() and the spec library
// (engine/spec: parser, canonical form, OpenAPI schema, README table, lfdem run
// --help, the contract's spec_keys) all read the rows from here, so a key is
// described once. Plain data; thread-safe (built once, read-only).
#pragma once

#include <string>
#include <vector>

#include "lfdem/config.hpp"
#include "lfdem/error.hpp"

namespace lfdem {

// Where a key's value lives. kEngine rows are RunConfig members the spec does
// not set (tuning and derived values set in code): they share the table so that
// every field name the engine's check() reports comes from it, but the parser
// refuses them as unknown keys and no document lists them.
enum class KeyOwner {
  kRun,      // RunConfig
  kEngine,   // RunConfig, not a spec key
  kGenerate, // GenerateParams (configuration.generate)
  kSpec,     // RunSpec, lfdem_spec
  kUntil,    // analysis::Until (the "until" section)
  kSource,   // ConfigurationSource (the "configuration" section)
};

enum class KeyType { kNumber, kInteger, kUnsigned, kEnum, kString, kBool };
const char *key_type_name(
    KeyType t); // "number", "integer", "unsigned", "enum", "string", "bool"

// The rule a key's value must meet. Bounds give "must be > 0 (got -1)" one
// bound at a time, or "must be in (0, 0.74) (got 1)" as one interval; a value
// with no lower bound must at least be finite. Enums give "must be one of ...".
// `note` tells the documents of a rule the code checks beside these (one that
// involves other keys).
struct KeyRule {
  enum class Bound { kNone, kOpen, kClosed };
  Bound lower = Bound::kNone;
  double lo = 0;
  Bound upper = Bound::kNone;
  double hi = 0;
  bool interval = false;
  bool finite = false; // a number without bounds must still be finite
  NameList names;      // KeyType::kEnum
  // A rule on an integer as given, before it is narrowed
  // (configuration.generate.particles).
  Status (*integer)(const std::string &field, long long n) = nullptr;
  const char *note = "";
  // Why the bounds are where they are, said in the failure message ("must be in [a, b]: why
  // (got v)") and in the documents.
  const char *why = "";

  static constexpr KeyRule none() { return {}; }
  static constexpr KeyRule gt(double v) {
    return with_lower({}, Bound::kOpen, v);
  }
  static constexpr KeyRule ge(double v) {
    return with_lower({}, Bound::kClosed, v);
  }
  constexpr KeyRule le(double v) const {
    return with_upper(*this, Bound::kClosed, v);
  }
  static constexpr KeyRule finite_le(double v) {
    KeyRule r = with_upper({}, Bound::kClosed, v);
    r.finite = true;
    return r;
  }
  static constexpr KeyRule in(Bound l, double a, double b, Bound u) {
    KeyRule r = with_upper(with_lower({}, l, a), u, b);
    r.interval = true;
    return r;
  }
  static KeyRule one_of(NameList n) {
    KeyRule r;
    r.names = n;
    return r;
  }
  static constexpr KeyRule
  integer_rule(Status (*f)(const std::string &, long long), const char *why) {
    KeyRule r;
    r.integer = f;
    r.note = why;
    return r;
  }
  constexpr KeyRule also(const char *why) const {
    KeyRule r = *this;
    r.note = why;
    return r;
  }
  constexpr KeyRule because(const char *reason) const {
    KeyRule r = *this;
    r.why = reason;
    return r;
  }
  // The bounds as text, e.g. "> 0", "in (0, 0.74)", "one of none, normal,
  // tangential"; empty without a rule.
  std::string text() const;

private:
  static constexpr KeyRule with_lower(KeyRule r, Bound b, double v) {
    r.lower = b;
    r.lo = v;
    return r;
  }
  static constexpr KeyRule with_upper(KeyRule r, Bound b, double v) {
    r.upper = b;
    r.hi = v;
    return r;
  }
};

// A key's default: the member's value in a default-constructed owner struct
// (the one place it is written), required (no default), one of a choice
// (control, configuration), or derived from other keys (model.kn, model.kt,
// seed) by the named functions.
struct KeyDefault {
  enum class Kind { kMember, kRequired, kChoice, kDerived };
  Kind kind = Kind::kMember;
  double (*derive)(const RunConfig &) =
      nullptr;                     // kDerived with a RunConfig rule
  std::string (*text)() = nullptr; // kDerived: the rule as text

  static constexpr KeyDefault member() { return {}; }
  static constexpr KeyDefault required() {
    return {Kind::kRequired, nullptr, nullptr};
  }
  static constexpr KeyDefault choice() {
    return {Kind::kChoice, nullptr, nullptr};
  }
  static constexpr KeyDefault derived(double (*f)(const RunConfig &),
                                      std::string (*t)()) {
    return {Kind::kDerived, f, t};
  }
};

struct KeyInfo {
  const char *path; // dotted spec path, e.g. "model.kn"
  KeyOwner owner;
  KeyType type;
  KeyDefault dflt;
  const char *unit; // "" when dimensionless
  KeyRule rule;
  const char *meaning;

  bool in_spec() const { return owner != KeyOwner::kEngine; }
};

// The derived defaults of the table (model.kn, model.kt from config.hpp's
// rules) and the seed's rule as text (the spec library applies it: it knows the
// configuration).
double default_kn_of(const RunConfig &c);
double default_kt_of(const RunConfig &c);
std::string default_seed_rule();

// Every row of spec_keys.def, in its order.
const std::vector<KeyInfo> &key_table();
// The row of `path`; nullptr when there is none.
const KeyInfo *find_key(const std::string &path);

// The message of k's rule for the value v (an enum as its index): ok, or an
// invalid-argument Error naming k.path, e.g. "model.kn must be >= 0 (got -1)".
Status check_key(const KeyInfo &k, double v);

// The numbers of the messages: 6 significant digits ("1e-10", "100000",
// "0.74").
std::string format_number(double v);

} // namespace lfdem
