// lfdemd_soak: issue 14's soak under load. Starts a real lfdemd on loopback (a fresh data
// directory, jobs running on its workers), runs --clients concurrent clients for --seconds
// mixing submits, reads, event streams, cancels and malformed requests (the framing refusals of
// connection_framing.hpp, an undecodable path, a foreign Host), then checks:
//   - every acknowledged submit (202) is there (GET /v1/jobs/{id} is 200);
//   - the daemon's RSS and thread count come back within --tolerance of their start, measured
//     after a --warmup burst of the same load has settled (waited for up to --settle seconds:
//     threads beyond --http-threads end after 5 s idle);
//   - the daemon answered every request (no connection refused or reset once it was up), and
//     a malformed request got exactly one answer;
//   - after SIGTERM, PRAGMA quick_check on jobs.db is ok.
// Prints one JSON line (requests/s, p50/p99 latency in ms, the figures above); exit 0 when all
// checks hold, 1 otherwise, 2 on bad arguments.
//
//   lfdemd_soak --lfdemd PATH [--clients 200] [--seconds 60] [--workers 1] [--settle 30]
//   lfdemd_soak --lfdemd PATH --jobs 0,2000,10000,35000   (RSS against jobs stored: soak_jobs.hpp)
#include <httplib.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "soak_client.hpp"
#include "soak_jobs.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

struct Args {
  std::string lfdemd;
  int clients = 200;
  double seconds = 60;
  int workers = 1;
  double settle_s = 30;
  double tolerance = 0.10;
  double warmup_s = 5;
  std::vector<long> jobs;  // --jobs: the memory-against-jobs mode instead of the soak
};

long proc_value(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(key.size()));
  return -1;
}

std::string quick_check(const std::string& db_path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open " + db_path;
  }
  std::string out;
  sqlite3_exec(
      db, "PRAGMA quick_check",
      [](void* o, int, char** v, char**) {
        *static_cast<std::string*>(o) += v[0] ? v[0] : "";
        return 0;
      },
      &out, nullptr);
  sqlite3_close(db);
  return out;
}

pid_t start_daemon(const Args& a, const std::string& dir, int& port) {
  const std::string port_file = dir + "/port";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string log = dir + "/lfdemd.log";
    freopen(log.c_str(), "w", stderr);
    const std::string clients = std::to_string(a.clients + 56);
    execl(a.lfdemd.c_str(), a.lfdemd.c_str(), "--data-dir", (dir + "/data").c_str(), "--listen",
          "127.0.0.1:0", "--port-file", port_file.c_str(), "--workers",
          std::to_string(a.workers).c_str(), "--max-connections", clients.c_str(),
          "--max-connections-per-client", clients.c_str(), "--max-watchers", "8",
          "--progress-interval", "0.05", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200; ++i) {
    std::ifstream in(port_file);
    if (in >> port) {
      httplib::Client c("127.0.0.1", port);
      if (auto r = c.Get("/healthz"); r && r->status == 200) return pid;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app("lfdemd_soak: issue 14's soak of lfdemd under load", "lfdemd_soak");
  app.add_option("--lfdemd", a.lfdemd, "the lfdemd binary")->required()->check(CLI::ExistingFile);
  app.add_option("--clients", a.clients, "concurrent clients")->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--seconds", a.seconds, "how long the load runs")->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--workers", a.workers, "lfdemd --workers")->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--settle", a.settle_s, "seconds to wait for RSS and threads to come back")
      ->capture_default_str()->check(CLI::Range(0.0, 600.0));
  app.add_option("--warmup", a.warmup_s, "seconds of the same load before the baseline")
      ->capture_default_str()->check(CLI::Range(0.0, 600.0));
  app.add_option("--tolerance", a.tolerance, "allowed growth of RSS and threads (fraction)")
      ->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--jobs", a.jobs,
                 "instead of the soak: print the daemon's RSS at each of these job counts")
      ->delimiter(',')->check(CLI::Range(0L, 200000L));
  CLI11_PARSE(app, argc, argv);

  std::string templ = (fs::temp_directory_path() / "lfdemd-soak-XXXXXX").string();
  if (!mkdtemp(templ.data())) return 1;
  const std::string dir = templ;
  int port = 0;
  const pid_t pid = start_daemon(a, dir, port);
  if (pid <= 0) {
    std::cerr << "lfdemd did not start (see " << dir << "/lfdemd.log)\n";
    return 1;
  }
  if (!a.jobs.empty()) {
    const bool measured = soak::measure_jobs_rss(
        port, a.jobs, [pid](const std::string& key) { return proc_value(pid, key); });
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    if (measured) fs::remove_all(dir);
    return measured ? 0 : 1;
  }
  // The baseline after a warm-up burst of the same load (--warmup seconds, all clients) and its
  // settling: first-use costs (the allocator's per-thread arenas, a simulation's first
  // factorisation, SQLite's caches) are paid once in a process's life and are not what the
  // soak looks for, which is growth under sustained load. The cold figure is printed too.
  const long rss_cold = proc_value(pid, "VmRSS:"), threads_cold = proc_value(pid, "Threads:");
  {
    soak::Totals warm;
    std::atomic<bool> warm_stop{false};
    std::vector<std::thread> warmers;
    for (int i = 0; i < a.clients; ++i)
      warmers.emplace_back([&, i] {
        soak::Client c(port, static_cast<unsigned>(100000 + i));
        while (!warm_stop) c.run_once(warm);
      });
    std::this_thread::sleep_for(std::chrono::duration<double>(a.warmup_s));
    warm_stop = true;
    for (auto& t : warmers) t.join();
    const auto until = Clock::now() + std::chrono::duration<double>(a.settle_s);
    while (proc_value(pid, "Threads:") > threads_cold && Clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
  const long rss0 = proc_value(pid, "VmRSS:"), threads0 = proc_value(pid, "Threads:");

  soak::Totals totals;
  std::atomic<bool> stop{false};
  std::vector<std::thread> clients;
  const auto t0 = Clock::now();
  for (int i = 0; i < a.clients; ++i)
    clients.emplace_back([&, i] {
      soak::Client c(port, static_cast<unsigned>(i + 1));
      while (!stop) c.run_once(totals);
    });
  long peak_threads = threads0, peak_rss = rss0;
  while (Clock::now() - t0 < std::chrono::duration<double>(a.seconds)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    peak_threads = std::max(peak_threads, proc_value(pid, "Threads:"));
    peak_rss = std::max(peak_rss, proc_value(pid, "VmRSS:"));
  }
  stop = true;
  for (auto& t : clients) t.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();

  // Every acknowledged job is there.
  long missing = 0;
  {
    httplib::Client c("127.0.0.1", port);
    for (const std::string& id : totals.acked()) {
      auto r = c.Get("/v1/jobs/" + id);
      if (!r || r->status != 200) ++missing;
    }
  }
  const auto limit = [&](long start) { return static_cast<long>(start * (1 + a.tolerance)) + 1; };
  long rss1 = 0, threads1 = 0;
  const auto settle_until = Clock::now() + std::chrono::duration<double>(a.settle_s);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    rss1 = proc_value(pid, "VmRSS:");
    threads1 = proc_value(pid, "Threads:");
  } while ((rss1 > limit(rss0) || threads1 > limit(threads0)) && Clock::now() < settle_until);

  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string check = quick_check(dir + "/data/jobs.db");

  const soak::Summary s = totals.summary();
  const bool ok = missing == 0 && rss1 <= limit(rss0) && threads1 <= limit(threads0) &&
                  check == "ok" && s.transport_errors == 0 && s.malformed_bad == 0 &&
                  s.server_errors == 0;
  json out = {{"clients", a.clients},
              {"seconds", elapsed},
              {"requests", s.requests},
              {"requests_per_s", s.requests / elapsed},
              {"p50_ms", s.p50_ms},
              {"p99_ms", s.p99_ms},
              {"by_kind", s.by_kind},
              {"acknowledged_jobs", totals.acked().size()},
              {"missing_jobs", missing},
              {"transport_errors", s.transport_errors},
              {"server_errors_5xx", s.server_errors},
              {"malformed_not_one_answer", s.malformed_bad},
              {"rss_kb", {{"cold", rss_cold}, {"start", rss0}, {"peak", peak_rss}, {"end", rss1}}},
              {"threads",
               {{"cold", threads_cold}, {"start", threads0}, {"peak", peak_threads}, {"end", threads1}}},
              {"quick_check", check},
              {"exit_status", WIFEXITED(status) ? WEXITSTATUS(status) : -1},
              {"data_dir", dir},
              {"ok", ok}};
  std::cout << out.dump() << std::endl;
  if (ok) fs::remove_all(dir);
  return ok ? 0 : 1;
}
