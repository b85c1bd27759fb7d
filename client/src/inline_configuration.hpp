// Sending a local configuration file with the spec: lfdemctl submit and sweep submit replace
// {"file": PATH} by {"inline": <the file's text>}, because the daemon does not open a client's
// paths (it refuses configuration.file unless started with --config-root). A relative PATH is
// resolved against the directory of the spec file that names it. Thread-safe (no shared state).
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

namespace lfdemctl {

// The daemon's bound on an inline configuration (kMaxConfigurationBytes of the engine's
// bounded_file.hpp, which the daemon checks again); lfdemctl refuses larger files before
// sending them.
constexpr std::size_t kMaxInlineConfigurationBytes = 64u << 20;

// Reads a regular local file of at most max_bytes into content; false with a reason.
bool read_local_file(const std::string& path, std::size_t max_bytes, std::string& content,
                     std::string& error);

// Reads the JSON object in the local file `path` (a spec or a sweep, with room for an inline
// configuration); false with "cannot read <what> file: ..." or "<path> is not a JSON object".
template <class Json>
bool read_json_object_file(const std::string& path, const char* what, Json& out,
                           std::string& error);

// In conf (a spec's "configuration" object), turns a string "file" into "inline". Leaves any
// other configuration as it is. spec_path is the file the spec was read from.
template <class Json>
bool inline_configuration_file(Json& conf, const std::string& spec_path, std::string& error);

}  // namespace lfdemctl
