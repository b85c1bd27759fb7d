// Thread-count independence (engine/README.md, "Threads"): the parallel parts (the
// single-precision preconditioner's passes, CG's products) split their work in a way fixed by
// the matrix alone, so a run gives the same numbers with 1, 2 or 3 threads, and the passes with
// a team match those without one. Also the team itself: every task runs once, on its member.
#include <gtest/gtest.h>

#include <cholmod.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "../bidisperse.hpp"
#include "assembled.hpp"
#include "float_factor.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"
#include "thread_team.hpp"

namespace {

lfdem::Configuration paper_like(int n, std::uint64_t seed) {
  return lfdem::test::bidisperse(n, 0.57, 3, seed);
}

TEST(ThreadTeam, RunsEveryTaskOnceOnItsMember) {
  for (int size : {1, 2, 3}) {
    lfdem::detail::ThreadTeam team(size);
    ASSERT_EQ(team.size(), size);
    for (int round = 0; round < 50; ++round) {
      const int tasks = 1 + round % 7;
      std::vector<std::atomic<int>> runs(tasks);
      std::vector<std::thread::id> who(tasks);
      team.run(tasks, [&](int t) {
        ++runs[t];
        who[t] = std::this_thread::get_id();
      });
      for (int t = 0; t < tasks; ++t) EXPECT_EQ(runs[t].load(), 1) << "task " << t;
      // Tasks t and t + size run on the same member; task 0 on the caller.
      EXPECT_EQ(who[0], std::this_thread::get_id());
      for (int t = size; t < tasks; ++t) EXPECT_EQ(who[t], who[t - size]);
    }
  }
}

TEST(ThreadTeam, HandsOverAfterSpinningAndAfterSleeping) {
  // Idle members spin for kSpinSeconds, then sleep; the caller waits for slow members the same
  // way. Every pause (none, shorter than the spin, longer), and members slower than the spin,
  // must still run each task once and return only when all are done.
  using lfdem::detail::ThreadTeam;
  const auto spin = std::chrono::duration<double>(ThreadTeam::kSpinSeconds);
  for (int size : {2, 3}) {
    ThreadTeam team(size);
    for (int round = 0; round < 60; ++round) {
      if (round % 3 == 1) std::this_thread::sleep_for(spin / 4);
      if (round % 3 == 2) std::this_thread::sleep_for(spin * 5);
      const bool slow = round % 4 == 3;
      std::vector<std::atomic<int>> runs(size);
      team.run(size, [&](int t) {
        if (slow && t > 0) std::this_thread::sleep_for(spin * 3);
        ++runs[t];
      });
      for (int t = 0; t < size; ++t) EXPECT_EQ(runs[t].load(), 1) << "round " << round << " task " << t;
    }
  }
}

// A particle system's matrix has a branched elimination tree, so the schedule has two bins.
TEST(Threads, PreconditionerPassesAreTheSameWithAndWithoutATeam) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, 1.0};
  const lfdem::test::Assembled sys(cfg, paper_like(300, 5));
  const auto& m = sys.matrix();
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  const size_t n = m.dimension(), nz = m.row_indices().size();
  cholmod_sparse* A = cholmod_allocate_sparse(n, n, nz, 1, 1, -1, CHOLMOD_REAL, &c);
  std::memcpy(A->p, m.column_pointers().data(), sizeof(int) * (n + 1));
  std::memcpy(A->i, m.row_indices().data(), sizeof(int) * nz);
  std::memcpy(A->x, m.values().data(), sizeof(double) * nz);
  c.supernodal = CHOLMOD_SUPERNODAL;
  cholmod_factor* L = cholmod_analyze(A, &c);
  ASSERT_TRUE(cholmod_factorize(A, L, &c));
  lfdem::detail::FloatFactor f;
  ASSERT_TRUE(f.load_structure(*L));
  f.load_values(*L);
  EXPECT_FALSE(f.bin(0).empty());
  EXPECT_FALSE(f.bin(1).empty());
  EXPECT_FALSE(f.top().empty());

  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(n, 2);
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = u(rng);
  const double* b[2] = {B.col(0).data(), B.col(1).data()};
  Eigen::MatrixXd X0(n, 2);
  double* x0[2] = {X0.col(0).data(), X0.col(1).data()};
  f.solve(2, b, x0);
  // The split passes solve the system (to single precision).
  Eigen::MatrixXd AX(n, 2);
  m.multiply(X0.data(), AX.data(), 2);
  for (int q = 0; q < 2; ++q) EXPECT_LT((AX.col(q) - B.col(q)).norm(), 1e-4 * B.col(q).norm());
  for (int size : {1, 2, 3}) {
    lfdem::detail::ThreadTeam team(size);
    for (int k : {1, 2}) {
      Eigen::MatrixXd X(n, 2);
      double* x[2] = {X.col(0).data(), X.col(1).data()};
      f.solve(k, b, x, &team);
      for (int q = 0; q < k; ++q)
        EXPECT_EQ(std::memcmp(X.col(q).data(), X0.col(q).data(), sizeof(double) * n), 0)
            << "team " << size << ", " << k << " columns, column " << q;
    }
    // The split product likewise.
    std::vector<double> work;
    Eigen::MatrixXd Y0(n, 2), Y(n, 2);
    m.multiply(B.data(), Y0.data(), 2, nullptr, work);
    m.multiply(B.data(), Y.data(), 2, &team, work);
    EXPECT_EQ(std::memcmp(Y.data(), Y0.data(), sizeof(double) * 2 * n), 0) << "team " << size;
    Eigen::MatrixXd Y1(n, 2);
    m.multiply(B.data(), Y1.data(), 2);
    EXPECT_LT((Y0 - Y1).norm(), 1e-13 * Y1.norm()) << "the split product is the product";
  }
  cholmod_free_factor(&L, &c);
  cholmod_free_sparse(&A, &c);
  cholmod_finish(&c);
}

// The end-to-end check: whole runs with 1, 2 and 3 threads, every output value equal (the
// contract is agreement within the solver's tolerance; the schedule gives exact equality).
TEST(Threads, RunsAgreeForAnyThreadCount) {
  const lfdem::Configuration conf = paper_like(300, 2);
  std::vector<std::vector<double>> rows[3];
  for (int threads = 1; threads <= 3; ++threads) {
    lfdem::RunConfig cfg;
    cfg.control = {lfdem::ControlMode::Stress, 1.0};
    cfg.model.kn = 2000;
    cfg.model.kt = 1000;
    cfg.target_strain = 0.01;
    cfg.output.every_strain = 0.005;
    cfg.execution.threads = threads;
    auto sim = lfdem::Simulation::create(cfg, conf).value();
    lfdem::Sample s;
    while (!sim->finished()) {
      ASSERT_TRUE(sim->advance(s).ok());
      rows[threads - 1].push_back({s.strain, s.eta_r, s.N1, s.N2, s.pressure, s.min_gap,
                                   static_cast<double>(s.steps)});
    }
    EXPECT_GT(sim->profile().cg_iterations, 0) << "the lagged factor's CG path must run";
  }
  for (int t = 1; t < 3; ++t) {
    ASSERT_EQ(rows[t].size(), rows[0].size());
    for (size_t r = 0; r < rows[0].size(); ++r)
      for (size_t q = 0; q < rows[0][r].size(); ++q)
        EXPECT_NEAR(rows[t][r][q], rows[0][r][q], 1e-10 * std::abs(rows[0][r][q]))
            << (t + 1) << " threads, row " << r << ", value " << q;
  }
}

// Exact continuation across thread counts: a state exported at an output by a one-thread run
// and continued with two threads gives the rows of the uninterrupted one-thread run.
TEST(Threads, ContinuationWithAnotherThreadCountIsExact) {
  const lfdem::Configuration conf = paper_like(300, 3);
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, 10.0};
  cfg.model.kn = 5000;
  cfg.model.kt = 2500;
  cfg.target_strain = 0.008;
  cfg.output.every_strain = 0.004;
  auto whole = lfdem::Simulation::create(cfg, conf).value();
  lfdem::Sample first, last;
  ASSERT_TRUE(whole->advance(first).ok());
  const lfdem::EngineState mid = whole->export_state();
  ASSERT_TRUE(whole->advance(last).ok());
  lfdem::RunConfig cfg2 = cfg;
  cfg2.execution.threads = 2;
  auto resumed = lfdem::Simulation::create(cfg2, mid).value();
  lfdem::Sample again;
  ASSERT_TRUE(resumed->advance(again).ok());
  EXPECT_EQ(again.strain, last.strain);
  EXPECT_EQ(again.steps, last.steps);
  EXPECT_EQ(again.eta_r, last.eta_r);
  EXPECT_EQ(again.N2, last.N2);
  EXPECT_EQ(again.min_gap, last.min_gap);
}

TEST(Threads, ThreadCountIsValidated) {
  const lfdem::Configuration conf = paper_like(300, 2);
  for (int bad : {0, -1, lfdem::kMaxEngineThreads + 1}) {
    lfdem::RunConfig cfg;
    cfg.execution.threads = bad;
    const auto made = lfdem::Simulation::create(cfg, conf);
    ASSERT_FALSE(made.ok()) << bad;
    EXPECT_EQ(made.error().field, "threads") << made.error().reason;
  }
}

}  // namespace
