// The inside of one Simulation (see lfdem/simulation.hpp for the contract): a thin owner that
// wires the parts. The plain state (sim_state.hpp) is read by the force balance
// (force_balance.hpp, with its assembly and solver) and the observers (stress.hpp,
// sample_fill.hpp), and written by the integrator (integrator.hpp) alone.
//
// Not thread-safe, except live_progress(). Units: those of the parts (internal: 6 pi eta0 = 1,
// lengths a_s, forces F_R*, time t0); the Sample and EngineState carry their own.
#pragma once

#include "force_balance.hpp"
#include "integrator.hpp"
#include "lfdem/config.hpp"
#include "lfdem/profile.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/state.hpp"
#include "sim_state.hpp"
#include "thread_team.hpp"

namespace lfdem {

class SimulationImpl {
 public:
  SimulationImpl(const RunConfig& cfg, const Configuration& conf);
  SimulationImpl(const RunConfig& cfg, const EngineState& st);

  Status sample_now(Sample& out);
  Status advance(Sample& out);
  bool finished() const { return state_.strain >= cfg_.target_strain - 1e-12; }
  double strain() const { return state_.strain; }
  const RunConfig& config() const { return cfg_; }
  void set_target_strain(double s) { cfg_.target_strain = s; }
  EngineState export_state() const { return detail::export_state(state_); }
  Frame frame() const;
  LiveProgress live_progress() const { return integrator_.live(); }
  void set_stop_request(StopRequest stop) { integrator_.set_stop_request(std::move(stop)); }
  EngineProfile profile() const;

 private:
  RunConfig cfg_;
  detail::SimState state_;
  // The team of execution.threads members that the solver and the pair updates share (null for
  // one thread).
  std::unique_ptr<detail::ThreadTeam> team_;
  detail::ForceBalance balance_;
  detail::Integrator integrator_;
  detail::Solution sample_;  // the split solve of the latest output row
  // Wall time of the sample fill and of sample_now()/advance() (the parts keep their own).
  double t_sample_ = 0, t_total_ = 0;
};

}  // namespace lfdem
