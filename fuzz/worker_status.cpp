// libFuzzer target: the worker heartbeat status.json (store::parse_worker_status, the parsing of
// read_worker_status), written by `lfdem worker` on a compute node and read by lfdemd. Any bytes
// give a WorkerStatus with a known state, or kCorruption (never an exception, a crash or UB).
#include <cstddef>
#include <cstdint>
#include <string>

#include "lfdem/store/worker_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace st = lfdem::store;
  auto r = st::parse_worker_status(std::string(reinterpret_cast<const char*>(data), size),
                                   "status.json");
  if (!r.ok()) {
    if (r.status().code() != st::ErrorCode::kCorruption) __builtin_trap();
    return 0;
  }
  bool known = false;
  for (const auto& s : st::worker_states()) known = known || s == r->state;
  if (!known) __builtin_trap();
  return 0;
}
