// Wall time of the step loop's phases, summed by the part that does each (EngineProfile).
// Seconds of std::chrono::steady_clock; no state, thread-safe.
#pragma once

#include <chrono>

namespace lfdem::detail {

using PhaseClock = std::chrono::steady_clock;

inline double seconds_since(PhaseClock::time_point t0) {
  return std::chrono::duration<double>(PhaseClock::now() - t0).count();
}

}  // namespace lfdem::detail
