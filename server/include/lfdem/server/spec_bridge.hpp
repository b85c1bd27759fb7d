// The server's one door to the run-spec library (lfdem_spec): validating a submitted body and
// turning a stored spec into what a worker needs to build the engine. Errors come back as
// problems naming the field. Pure functions (the configuration file is read, nothing is
// written); thread-safe.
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

struct Submission {
  std::string spec_text;  // the run spec as stored (name and priority removed), compact JSON
  std::string name;
  int priority = 0;
  double target_strain = 0;  // the engine's target: until.max_strain with until, else strain
  // configuration.from_job and .from_strain, when the run starts from another job's state
  // (the caller must check the parent and pin from_strain: see from_job.hpp).
  std::optional<std::string> from_job;
  std::optional<double> from_strain;
};

// Validates a POST /v1/jobs body: a run spec plus optional "name" (string) and "priority"
// (integer). A relative configuration.file is refused: the daemon has no spec directory to
// resolve it against (lfdemctl makes it absolute before sending).
Outcome<Submission> check_submission(const nlohmann::json& body);

// Sets configuration.from_strain of a from_job spec (as check_submission returned it) and gives
// the canonical text again.
Outcome<std::string> pin_from_strain(const std::string& spec_text, double strain);

struct RunPlan {
  RunConfig config;  // config.target_strain: until.max_strain with until, else strain
  double checkpoint_every_strain = 1.0;
  double discard_strain = 5.0;
  analysis::StopRule stop;            // when the run stops (stop_rule.hpp)
  ConfigurationSource configuration;  // where its particles come from
};

// Parses a stored spec (no configuration is built).
Outcome<RunPlan> plan_run(const std::string& spec_text);

// Builds the initial configuration (generated or read from file) of a stored spec; a from_job
// spec is a problem on configuration.from_job (its state comes from from_job.hpp).
Outcome<Configuration> initial_configuration(const std::string& spec_text);

// Where a stored spec's particles come from: the radii its generate or file source gives, or
// the parent job whose radii it inherits (configuration.from_job).
struct ParticleSource {
  std::vector<double> radii;  // a_s, particle order; empty when from_job is set
  std::optional<std::string> from_job;
};
Outcome<ParticleSource> particle_source(const std::string& spec_text);

}  // namespace lfdem::server
