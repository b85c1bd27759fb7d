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
#include <fstream>
#include <sstream>

#include "json_fields.hpp"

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

// validate() messages are "<field> <reason>"; split them back for SpecError.
[[noreturn]] void fail_validation(const std::string& message) {
  const auto space = message.find(' ');
  fail(message.substr(0, space), space == std::string::npos ? "is invalid" : message.substr(space + 1));
}

const json& empty_object() {
  static const json empty = json::object();
  return empty;
}

const json& member_or_empty(const Fields& f, const std::string& key) {
  return f.has(key) ? f.at(key) : empty_object();
}

// configuration.from_job: the id as the daemon spells its job ids (the routes' pattern).
void parse_from_job(const Fields& conf, ConfigurationSource& src) {
  src.kind = ConfigurationSource::Kind::FromJob;
  const json& id = conf.at("from_job");
  if (!id.is_string() || id.get<std::string>().empty())
    fail(conf.field("from_job"), "must be a non-empty job id string (got " +
                                     (id.is_string() ? std::string("\"\"") : spec_detail::type_name(id)) + ")");
  const std::string text = id.get<std::string>();
  const bool charset_ok = std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
  if (!charset_ok || text.size() > 100)
    fail(conf.field("from_job"), "must be a job id of at most 100 letters, digits, '_', '.' or "
                                 "'-' (got " + id.dump() + ")");
  src.from_job = text;
  if (conf.has("from_strain")) {
    const double s = *conf.number("from_strain");
    if (!(s >= 0) || !std::isfinite(s))
      fail(conf.field("from_strain"), "must be a finite strain >= 0 (got " + json(s).dump() + ")");
    src.from_strain = s;
  }
}

void parse_configuration(const Fields& top, const SpecParseOptions& opts, RunSpec& spec) {
  if (!top.has("configuration")) fail("configuration", "is required");
  const Fields conf(top.at("configuration"), "configuration",
                    {"generate", "file", "from_job", "from_strain"});
  const int sources = conf.has("generate") + conf.has("file") + conf.has("from_job");
  if (sources != 1) fail("configuration", "must give exactly one of generate, file or from_job");
  if (conf.has("from_strain") && !conf.has("from_job"))
    fail(conf.field("from_strain"), "is only allowed with configuration.from_job");
  ConfigurationSource& src = spec.configuration;
  if (conf.has("from_job")) return parse_from_job(conf, src);
  if (conf.has("generate")) {
    src.kind = ConfigurationSource::Kind::Generate;
    const Fields g(conf.at("generate"), "configuration.generate",
                   {"particles", "phi", "size_ratio", "large_fraction", "seed"});
    GenerateParams& p = src.generate;
    if (!g.has("particles")) fail(g.field("particles"), "is required");
    const std::int64_t n = *g.integer("particles");
    // Out-of-int values are clamped so validate() reports them with its own range message.
    p.particles = static_cast<int>(std::clamp<std::int64_t>(n, INT_MIN, INT_MAX));
    p.phi = g.required_number("phi");
    p.size_ratio = g.number_or("size_ratio", p.size_ratio);
    p.large_fraction = g.number_or("large_fraction", p.large_fraction);
    p.seed = g.unsigned_integer("seed").value_or(p.seed);
    if (const std::string e = validate(p); !e.empty()) fail_validation(e);
    return;
  }
  src.kind = ConfigurationSource::Kind::File;
  const json& file = conf.at("file");
  if (!file.is_string() || file.get<std::string>().empty())
    fail("configuration.file", "must be a non-empty string path");
  namespace fs = std::filesystem;
  fs::path path(file.get<std::string>());
  if (path.is_relative()) {
    std::error_code ec;
    const fs::path base = opts.base_dir.empty() ? fs::current_path(ec) : fs::path(opts.base_dir);
    path = base / path;
  }
  src.file = fs::absolute(path).lexically_normal().string();
  // Read and check now, so that a spec that parses is a spec that can run.
  const SpecResult<Configuration> c = build_configuration(spec);
  if (!c.ok()) throw SpecFailure{c.error};
}

void parse_control(const Fields& top, RunSpec& spec) {
  if (!top.has("control")) fail("control", "is required");
  const Fields c(top.at("control"), "control", {"stress", "rate"});
  if (c.has("stress") == c.has("rate")) fail("control", "must give exactly one of stress or rate");
  ControlParams& ctl = spec.run.control;
  ctl.mode = c.has("stress") ? ControlMode::Stress : ControlMode::Rate;
  ctl.value = *c.number(c.has("stress") ? "stress" : "rate");
}

void parse_model(const Fields& top, RunSpec& spec) {
  const Fields m(member_or_empty(top, "model"), "model",
                 {"friction", "debye_length", "lubrication", "lub_regularization", "lub_max_gap",
                  "kn", "kt", "contact_relaxation_time", "drag", "rotlet_stress"});
  ModelParams& p = spec.run.model;
  p.friction = m.number_or("friction", p.friction);
  p.debye_length = m.number_or("debye_length", p.debye_length);
  p.lubrication = m.choice("lubrication", kLubrication).value_or(p.lubrication);
  p.lub_regularization = m.number_or("lub_regularization", p.lub_regularization);
  p.lub_max_gap = m.number_or("lub_max_gap", p.lub_max_gap);
  // The stiffness defaults follow the imposed stress (README rule), so they need the control.
  p.kn = m.number_or("kn", default_kn(spec.run.control));
  p.kt = m.number_or("kt", p.kn / 2);
  p.contact_relaxation_time = m.number_or("contact_relaxation_time", p.contact_relaxation_time);
  p.drag = m.number_or("drag", p.drag);
  p.rotlet_stress = m.choice("rotlet_stress", kRotlet).value_or(p.rotlet_stress);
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
  if (!(until.max_strain >= spec.strain))
    fail(u.field("max_strain"), "must be >= strain (" + json(spec.strain).dump() + "; got " +
                                    json(until.max_strain).dump() + ")");
  spec.until = until;
  spec.run.target_strain = until.max_strain;
}

json canonical_of(const RunSpec& spec) {
  const RunConfig& r = spec.run;
  json doc;
  if (spec.configuration.kind == ConfigurationSource::Kind::Generate) {
    const GenerateParams& g = spec.configuration.generate;
    doc["configuration"]["generate"] = {{"particles", g.particles},
                                        {"phi", g.phi},
                                        {"size_ratio", g.size_ratio},
                                        {"large_fraction", g.large_fraction},
                                        {"seed", g.seed}};
  } else if (spec.configuration.kind == ConfigurationSource::Kind::File) {
    doc["configuration"]["file"] = spec.configuration.file;
  } else {
    doc["configuration"]["from_job"] = spec.configuration.from_job;
    if (spec.configuration.from_strain)
      doc["configuration"]["from_strain"] = *spec.configuration.from_strain;
  }
  doc["control"][r.control.mode == ControlMode::Stress ? "stress" : "rate"] = r.control.value;
  doc["strain"] = spec.strain;
  // Absent rather than null without until, so that fixed-strain specs keep their hashes.
  if (spec.until)
    doc["until"] = {{"rel_error", spec.until->rel_error}, {"max_strain", spec.until->max_strain}};
  doc["seed"] = r.seed;
  const ModelParams& m = r.model;
  doc["model"] = {{"friction", m.friction},
                  {"debye_length", m.debye_length},
                  {"lubrication", name_of(kLubrication, m.lubrication)},
                  {"lub_regularization", m.lub_regularization},
                  {"lub_max_gap", m.lub_max_gap},
                  {"kn", m.kn},
                  {"kt", m.kt},
                  {"contact_relaxation_time", m.contact_relaxation_time},
                  {"drag", m.drag},
                  {"rotlet_stress", name_of(kRotlet, m.rotlet_stress)}};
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
    if (const std::string e = validate(spec.run); !e.empty()) fail_validation(e);
    parse_until(top, spec);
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
    r.error = {"spec", std::string("is not valid JSON: ") + e.what(), ""};
    r.error.message = "spec " + r.error.reason;
    return r;
  }
  return parse_run_spec(doc, opts);
}

SpecResult<RunSpec> load_run_spec_file(const std::string& path, const SpecParseOptions& opts) {
  std::ifstream in(path);
  if (!in) {
    SpecResult<RunSpec> r;
    r.error = {"spec", "file cannot be opened: " + path, "spec file cannot be opened: " + path};
    return r;
  }
  std::ostringstream text;
  text << in.rdbuf();
  SpecParseOptions o = opts;
  o.base_dir = std::filesystem::absolute(path).parent_path().string();
  return parse_run_spec_text(text.str(), o);
}

SpecResult<Configuration> build_configuration(const RunSpec& spec) {
  SpecResult<Configuration> r;
  const ConfigurationSource& src = spec.configuration;
  const std::string field = src.kind == ConfigurationSource::Kind::Generate ? "configuration.generate"
                            : src.kind == ConfigurationSource::Kind::File   ? "configuration.file"
                                                                             : "configuration.from_job";
  auto set_error = [&](const std::string& reason) {
    r.error = {field, reason, field + " " + reason};
  };
  if (src.kind == ConfigurationSource::Kind::FromJob) {
    set_error("names a job of the daemon (" + src.from_job +
              "); only lfdemd, which holds the job store, can start from its final state");
    return r;
  }
  try {
    if (src.kind == ConfigurationSource::Kind::Generate) {
      r.value = generate_bidisperse(src.generate);
      return r;
    }
    if (!std::filesystem::exists(src.file)) {
      set_error("does not exist: " + src.file);
      return r;
    }
    Configuration c = read_text_configuration_file(src.file);
    if (const std::string e = check_configuration(c); !e.empty()) {
      set_error("is not usable: " + src.file + ": " + e);
      return r;
    }
    r.value = std::move(c);
  } catch (const std::exception& e) {
    set_error(src.kind == ConfigurationSource::Kind::Generate
                  ? std::string("failed: ") + e.what()
                  : std::string("cannot be read: ") + e.what());
  }
  return r;
}

SpecResult<std::vector<double>> configuration_radii(const RunSpec& spec) {
  SpecResult<std::vector<double>> r;
  const ConfigurationSource& src = spec.configuration;
  if (src.kind == ConfigurationSource::Kind::Generate) {
    // generate_bidisperse's layout: the small particles (radius 1) first, then the large ones.
    const GenerateParams& g = src.generate;
    const SpeciesCounts counts = species_counts(g);
    std::vector<double> radii(static_cast<std::size_t>(g.particles), g.size_ratio);
    std::fill(radii.begin(), radii.begin() + counts.small, 1.0);
    r.value = std::move(radii);
    return r;
  }
  const SpecResult<Configuration> c = build_configuration(spec);
  if (!c.ok()) {
    r.error = c.error;
    return r;
  }
  r.value = c.value->radii;
  return r;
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
