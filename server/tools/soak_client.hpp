// One client of lfdemd_soak (soak.cpp): each run_once makes one request of a kind drawn by
// weight (submit, read, list, healthz, event stream, cancel, malformed) and records its latency
// and outcome in the shared Totals. A Client is used by one thread; Totals is thread-safe.
#pragma once

#include <httplib.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace soak {

struct Summary {
  long requests = 0;
  double p50_ms = 0, p99_ms = 0;
  long transport_errors = 0;  // no answer from a daemon that is up (refused, reset, timeout)
  long server_errors = 0;     // 5xx other than 503
  long malformed_bad = 0;     // a malformed request that did not get exactly one answer
  nlohmann::json by_kind;     // kind -> {count, statuses}
};

class Totals {
 public:
  void record(const std::string& kind, double ms, int status) {
    std::lock_guard<std::mutex> lock(m_);
    ms_.push_back(ms);
    kind_ms_[kind].push_back(ms);
    auto& k = kinds_[kind];
    k[status == 0 ? "error" : std::to_string(status)]++;
    if (status == 0) ++transport_;
    if (status >= 500 && status != 503) ++server_;
  }
  void malformed_bad() {
    std::lock_guard<std::mutex> lock(m_);
    ++malformed_bad_;
  }
  void ack(const std::string& id) {
    std::lock_guard<std::mutex> lock(m_);
    acked_.push_back(id);
  }
  std::vector<std::string> acked() {
    std::lock_guard<std::mutex> lock(m_);
    return acked_;
  }
  std::string some_job(std::mt19937& rng) {
    std::lock_guard<std::mutex> lock(m_);
    if (acked_.empty()) return "j-000001";
    return acked_[std::uniform_int_distribution<std::size_t>(0, acked_.size() - 1)(rng)];
  }
  Summary summary() {
    std::lock_guard<std::mutex> lock(m_);
    Summary s;
    s.requests = static_cast<long>(ms_.size());
    auto percentiles = [](std::vector<double> v, double& p50, double& p99) {
      std::sort(v.begin(), v.end());
      if (v.empty()) return;
      p50 = v[v.size() / 2];
      p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
    };
    percentiles(ms_, s.p50_ms, s.p99_ms);
    s.transport_errors = transport_;
    s.server_errors = server_;
    s.malformed_bad = malformed_bad_;
    for (const auto& [kind, statuses] : kinds_) {
      double p50 = 0, p99 = 0;
      percentiles(kind_ms_[kind], p50, p99);
      s.by_kind[kind] = {{"statuses", statuses}, {"p50_ms", p50}, {"p99_ms", p99}};
    }
    return s;
  }

 private:
  std::mutex m_;
  std::vector<double> ms_;
  std::map<std::string, std::map<std::string, long>> kinds_;
  std::map<std::string, std::vector<double>> kind_ms_;
  std::vector<std::string> acked_;
  long transport_ = 0, server_ = 0, malformed_bad_ = 0;
};

class Client {
 public:
  Client(int port, unsigned seed) : port_(port), rng_(seed), http_("127.0.0.1", port) {
    http_.set_keep_alive(true);
    http_.set_read_timeout(30, 0);
  }

  void run_once(Totals& t) {
    const int pick = std::uniform_int_distribution<int>(0, 99)(rng_);
    const auto t0 = std::chrono::steady_clock::now();
    auto done = [&](const std::string& kind, int status) {
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      t.record(kind, ms, status);
    };
    if (pick < 3) {
      const nlohmann::json spec = {
          {"configuration",
           {{"generate", {{"particles", 60}, {"phi", 0.5}, {"size_ratio", 1.4}, {"seed", pick}}}}},
          {"control", {{"stress", 1.0}}},
          {"strain", 0.02},
          {"output", {{"every_strain", 0.01}, {"checkpoint_every_strain", 1.0}}}};
      auto r = http_.Post("/v1/jobs", spec.dump(), "application/json");
      done("submit", r ? r->status : 0);
      if (r && r->status == 202) {
        const auto doc = nlohmann::json::parse(r->body, nullptr, false);
        if (doc.is_object() && doc.contains("id")) t.ack(doc["id"].get<std::string>());
      }
    } else if (pick < 43) {
      auto r = http_.Get("/v1/jobs/" + t.some_job(rng_));
      done("read", r ? r->status : 0);
    } else if (pick < 63) {
      auto r = http_.Get("/v1/jobs?limit=20");
      done("list", r ? r->status : 0);
    } else if (pick < 73) {
      auto r = http_.Get("/healthz");
      done("healthz", r ? r->status : 0);
    } else if (pick < 78) {
      // An event stream, left after its first event (or the refusal past --max-watchers).
      httplib::Client sse("127.0.0.1", port_);
      sse.set_read_timeout(10, 0);
      int status = 0;
      auto r = sse.Get(
          "/v1/jobs/" + t.some_job(rng_) + "/events",
          [&](const httplib::Response& res) {
            status = res.status;
            return true;
          },
          [](const char*, size_t) { return false; });
      done("events", status != 0 ? status : (r ? r->status : 0));
    } else if (pick < 83) {
      auto r = http_.Post("/v1/jobs/" + t.some_job(rng_) + "/cancel", "", "application/json");
      done("cancel", r ? r->status : 0);
    } else {
      const int answers = malformed(pick % kMalformed);
      done("malformed", answers > 0 ? 400 : 0);
      if (answers != 1) t.malformed_bad();
    }
  }

 private:
  static constexpr int kMalformed = 6;

  // Sends one of the malformed requests on its own connection; returns how many responses came
  // back before the daemon closed it (0 on no answer within 10 s).
  int malformed(int which) const {
    const std::string host = "Host: 127.0.0.1\r\n";
    const std::string tail = "GET /healthz HTTP/1.1\r\n" + host + "\r\n";
    const std::string cases[kMalformed] = {
        "POST /v1/jobs HTTP/1.1\r\n" + host + "Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n" + tail,
        "GET /healthz HTTP/1.1\r\n" + host + "Content-Length: " + std::to_string(tail.size()) +
            "\r\n\r\n" + tail,
        "POST /v1/jobs HTTP/1.1\r\n" + host + "Content-Length: 2\r\nContent-Length: 40\r\n\r\n{}" + tail,
        "GET /%ff HTTP/1.1\r\n" + host + "Connection: close\r\n\r\n",
        "GET /healthz HTTP/1.1\r\nHost: evil.example\r\n\r\n" + tail,
        "GET /v1/jobs?cursor=c99999999999999999999 HTTP/1.1\r\n" + host + "Connection: close\r\n\r\n",
    };
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port_));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      return 0;
    }
    const std::string& bytes = cases[which];
    ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    ::shutdown(fd, SHUT_WR);
    std::string got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            until - std::chrono::steady_clock::now())
                            .count();
      pollfd p{fd, POLLIN, 0};
      if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) break;
      char buf[4096];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fd);
    int n = 0;
    for (auto at = got.find("HTTP/1.1 "); at != std::string::npos; at = got.find("HTTP/1.1 ", at + 1))
      ++n;
    return n;
  }

  int port_;
  std::mt19937 rng_;
  httplib::Client http_;
};

}  // namespace soak
