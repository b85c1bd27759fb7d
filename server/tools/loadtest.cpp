// lfdemd_loadtest: requests per second and latency percentiles of GET /v1/jobs/{id} against a
// running lfdemd. Loopback only, bounded in request count and in time.
//
//   lfdemd_loadtest --server http://127.0.0.1:PORT --job ID [--threads T] [--requests N]
//                   [--seconds S]
//
// T client threads, each with its own keep-alive connection, share N requests (default 4000)
// and stop early after S seconds (default 20). Prints one JSON line.
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <mutex>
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

bool parse(int argc, char** argv, Args& a, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (i + 1 >= argc) {
      error = k + " needs a value";
      return false;
    }
    const std::string v = argv[++i];
    try {
      if (k == "--server") a.server = v;
      else if (k == "--job") a.job = v;
      else if (k == "--threads") a.threads = std::stoi(v);
      else if (k == "--requests") a.requests = std::stol(v);
      else if (k == "--seconds") a.seconds = std::stod(v);
      else {
        error = "unknown argument " + k;
        return false;
      }
    } catch (...) {
      error = "bad value for " + k;
      return false;
    }
  }
  const bool loopback = a.server.rfind("http://127.", 0) == 0 ||
                        a.server.rfind("http://localhost", 0) == 0 ||
                        a.server.rfind("http://[::1]", 0) == 0;
  if (!loopback) error = "only loopback servers (http://127.x.x.x:PORT) may be load-tested";
  else if (a.job.empty()) error = "--job ID is required";
  else if (a.threads < 1 || a.threads > 64) error = "--threads must be in [1, 64]";
  else if (a.requests < 1 || a.requests > 1000000) error = "--requests must be in [1, 1e6]";
  else if (a.seconds <= 0 || a.seconds > 600) error = "--seconds must be in (0, 600]";
  return error.empty();
}

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  std::size_t i = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(i, sorted.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  std::string error;
  if (!parse(argc, argv, a, error)) {
    std::cerr << "lfdemd_loadtest: " << error << "\n";
    return 2;
  }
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
