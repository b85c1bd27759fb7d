// The force balance of one configuration (spec §6): assembles R_FU and the right-hand sides,
// factorises and solves, and under stress control finds the shear rate from the affine
// equation sigma = s0 + gamma_dot s1 (U = U0 + gamma_dot U1); under rate control the rate is the
// imposed one. A compute: it reads the state and returns a Solution, never writes the state.
//
// Owns the Assembly, the SymmetricSolver (CHOLMOD in production, any solver for tests) and
// the workspaces of a solve (right-hand sides, solutions), kept between calls so that the step
// loop does not allocate. Not thread-safe; one per simulation. Internal units: 6 pi eta0 = 1,
// velocities a_s/t0, rates 1/t0, stress F_R*/a_s^2.
#pragma once

#include <Eigen/Dense>
#include <memory>

#include "assembly.hpp"
#include "lfdem/config.hpp"
#include "lfdem/error.hpp"
#include "sim_state.hpp"
#include "solver.hpp"

namespace lfdem::detail {

// Velocities from the force balance of one configuration.
struct Solution {
  Eigen::VectorXd U;   // non-affine (U';Omega') per particle, at the final rate
  double rate = 0;     // gamma_dot
  // Per-source split (filled for output samples only): spring, repulsion, E-flow, dashpot
  // velocities at unit rate for the last two.
  Eigen::MatrixXd by_source;
};

class ForceBalance {
 public:
  // solver: null for CHOLMOD with cfg.solver on `team` (null: one thread; it must outlive the
  // force balance).
  explicit ForceBalance(const RunConfig& cfg, ThreadTeam* team = nullptr,
                        std::unique_ptr<SymmetricSolver> solver = nullptr);

  // Solves at the state. split also fills sol.by_source (output samples). Errors: a failed
  // factorisation or solve, non-finite velocities.
  Status solve(const SimState& state, bool split, Solution& sol);
  // Start of an output interval: a fresh pattern and factorisation, so that the solver's
  // schedule depends on the engine state alone.
  void reset();

  // The latest assembly (matrix and resisting slots) that the stress sums read.
  const Assembly& assembly() const { return assembly_; }
  const SymmetricSolver& solver() const { return *solver_; }
  // Wall time of the rate computation (stress sums) so far.
  double stress_seconds() const { return stress_seconds_; }

 private:
  ModelParams model_;
  ThreadTeam* team_;  // shares the stress sums (null: one thread)
  ControlParams control_;
  double sigma_ = 0;  // imposed shear stress, internal units
  Assembly assembly_;
  std::unique_ptr<SymmetricSolver> solver_;
  Eigen::MatrixXd B_, B2_, X2_;  // right-hand sides by source, summed pairs, their solution
  Eigen::VectorXd U0_, U1_;      // static and unit-rate velocities
  double stress_seconds_ = 0;
};

}  // namespace lfdem::detail
