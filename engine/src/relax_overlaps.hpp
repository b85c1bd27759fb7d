// Zero-flow overlap relaxation used by the bidisperse generator (spec §9). Private to the engine.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lfdem/run_control.hpp"
#include "relax_cell_grid.hpp"

namespace lfdem::detail {

struct RelaxParams {
  double kn = 1.0;            // spring stiffness of the soft overlap force
  double disp_max = 5e-3;     // largest displacement per Euler step, a_s
  double chunk_time = 2.0;    // the stop test is made between chunks of this duration
  double target_min_xi = -0.01;    // stop once every reduced gap is at least this
  double contact_fraction = 0.05;  // ... or once contacts/N is at most this, provided that
  double deflation = 1.01;         // after dividing the radii by this nothing overlaps
  double skin = 0.3;               // Verlet-list skin, a_s
  int max_chunks = 2000;           // give up (converged = false) after this many chunks
};

struct RelaxResult {
  bool converged = false;
  double min_xi = 0;                 // smallest reduced gap 2r/(a_i+a_j) - 2 at the end
  double contacts_per_particle = 0;  // pairs with r < a_i + a_j, per particle
  std::int64_t steps = 0;
  int chunks = 0;
  bool interrupted = false;  // the stop request answered true between two chunks
};

// Moves positions (wrapped in [0, L)) under overdamped Euler dynamics: linear springs of
// stiffness kn on overlapping pairs and a Stokes drag a_i per particle, no flow, no shift.
// `stop` is polled before every chunk (bounded work each: chunk_time / its step).
RelaxResult relax_overlaps(std::vector<Vec3>& positions, const std::vector<double>& radii,
                           const Vec3& box, const RelaxParams& params,
                           const StopRequest& stop = {});

}  // namespace lfdem::detail
