// The full exported state of a simulation: everything a continuation needs. Plain data with
// flat arrays so that store/ can write it to HDF5 without knowing the engine's internals.
// The fields (names, types, units, lengths) are listed once, in state_fields.def; the struct,
// for_each_state_field and state_length_error are generated from it. Not thread-safe (plain data).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace lfdem {

using StateBox = std::array<double, 3>;

// How many values a field of EngineState holds (see state_fields.def).
enum class StateCount { kScalar, kParticles, kPairs, kFixed };
struct StateFieldInfo {
  const char* name;  // its name in a checkpoint
  StateCount count;
  std::size_t per;   // values per particle / pair, or the fixed length
};

// Every field but `version` comes from state_fields.def, so the struct, the checkpoint and its
// checksum cannot disagree on the list.
struct EngineState {
  static constexpr int kVersion = 1;
  int version = kVersion;  // written as "state_version"
#define LFDEM_STATE_FIELD(type, member, name, count, per) type member{};
#include "lfdem/state_fields.def"
};

// Calls f(info, field) for every field of `s` (const or not) in state_fields.def order.
template <typename State, typename F>
void for_each_state_field(State& s, F&& f) {
#define LFDEM_STATE_FIELD(type, member, name, count, per) \
  f(StateFieldInfo{name, StateCount::k##count, per}, s.member);
#include "lfdem/state_fields.def"
}

inline constexpr std::size_t kStateFieldCount = 0
#define LFDEM_STATE_FIELD(type, member, name, count, per) +1
#include "lfdem/state_fields.def"
    ;

// Empty when every array has the length the table gives it (N = radii.size() particles,
// P = pair_i.size() pairs); otherwise the first field that does not, and why.
inline std::string state_length_error(const EngineState& s) {
  std::string error;
  const std::size_t n = s.radii.size(), p = s.pair_i.size();
  for_each_state_field(s, [&](const StateFieldInfo& f, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (!std::is_arithmetic_v<T> && !std::is_same_v<T, std::string>) {
      std::size_t want = f.per;
      const char* what = "fixed";
      if (f.count == StateCount::kParticles) want *= n, what = " per particle";
      if (f.count == StateCount::kPairs) want *= p, what = " per pair";
      if (error.empty() && v.size() != want)
        error = std::string(f.name) + " has " + std::to_string(v.size()) + " values, expected " +
                std::to_string(want) + " (" +
                (f.count == StateCount::kFixed ? std::string("fixed length")
                                               : std::to_string(f.per) + what) +
                ")";
    }
  });
  return error;
}

// The state a new run starts from when it begins where another run ended (the daemon's
// configuration.from_job): the same particles, radii, box, Lees-Edwards shift, pairs with their
// contact states and tangential stretch, shear rate, time step and latest slip speed; strain,
// time, step count and MSD displacements back to 0, the row count to 1 (as a run built from a
// Configuration, whose strain-0 row is row 0), the random generator seeded with the new run's
// seed as a fresh run seeds it.
inline EngineState restart_from(EngineState s, std::uint64_t seed) {
  s.strain = 0;
  s.time = 0;
  s.steps = 0;
  s.output_index = 1;
  std::fill(s.displacement.begin(), s.displacement.end(), 0.0);
  std::ostringstream rng;
  rng << std::mt19937_64(seed);
  s.rng_state = rng.str();
  return s;
}

}  // namespace lfdem
