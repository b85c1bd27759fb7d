// Time integration (spec §7): the one part that writes the state. Each step solves the force
// balance, chooses the time step (spec §7.3: the largest particle or contact slip speed may
// move disp_max, the strain lands exactly on the next output strain), advances the Lees-Edwards
// shift, moves the particles by the explicit Euler or the predictor-corrector scheme with the
// per-sub-step pair updates of spec §7.2, and merges new pairs after the move. Each output
// interval starts with a fresh pattern and factorisation (ForceBalance::reset), so a run
// restored from a state exported at an output continues exactly as the uninterrupted run.
//
// Owns the step's workspaces (solutions, velocity vectors), the mean time step of the current
// output interval and the live progress. Not thread-safe, except live(), which another thread
// may read while a step runs. Units: time t0, strain dimensionless, velocities a_s/t0.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "force_balance.hpp"
#include "lfdem/config.hpp"
#include "lfdem/error.hpp"
#include "lfdem/run_control.hpp"
#include "pair_update.hpp"
#include "sim_state.hpp"

namespace lfdem::detail {

class Integrator {
 public:
  // Publishes the state's strain and step count as the live progress. team: shares the pair
  // updates and searches (null: one thread; it must outlive the integrator).
  Integrator(const RunConfig& cfg, const SimState& state, ThreadTeam* team = nullptr);

  // The next output strain after the state's: a multiple of output.every_strain, or
  // target_strain if that comes first.
  double next_output_strain(const SimState& state, double target_strain) const;
  // Steps the state to the next output strain and counts the row. Errors: the force balance's,
  // a collapsed time step, no progress in a million steps; kInterrupted when
  // the stop request answered true.
  Status advance_to_output(SimState& state, ForceBalance& balance, double target_strain);
  // The mean time step since the output interval began, or the latest one if none was taken.
  double mean_dt(const SimState& state) const { return dt_count_ > 0 ? dt_sum_ / dt_count_ : state.dt; }
  // Forgets the mean (after the row at an output strain is filled).
  void clear_mean_dt() {
    dt_sum_ = 0;
    dt_count_ = 0;
  }
  LiveProgress live() const { return {live_strain_.load(), live_steps_.load()}; }
  // Polled before every step of advance_to_output (see run_control.hpp).
  void set_stop_request(StopRequest stop) { stop_ = std::move(stop); }
  // Wall time in pair updates and searches so far.
  double pair_seconds() const { return pair_seconds_; }

 private:
  Status step(SimState& state, ForceBalance& balance, double target_strain);
  void total_velocities(const SimState& state, const Solution& sol, std::vector<Vec3>& v,
                        std::vector<Vec3>& w) const;

  IntegratorParams params_;
  ModelParams model_;
  double every_strain_ = 0;
  double dt_sum_ = 0;
  int dt_count_ = 0;
  // Published at the end of each step for readers on other threads.
  std::atomic<double> live_strain_{0};
  std::atomic<std::uint64_t> live_steps_{0};
  double pair_seconds_ = 0;
  StopRequest stop_;
  ThreadTeam* team_;
  PairSearchWork search_;  // the pair search's cell lists and merge buffer
  // Workspaces of step(): predictor and corrector solutions, their total velocities, the
  // predictor's velocities corrected for boundary crossings, and the corrector's move.
  Solution pred_, corr_;
  std::vector<Vec3> v0_, w0_, v0c_, v1_, w1_, dv_, vbar_, wbar_;
};

}  // namespace lfdem::detail
