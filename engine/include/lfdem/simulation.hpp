// The face of the engine: one Simulation per run. Owns all its state (particles, pairs, the
// sparse solver and its workspace, the random generator); no globals, so independent
// Simulations may run concurrently on different threads. A single Simulation is not
// thread-safe. The engine never prints.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lfdem/config.hpp"
#include "lfdem/profile.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/frame.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/state.hpp"

namespace lfdem {

// Result of advancing: ok, or a numerical failure (factorisation failure, time step collapse).
struct Status {
  bool ok = true;
  std::string message;
  static Status Ok() { return {}; }
  static Status Error(std::string m) { return {false, std::move(m)}; }
};

class SimulationImpl;

class Simulation {
 public:
  // Throws std::invalid_argument (message naming the field) if cfg or conf is invalid.
  Simulation(const RunConfig& cfg, const Configuration& conf);
  // Continue from an exported state. Throws std::invalid_argument if the state is inconsistent.
  Simulation(const RunConfig& cfg, const EngineState& state);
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
  struct LiveProgress {
    double strain = 0;
    std::uint64_t steps = 0;
  };
  LiveProgress live_progress() const;

  // Wall time by phase and solver work since construction (benchmarks).
  EngineProfile profile() const;

 private:
  std::unique_ptr<SimulationImpl> impl_;
};

}  // namespace lfdem
