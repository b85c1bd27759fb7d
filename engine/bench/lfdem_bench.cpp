// Engine benchmark: wall seconds and steps per strain unit for paper-like systems
// (phi = 0.57, delta = 3, zeta = 0.5, sigma/sigma0 = 10) at N = 200, 500, 1000, then the
// per-phase table (ms per step: pair search, assembly, factorisation, solves, stress, other)
// and the solver's work per step.
// Usage: lfdem_bench [--strain S] [--particles N[,N...]] [--stress X] [--direct]
//                    [--skin G] [--lag-pattern-changes 0/1] [--refactor-iterations K]
//                    [--factor-speed-ratio R] [--threads T]
// --direct factorises before every solve with no pattern skin (the reference code's schedule).
#include <chrono>
#include <ctime>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/profile.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/process_memory.hpp"
#include "lfdem/threads.hpp"

int main(int argc, char** argv) {
  lfdem::limit_openmp_threads(argv);
  lfdem::set_process_memory_policy();  // freed factor-sized blocks leave, large ones on huge pages
  double strain = 0.2, stress = 10;
  std::vector<int> sizes = {200, 500, 1000};
  lfdem::SolverParams solver;
  bool direct = false;
  CLI::App app("Engine benchmark: seconds and steps per strain unit, then ms per step by phase.",
               "lfdem_bench");
  app.add_option("--strain", strain, "strain to run each system to")
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 1e6));
  app.add_option("--particles", sizes, "system sizes N, comma-separated")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(2, 100000000));
  app.add_option("--stress", stress, "imposed stress sigma/sigma0")
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 1e9));
  app.add_flag("--direct", direct,
               "factorise before every solve, no pattern skin (the reference code's schedule)");
  app.add_option("--skin", solver.pattern_skin, "pattern skin (reduced gap)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--lag-pattern-changes", solver.lag_pattern_changes,
                 "a pattern change keeps the lagged factor until the next refactorisation")
      ->capture_default_str();
  app.add_option("--refactor-iterations", solver.refactor_iterations,
                 "CG iterations beyond which the factor is refreshed")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  app.add_option("--factor-speed-ratio", solver.factor_speed_ratio,
                 "cost rule for refactoring: factorisation over CG flop rate (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--float-preconditioner", solver.float_preconditioner,
                 "precondition CG with a single-precision copy of the factor (0: CHOLMOD's)")
      ->capture_default_str();
  app.add_option("--float-factorisation", solver.float_factorisation,
                 "factorise in single precision (0: CHOLMOD in double, then the copy)")
      ->capture_default_str();
  app.add_option("--extrapolate", solver.extrapolate_guess,
                 "start CG from X1 + X2 - X3 of the last solutions (0: from X1)")
      ->capture_default_str();
  app.add_option("--rescale-blocks", solver.rescale_blocks,
                 "rescale the lagged factor by the current diagonal blocks (0: the factor as it is)")
      ->capture_default_str();
  int threads = 1;
  app.add_option("--threads", threads, "threads of one run (lfdem run --threads)")
      ->capture_default_str()
      ->check(CLI::Range(1, lfdem::kMaxEngineThreads));
  if (const std::optional<int> rc = parse_bench_args(app, argc, argv)) return *rc;
  if (direct) {
    solver.lagged_factor = false;
    solver.pattern_skin = 0;
  }
  std::printf("# BLAS: %s\n", lfdem::blas_kernels().c_str());
  // cpu_s/strain is the process CPU time: on a shared machine it is the steadier figure.
  std::printf("%8s %10s %14s %14s %14s %10s %10s %11s\n", "N", "strain", "wall_s/strain", "cpu_s/strain",
              "steps/strain", "eta_r", "min_gap", "generate_s");
  std::vector<lfdem::EngineProfile> profiles;
  for (int n : sizes) {
    const lfdem::GenerateParams g = paper_system(n);
    const auto g0 = std::chrono::steady_clock::now();
    const lfdem::Configuration conf = lfdem::generate_bidisperse(g).value();
    const double gen = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
    lfdem::RunConfig cfg;
    cfg.control = {lfdem::ControlMode::Stress, stress};
    cfg.model.kn = lfdem::default_kn(cfg.control);
    cfg.model.kt = cfg.model.kn / 2;
    cfg.target_strain = strain;
    cfg.output.every_strain = 0.01;
    cfg.solver = solver;
    cfg.execution.threads = threads;
    auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    if (const lfdem::Status st0 = sim.sample_now(s); !st0.ok()) {
      std::fprintf(stderr, "lfdem_bench: %s\n", st0.message().c_str());
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    while (!sim.finished()) {
      const lfdem::Status st = sim.advance(s);
      if (!st.ok()) {
        std::fprintf(stderr, "N=%d: %s\n", n, st.message().c_str());
        return 1;
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf("%8d %10.3g %14.4g %14.4g %14.4g %10.4g %10.4g %11.3g\n", n, strain, wall / strain,
                cpu / strain, s.steps / strain, s.eta_r, s.min_gap, gen);
    std::fflush(stdout);
    profiles.push_back(sim.profile());
  }
  std::printf("\nms per step (advance and samples)\n%8s %9s %9s %9s %9s %9s %9s %9s | %9s %9s %9s\n", "N",
              "pairs", "assembly", "factor", "solves", "stress", "other", "total", "factor/st",
              "analys/st", "cg_it/sol");
  for (size_t k = 0; k < profiles.size(); ++k) {
    const lfdem::EngineProfile& p = profiles[k];
    const double st = static_cast<double>(p.steps), ms = 1e3 / st;
    const double other = p.total_s - p.pair_search_s - p.assembly_s - p.factorisation_s - p.solve_s - p.stress_s;
    std::printf("%8d %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f | %9.3f %9.4f %9.2f\n", sizes[k],
                p.pair_search_s * ms, p.assembly_s * ms, p.factorisation_s * ms, p.solve_s * ms,
                p.stress_s * ms, other * ms, p.total_s * ms, p.factorisations / st, p.analyses / st,
                p.solves > 0 ? static_cast<double>(p.cg_iterations) / p.solves : 0.0);
  }
  return 0;
}
