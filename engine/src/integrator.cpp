// The adaptive step, predictor-corrector and Euler, landing exactly on output strains (spec §7).
#include "integrator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pair_update.hpp"
#include "phase_clock.hpp"

namespace lfdem::detail {

Integrator::Integrator(const RunConfig& cfg, const SimState& state, ThreadTeam* team)
    : params_(cfg.integrator), model_(cfg.model), every_strain_(cfg.output.every_strain), team_(team) {
  live_strain_.store(state.strain);
  live_steps_.store(state.steps);
}

double Integrator::next_output_strain(const SimState& state, double target_strain) const {
  const double every = every_strain_;
  const double k = std::floor(state.strain / every + 1e-9) + 1;
  return std::min(k * every, target_strain);
}

void Integrator::total_velocities(const SimState& state, const Solution& sol, std::vector<Vec3>& v,
                                  std::vector<Vec3>& w) const {
  const int N = state.particles.n;
  const std::vector<Vec3>& x = state.particles.x;
  v.resize(N);
  w.resize(N);
  for (int i = 0; i < N; ++i) {
    v[i] = sol.U.segment<3>(6 * i) + Vec3(sol.rate * x[i].z(), 0, 0);
    w[i] = sol.U.segment<3>(6 * i + 3) + Vec3(0, 0.5 * sol.rate, 0);
  }
}

Status Integrator::step(SimState& state, ForceBalance& balance, double target_strain) {
  Particles& P = state.particles;
  const int N = P.n;
  Box& box = P.box;
  if (Status s = balance.solve(state, false, pred_); !s.ok()) return s;
  const double g = pred_.rate;

  // Time step (spec §7.3).
  double dt;
  if (params_.fixed_dt > 0) {
    dt = params_.fixed_dt;
  } else {
    double vmax = state.max_slip;
    for (int i = 0; i < N; ++i) vmax = std::max(vmax, pred_.U.segment<3>(6 * i).norm());
    const double dm = params_.disp_max;
    dt = vmax > 0 ? dm / vmax : (g != 0 ? dm / std::abs(g) : params_.initial_dt);
    if (std::abs(g) * dt > dm) dt = dm / std::abs(g);
  }
  const double target = next_output_strain(state, target_strain);
  bool land = false;
  if (g > 0 && state.strain + g * dt >= target - 1e-12 * std::max(1.0, target)) {
    dt = (target - state.strain) / g;
    land = true;
  }
  if (!(dt > 0) || (!land && dt < 1e-14))
    return Error::numerical("time step collapsed (dt = " + std::to_string(dt) + ") at strain " +
                         std::to_string(state.strain));

  // Lees-Edwards advance, once per step, with the predictor rate.
  box.shift += g * dt * box.Lz;
  box.shift -= box.Lx * std::floor(box.shift / box.Lx);
  state.strain = land ? target : state.strain + g * dt;
  state.time += dt;

  for (Pair& p : state.pairs) p.stretch_start = p.stretch;
  total_velocities(state, pred_, v0_, w0_);
  auto move = [&](const std::vector<Vec3>& v, double h, std::vector<Vec3>* correct, double rate) {
    for (int i = 0; i < N; ++i) {
      const Vec3 d = v[i] * h;
      P.x[i] += d;
      P.disp[i] += d;
      const int crossed = box.wrap(P.x[i]);
      if (correct && crossed) (*correct)[i].x() -= crossed * rate * box.Lz;
    }
  };

  if (params_.scheme == IntegrationScheme::Euler) {
    move(v0_, dt, nullptr, g);
    const auto t0 = PhaseClock::now();
    state.max_slip = update_pairs(P, model_, v0_, w0_, g, dt, state.pairs, team_);
    pair_seconds_ += seconds_since(t0);
  } else {
    v0c_ = v0_;
    move(v0_, dt, &v0c_, g);
    auto t0 = PhaseClock::now();
    state.max_slip = update_pairs(P, model_, v0_, w0_, g, dt, state.pairs, team_);
    pair_seconds_ += seconds_since(t0);
    if (Status s = balance.solve(state, false, corr_); !s.ok()) return s;
    total_velocities(state, corr_, v1_, w1_);
    dv_.resize(N);
    vbar_.resize(N);
    wbar_.resize(N);
    for (int i = 0; i < N; ++i) {
      dv_[i] = 0.5 * (v1_[i] - v0c_[i]);
      vbar_[i] = 0.5 * (v1_[i] + v0c_[i]);
      wbar_[i] = 0.5 * (w1_[i] + w0_[i]);
    }
    move(dv_, dt, nullptr, g);
    t0 = PhaseClock::now();
    state.max_slip = update_pairs(P, model_, vbar_, wbar_, 0.5 * (g + corr_.rate), dt, state.pairs, team_);
    pair_seconds_ += seconds_since(t0);
  }
  const auto t1 = PhaseClock::now();
  search_pairs(P, model_, state.pairs, search_, team_);
  pair_seconds_ += seconds_since(t1);
  state.rate = g;
  state.dt = dt;
  dt_sum_ += dt;
  ++dt_count_;
  ++state.steps;
  live_strain_.store(state.strain);
  live_steps_.store(state.steps);
  return Status();
}

Status Integrator::advance_to_output(SimState& state, ForceBalance& balance, double target_strain) {
  const double target = next_output_strain(state, target_strain);
  clear_mean_dt();
  // Every output interval starts from a solver state that depends on the engine state alone (a
  // fresh pattern and factorisation), so a run restored from an export made here continues
  // exactly as the uninterrupted run does.
  balance.reset();
  const std::uint64_t budget = 1'000'000;
  for (std::uint64_t n = 0; state.strain < target - 1e-12 * std::max(1.0, target); ++n) {
    if (n >= budget) return Error::numerical("no progress towards the next output strain");
    if (stop_ && stop_())
      return Error::interrupted("stop requested at strain " + std::to_string(state.strain));
    if (Status s = step(state, balance, target_strain); !s.ok()) return s;
  }
  ++state.output_index;
  return Status();
}

}  // namespace lfdem::detail
