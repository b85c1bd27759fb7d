// The server's one door to the run-spec library (lfdem_spec): validating a submitted body and
// turning a stored spec into what a worker needs to build the engine. Errors come back as
// problems naming the field. Pure functions (the configuration file is read, nothing is
// written); thread-safe once set_configuration_root has run (at start, before requests).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

// The directory under which lfdemd opens configuration.file paths (--config-root); empty, the
// default, refuses every configuration.file with a reason that points to configuration.inline.
// Call once at start, before any thread parses a spec.
void set_configuration_root(const std::string& dir);
const std::string& configuration_root();

// The one conversion of the engine's Error into a Problem at the HTTP edge: an invalid argument
// (every spec error) is a 400 whose detail is field + " " + reason and whose field is the
// field ("spec" when none); any other code is a 500.
Problem spec_problem(const Error& e);

struct Submission {
  std::string spec_text;  // the run spec as stored (name and priority removed), compact JSON
  std::string name;
  int priority = 0;
  double target_strain = 0;  // the engine's target: until.max_strain with until, else strain
  // configuration.from_job and .from_strain, when the run starts from another job's state
  // (the caller must check the parent and pin from_strain: see from_job.hpp).
  std::optional<std::string> from_job;
  std::optional<double> from_strain;
  // configuration.inline, when the particles came in the body: the daemon also keeps it as
  // kInlineConfigurationFile in the job's directory.
  std::optional<std::string> inline_configuration;
  std::vector<std::string> warnings;  // spec_warnings(): the 202 body's "warnings"
};

// The name of an inline configuration's copy in the job's directory.
inline constexpr const char* kInlineConfigurationFile = "configuration.dat";

// Validates a POST /v1/jobs body: a run spec plus optional "name" (string) and "priority"
// (integer). configuration.file is refused unless set_configuration_root named a root, and then
// must be absolute and inside it; configuration.inline carries a client's file instead.
Outcome<Submission> check_submission(const nlohmann::json& body);

// Sets configuration.from_strain of a from_job spec (as check_submission returned it) and gives
// the canonical text again.
Outcome<std::string> pin_from_strain(const std::string& spec_text, double strain);

// analysis.discard_strain of a stored spec: the one lookup behind /result, /msd and /structure
// (its default when the text does not parse, as a row stored by an older daemon may not).
double stored_discard_strain(const std::string& spec_text);

// Parses a stored spec once, for a worker: the typed value the run driver takes (a file or inline
// configuration read and checked here, not again).
Outcome<RunSpec> parse_stored_spec(const std::string& spec_text);

// Where a stored spec's particles come from: the radii its generate or file source gives, or
// the parent job whose radii it inherits (configuration.from_job).
struct ParticleSource {
  std::vector<double> radii;  // a_s, particle order; empty when from_job is set
  std::optional<std::string> from_job;
};
Outcome<ParticleSource> particle_source(const std::string& spec_text);

}  // namespace lfdem::server
