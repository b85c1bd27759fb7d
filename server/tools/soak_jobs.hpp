// lfdemd_soak --jobs N1,N2,...: the daemon's memory against the number of jobs it stores.
// Jobs are made by sweeps of up to 10 000 points (one point, one job; each distinct) and
// cancelled at once through the sweep, so they are stored and closed without running, as a
// lab server's history is. At each count, after a page of jobs, the sweeps list and /metrics
// have been read and the daemon has been idle for a moment, prints one JSON line:
//   {"jobs": N, "rss_kb": ..., "threads": ..., "seconds": ...}
#pragma once

#include <httplib.h>
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace soak {

// `proc_value(key)` reads a field of the daemon's /proc status (kB for VmRSS).
inline bool measure_jobs_rss(int port, const std::vector<long>& counts,
                             const std::function<long(const std::string&)>& proc_value) {
  using Clock = std::chrono::steady_clock;
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(600, 0);
  c.set_write_timeout(600, 0);
  const nlohmann::json base = {
      {"configuration",
       {{"generate", {{"particles", 20}, {"phi", 0.5}, {"size_ratio", 1.4}, {"seed", 1}}}}},
      {"control", {{"stress", 1.0}}},
      {"strain", 0.01},
      {"output", {{"every_strain", 0.01}, {"checkpoint_every_strain", 1.0}}}};
  const auto t0 = Clock::now();
  long stored = 0;
  for (const long target : counts) {
    while (stored < target) {
      const long n = std::min<long>(10000, target - stored);
      nlohmann::json values = nlohmann::json::array();
      for (long i = 0; i < n; ++i) values.push_back(1.0 + 1e-4 * static_cast<double>(stored + i));
      const nlohmann::json body = {{"name", "rss"}, {"base", base},
                                   {"axes", {{"control.stress", values}}}};
      auto made = c.Post("/v1/sweeps", body.dump(), "application/json");
      if (!made || (made->status != 202 && made->status != 200)) {
        std::cerr << "POST /v1/sweeps: " << (made ? std::to_string(made->status) : "no answer")
                  << (made ? " " + made->body.substr(0, 300) : "") << "\n";
        return false;
      }
      const auto doc = nlohmann::json::parse(made->body, nullptr, false);
      const std::string id = doc.value("id", "");
      auto cancelled = c.Post("/v1/sweeps/" + id + "/cancel", "", "application/json");
      if (!cancelled || cancelled->status != 200) {
        std::cerr << "cancel " << id << ": "
                  << (cancelled ? std::to_string(cancelled->status) : "no answer") << "\n";
        return false;
      }
      stored += n;
    }
    // The reads whose work grows with the jobs stored, then a moment idle (longer than the
    // daemon's interval between two trims of the allocator).
    for (const char* path : {"/v1/jobs?limit=100", "/v1/sweeps", "/metrics", "/healthz"}) {
      auto r = c.Get(path);
      if (!r || r->status != 200) {
        std::cerr << "GET " << path << ": " << (r ? std::to_string(r->status) : "no answer")
                  << "\n";
        return false;
      }
    }
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const nlohmann::json line = {
        {"jobs", stored},
        {"rss_kb", proc_value("VmRSS:")},
        {"threads", proc_value("Threads:")},
        {"seconds", std::chrono::duration<double>(Clock::now() - t0).count()}};
    std::cout << line.dump() << std::endl;
  }
  return true;
}

}  // namespace soak
