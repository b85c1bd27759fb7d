// The force balance under stress or rate control (spec §6.2).
#include "force_balance.hpp"

#include <cmath>
#include <string>

#include "phase_clock.hpp"
#include "stress.hpp"

namespace lfdem::detail {

namespace {
constexpr double kSixPi = 6 * M_PI;
constexpr double kEta0 = 1 / kSixPi;  // solvent viscosity in internal units
}  // namespace

ForceBalance::ForceBalance(const RunConfig& cfg, ThreadTeam* team, std::unique_ptr<SymmetricSolver> solver)
    : model_(cfg.model),
      team_(team),
      control_(cfg.control),
      assembly_(cfg, team),
      solver_(solver ? std::move(solver) : make_cholmod_solver(cfg.solver, team)) {
  if (control_.mode == ControlMode::Stress) sigma_ = control_.value / kSixPi;
}

void ForceBalance::reset() {
  assembly_.invalidate_pattern();
  solver_->reset();
}

Status ForceBalance::solve(const SimState& state, bool split, Solution& sol) {
  const Particles& particles = state.particles;
  const bool changed = assembly_.assemble(particles, state.pairs);
  std::string err;
  if (!solver_->factor(assembly_.matrix(), changed, &err)) return Error::numerical(err);
  assembly_.build_rhs(particles, state.pairs, B_);
  if (split) {
    if (!solver_->solve(B_, sol.by_source, &err)) return Error::numerical(err);
    U0_ = sol.by_source.col(0) + sol.by_source.col(1);
    U1_ = sol.by_source.col(2) + sol.by_source.col(3);
  } else {
    B2_.resize(6 * particles.n, 2);
    B2_.col(0) = B_.col(0) + B_.col(1);
    B2_.col(1) = B_.col(2) + B_.col(3);
    if (!solver_->solve(B2_, X2_, &err)) return Error::numerical(err);
    U0_ = X2_.col(0);
    U1_ = X2_.col(1);
  }
  const auto t0 = PhaseClock::now();
  if (control_.mode == ControlMode::Stress) {
    // Only the shear components of S0 and S1 enter the rate (the sums' ShearComponent form).
    using Shear = ShearComponent;
    // S0 and S1 by the assembly's two parts, one each on a team of two (each core reads the
    // pairs and slots its part of the assembly wrote), added in part order.
    double s[2][2];
    auto sum = [&](int t) {
      StressBySource(model_, particles, state.pairs, assembly_, t).control_sums<Shear>(U0_, U1_, s[t][0], s[t][1]);
    };
    run_tasks(team_, 2, sum);
    const double V = particles.box.volume();
    const double s0 = (s[0][0] + s[1][0]) / V;
    const double s1 = (s[0][1] + s[1][1]) / V + 2 * kEta0 * Shear::of(unit_shear_rate_tensor());
    sol.rate = s1 != 0 ? (sigma_ - s0) / s1 : 1.0;
  } else {
    sol.rate = control_.value;
  }
  sol.U = U0_ + sol.rate * U1_;
  stress_seconds_ += seconds_since(t0);
  if (!sol.U.allFinite() || !std::isfinite(sol.rate))
    return Error::numerical("non-finite velocities from the force balance at strain " +
                         std::to_string(state.strain));
  return Status();
}

}  // namespace lfdem::detail
