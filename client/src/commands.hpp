// lfdemctl's commands. Each takes the parsed invocation and an ApiClient, writes its output to
// out and its errors to err, and returns the process exit status (0 ok, 1 server error or a
// job that ended badly, 2 usage or local file error, 3 server unreachable). Never exits.
#pragma once

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "api.hpp"
#include "args.hpp"

namespace lfdemctl {

constexpr int kExitOk = 0;
constexpr int kExitServer = 1;
constexpr int kExitUsage = 2;
constexpr int kExitUnreachable = 3;

int run_command(const Invocation& inv, ApiClient& api, std::ostream& out, std::ostream& err);

// Reads a spec file and replaces configuration.file by configuration.inline, the content of
// that local file (a relative path resolved against the spec file's directory; see
// inline_configuration.hpp). Returns false with a reason.
bool load_spec_for_submit(const std::string& path, nlohmann::json& spec, std::string& error);

}  // namespace lfdemctl
