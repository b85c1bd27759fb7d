// lfdemctl's sweep commands ("sweep submit FILE", "sweep status ID", "sweep table ID",
// "sweep watch ID", "sweep cancel|pause|resume|retry ID", "sweep list", "sweep add ID FILE").
// Same contract as commands.hpp: output to out, errors to err, the exit status returned
// (0 ok, 1 server error or a sweep that ended with a failed or cancelled point, 2 usage or
// local file error, 3 server unreachable). Never exits.
#pragma once

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "api.hpp"
#include "args.hpp"

namespace lfdemctl {

// inv.command starts with "sweep ".
int run_sweep_command(const Invocation& inv, ApiClient& api, std::ostream& out,
                      std::ostream& err);

// Reads a sweep file (axes keep their order) and replaces base.configuration.file by
// base.configuration.inline, that local file's content (inline_configuration.hpp). Returns
// false with a reason.
bool load_sweep_file(const std::string& path, nlohmann::ordered_json& body, std::string& error);

// One watch line for a point of a sweep document, e.g.
// "point 2  control.stress=3  j-000003  running    strain 0.060/0.120  50.0%".
std::string sweep_point_line(const nlohmann::ordered_json& point);

}  // namespace lfdemctl
