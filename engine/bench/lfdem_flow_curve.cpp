// Validation command: a flow curve eta_r(sigma/sigma0) with N1, N2 and the particle pressure
// for one bidisperse system, with the default model (spec §11, README stiffness rule).
// Usage: lfdem_flow_curve [--particles N] [--phi PHI] [--size-ratio D] [--large-fraction Z]
//                         [--strain S] [--discard S] [--stresses a,b,c] [--threads T] [--seed K]
// Prints one table row per stress: means and standard errors over strain >= discard by the
// project's steady-state estimator (lfdem_analysis: automatic blocking), a drift column (the
// quantities whose window drifts, "-" for none, "?" when too short to tell), the smallest gap
// seen, and wall/CPU seconds per strain unit.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command_line.hpp"
#include "lfdem/analysis/steady_state.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/process_memory.hpp"
#include "lfdem/threads.hpp"

namespace {

struct Point {
  double stress = 0;
  std::vector<lfdem::Sample> rows;
  double wall = 0, cpu = 0, min_gap = 1e9;
  std::string error;
};

// The flow curve's columns, in printed order: the name in the drift column, the member.
struct Quantity {
  const char* name;
  double lfdem::Sample::*member;
};
const Quantity kQuantities[] = {{"eta_r", &lfdem::Sample::eta_r},
                                {"N1", &lfdem::Sample::N1},
                                {"N2", &lfdem::Sample::N2},
                                {"pressure", &lfdem::Sample::pressure},
                                {"contacts", &lfdem::Sample::contacts_per_particle},
                                {"rate", &lfdem::Sample::shear_rate}};
constexpr int kNumQuantities = sizeof kQuantities / sizeof kQuantities[0];

}  // namespace

int main(int argc, char** argv) {
  lfdem::limit_openmp_threads(argv);
  lfdem::set_process_memory_policy();  // freed factor-sized blocks leave, large ones on huge pages
  lfdem::GenerateParams g = paper_system(200);
  double strain = 5, discard = 1;
  int threads = 2;
  std::vector<double> stresses = {0.1, 1, 10, 100};
  CLI::App app("Flow curve eta_r(sigma/sigma0) with N1, N2 and the particle pressure of one "
               "bidisperse system.",
               "lfdem_flow_curve");
  app.add_option("--particles", g.particles, "number of particles N")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000000));
  app.add_option("--phi", g.phi, "volume fraction")->capture_default_str()->check(CLI::Range(0.0, 0.74));
  app.add_option("--size-ratio", g.size_ratio, "large to small radius ratio")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 100.0));
  app.add_option("--large-fraction", g.large_fraction, "volume fraction of large particles")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--strain", strain, "strain of each run")->capture_default_str()->check(CLI::Range(1e-9, 1e6));
  app.add_option("--discard", discard, "strain discarded before the averages")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--stresses", stresses, "stresses sigma/sigma0, comma-separated")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 1e9));
  app.add_option("--threads", threads, "runs at a time")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--seed", g.seed, "random seed of the configuration")->capture_default_str();
  if (const std::optional<int> rc = parse_bench_args(app, argc, argv)) return *rc;
  lfdem::Result<lfdem::Configuration> made = lfdem::generate_bidisperse(g);
  if (!made.ok()) {
    std::fprintf(stderr, "lfdem_flow_curve: %s\n", made.error().message().c_str());
    return 2;
  }
  const lfdem::Configuration conf = std::move(made).value();
  std::vector<Point> points(stresses.size());
  std::atomic<size_t> next{0};
  std::mutex log_mutex;
  auto work = [&]() {
    for (size_t k; (k = next++) < points.size();) {
      Point& p = points[k];
      p.stress = stresses[k];
      lfdem::RunConfig cfg;
      cfg.control = {lfdem::ControlMode::Stress, p.stress};
      cfg.model.kn = lfdem::default_kn(cfg.control);
      cfg.model.kt = cfg.model.kn / 2;
      cfg.target_strain = strain;
      auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
      lfdem::Simulation& sim = *sim_owned;
      lfdem::Sample s;
      const auto t0 = std::chrono::steady_clock::now();
      timespec c0;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
      while (!sim.finished()) {
        const lfdem::Status st = sim.advance(s);
        if (!st.ok()) {
          p.error = st.message();
          break;
        }
        p.rows.push_back(s);
        p.min_gap = std::min(p.min_gap, s.min_gap);
        if (p.rows.size() % 100 == 0) {
          std::lock_guard<std::mutex> lock(log_mutex);
          std::fprintf(stderr, "sigma %g: strain %.2f eta_r %.4g\n", p.stress, s.strain, s.eta_r);
        }
      }
      timespec c1;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
      p.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      p.cpu = (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();

  std::printf("# flow curve: N=%d phi=%g delta=%g zeta=%g seed=%llu, strain %g, averages over strain >= %g\n",
              g.particles, g.phi, g.size_ratio, g.large_fraction,
              static_cast<unsigned long long>(g.seed), strain, discard);
  std::printf("# kn = %s, kt = %s; other model parameters at their defaults\n",
              lfdem::default_kn_rule().c_str(), lfdem::default_kt_rule().c_str());
  std::printf("# se: blocking standard error (lfdem_analysis); drift: quantities whose window drifts, '-' none, '?' too short\n");
  std::printf("%10s %10s %9s %10s %9s %10s %9s %10s %9s %10s %9s %10s %12s %12s  %s\n", "sigma/s0", "eta_r",
              "se", "N1", "se", "N2", "se", "pressure", "se", "contacts", "rate", "min_gap", "wall_s/strain",
              "cpu_s/strain", "drift");
  for (const Point& p : points) {
    if (!p.error.empty()) {
      std::printf("%10g  failed: %s\n", p.stress, p.error.c_str());
      continue;
    }
    std::vector<double> strains;
    for (const auto& r : p.rows) strains.push_back(r.strain);
    double m[kNumQuantities], e[kNumQuantities];
    std::string drift;
    for (int q = 0; q < kNumQuantities; ++q) {
      std::vector<double> v;
      for (const auto& r : p.rows) v.push_back(r.*(kQuantities[q].member));
      const lfdem::analysis::SteadyEstimate est =
          lfdem::analysis::steady_estimate(strains, v, discard);
      m[q] = est.mean;
      e[q] = est.std_error;
      if (!est.has_error()) drift = "?";
      else if (est.drift && drift != "?")
        drift += (drift.empty() ? "" : ",") + std::string(kQuantities[q].name);
    }
    if (drift.empty()) drift = "-";
    std::printf("%10g %10.4g %9.2g %10.4g %9.2g %10.4g %9.2g %10.4g %9.2g %10.4g %9.4g %10.4g %12.4g %12.4g  %s\n",
                p.stress, m[0], e[0], m[1], e[1], m[2], e[2], m[3], e[3], m[4], m[5], p.min_gap,
                p.wall / strain, p.cpu / strain, drift.c_str());
  }
  return 0;
}
