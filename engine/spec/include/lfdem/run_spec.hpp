// The run spec: the JSON document of issue 2 that both `lfdem run` and the HTTP service accept,
// parsed into the engine's typed RunConfig in this one place.
//
//   {"configuration": {"generate": {...}} | {"file": "conf.dat"} | {"inline": "# np1 ..."}
//                     | {"from_job": "j-000004"},
//    "control": {"stress": S} | {"rate": R},
//    "strain": 30, "seed": 1,
//    "until": {"rel_error": 0.02, "max_strain": 60},            (optional)
//    "model": {...}, "integrator": {...}, "output": {...}, "analysis": {...}}
//
// "until" makes the run go past "strain" and stop at the first output point where the
// steady-state eta_r is known to rel_error, or at max_strain (lfdem/analysis/stop_rule.hpp).
// "from_job" starts from the final state of a completed daemon job; only lfdemd can resolve it
// (it needs the job store), so build_configuration refuses it. "inline" carries the text of a
// configuration file (the reference format of configuration.hpp) inside the spec, for a client
// whose files are not on the daemon's disk; "file" names a path the parser opens itself, which
// SpecParseOptions may restrict to one directory (lfdemd's --config-root).
//
// Errors are values: parsing never throws (a malformed document, an unknown key, a wrong type, an
// out-of-range value, an unreadable or unusable configuration file all come back as the
// engine's Error (error.hpp), of code kInvalidArgument with the field's dotted path, "spec" for
// the document itself; nothing of a configuration file's content is ever quoted in it).
// All functions are thread-safe (no shared state).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem {

// The defaults of the spec's own keys (not RunConfig's), written once: RunSpec, the daemon's
// The spec table and its documents take them from here.
constexpr double kDefaultCheckpointEveryStrain = 1.0;  // output.checkpoint_every_strain
constexpr double kDefaultDiscardStrain = 5.0;          // analysis.discard_strain
constexpr double kDefaultSnapshotEveryStrain = 1.0;    // output.snapshot_every_strain
// Particle snapshots are whole frames: a run writes at most this many of them.
constexpr double kMaxSnapshotsPerRun = 1e5;  // so the default spacing fits the longest run (kMaxStrain)

struct ConfigurationSource {
  enum class Kind { Generate, File, Inline, FromJob };
  Kind kind = Kind::Generate;
  GenerateParams generate;  // when kind == Generate
  std::string file;         // when kind == File: absolute, lexically normalised path
  std::string inline_text;  // when kind == Inline: the configuration in the reference format
  // When kind == FromJob: the parent job's id, and the strain of the parent's checkpoint to
  // start from (configuration.from_strain; lfdemd fills in the parent's final strain at
  // submission, so the stored spec names one immutable state).
  std::string from_job;
  std::optional<double> from_strain;
  // When kind is File or Inline: the configuration as the parser read and checked it, so that
  // build_configuration does not read (or parse) it a second time. Shared: RunSpec copies stay cheap.
  std::shared_ptr<const Configuration> loaded;
};

struct RunSpec {
  // run.target_strain is the strain the engine runs to: until->max_strain with "until",
  // "strain" without.
  RunConfig run;
  double strain = 0;                    // the spec's "strain": a fixed-strain run's length, the
                                        // least an "until" run goes
  std::optional<analysis::Until> until;  // "until", when given
  ConfigurationSource configuration;
  double checkpoint_every_strain = kDefaultCheckpointEveryStrain;  // output.checkpoint_every_strain
  double discard_strain = kDefaultDiscardStrain;  // analysis.discard_strain: transient left out of averages
  // output.snapshot_every_strain: strain between particle snapshots (snapshots.h5), a multiple
  // of output.every_strain; 0: none. output.snapshot_contacts: frames carry the pairs.
  double snapshot_every_strain = kDefaultSnapshotEveryStrain;
  bool snapshot_contacts = true;
  // The document with every default filled in, kn/kt resolved, the file path made absolute,
  // and the caller's extra top-level keys left out. Parsing it again gives the same RunSpec.
  nlohmann::json canonical;

  // The stopping rule of this run (strain, discard_strain, until).
  analysis::StopRule stop_rule() const { return {strain, discard_strain, until}; }
};

struct SpecParseOptions {
  // Relative configuration.file paths are resolved against this directory (empty: the
  // process's working directory).
  std::string base_dir;
  // Top-level keys that are accepted and ignored (the daemon's "name" and "priority").
  std::set<std::string> extra_top_level_keys;
  // Which paths configuration.file may name. false: any (the lfdem command, whose user owns
  // the files). true: only paths that resolve (symbolic links followed) inside file_root, and
  // none at all when file_root is empty. A refused path gets one answer whether or not it
  // exists, so the parser tells nobody what lies outside the root.
  bool restrict_files = false;
  std::string file_root;
};

// Parses and validates a spec document. A configuration file is read and checked
// (check_configuration) here, so a spec that parses can be run.
Result<RunSpec> parse_run_spec(const nlohmann::json& doc, const SpecParseOptions& opts = {});
// The same from JSON text; a syntax error is reported with field "spec".
Result<RunSpec> parse_run_spec_text(const std::string& text,
                                        const SpecParseOptions& opts = {});
// Reads a spec file; base_dir is the file's own directory, so relative paths inside it resolve
// relative to the spec file. opts.base_dir is ignored.
Result<RunSpec> load_run_spec_file(const std::string& path, const SpecParseOptions& opts = {});

// The initial configuration of a run: generated (deterministic in the generate seed; may take
// seconds for large N), read from the file (a regular file of at most kMaxConfigurationBytes,
// bounded_file.hpp) or from the inline text. Errors name "configuration.generate",
// "configuration.file" or "configuration.inline"; a from_job source is an error naming
// "configuration.from_job" (only the daemon can read another job's state).
// `stop` is polled during a generator's relaxation (run_control.hpp); when it answers true the
// result is an error naming "configuration.generate".
Result<Configuration> build_configuration(const RunSpec& spec, const StopRequest& stop = {});

// The particle radii (a_s, in particle order) of the configuration a generate or file source
// describes, without relaxing a generated one: what a state restored for this spec must hold.
// A from_job source has no radii of its own (they are its parent's): an error naming
// "configuration.from_job".
Result<std::vector<double>> configuration_radii(const RunSpec& spec);

// A stable identifier of the physics asked for: FNV-1a 64 of canonical.dump(), as 16 lowercase
// hex digits. Equal specs (after defaults) give equal hashes, whatever their key order or the
// extra keys they carried.
std::string spec_hash(const RunSpec& spec);

// What a valid spec is likely not to mean, one sentence each (said at submit: the 202 body's
// "warnings", `lfdem run`'s "warning:" lines). Today: analysis.discard_strain at or beyond the
// most strain the run can reach, which leaves no row for the steady-state averages.
std::vector<std::string> spec_warnings(const RunSpec& spec);
std::uint64_t fnv1a64(const std::string& bytes);

}  // namespace lfdem
