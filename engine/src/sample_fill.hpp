// The output row (lfdem/sample.hpp) at the current state: the stress of spec §8 by source
// (contact, dashpot, hydrodynamic, repulsion) with the viscosities and normal stress
// differences derived from it, the contact counts, the smallest gap, and the mean square
// displacements of small and large particles. An observer: it reads the state, the latest
// assembly and the Solution of a split solve there, and writes only the Sample.
//
// A pure function; thread-safe on distinct outputs. Inputs are in internal units (6 pi eta0 = 1);
// the Sample's units are those listed by sample_columns() (stress in sigma0, viscosities in
// eta0, MSD in a_s^2).
#pragma once

#include "assembly.hpp"
#include "force_balance.hpp"
#include "lfdem/config.hpp"
#include "lfdem/sample.hpp"
#include "sim_state.hpp"

namespace lfdem::detail {

// sol must come from ForceBalance::solve(state, split = true) with assembly its assembly.
// mean_dt: the mean time step since the last output (the Sample's dt column).
void fill_sample(const ModelParams& model, const SimState& state, const Assembly& assembly,
                 const Solution& sol, double mean_dt, Sample& out);

}  // namespace lfdem::detail
