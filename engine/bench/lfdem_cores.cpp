// Are two of this machine's CPUs two cores, or two hardware threads of one core? A two-thread
// speed-up means something different in each case, and a virtual machine's CPU list does not
// say which it is (lscpu shows one thread per core either way).
//
// Times two kernels on one CPU alone, then on two CPUs at once (each thread pinned to its own):
//   throughput: six independent integer chains, which keep a core's execution units busy;
//   latency:    one chain of dependent floating-point operations, which leaves them idle.
// On two cores both kernels run as fast together as alone (ratio about 1). On two hardware
// threads of one core the throughput kernel slows by about 2x when both run, while the latency
// kernel does not (the core interleaves the two chains). Prints each time, the ratios and the
// verdict: "two cores", "one core, two hardware threads" or "unclear" (a busy machine).
// Usage: lfdem_cores [--cpus A,B] [--repeats R]
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>
#include <vector>

#include "command_line.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Independent integer chains: about six operations a cycle on a free core.
std::uint64_t throughput_kernel(std::uint64_t rounds) {
  std::uint64_t a = 1, b = 2, c = 3, d = 4, e = 5, f = 6;
  for (std::uint64_t i = 0; i < rounds; ++i) {
    a += i ^ b;
    b += c >> 1;
    c ^= d + i;
    d += e & i;
    e ^= f + 3;
    f += a >> 2;
  }
  return a + b + c + d + e + f;
}

// One dependent chain of multiply-adds: each waits for the one before.
double latency_kernel(std::uint64_t rounds) {
  double x = 0.5;
  for (std::uint64_t i = 0; i < rounds; ++i) x = x * 1.0000001 + 1e-9;
  return x;
}

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

std::atomic<double> sink{0};

// Seconds of kernel k on each of the given CPUs, all started together.
template <class Kernel>
std::vector<double> run_on(const std::vector<int>& cpus, Kernel kernel, std::uint64_t rounds) {
  std::vector<double> seconds(cpus.size(), 0);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (size_t t = 0; t < cpus.size(); ++t)
    threads.emplace_back([&, t] {
      if (!pin(cpus[t])) std::fprintf(stderr, "lfdem_cores: cannot pin a thread to CPU %d\n", cpus[t]);
      ready.fetch_add(1);
      while (ready.load() < static_cast<int>(cpus.size())) {
      }
      const auto t0 = Clock::now();
      const double r = static_cast<double>(kernel(rounds));
      seconds[t] = std::chrono::duration<double>(Clock::now() - t0).count();
      sink.store(sink.load() + r);
    });
  for (auto& th : threads) th.join();
  return seconds;
}

struct Ratio {
  double alone = 0, together = 0;
  double ratio() const { return together / alone; }
};

// Best of `repeats` for one CPU alone and for both together (the slower of the two threads).
template <class Kernel>
Ratio measure(int a, int b, Kernel kernel, std::uint64_t rounds, int repeats) {
  Ratio r{1e30, 1e30};
  for (int k = 0; k < repeats; ++k) {
    r.alone = std::min(r.alone, run_on({a}, kernel, rounds)[0]);
    const auto both = run_on({a, b}, kernel, rounds);
    r.together = std::min(r.together, std::max(both[0], both[1]));
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> cpus = {0, 1};
  int repeats = 3;
  CLI::App app("Whether two CPUs are two cores or two hardware threads of one core.", "lfdem_cores");
  app.add_option("--cpus", cpus, "the two CPUs to compare, comma-separated")
      ->delimiter(',')
      ->expected(2)
      ->capture_default_str()
      ->check(CLI::Range(0, 4095));
  app.add_option("--repeats", repeats, "best of this many runs of each kernel")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  if (const std::optional<int> rc = parse_bench_args(app, argc, argv)) return *rc;
  if (cpus[0] == cpus[1]) {
    std::fprintf(stderr, "error: --cpus: the two CPUs must differ (got %d twice)\n", cpus[0]);
    return 2;
  }
  const Ratio tp = measure(cpus[0], cpus[1], throughput_kernel, 300'000'000, repeats);
  const Ratio lat = measure(cpus[0], cpus[1], latency_kernel, 100'000'000, repeats);
  std::printf("%-11s %9s %11s %7s\n", "kernel", "alone_s", "together_s", "ratio");
  std::printf("%-11s %9.3f %11.3f %7.2f\n", "throughput", tp.alone, tp.together, tp.ratio());
  std::printf("%-11s %9.3f %11.3f %7.2f\n", "latency", lat.alone, lat.together, lat.ratio());
  const char* verdict = "unclear";
  if (tp.ratio() < 1.25 && lat.ratio() < 1.25) verdict = "two cores";
  else if (tp.ratio() > 1.6 && lat.ratio() < 1.25) verdict = "one core, two hardware threads";
  std::printf("CPUs %d and %d: %s\n", cpus[0], cpus[1], verdict);
  return 0;
}
