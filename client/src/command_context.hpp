// What every lfdemctl command body works with (commands.cpp, sweep_commands.cpp,
// structure_commands.cpp): the parsed invocation, the HTTP client and the two streams, and the
// one way a failed request is reported. Private to client/src.
#pragma once

#include <ostream>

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

}  // namespace lfdemctl
