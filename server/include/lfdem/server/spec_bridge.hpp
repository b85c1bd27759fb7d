// The server's one door to the run-spec library (lfdem_spec): validating a submitted body and
// turning a stored spec into what a worker needs to build the engine. Errors come back as
// problems naming the field. Pure functions (the configuration file is read, nothing is
// written); thread-safe.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

struct Submission {
  std::string spec_text;  // the run spec as stored (name and priority removed), compact JSON
  std::string name;
  int priority = 0;
  double target_strain = 0;
};

// Validates a POST /v1/jobs body: a run spec plus optional "name" (string) and "priority"
// (integer). A relative configuration.file is refused: the daemon has no spec directory to
// resolve it against (lfdemctl makes it absolute before sending).
Outcome<Submission> check_submission(const nlohmann::json& body);

struct RunPlan {
  RunConfig config;
  double checkpoint_every_strain = 1.0;
  double discard_strain = 5.0;
};

// Parses a stored spec (no configuration is built).
Outcome<RunPlan> plan_run(const std::string& spec_text);

// Builds the initial configuration (generated or read from file) of a stored spec.
Outcome<Configuration> initial_configuration(const std::string& spec_text);

}  // namespace lfdem::server
