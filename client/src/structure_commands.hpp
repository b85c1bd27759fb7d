// lfdemctl's microstructure commands: "snapshots ID" (the frames' index and strain),
// "snapshot ID K [--format json|extxyz|lammps-dump] [-o FILE]" (one frame, written as the
// daemon sends it), "structure ID" (psi, layer spacing and contacts by pair type per frame,
// the g(r) window) and "fit-relaxation ID [--column C] [--strain-min X] [--strain-max X]"
// (A exp(-B strain) + C with standard errors). Same contract as commands.hpp: output to out,
// errors to err, the exit status returned (0 ok, 1 server error, 2 usage or local file
// error, 3 server unreachable). Never exits.
#pragma once

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "api.hpp"
#include "args.hpp"

namespace lfdemctl {

bool is_structure_command(const std::string& command);
int run_structure_command(const Invocation& inv, ApiClient& api, std::ostream& out,
                          std::ostream& err);

// The text forms (without --json) of the replies of /snapshots, /structure and
// /v1/analysis/relaxation-fit.
std::string format_snapshot_list(const nlohmann::json& list);
std::string format_structure(const nlohmann::json& structure);
std::string format_relaxation_fit(const nlohmann::json& fit);

}  // namespace lfdemctl
