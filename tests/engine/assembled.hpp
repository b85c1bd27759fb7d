// Test helper: a configuration's initial state (pairs searched) and the force balance's
// assembly at it, built from the engine's parts as SimulationImpl builds them.
#pragma once

#include "assembly.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"
#include "sim_state.hpp"
#include "sym_matrix.hpp"

namespace lfdem::test {

struct Assembled {
  Assembled(const RunConfig& cfg, const Configuration& conf)
      : state(detail::state_from_configuration(cfg, conf)), assembly(cfg) {
    assembly.assemble(state.particles, state.pairs);
  }
  const detail::SymBlockMatrix& matrix() const { return assembly.matrix(); }

  detail::SimState state;
  detail::Assembly assembly;
};

}  // namespace lfdem::test
