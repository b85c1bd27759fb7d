// The full exported state of a simulation: everything a continuation needs. Plain data with
// flat arrays so that store/ can write it to HDF5 without knowing the engine's internals.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace lfdem {

struct EngineState {
  static constexpr int kVersion = 1;
  int version = kVersion;

  std::vector<double> positions;     // 3N: x y z per particle, wrapped into the box, a_s
  std::vector<double> radii;         // N, a_s
  std::vector<double> displacement;  // 3N: unwrapped displacement since strain 0 (for MSD), a_s
  std::array<double, 3> box{0, 0, 0};
  double lees_edwards_shift = 0;     // a_s
  double strain = 0;
  double time = 0;                   // t0
  double dt = 0;                     // last time step, t0
  double shear_rate = 0;             // last shear rate, gamma0_dot
  double max_contact_velocity = 0;   // max |v_s| of the latest pair update (enters the next dt)
  std::uint64_t steps = 0;           // integration steps since strain 0
  // Rows of the time series up to and including the current strain: 1 (the strain-0 row of
  // sample_now) + one per advance(). A resumed run keeps exactly this many rows.
  std::uint64_t output_index = 0;

  // Interacting pairs (i < j), sorted by (i, j).
  std::vector<std::int32_t> pair_i;
  std::vector<std::int32_t> pair_j;
  std::vector<std::int32_t> pair_contact;   // 0 = no contact, 1 = static, 2 = sliding
  std::vector<double> pair_stretch;         // 3P: tangential spring stretch xi_t, a_s

  std::string rng_state;  // textual std::mt19937_64 state
};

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
