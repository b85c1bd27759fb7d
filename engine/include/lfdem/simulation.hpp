// The face of the engine: one Simulation per run. Owns all its state (particles, pairs, the
// sparse solver and its workspace, the random generator); no globals, so independent
// Simulations may run concurrently on different threads. A single Simulation is not
// thread-safe. The engine never prints.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lfdem/config.hpp"
#include "lfdem/error.hpp"
#include "lfdem/profile.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/frame.hpp"
#include "lfdem/run_control.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/state.hpp"

namespace lfdem {

class SimulationImpl;

class Simulation {
 public:
  // A simulation of cfg from conf. Errors: kInvalidArgument naming the field of cfg that
  // breaks a rule (validate), or why conf cannot be used.
  static Result<std::unique_ptr<Simulation>> create(const RunConfig& cfg, const Configuration& conf);
  // Continue from an exported state; kInvalidArgument when the state is inconsistent.
  static Result<std::unique_ptr<Simulation>> create(const RunConfig& cfg, const EngineState& state);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Observables at the current state without advancing (the strain-0 row).
  Status sample_now(Sample& out);
  // Advances to the next output strain (a multiple of output.every_strain, or target_strain if
  // that comes first) and fills the row there.
  Status advance(Sample& out);
  bool finished() const;  // strain has reached target_strain
  double strain() const;
  const RunConfig& config() const;
  // Raise the target strain (used to extend a finished run).
  void set_target_strain(double strain);

  EngineState export_state() const;
  // The particles and pair forces at the latest output row, the one sample_now() or advance()
  // last filled (velocities and forces come from that row's solve). Empty (no particle) before
  // the first row of this Simulation.
  Frame frame() const;

  // Strain and step count as of the last completed step. Unlike everything else here, this may
  // be read from another thread while advance() runs (for progress reports between rows).
  using LiveProgress = lfdem::LiveProgress;
  LiveProgress live_progress() const;
  // Polled once per step by advance(), which returns an Error of code kInterrupted when it
  // answers true (the state is then between output points: do not export it).
  void set_stop_request(StopRequest stop);

  // Wall time by phase and solver work since construction (benchmarks).
  EngineProfile profile() const;

 private:
  explicit Simulation(std::unique_ptr<SimulationImpl> impl);
  std::unique_ptr<SimulationImpl> impl_;
};

}  // namespace lfdem
