// The snapshot frame (lfdem/frame.hpp) at the current state: an observer, like the sample
// fill. It reads the state, the latest assembly and the Solution of the output row's split
// solve, and writes only the Frame. Each pair's force on i is split by source: lubrication
// (-R_pair U' plus the E-infinity term, for lubricated pairs), contact (springs and dashpot,
// with the dashpot's U-infinity term) and repulsion; together with the Stokes drag they
// balance on every particle, which is the force balance the engine solved.
//
// Inputs in internal units (6 pi eta0 = 1); the Frame's units are those of lfdem/frame.hpp.
#pragma once

#include "assembly.hpp"
#include "force_balance.hpp"
#include "lfdem/config.hpp"
#include "lfdem/frame.hpp"
#include "sim_state.hpp"

namespace lfdem::detail {

// sol must come from ForceBalance::solve(state, split = true) with assembly its assembly.
void fill_frame(const ModelParams& model, const SimState& state, const Assembly& assembly,
                const Solution& sol, Frame& out);

}  // namespace lfdem::detail
