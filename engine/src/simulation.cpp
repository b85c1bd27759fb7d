// The public face and its owner: construction, output rows, export and the profile.
#include <stdexcept>

#include "frame_fill.hpp"
#include "phase_clock.hpp"
#include "sample_fill.hpp"
#include "simulation_impl.hpp"

namespace lfdem {

namespace {

const RunConfig& checked(const RunConfig& cfg) {
  if (const auto st = check(cfg); !st.ok()) throw std::invalid_argument(st.message());
  return cfg;
}

std::unique_ptr<detail::ThreadTeam> make_team(const RunConfig& cfg) {
  const int k = cfg.execution.threads;
  return k > 1 ? std::make_unique<detail::ThreadTeam>(k) : nullptr;
}

}  // namespace

SimulationImpl::SimulationImpl(const RunConfig& cfg, const Configuration& conf)
    : cfg_(checked(cfg)),
      state_(detail::state_from_configuration(cfg_, conf)),
      team_(make_team(cfg_)),
      balance_(cfg_, team_.get()),
      integrator_(cfg_, state_, team_.get()) {}

SimulationImpl::SimulationImpl(const RunConfig& cfg, const EngineState& st)
    : cfg_(checked(cfg)),
      state_(detail::state_from_export(cfg_, st)),
      team_(make_team(cfg_)),
      balance_(cfg_, team_.get()),
      integrator_(cfg_, state_, team_.get()) {}

Status SimulationImpl::sample_now(Sample& out) {
  const auto t0 = detail::PhaseClock::now();
  Status s = balance_.solve(state_, true, sample_);
  if (s.ok()) {
    const auto t1 = detail::PhaseClock::now();
    detail::fill_sample(cfg_.model, state_, balance_.assembly(), sample_,
                        integrator_.mean_dt(state_), out);
    t_sample_ += detail::seconds_since(t1);
  }
  t_total_ += detail::seconds_since(t0);
  return s;
}

Status SimulationImpl::advance(Sample& out) {
  if (finished()) return Error::numerical("the run has already reached its target strain");
  const auto t0 = detail::PhaseClock::now();
  const Status stepped = integrator_.advance_to_output(state_, balance_, cfg_.target_strain);
  t_total_ += detail::seconds_since(t0);
  if (!stepped.ok()) return stepped;
  Status s = sample_now(out);
  integrator_.clear_mean_dt();
  return s;
}

Frame SimulationImpl::frame() const {
  Frame out;
  if (sample_.U.size() != 6 * state_.particles.n) return out;  // no row solved yet
  detail::fill_frame(cfg_.model, state_, balance_.assembly(), sample_, out);
  return out;
}

EngineProfile SimulationImpl::profile() const {
  const detail::SolverCounters& c = balance_.solver().counters();
  EngineProfile p;
  p.steps = state_.steps;
  p.analyses = c.analyses;
  p.factorisations = c.factorisations;
  p.solves = c.solves;
  p.cg_iterations = c.cg_iterations;
  p.pair_search_s = integrator_.pair_seconds();
  p.assembly_s = balance_.assembly().seconds();
  p.factorisation_s = c.factor_seconds;
  p.solve_s = c.solve_seconds;
  p.stress_s = balance_.stress_seconds() + t_sample_;
  p.total_s = t_total_;
  return p;
}

// ---- public face ----

namespace {

// The parts below the face still throw std::invalid_argument on a bad config or state (their
// constructors have no other way out); the factory is the one place that becomes an Error.
template <class Source>
Result<std::unique_ptr<Simulation>> build(const RunConfig& cfg, const Source& source,
                                          std::unique_ptr<Simulation> (*wrap)(std::unique_ptr<SimulationImpl>)) {
  if (Status st = check(cfg); !st.ok()) return st.error();
  try {
    return wrap(std::make_unique<SimulationImpl>(cfg, source));
  } catch (const std::invalid_argument& e) {
    return Error::invalid({}, e.what());
  } catch (const std::exception& e) {
    return Error::internal(e.what());
  }
}

}  // namespace

Simulation::Simulation(std::unique_ptr<SimulationImpl> impl) : impl_(std::move(impl)) {}

Result<std::unique_ptr<Simulation>> Simulation::create(const RunConfig& cfg, const Configuration& conf) {
  return build(cfg, conf, [](std::unique_ptr<SimulationImpl> impl) {
    return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
  });
}
Result<std::unique_ptr<Simulation>> Simulation::create(const RunConfig& cfg, const EngineState& state) {
  return build(cfg, state, [](std::unique_ptr<SimulationImpl> impl) {
    return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
  });
}
void Simulation::set_stop_request(StopRequest stop) { impl_->set_stop_request(std::move(stop)); }
Simulation::~Simulation() = default;
Status Simulation::sample_now(Sample& out) { return impl_->sample_now(out); }
Status Simulation::advance(Sample& out) { return impl_->advance(out); }
Frame Simulation::frame() const { return impl_->frame(); }
bool Simulation::finished() const { return impl_->finished(); }
double Simulation::strain() const { return impl_->strain(); }
const RunConfig& Simulation::config() const { return impl_->config(); }
void Simulation::set_target_strain(double s) { impl_->set_target_strain(s); }
EngineState Simulation::export_state() const { return impl_->export_state(); }
Simulation::LiveProgress Simulation::live_progress() const { return impl_->live_progress(); }
EngineProfile Simulation::profile() const { return impl_->profile(); }

}  // namespace lfdem
