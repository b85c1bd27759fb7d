// Internal state and operations of one simulation (see lfdem/simulation.hpp for the contract).
// The particle state is plain data; pair updates, assembly and stress read it, the integrator
// alone moves particles. Units: 6 pi eta0 = 1, lengths a_s, forces F_R*, time t0.
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <chrono>
#include <memory>
#include <random>
#include <vector>

#include "geometry.hpp"
#include "lfdem/config.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/state.hpp"
#include "pair_laws.hpp"
#include "solver.hpp"
#include "sym_matrix.hpp"

namespace lfdem {

namespace detail {

enum ContactState : int { kNoContact = 0, kStatic = 1, kSliding = 2 };

struct Pair {
  int i = 0, j = 0;
  double cutoff = 0;
  // Geometry, refreshed at every pair update.
  Vec3 rvec = Vec3::Zero();  // x_j - x_i, minimum image
  Vec3 n = Vec3::UnitX();
  double r = 0;
  double xi = 0;  // reduced gap 2r/(a_i+a_j) - 2
  int m = 0;      // Lees-Edwards pair flag
  // Contact.
  int contact = kNoContact;
  Vec3 stretch = Vec3::Zero();        // tangential spring stretch xi_t (dimensional)
  Vec3 stretch_start = Vec3::Zero();  // its value at the start of the step (PC corrector)
  double slip_speed = 0;              // |v_s| of the latest update
  bool resisting(bool lub_on) const { return contact != kNoContact || (lub_on && xi > 0); }
};

// Velocities from the force balance of one configuration.
struct Solution {
  Eigen::VectorXd U;   // non-affine (U';Omega') per particle, at the final rate
  double rate = 0;     // gamma_dot
  // Per-source split (filled for output samples only): spring, repulsion, E-flow, dashpot
  // velocities at unit rate for the last two.
  Eigen::MatrixXd by_source;
};

}  // namespace detail

class SimulationImpl {
 public:
  SimulationImpl(const RunConfig& cfg, const Configuration& conf);
  SimulationImpl(const RunConfig& cfg, const EngineState& st);

  Status sample_now(Sample& out);
  Status advance(Sample& out);
  bool finished() const { return strain_ >= cfg_.target_strain - 1e-12; }
  double strain() const { return strain_; }
  const RunConfig& config() const { return cfg_; }
  void set_target_strain(double s) { cfg_.target_strain = s; }
  EngineState export_state() const;
  Simulation::LiveProgress live_progress() const { return {live_strain_.load(), live_steps_.load()}; }

  // Exposed for tests: assemble at the current state and return the matrix.
  const detail::SymBlockMatrix& assemble_for_test();
  void use_dense_solver();
  int solver_analyses() const { return solver_->analyses(); }
  const detail::SolverCounters& solver_counters() const { return solver_->counters(); }
  EngineProfile profile() const;
  const std::vector<detail::Pair>& pairs() const { return pairs_; }

 private:
  using Vec3 = detail::Vec3;
  using Mat3 = detail::Mat3;

  void init_common();
  void search_pairs();
  void update_pair_geometry(detail::Pair& p) const;
  // Pair update after a move (spec §7.2); vel/omega are the total velocities of the move.
  void update_pairs(const std::vector<Vec3>& vel, const std::vector<Vec3>& omega, double rate,
                    double dt);
  void assemble(bool* pattern_changed);
  // The matrix pattern: the resisting pairs plus those within solver.pattern_skin beyond the
  // pair range, sorted; rebuilt when a resisting pair falls outside it.
  void rebuild_pattern();
  // Right-hand sides: columns spring, repulsion, E-flow (unit rate), dashpot U-inf (unit rate).
  Eigen::MatrixXd build_rhs() const;
  Status solve(bool split, detail::Solution& sol);
  // Stress tensor parts (internal units, not yet divided by V). rate multiplies the affine
  // terms of the dashpot.
  Mat3 stress_gu(const Eigen::VectorXd& U) const;
  Mat3 stress_dashpot(const Eigen::VectorXd& U, double rate) const;
  Mat3 stress_springs() const;
  Mat3 stress_repulsion() const;
  Mat3 stress_me() const;
  void fill_sample(const detail::Solution& sol, Sample& out) const;
  Status step();
  void total_velocities(const detail::Solution& sol, std::vector<Vec3>& v,
                        std::vector<Vec3>& w) const;
  double next_output_strain() const;

  RunConfig cfg_;
  int N_ = 0;
  std::vector<Vec3> x_;     // wrapped positions
  std::vector<Vec3> disp_;  // unwrapped displacement since strain 0
  std::vector<double> a_;
  std::vector<char> large_;
  detail::Box box_;
  double strain_ = 0, time_ = 0, dt_ = 0, rate_ = 0, max_slip_ = 0;
  std::uint64_t steps_ = 0, output_index_ = 0;
  std::vector<detail::Pair> pairs_;
  std::mt19937_64 rng_;
  double sigma_ = 0;  // imposed shear stress, internal units
  // Published at the end of each step for readers on other threads.
  std::atomic<double> live_strain_{0};
  std::atomic<std::uint64_t> live_steps_{0};
  double dt_sum_ = 0;
  int dt_count_ = 0;

  // Assembly products, valid after assemble().
  detail::SymBlockMatrix R_;
  std::vector<std::pair<int, int>> pattern_;       // pairs with a block in R_
  std::vector<int> res_pair_;                       // pair index of each resistance slot
  std::vector<int> res_block_;                      // pattern_ index of each resistance slot
  std::vector<detail::PairResistance> res_coeff_;   // per resistance slot
  std::vector<detail::PairBlocks> res_blocks_;      // per resistance slot
  std::unique_ptr<detail::SymmetricSolver> solver_;
  bool pattern_valid_ = false;
  double beta_n_ = 0, beta_t_ = 0;
  Mat3 Ehat_;
  Vec3 Whaty_;

  // Wall time by phase (the solver keeps its own).
  using Clock = std::chrono::steady_clock;
  static double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }
  double t_pairs_ = 0, t_assembly_ = 0, t_stress_ = 0, t_total_ = 0;
};

}  // namespace lfdem
