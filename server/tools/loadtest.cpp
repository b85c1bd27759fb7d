// lfdemd_loadtest: requests per second and latency percentiles of GET /v1/jobs/{id} against a
// running lfdemd. Loopback only, bounded in request count and in time.
//
//   lfdemd_loadtest --server http://127.0.0.1:PORT --job ID [--threads T] [--requests N]
//                   [--seconds S]
//
// T client threads, each with its own keep-alive connection, share N requests (default 4000)
// and stop early after S seconds (default 20). Prints one JSON line.
#include <httplib.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

struct Args {
  std::string server = "http://127.0.0.1:8080";
  std::string job;
  int threads = 4;
  long requests = 4000;
  double seconds = 20;
};

// The flags through CLI11, as the other commands parse theirs; ranges checked there too.
// Returns the exit code when the program should stop (help, a bad flag), else nothing.
std::optional<int> parse(int argc, char** argv, Args& a) {
  CLI::App app("Requests per second and latency percentiles of GET /v1/jobs/{id} against a "
               "running lfdemd on loopback.", "lfdemd_loadtest");
  app.add_option("--server", a.server, "the daemon's URL, loopback only")->capture_default_str();
  app.add_option("--job", a.job, "the job id to read")->required();
  app.add_option("--threads", a.threads, "client threads")->check(CLI::Range(1, 64))->capture_default_str();
  app.add_option("--requests", a.requests, "requests in all")->check(CLI::Range(1L, 1000000L))->capture_default_str();
  app.add_option("--seconds", a.seconds, "stop after this long")->check(CLI::Range(1e-3, 600.0))->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const bool loopback = a.server.rfind("http://127.", 0) == 0 ||
                        a.server.rfind("http://localhost", 0) == 0 ||
                        a.server.rfind("http://[::1]", 0) == 0;
  if (!loopback) {
    std::cerr << "lfdemd_loadtest: --server: only loopback servers (http://127.x.x.x:PORT) may be load-tested\n";
    return 2;
  }
  return std::nullopt;
}

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  std::size_t i = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(i, sorted.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (const std::optional<int> rc = parse(argc, argv, a)) return *rc;
  using Clock = std::chrono::steady_clock;
  std::atomic<long> issued{0};
  std::atomic<long> errors{0};
  std::mutex mu;
  std::vector<double> latencies_ms;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration<double>(a.seconds);
  const std::string path = "/v1/jobs/" + a.job;

  std::vector<std::thread> threads;
  for (int t = 0; t < a.threads; ++t) {
    threads.emplace_back([&] {
      httplib::Client cli(a.server);
      cli.set_keep_alive(true);
      cli.set_read_timeout(10, 0);
      std::vector<double> mine;
      while (issued.fetch_add(1) < a.requests && Clock::now() < deadline) {
        const auto t0 = Clock::now();
        auto res = cli.Get(path);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (!res || res->status != 200) errors++;
        mine.push_back(ms);
      }
      std::lock_guard<std::mutex> lock(mu);
      latencies_ms.insert(latencies_ms.end(), mine.begin(), mine.end());
    });
  }
  for (auto& t : threads) t.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  std::sort(latencies_ms.begin(), latencies_ms.end());
  nlohmann::json out{{"route", "GET " + path},
                     {"threads", a.threads},
                     {"requests", latencies_ms.size()},
                     {"errors", errors.load()},
                     {"seconds", elapsed},
                     {"requests_per_second", static_cast<double>(latencies_ms.size()) / elapsed},
                     {"p50_ms", percentile(latencies_ms, 0.50)},
                     {"p99_ms", percentile(latencies_ms, 0.99)},
                     {"max_ms", latencies_ms.empty() ? 0 : latencies_ms.back()}};
  std::cout << out.dump() << std::endl;
  return errors.load() == 0 ? 0 : 1;
}
