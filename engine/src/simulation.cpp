// Construction, time integration (spec §7) and state export of a simulation.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "simulation_impl.hpp"

namespace lfdem {

using detail::Pair;

namespace {
constexpr double kSixPi = 6 * M_PI;
}

SimulationImpl::SimulationImpl(const RunConfig& cfg, const Configuration& conf) : cfg_(cfg) {
  if (auto e = validate(cfg); !e.empty()) throw std::invalid_argument(e);
  if (auto e = check_configuration(conf); !e.empty()) throw std::invalid_argument("configuration: " + e);
  N_ = conf.size();
  x_.resize(N_);
  for (int i = 0; i < N_; ++i) x_[i] = Vec3(conf.positions[i][0], conf.positions[i][1], conf.positions[i][2]);
  a_ = conf.radii;
  disp_.assign(N_, Vec3::Zero());
  box_.Lx = conf.box[0];
  box_.Ly = conf.box[1];
  box_.Lz = conf.box[2];
  box_.shift = conf.lees_edwards_shift;
  rng_.seed(cfg.seed);
  init_common();
  dt_ = cfg_.integrator.fixed_dt > 0 ? cfg_.integrator.fixed_dt : cfg_.integrator.initial_dt;
  output_index_ = 1;  // the strain-0 row (sample_now) is row 0 of every run
  search_pairs();
}

SimulationImpl::SimulationImpl(const RunConfig& cfg, const EngineState& st) : cfg_(cfg) {
  if (auto e = validate(cfg); !e.empty()) throw std::invalid_argument(e);
  if (st.version != EngineState::kVersion)
    throw std::invalid_argument("state: unsupported version " + std::to_string(st.version));
  N_ = static_cast<int>(st.radii.size());
  const size_t P = st.pair_i.size();
  if (N_ < 1) throw std::invalid_argument("state: no particles");
  if (std::string e = state_length_error(st); !e.empty())
    throw std::invalid_argument("state: inconsistent array sizes: " + e);
  x_.resize(N_);
  disp_.resize(N_);
  a_ = st.radii;
  for (int i = 0; i < N_; ++i) {
    x_[i] = Vec3(st.positions[3 * i], st.positions[3 * i + 1], st.positions[3 * i + 2]);
    disp_[i] = Vec3(st.displacement[3 * i], st.displacement[3 * i + 1], st.displacement[3 * i + 2]);
  }
  box_.Lx = st.box[0];
  box_.Ly = st.box[1];
  box_.Lz = st.box[2];
  box_.shift = st.lees_edwards_shift;
  strain_ = st.strain;
  time_ = st.time;
  dt_ = st.dt;
  rate_ = st.shear_rate;
  max_slip_ = st.max_contact_velocity;
  steps_ = st.steps;
  output_index_ = st.output_index;
  live_strain_.store(strain_);
  live_steps_.store(steps_);
  init_common();
  pairs_.resize(P);
  for (size_t k = 0; k < P; ++k) {
    Pair& p = pairs_[k];
    p.i = st.pair_i[k];
    p.j = st.pair_j[k];
    if (p.i < 0 || p.j <= p.i || p.j >= N_) throw std::invalid_argument("state: bad pair indices");
    if (k > 0 && !(pairs_[k - 1].i < p.i || (pairs_[k - 1].i == p.i && pairs_[k - 1].j < p.j)))
      throw std::invalid_argument("state: pairs not sorted");
    p.cutoff = detail::pair_cutoff(a_[p.i], a_[p.j], cfg_.model.lub_max_gap);
    p.contact = st.pair_contact[k];
    p.stretch = Vec3(st.pair_stretch[3 * k], st.pair_stretch[3 * k + 1], st.pair_stretch[3 * k + 2]);
    p.stretch_start = p.stretch;
    update_pair_geometry(p);
  }
  if (!st.rng_state.empty()) {
    std::istringstream in(st.rng_state);
    in >> rng_;
    if (!in) throw std::invalid_argument("state: unreadable random generator state");
  }
}

void SimulationImpl::init_common() {
  const double amin = *std::min_element(a_.begin(), a_.end());
  large_.resize(N_);
  for (int i = 0; i < N_; ++i) large_[i] = a_[i] > amin * (1 + 1e-6);
  if (cfg_.control.mode == ControlMode::Stress) {
    sigma_ = cfg_.control.value / kSixPi;
  } else {
    rate_ = cfg_.control.value;
  }
  const ModelParams& m = cfg_.model;
  beta_n_ = m.contact_relaxation_time > 0 ? 4 * m.kn * m.contact_relaxation_time : 1 / m.lub_regularization;
  const bool tangential = m.lubrication == LubricationModel::Tangential;
  beta_t_ = (tangential || m.friction > 0) ? std::log(1 / m.lub_regularization) : 0.0;
  Ehat_ << 0, 0, 0.5, 0, 0, 0, 0.5, 0, 0;
  solver_ = detail::make_cholmod_solver(cfg_.solver);
}

void SimulationImpl::use_dense_solver() {
  solver_ = detail::make_dense_solver();
  pattern_valid_ = false;
}

const detail::SymBlockMatrix& SimulationImpl::assemble_for_test() {
  bool changed = false;
  assemble(&changed);
  return R_;
}

double SimulationImpl::next_output_strain() const {
  const double every = cfg_.output.every_strain;
  const double k = std::floor(strain_ / every + 1e-9) + 1;
  return std::min(k * every, cfg_.target_strain);
}

void SimulationImpl::total_velocities(const detail::Solution& sol, std::vector<Vec3>& v,
                                      std::vector<Vec3>& w) const {
  v.resize(N_);
  w.resize(N_);
  for (int i = 0; i < N_; ++i) {
    v[i] = sol.U.segment<3>(6 * i) + Vec3(sol.rate * x_[i].z(), 0, 0);
    w[i] = sol.U.segment<3>(6 * i + 3) + Vec3(0, 0.5 * sol.rate, 0);
  }
}

Status SimulationImpl::step() {
  detail::Solution pred;
  if (Status s = solve(false, pred); !s.ok) return s;
  const double g = pred.rate;

  // Time step (spec §7.3).
  double dt;
  if (cfg_.integrator.fixed_dt > 0) {
    dt = cfg_.integrator.fixed_dt;
  } else {
    double vmax = max_slip_;
    for (int i = 0; i < N_; ++i) vmax = std::max(vmax, pred.U.segment<3>(6 * i).norm());
    const double dm = cfg_.integrator.disp_max;
    dt = vmax > 0 ? dm / vmax : (g != 0 ? dm / std::abs(g) : cfg_.integrator.initial_dt);
    if (std::abs(g) * dt > dm) dt = dm / std::abs(g);
  }
  const double target = next_output_strain();
  bool land = false;
  if (g > 0 && strain_ + g * dt >= target - 1e-12 * std::max(1.0, target)) {
    dt = (target - strain_) / g;
    land = true;
  }
  if (!(dt > 0) || (!land && dt < 1e-14))
    return Status::Error("time step collapsed (dt = " + std::to_string(dt) + ") at strain " +
                         std::to_string(strain_));

  // Lees-Edwards advance, once per step, with the predictor rate.
  box_.shift += g * dt * box_.Lz;
  box_.shift -= box_.Lx * std::floor(box_.shift / box_.Lx);
  strain_ = land ? target : strain_ + g * dt;
  time_ += dt;

  for (Pair& p : pairs_) p.stretch_start = p.stretch;
  std::vector<Vec3> v0, w0;
  total_velocities(pred, v0, w0);
  auto move = [&](const std::vector<Vec3>& v, double h, std::vector<Vec3>* correct, double rate) {
    for (int i = 0; i < N_; ++i) {
      const Vec3 d = v[i] * h;
      x_[i] += d;
      disp_[i] += d;
      const int crossed = box_.wrap(x_[i]);
      if (correct && crossed) (*correct)[i].x() -= crossed * rate * box_.Lz;
    }
  };

  if (cfg_.integrator.scheme == IntegrationScheme::Euler) {
    move(v0, dt, nullptr, g);
    const auto t0 = Clock::now();
    update_pairs(v0, w0, g, dt);
    t_pairs_ += since(t0);
  } else {
    std::vector<Vec3> v0c = v0;
    move(v0, dt, &v0c, g);
    auto t0 = Clock::now();
    update_pairs(v0, w0, g, dt);
    t_pairs_ += since(t0);
    detail::Solution corr;
    if (Status s = solve(false, corr); !s.ok) return s;
    std::vector<Vec3> v1, w1;
    total_velocities(corr, v1, w1);
    std::vector<Vec3> dv(N_), vbar(N_), wbar(N_);
    for (int i = 0; i < N_; ++i) {
      dv[i] = 0.5 * (v1[i] - v0c[i]);
      vbar[i] = 0.5 * (v1[i] + v0c[i]);
      wbar[i] = 0.5 * (w1[i] + w0[i]);
    }
    move(dv, dt, nullptr, g);
    t0 = Clock::now();
    update_pairs(vbar, wbar, 0.5 * (g + corr.rate), dt);
    t_pairs_ += since(t0);
  }
  const auto t1 = Clock::now();
  search_pairs();
  t_pairs_ += since(t1);
  rate_ = g;
  dt_ = dt;
  dt_sum_ += dt;
  ++dt_count_;
  ++steps_;
  live_strain_.store(strain_);
  live_steps_.store(steps_);
  return Status::Ok();
}

Status SimulationImpl::sample_now(Sample& out) {
  const auto t0 = Clock::now();
  detail::Solution sol;
  Status s = solve(true, sol);
  if (s.ok) {
    const auto t1 = Clock::now();
    fill_sample(sol, out);
    t_stress_ += since(t1);
  }
  t_total_ += since(t0);
  return s;
}

Status SimulationImpl::advance(Sample& out) {
  if (finished()) return Status::Error("the run has already reached its target strain");
  const double target = next_output_strain();
  dt_sum_ = 0;
  dt_count_ = 0;
  // Every output interval starts from a solver state that depends on the engine state alone (a
  // fresh pattern and factorisation), so a run restored from an export made here continues
  // exactly as the uninterrupted run does.
  pattern_valid_ = false;
  solver_->reset();
  const auto t0 = Clock::now();
  const std::uint64_t budget = 1'000'000;
  for (std::uint64_t n = 0; strain_ < target - 1e-12 * std::max(1.0, target); ++n) {
    if (n >= budget) return Status::Error("no progress towards the next output strain");
    if (Status s = step(); !s.ok) {
      t_total_ += since(t0);
      return s;
    }
  }
  t_total_ += since(t0);
  ++output_index_;
  Status s = sample_now(out);
  dt_sum_ = 0;
  dt_count_ = 0;
  return s;
}

EngineState SimulationImpl::export_state() const {
  EngineState st;
  st.positions.resize(3 * N_);
  st.displacement.resize(3 * N_);
  for (int i = 0; i < N_; ++i)
    for (int c = 0; c < 3; ++c) {
      st.positions[3 * i + c] = x_[i][c];
      st.displacement[3 * i + c] = disp_[i][c];
    }
  st.radii = a_;
  st.box = {box_.Lx, box_.Ly, box_.Lz};
  st.lees_edwards_shift = box_.shift;
  st.strain = strain_;
  st.time = time_;
  st.dt = dt_;
  st.shear_rate = rate_;
  st.max_contact_velocity = max_slip_;
  st.steps = steps_;
  st.output_index = output_index_;
  for (const Pair& p : pairs_) {
    st.pair_i.push_back(p.i);
    st.pair_j.push_back(p.j);
    st.pair_contact.push_back(p.contact);
    for (int c = 0; c < 3; ++c) st.pair_stretch.push_back(p.stretch[c]);
  }
  std::ostringstream os;
  os << rng_;
  st.rng_state = os.str();
  return st;
}

EngineProfile SimulationImpl::profile() const {
  const detail::SolverCounters& c = solver_->counters();
  EngineProfile p;
  p.steps = steps_;
  p.analyses = c.analyses;
  p.factorisations = c.factorisations;
  p.solves = c.solves;
  p.cg_iterations = c.cg_iterations;
  p.pair_search_s = t_pairs_;
  p.assembly_s = t_assembly_;
  p.factorisation_s = c.factor_seconds;
  p.solve_s = c.solve_seconds;
  p.stress_s = t_stress_;
  p.total_s = t_total_;
  return p;
}

// ---- public face ----

Simulation::Simulation(const RunConfig& cfg, const Configuration& conf)
    : impl_(std::make_unique<SimulationImpl>(cfg, conf)) {}
Simulation::Simulation(const RunConfig& cfg, const EngineState& state)
    : impl_(std::make_unique<SimulationImpl>(cfg, state)) {}
Simulation::~Simulation() = default;
Status Simulation::sample_now(Sample& out) { return impl_->sample_now(out); }
Status Simulation::advance(Sample& out) { return impl_->advance(out); }
bool Simulation::finished() const { return impl_->finished(); }
double Simulation::strain() const { return impl_->strain(); }
const RunConfig& Simulation::config() const { return impl_->config(); }
void Simulation::set_target_strain(double s) { impl_->set_target_strain(s); }
EngineState Simulation::export_state() const { return impl_->export_state(); }
Simulation::LiveProgress Simulation::live_progress() const { return impl_->live_progress(); }
EngineProfile Simulation::profile() const { return impl_->profile(); }

}  // namespace lfdem
