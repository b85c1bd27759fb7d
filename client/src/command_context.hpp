// What every lfdemctl command body works with (commands.cpp, sweep_commands.cpp,
// structure_commands.cpp): the parsed invocation, the HTTP client and the two streams, and the
// one way a failed request is reported. Private to client/src.
#pragma once

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>

#include "api.hpp"
#include "commands.hpp"

namespace lfdemctl {

struct Ctx {
  const Invocation& inv;
  ApiClient& api;
  std::ostream& out;
  std::ostream& err;
};

// Prints the failure and gives the exit status: kExitServer for a reply, kExitUnreachable when
// no reply came.
inline int fail(Ctx& c, const ApiResponse& r) {
  c.err << describe_failure(r) << "\n";
  return r.transport_error.empty() ? kExitServer : kExitUnreachable;
}

// GET path into `file` through file.part, renamed over file only once the body arrived whole;
// a failed download leaves no file behind. Says "wrote FILE" unless --json.
inline int download_to_file(Ctx& c, const std::string& path, const std::string& file) {
  const std::string tmp = file + ".part";
  ApiResponse r;
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) {
      c.err << "error: cannot write " << tmp << "\n";
      return kExitUsage;
    }
    r = c.api.download(path, f);
  }
  std::error_code ec;
  if (!r.ok()) {
    std::filesystem::remove(tmp, ec);
    return fail(c, r);
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    c.err << "error: cannot rename " << tmp << ": " << ec.message() << "\n";
    return kExitUsage;
  }
  if (!c.inv.json) c.out << "wrote " << file << "\n";
  return kExitOk;
}

}  // namespace lfdemctl
