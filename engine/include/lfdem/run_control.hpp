// What a caller on another thread may see of a running simulation, and how it asks the engine
// to stop: the live progress (read while advance() runs) and the stop request, a callback the
// engine polls once per integration step (and once per relaxation chunk of the generator).
// A true answer makes advance() return an Error of code kInterrupted at once, leaving the state
// between output points: the caller must not export it, but resume from its last export.
#pragma once

#include <cstdint>
#include <functional>

namespace lfdem {

struct LiveProgress {
  double strain = 0;
  std::uint64_t steps = 0;
};

// Polled from the thread that runs the engine; it must be cheap (an atomic load, a lookup under
// a mutex) and thread-safe against whoever sets the request. Empty: never stop.
using StopRequest = std::function<bool()>;

}  // namespace lfdem
