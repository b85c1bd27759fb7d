// Fill-reducing orderings for the resistance matrix: for each N, the matrix of a freshly
// generated paper-like configuration (phi = 0.57, delta = 3, zeta = 0.5, seed 1) analysed by
// CHOLMOD's default strategy (AMD, then METIS if AMD's factor is dense), AMD alone, METIS alone
// (the solver's choice) and NESDIS; prints the analysis time, the factor's entries and flops,
// and the numeric factorisation and one-column solve times (best of several, one core), and the
// time of one two-column solve with the solver's single-precision copy of the factor, then with
// its half-precision copy (FloatFactor::compress, in the kernels this CPU runs) for two columns
// and for one, and for two columns on a team of two threads (half2_t2_ms; 0 where the CPU has
// no half-precision kernels).
// Usage: lfdem_orderings [--particles 200,500,1000,2000] [--repeats 5]
#include <cholmod.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

#include "assembly.hpp"
#include "command_line.hpp"
#include "float_factor.hpp"
#include "lfdem/configuration.hpp"
#include "sim_state.hpp"
#include "thread_team.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Ordering {
  const char* name;
  int methods;  // CHOLMOD nmethods: 0 is its default strategy
  int ordering;
};

void measure(const lfdem::detail::SymBlockMatrix& m, const Ordering& o, int repeats, int N) {
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  c.nmethods = o.methods;
  if (o.methods == 1) c.method[0].ordering = o.ordering;
  const size_t n = m.dimension(), nz = m.row_indices().size();
  cholmod_sparse* A = cholmod_allocate_sparse(n, n, nz, 1, 1, -1, CHOLMOD_REAL, &c);
  std::memcpy(A->p, m.column_pointers().data(), sizeof(int) * (n + 1));
  std::memcpy(A->i, m.row_indices().data(), sizeof(int) * nz);
  std::memcpy(A->x, m.values().data(), sizeof(double) * nz);
  double analyse = 1e30, factor = 1e30, solve = 1e30, lnz = 0, flops = 0;
  int chosen = -1;
  cholmod_factor* L = nullptr;
  for (int r = 0; r < repeats; ++r) {
    if (L) cholmod_free_factor(&L, &c);
    const auto t0 = Clock::now();
    L = cholmod_analyze(A, &c);
    analyse = std::min(analyse, seconds_since(t0));
    lnz = c.lnz;
    flops = c.fl;
    chosen = c.method[c.selected].ordering;
  }
  cholmod_dense* b = cholmod_ones(n, 1, CHOLMOD_REAL, &c);
  cholmod_dense *X = nullptr, *Y = nullptr, *E = nullptr;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    cholmod_factorize(A, L, &c);
    factor = std::min(factor, seconds_since(t0));
  }
  for (int r = 0; r < 4 * repeats; ++r) {
    const auto t0 = Clock::now();
    cholmod_solve2(CHOLMOD_A, L, b, nullptr, &X, nullptr, &Y, &E, &c);
    solve = std::min(solve, seconds_since(t0));
  }
  double float2 = 0, half2 = 0, half1 = 0, half2_team = 0;
  lfdem::detail::FloatFactor f;
  if (f.load_structure(*L)) {
    f.load_values(*L);
    std::vector<double> b0(n, 1.0), b1(n, -1.0), x0(n), x1(n);
    const double* bb[2] = {b0.data(), b1.data()};
    double* xx[2] = {x0.data(), x1.data()};
    float2 = 1e30;
    for (int r = 0; r < 4 * repeats; ++r) {
      const auto t0 = Clock::now();
      f.solve(2, bb, xx);
      float2 = std::min(float2, seconds_since(t0));
    }
    if (f.compress()) {
      half2 = half1 = 1e30;
      for (int r = 0; r < 4 * repeats; ++r) {
        auto t0 = Clock::now();
        f.solve(2, bb, xx);
        half2 = std::min(half2, seconds_since(t0));
        t0 = Clock::now();
        f.solve(1, bb, xx);
        half1 = std::min(half1, seconds_since(t0));
      }
      lfdem::detail::ThreadTeam team(2);
      half2_team = 1e30;
      for (int r = 0; r < 4 * repeats; ++r) {
        const auto t0 = Clock::now();
        f.solve(2, bb, xx, &team);
        half2_team = std::min(half2_team, seconds_since(t0));
      }
    }
  }
  const char* chosen_name = chosen == CHOLMOD_AMD ? "amd" : chosen == CHOLMOD_METIS ? "metis"
                            : chosen == CHOLMOD_NESDIS ? "nesdis" : "other";
  std::printf("%8d %-8s %-7s %10.2f %10.3f %10.3g %10.2f %10.3f %10.3f %10.3f %10.3f %11.3f\n", N,
              o.name, chosen_name, 1e3 * analyse, lnz / 1e6, flops, 1e3 * factor, 1e3 * solve,
              1e3 * float2, 1e3 * half2, 1e3 * half1, 1e3 * half2_team);
  cholmod_free_dense(&X, &c);
  cholmod_free_dense(&Y, &c);
  cholmod_free_dense(&E, &c);
  cholmod_free_dense(&b, &c);
  cholmod_free_factor(&L, &c);
  cholmod_free_sparse(&A, &c);
  cholmod_finish(&c);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fill-reducing orderings of the resistance matrix, timed with CHOLMOD"};
  std::vector<int> sizes{200, 500, 1000, 2000};
  int repeats = 5;
  app.add_option("--particles", sizes, "system sizes N, comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(2, 100000));
  app.add_option("--repeats", repeats, "timings are the best of this many")->check(CLI::Range(1, 100));
  if (const auto status = parse_bench_args(app, argc, argv)) return *status;

  const Ordering orderings[] = {{"default", 0, 0},
                                {"amd", 1, CHOLMOD_AMD},
                                {"metis", 1, CHOLMOD_METIS},
                                {"nesdis", 1, CHOLMOD_NESDIS}};
  std::printf("%8s %-8s %-7s %10s %10s %10s %10s %10s %10s %10s %10s %11s\n", "N", "asked", "used",
              "analyse_ms", "lnz_M", "flops", "factor_ms", "solve1_ms", "float2_ms", "half2_ms",
              "half1_ms", "half2_t2_ms");
  for (int N : sizes) {
    const lfdem::GenerateParams g = paper_system(N);
    lfdem::RunConfig cfg;
    cfg.control = {lfdem::ControlMode::Stress, 10};
    const lfdem::detail::SimState state =
        lfdem::detail::state_from_configuration(cfg, lfdem::generate_bidisperse(g).value());
    lfdem::detail::Assembly assembly(cfg);
    assembly.assemble(state.particles, state.pairs);
    for (const Ordering& o : orderings) measure(assembly.matrix(), o, repeats, N);
  }
  return 0;
}
