// Where one Simulation's wall time went, for benchmarks (lfdem_bench's per-phase table).
// Plain data, filled by Simulation::profile(); counts and seconds since construction.
#pragma once

#include <cstdint>

namespace lfdem {

struct EngineProfile {
  std::uint64_t steps = 0;
  long analyses = 0;        // symbolic analyses of the matrix pattern
  long factorisations = 0;  // numeric Cholesky factorisations
  long solves = 0;          // force-balance solves (each with 2 or 4 right-hand sides)
  long cg_iterations = 0;   // preconditioned CG iterations, summed over solves
  // Wall seconds inside advance() and sample_now(), by phase.
  double pair_search_s = 0;    // neighbour search, pair geometry, contact updates
  double assembly_s = 0;       // resistance matrix, pattern upkeep, right-hand sides
  double factorisation_s = 0;  // symbolic analyses and numeric factorisations
  double solve_s = 0;          // triangular solves and CG iterations
  double stress_s = 0;         // stress sums of the force balance and the samples
  double total_s = 0;          // everything, including the integrator and the rest
};

}  // namespace lfdem
