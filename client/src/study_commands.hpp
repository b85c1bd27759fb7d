// lfdemctl's study commands ("study jamming --base SPEC --phi-range LO HI --frictionless LO HI
// --frictional LO HI --target-error E --budget-core-hours H", "study show ID", "study list",
// "study cancel ID").
// Same contract as commands.hpp: output to out, errors to err, the exit status returned (0 ok,
// 1 server error, 2 usage or local file error, 3 server unreachable). A body the server
// refuses is reported under the flag that gave the field. Never exits.
#pragma once

#include <ostream>

#include "api.hpp"
#include "args.hpp"

namespace lfdemctl {

// inv.command starts with "study ".
int run_study_command(const Invocation& inv, ApiClient& api, std::ostream& out,
                      std::ostream& err);

}  // namespace lfdemctl
