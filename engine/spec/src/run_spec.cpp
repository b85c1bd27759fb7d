// Run spec JSON -> RunSpec. The range rules themselves live in the engine's validate(); this
// file owns the document's shape (keys, types, either/or choices), the defaults that depend on
// other fields (kn from the control, kt from kn, the seed), and the canonical form.
#include "lfdem/run_spec.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "json_fields.hpp"
#include "lfdem/bounded_file.hpp"

namespace lfdem {

using nlohmann::json;
using spec_detail::fail;
using spec_detail::Fields;
using spec_detail::SpecFailure;

namespace {

constexpr std::initializer_list<std::pair<const char*, LubricationModel>> kLubrication = {
    {"none", LubricationModel::None},
    {"normal", LubricationModel::Normal},
    {"tangential", LubricationModel::Tangential}};
constexpr std::initializer_list<std::pair<const char*, RotletStressCoefficient>> kRotlet = {
    {"YM", RotletStressCoefficient::YM}, {"YH", RotletStressCoefficient::YH}};
constexpr std::initializer_list<std::pair<const char*, IntegrationScheme>> kScheme = {
    {"predictor_corrector", IntegrationScheme::PredictorCorrector},
    {"euler", IntegrationScheme::Euler}};

template <class E>
std::string name_of(std::initializer_list<std::pair<const char*, E>> options, E value) {
  for (const auto& o : options) {
    if (o.second == value) return o.first;
  }
  return "?";
}

// The engine's rules give a FieldError; inside the parser it travels as a SpecFailure.
void require(const std::optional<FieldError>& e) {
  if (e) throw SpecFailure{*e};
}

const json& empty_object() {
  static const json empty = json::object();
  return empty;
}

const json& member_or_empty(const Fields& f, const std::string& key) {
  return f.has(key) ? f.at(key) : empty_object();
}

void parse_control(const Fields& top, RunSpec& spec) {
  if (!top.has("control")) fail("control", "is required");
  const Fields c(top.at("control"), "control", {"stress", "rate"});
  if (c.has("stress") == c.has("rate")) fail("control", "must give exactly one of stress or rate");
  ControlParams& ctl = spec.run.control;
  ctl.mode = c.has("stress") ? ControlMode::Stress : ControlMode::Rate;
  ctl.value = *c.number(c.has("stress") ? "stress" : "rate");
}

// The model keys, written once: parse_model reads them, canonical_of writes them, in this order.
// A key is a number (a member of ModelParams) or one of the two choices; kn and kt have
// defaults that depend on the control and on kn (README rule), so kn comes before kt.
enum class ModelChoice { None, Lubrication, Rotlet };
struct ModelKey {
  const char* name;
  double ModelParams::*number;
  ModelChoice choice;
  double (*fallback)(const ModelParams&, const ControlParams&);  // nullptr: ModelParams' default
};
const std::vector<ModelKey>& model_keys() {
  static const std::vector<ModelKey> keys = {
      {"friction", &ModelParams::friction, ModelChoice::None, nullptr},
      {"debye_length", &ModelParams::debye_length, ModelChoice::None, nullptr},
      {"lubrication", nullptr, ModelChoice::Lubrication, nullptr},
      {"lub_regularization", &ModelParams::lub_regularization, ModelChoice::None, nullptr},
      {"lub_max_gap", &ModelParams::lub_max_gap, ModelChoice::None, nullptr},
      {"kn", &ModelParams::kn, ModelChoice::None,
       [](const ModelParams&, const ControlParams& c) { return default_kn(c); }},
      {"kt", &ModelParams::kt, ModelChoice::None,
       [](const ModelParams& m, const ControlParams&) { return m.kn / 2; }},
      {"contact_relaxation_time", &ModelParams::contact_relaxation_time, ModelChoice::None, nullptr},
      {"drag", &ModelParams::drag, ModelChoice::None, nullptr},
      {"rotlet_stress", nullptr, ModelChoice::Rotlet, nullptr},
  };
  return keys;
}

void parse_model(const Fields& top, RunSpec& spec) {
  std::vector<std::string> known;
  for (const ModelKey& k : model_keys()) known.push_back(k.name);
  const Fields m(member_or_empty(top, "model"), "model", known);
  ModelParams& p = spec.run.model;
  for (const ModelKey& k : model_keys()) {
    switch (k.choice) {
      case ModelChoice::Lubrication:
        p.lubrication = m.choice(k.name, kLubrication).value_or(p.lubrication);
        break;
      case ModelChoice::Rotlet:
        p.rotlet_stress = m.choice(k.name, kRotlet).value_or(p.rotlet_stress);
        break;
      case ModelChoice::None: {
        const double fallback = k.fallback ? k.fallback(p, spec.run.control) : p.*k.number;
        p.*k.number = m.number_or(k.name, fallback);
        break;
      }
    }
  }
}

json model_canonical(const ModelParams& p) {
  json doc = json::object();
  for (const ModelKey& k : model_keys()) {
    switch (k.choice) {
      case ModelChoice::Lubrication:
        doc[k.name] = name_of(kLubrication, p.lubrication);
        break;
      case ModelChoice::Rotlet:
        doc[k.name] = name_of(kRotlet, p.rotlet_stress);
        break;
      case ModelChoice::None:
        doc[k.name] = p.*k.number;
        break;
    }
  }
  return doc;
}

void parse_integrator(const Fields& top, RunSpec& spec) {
  const Fields in(member_or_empty(top, "integrator"), "integrator",
                  {"scheme", "disp_max", "fixed_dt"});
  IntegratorParams& p = spec.run.integrator;
  p.scheme = in.choice("scheme", kScheme).value_or(p.scheme);
  if (in.has("disp_max") && in.has("fixed_dt"))
    fail("integrator", "must give at most one of disp_max or fixed_dt");
  p.disp_max = in.number_or("disp_max", p.disp_max);
  if (in.has("fixed_dt")) {
    p.fixed_dt = *in.number("fixed_dt");
    // 0 means "adaptive" inside RunConfig; in the spec, asking for a fixed step of 0 is a mistake.
    if (!(p.fixed_dt > 0)) fail(in.field("fixed_dt"), "must be > 0");
  }
}

void parse_output_and_analysis(const Fields& top, RunSpec& spec) {
  const Fields out(member_or_empty(top, "output"), "output",
                   {"every_strain", "checkpoint_every_strain"});
  spec.run.output.every_strain = out.number_or("every_strain", spec.run.output.every_strain);
  spec.checkpoint_every_strain = out.number_or("checkpoint_every_strain", spec.checkpoint_every_strain);
  if (!(spec.checkpoint_every_strain > 0) || !std::isfinite(spec.checkpoint_every_strain))
    fail(out.field("checkpoint_every_strain"), "must be > 0");
  const Fields an(member_or_empty(top, "analysis"), "analysis", {"discard_strain"});
  spec.discard_strain = an.number_or("discard_strain", spec.discard_strain);
  if (!(spec.discard_strain >= 0) || !std::isfinite(spec.discard_strain))
    fail(an.field("discard_strain"), "must be >= 0");
}

// "until": both keys required; the engine then runs to max_strain at most.
void parse_until(const Fields& top, RunSpec& spec) {
  if (!top.has("until")) return;
  const Fields u(top.at("until"), "until", {"rel_error", "max_strain"});
  analysis::Until until;
  until.rel_error = u.required_number("rel_error");
  if (!(until.rel_error > 0 && until.rel_error < 1))
    fail(u.field("rel_error"), "must be in (0, 1) (got " + json(until.rel_error).dump() + ")");
  until.max_strain = u.required_number("max_strain");
  if (!std::isfinite(until.max_strain))
    fail(u.field("max_strain"), "must be finite");
  if (!(until.max_strain <= kMaxStrain))
    fail(u.field("max_strain"), "must be <= " + json(kMaxStrain).dump() + " (got " +
                                    json(until.max_strain).dump() + ")");
  if (!(until.max_strain >= spec.strain))
    fail(u.field("max_strain"), "must be >= strain (" + json(spec.strain).dump() + "; got " +
                                    json(until.max_strain).dump() + ")");
  spec.until = until;
  spec.run.target_strain = until.max_strain;
}

// Checkpoints are whole engine states: a run writes at most kMaxCheckpointsPerRun of them.
void check_checkpoint_count(const RunSpec& spec) {
  const double least = spec.run.target_strain / kMaxCheckpointsPerRun;
  if (!(spec.checkpoint_every_strain >= least))
    fail("output.checkpoint_every_strain",
         "must be >= " + json(least).dump() + ": a run of strain " +
             json(spec.run.target_strain).dump() + " writes at most " +
             json(kMaxCheckpointsPerRun).dump() + " checkpoints (got " +
             json(spec.checkpoint_every_strain).dump() + ")");
}

json canonical_of(const RunSpec& spec) {
  const RunConfig& r = spec.run;
  json doc;
  doc["configuration"] = spec_detail::configuration_canonical(spec.configuration);
  doc["control"][r.control.mode == ControlMode::Stress ? "stress" : "rate"] = r.control.value;
  doc["strain"] = spec.strain;
  // Absent rather than null without until, so that fixed-strain specs keep their hashes.
  if (spec.until)
    doc["until"] = {{"rel_error", spec.until->rel_error}, {"max_strain", spec.until->max_strain}};
  doc["seed"] = r.seed;
  doc["model"] = model_canonical(r.model);
  json& integ = doc["integrator"];
  integ["scheme"] = name_of(kScheme, r.integrator.scheme);
  if (r.integrator.fixed_dt > 0) {
    integ["fixed_dt"] = r.integrator.fixed_dt;
  } else {
    integ["disp_max"] = r.integrator.disp_max;
  }
  doc["output"] = {{"every_strain", r.output.every_strain},
                   {"checkpoint_every_strain", spec.checkpoint_every_strain}};
  doc["analysis"] = {{"discard_strain", spec.discard_strain}};
  return doc;
}

}  // namespace

SpecResult<RunSpec> parse_run_spec(const json& doc, const SpecParseOptions& opts) {
  SpecResult<RunSpec> result;
  try {
    std::vector<std::string> known = {"configuration", "control",  "strain", "until", "model",
                                      "integrator",    "output",   "analysis", "seed"};
    known.insert(known.end(), opts.extra_top_level_keys.begin(), opts.extra_top_level_keys.end());
    if (!doc.is_object()) fail("spec", "must be a JSON object (got " + spec_detail::type_name(doc) + ")");
    const Fields top(doc, "", known);
    RunSpec spec;
    // Control first: the default stiffness depends on it.
    parse_control(top, spec);
    if (!top.has("strain")) fail("strain", "is required");
    spec.strain = *top.number("strain");
    spec.run.target_strain = spec.strain;
    parse_model(top, spec);
    parse_integrator(top, spec);
    parse_output_and_analysis(top, spec);
    require(check(spec.run));
    parse_until(top, spec);
    // An until run goes to max_strain: its rows and checkpoints are counted to there.
    require(check(spec.run));
    check_checkpoint_count(spec);
    parse_configuration(top, opts, spec);
    const bool generated = spec.configuration.kind == ConfigurationSource::Kind::Generate;
    spec.run.seed = top.unsigned_integer("seed").value_or(generated ? spec.configuration.generate.seed : 1);
    spec.canonical = canonical_of(spec);
    result.value = std::move(spec);
  } catch (const SpecFailure& f) {
    result.error = f.error;
  }
  return result;
}

SpecResult<RunSpec> parse_run_spec_text(const std::string& text, const SpecParseOptions& opts) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    SpecResult<RunSpec> r;
    r.error = {"spec", std::string("is not valid JSON: ") + e.what()};
    return r;
  }
  return parse_run_spec(doc, opts);
}

SpecResult<RunSpec> load_run_spec_file(const std::string& path, const SpecParseOptions& opts) {
  // A spec holds at most an inline configuration and a little JSON around it.
  const BoundedRead file = read_bounded_regular_file(path, kMaxConfigurationBytes + (1u << 20));
  if (!file.ok) {
    SpecResult<RunSpec> r;
    r.error = {"spec", "file " + file.reason + ": " + path};
    return r;
  }
  SpecParseOptions o = opts;
  o.base_dir = std::filesystem::absolute(path).parent_path().string();
  return parse_run_spec_text(file.content, o);
}

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string spec_hash(const RunSpec& spec) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(spec.canonical.dump())));
  return buf;
}

}  // namespace lfdem
