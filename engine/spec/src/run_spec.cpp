// Run spec JSON -> RunSpec. The keys, their types, defaults and rules are the rows of
// lfdem/spec_keys.def (spec_rows.cpp binds them to RunSpec); the engine's check() applies the
// rules of RunConfig's keys. This file owns the order of the sections, the either/or choices
// and the rules across keys, and the canonical form.
#include "lfdem/run_spec.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "json_fields.hpp"
#include "spec_rows.hpp"
#include "lfdem/bounded_file.hpp"

namespace lfdem {

using nlohmann::json;
using spec_detail::at_path;
using spec_detail::fail;
using spec_detail::Fields;
using spec_detail::read_row;
using spec_detail::section_keys;
using spec_detail::spec_row;
using spec_detail::spec_rows;
using spec_detail::SpecFailure;
using spec_detail::SpecRow;

// The engine's rules give a Status; inside the parser its Error travels as a SpecFailure.
static void require(const Status& st) {
  if (!st.ok()) throw SpecFailure{st.error()};
}

namespace {

const json& empty_object() {
  static const json empty = json::object();
  return empty;
}

const json& member_or_empty(const Fields& f, const std::string& key) {
  return f.has(key) ? f.at(key) : empty_object();
}

// A section's object with the keys the table gives it.
Fields section(const Fields& top, const std::string& name) {
  return Fields(member_or_empty(top, name), name, section_keys(name));
}

// Every row of a section, read in table order (model, output, analysis).
void read_section(const Fields& f, RunSpec& spec) {
  for (const SpecRow& row : spec_rows()) {
    if (row.info->in_spec() && row.section() == f.path()) read_row(f, row, spec);
  }
}

// control: exactly one of its keys, each naming a ControlMode.
void parse_control(const Fields& top, RunSpec& spec) {
  if (!top.has("control")) fail("control", "is required");
  const Fields c(top.at("control"), "control", section_keys("control"));
  const NameList modes = enum_names<ControlMode>();
  int given = 0;
  for (int i = 0; i < modes.count; ++i) {
    if (!c.has(modes.names[i])) continue;
    ++given;
    spec.run.control.mode = static_cast<ControlMode>(i);
  }
  if (given != 1) {
    std::string list;
    for (int i = 0; i < modes.count; ++i) list += (i ? " or " : "") + std::string(modes.names[i]);
    fail("control", "must give exactly one of " + list);
  }
  read_row(c, spec_row(std::string("control.") + enum_name(spec.run.control.mode)), spec);
}

void parse_integrator(const Fields& top, RunSpec& spec) {
  const Fields in = section(top, "integrator");
  read_row(in, spec_row("integrator.scheme"), spec);
  if (in.has("disp_max") && in.has("fixed_dt"))
    fail("integrator", "must give at most one of disp_max or fixed_dt");
  read_row(in, spec_row("integrator.disp_max"), spec);
  read_row(in, spec_row("integrator.fixed_dt"), spec);
  // 0 means "adaptive" inside RunConfig; in the spec, asking for a fixed step of 0 is a mistake.
  if (in.has("fixed_dt") && !(spec.run.integrator.fixed_dt > 0))
    fail(in.field("fixed_dt"), "must be > 0");
}

// "until": both keys required; the engine then runs to max_strain at most.
void parse_until(const Fields& top, RunSpec& spec) {
  if (!top.has("until")) return;
  const Fields u(top.at("until"), "until", section_keys("until"));
  spec.until.emplace();
  read_section(u, spec);
  if (!(spec.until->max_strain >= spec.strain))
    fail(u.field("max_strain"), "must be >= strain (" + json(spec.strain).dump() + "; got " +
                                    json(spec.until->max_strain).dump() + ")");
  spec.run.target_strain = spec.until->max_strain;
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

// Snapshots land on output rows, so their spacing is 0 or a whole number of row spacings, and
// a run writes at most kMaxSnapshotsPerRun frames.
void check_snapshot_spacing(const RunSpec& spec) {
  const double every = spec.snapshot_every_strain, rows = spec.run.output.every_strain;
  if (every == 0) return;
  const double k = std::round(every / rows);
  if (!(k >= 1) || std::fabs(every - k * rows) > 1e-9 * every)
    fail("output.snapshot_every_strain",
         "must be 0 or a multiple of output.every_strain (" + json(rows).dump() + "; got " +
             json(every).dump() + ")");
  const double least = spec.run.target_strain / kMaxSnapshotsPerRun;
  if (!(every >= least))
    fail("output.snapshot_every_strain",
         "must be >= " + json(least).dump() + ": a run of strain " + json(spec.run.target_strain).dump() +
             " writes at most " + json(kMaxSnapshotsPerRun).dump() + " snapshots (got " + json(every).dump() + ")");
}

// Whether the canonical form holds a row: the chosen one of each choice, until's keys when
// until was given, fixed_dt or disp_max, never an engine row.
bool written(const SpecRow& row, const RunSpec& spec) {
  using Kind = ConfigurationSource::Kind;
  const std::string p = row.path();
  const KeyOwner owner = row.info->owner;
  const Kind kind = spec.configuration.kind;
  if (!row.info->in_spec()) return false;
  if (owner == KeyOwner::kUntil) return spec.until.has_value();
  if (owner == KeyOwner::kGenerate) return kind == Kind::Generate;
  if (p == "configuration.file") return kind == Kind::File;
  if (p == "configuration.inline") return kind == Kind::Inline;
  if (p == "configuration.from_job") return kind == Kind::FromJob;
  if (p == "configuration.from_strain") return kind == Kind::FromJob && spec.configuration.from_strain;
  if (row.section() == "control") return p == std::string("control.") + enum_name(spec.run.control.mode);
  if (p == "integrator.fixed_dt") return spec.run.integrator.fixed_dt > 0;
  if (p == "integrator.disp_max") return !(spec.run.integrator.fixed_dt > 0);
  return true;
}

json canonical_of(const RunSpec& spec) {
  json doc = json::object();
  for (const SpecRow& row : spec_rows()) {
    if (!written(row, spec)) continue;
    // "strain" is the spec's own length; the row's member is the engine's target.
    at_path(doc, row.path()) = row.path() == "strain" ? json(spec.strain) : row.get(spec);
  }
  return doc;
}

}  // namespace

Result<RunSpec> parse_run_spec(const json& doc, const SpecParseOptions& opts) {
  try {
    std::vector<std::string> known = section_keys("");
    known.insert(known.end(), opts.extra_top_level_keys.begin(), opts.extra_top_level_keys.end());
    if (!doc.is_object()) fail("spec", "must be a JSON object (got " + spec_detail::type_name(doc) + ")");
    const Fields top(doc, "", known);
    RunSpec spec;
    // Control first: the default stiffness depends on it.
    parse_control(top, spec);
    read_row(top, spec_row("strain"), spec);
    spec.strain = spec.run.target_strain;
    read_section(section(top, "model"), spec);
    parse_integrator(top, spec);
    read_section(section(top, "output"), spec);
    read_section(section(top, "analysis"), spec);
    require(check(spec.run));
    parse_until(top, spec);
    // An until run goes to max_strain: its rows and checkpoints are counted to there.
    require(check(spec.run));
    check_checkpoint_count(spec);
    check_snapshot_spacing(spec);
    parse_configuration(top, opts, spec);
    // The seed's derived default (spec_keys.def): the generator's seed, else 1.
    const bool generated = spec.configuration.kind == ConfigurationSource::Kind::Generate;
    spec.run.seed = generated ? spec.configuration.generate.seed : 1;
    read_row(top, spec_row("seed"), spec);
    spec.canonical = canonical_of(spec);
    return spec;
  } catch (const SpecFailure& f) {
    return f.error;
  }
}

Result<RunSpec> parse_run_spec_text(const std::string& text, const SpecParseOptions& opts) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    return Error::invalid("spec", std::string("is not valid JSON: ") + e.what());
  }
  return parse_run_spec(doc, opts);
}

Result<RunSpec> load_run_spec_file(const std::string& path, const SpecParseOptions& opts) {
  // A spec holds at most an inline configuration and a little JSON around it.
  const BoundedRead file = read_bounded_regular_file(path, kMaxConfigurationBytes + (1u << 20));
  if (!file.ok) return Error::invalid("spec", "file " + file.reason + ": " + path);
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

std::vector<std::string> spec_warnings(const RunSpec& spec) {
  std::vector<std::string> out;
  const double reach = spec.until ? spec.until->max_strain : spec.strain;
  if (spec.discard_strain >= reach) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "analysis.discard_strain (%g) >= the run's %s (%g): every row falls in the "
                  "discarded transient and the result will have no steady-state estimate; lower "
                  "analysis.discard_strain or run longer",
                  spec.discard_strain, spec.until ? "until.max_strain" : "strain", reach);
    out.push_back(buf);
  }
  return out;
}

std::string spec_hash(const RunSpec& spec) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(spec.canonical.dump())));
  return buf;
}

}  // namespace lfdem
