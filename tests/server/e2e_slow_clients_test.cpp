// End-to-end regression tests of issue 9 item 4's slow clients, against the real lfdemd on
// loopback with raw sockets: the header-read deadline (--header-timeout) on a fresh and on a
// keep-alive connection, the limit of connections per client address
// (--max-connections-per-client, with 127.0.0.2 as a second client), the same two over https
// (a trickled TLS handshake; a refused connection closed without a handshake), and what the
// deadline must leave alone: keep-alive clients that send promptly, and event streams.
#include <algorithm>
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "raw_socket.hpp"

namespace lfdem::testing {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

const std::string kHealthz = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";

// A self-signed certificate for 127.0.0.1 as dir/cert.pem and dir/key.pem.
bool make_certificate(const TempDir& dir) {
  const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
                          "-addext subjectAltName=IP:127.0.0.1 -keyout '" + dir.file("key.pem") +
                          "' -out '" + dir.file("cert.pem") + "' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

std::vector<std::string> tls_args(const TempDir& dir, std::vector<std::string> more) {
  more.insert(more.end(), {"--tls-cert", dir.file("cert.pem"), "--tls-key", dir.file("key.pem")});
  return more;
}

TEST(SlowClientsE2E, TricklingHeadersAreCutAtTheDeadlineAndHealthzStaysUp) {
  // The case: 16 connections each sending one header line every 4 s. The pool is held
  // at 16 threads, so before the deadline they held every thread for as long as they trickled
  // and /healthz was not answered at all.
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--header-timeout", "2", "--http-threads", "16",
                                     "--max-connections", "16", "--read-timeout", "30"});
  ASSERT_TRUE(d.start()) << d.log();
  constexpr int kSlow = 16;
  std::vector<double> closed_after(kSlow, -1);
  std::vector<std::string> replies(kSlow);
  std::vector<std::thread> slow;
  for (int i = 0; i < kSlow; ++i)
    slow.emplace_back([&, i] {
      RawConn c(d.port());
      const auto t0 = Clock::now();
      if (!c.send_all("POST /v1/jobs HTTP/1.1\r\n")) return;
      for (int line = 0; line < 5; ++line) {  // ~20 s at most
        if (c.closed_within(seconds(4), &replies[i])) {
          closed_after[i] = seconds_since(t0);
          return;
        }
        if (!c.send_all("X-Slow-" + std::to_string(line) + ": 1\r\n")) {
          closed_after[i] = seconds_since(t0);
          return;
        }
      }
    });
  std::this_thread::sleep_for(milliseconds(300));
  std::vector<double> healthz;
  const auto poll_until = Clock::now() + seconds(6);
  while (Clock::now() < poll_until) {
    RawConn c(d.port());
    const auto t0 = Clock::now();
    c.send_all(kHealthz);
    const bool ok = status_of(c.read_response(seconds(8))) == 200;
    healthz.push_back(ok ? seconds_since(t0) : 1e9);
    std::this_thread::sleep_for(milliseconds(250));
  }
  for (auto& t : slow) t.join();
  for (int i = 0; i < kSlow; ++i) {
    EXPECT_GE(closed_after[i], 1.5) << "connection " << i;
    EXPECT_LE(closed_after[i], 3.5) << "connection " << i << " (-1: never closed)";
    EXPECT_EQ(status_of(replies[i]), 408) << replies[i];
  }
  ASSERT_GE(healthz.size(), 5u);
  for (double t : healthz) EXPECT_LT(t, 2.5) << "a /healthz took " << t << " s (1e9: no answer)";
}

TEST(SlowClientsE2E, SecondRequestOnAKeepAliveConnectionHasItsOwnDeadline) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--header-timeout", "2", "--read-timeout", "30"});
  ASSERT_TRUE(d.start()) << d.log();
  RawConn c(d.port());
  ASSERT_TRUE(c.send_all(kHealthz));
  const std::string first = c.read_response(seconds(5));
  ASSERT_EQ(status_of(first), 200) << first;
  ASSERT_NE(header_of(first, "Connection"), "close") << first;
  // The second request starts promptly and then trickles, one line every 0.5 s, well inside
  // --read-timeout: before, it kept the connection (and a thread) for as long as it went on.
  const auto t0 = Clock::now();
  ASSERT_TRUE(c.send_all("GET /healthz HTTP/1.1\r\n"));
  std::string reply;
  double closed_after = -1;
  for (int line = 0; line < 16 && closed_after < 0; ++line) {
    if (c.closed_within(milliseconds(500), &reply) ||
        !c.send_all("X-Slow-" + std::to_string(line) + ": 1\r\n"))
      closed_after = seconds_since(t0);
  }
  EXPECT_GE(closed_after, 1.5) << "-1: never closed";
  EXPECT_LE(closed_after, 3.5);
  EXPECT_EQ(status_of(reply), 408) << reply;
  EXPECT_EQ(Http(d.port()).get("/healthz").status, 200);
}

TEST(SlowClientsE2E, PromptKeepAliveRequestsOutlastTheDeadline) {
  // Each request gets the deadline afresh from the end of the previous response: a client
  // sending ten requests over ~4 s on one connection, with --header-timeout 1, is served.
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--header-timeout", "1"});
  ASSERT_TRUE(d.start()) << d.log();
  RawConn c(d.port());
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(c.send_all(kHealthz)) << "request " << i;
    const std::string r = c.read_response(seconds(5));
    ASSERT_EQ(status_of(r), 200) << "request " << i << ": " << r;
    std::this_thread::sleep_for(milliseconds(400));
  }
}

TEST(SlowClientsE2E, ConnectionsPastThePerClientLimitAreRefused) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--max-connections-per-client", "4", "--read-timeout", "30"});
  ASSERT_TRUE(d.start()) << d.log();
  // Five connections from 127.0.0.1, each in the middle of its request line. A slot is taken
  // when a request thread picks the connection up, and under load the threads need not pick
  // them up in the order they were opened: so exactly one of the five (not necessarily the
  // last) is refused, with a 503 and Retry-After, and closed at once.
  std::vector<std::unique_ptr<RawConn>> conns;
  for (int i = 0; i < 5; ++i) {
    conns.push_back(std::make_unique<RawConn>(d.port()));
    ASSERT_TRUE(conns.back()->ok());
    ASSERT_TRUE(conns.back()->send_all("GET /healthz HTTP/1.1\r\n"));
    if (i == 3) std::this_thread::sleep_for(milliseconds(300));
  }
  const auto t0 = Clock::now();
  std::vector<int> refused;
  std::string got;
  while (refused.empty() && seconds_since(t0) < 3.0)
    for (int i = 0; i < 5; ++i)
      if (conns[i]->closed_within(milliseconds(20), &got)) refused.push_back(i);
  for (int i = 0; i < 5; ++i)  // any other one closing as well is a fault
    if (std::find(refused.begin(), refused.end(), i) == refused.end() &&
        conns[i]->closed_within(milliseconds(100)))
      refused.push_back(i);
  ASSERT_EQ(refused.size(), 1u) << "connections closed: " << refused.size();
  EXPECT_LT(seconds_since(t0), 1.5);
  EXPECT_EQ(status_of(got), 503) << got;
  EXPECT_EQ(header_of(got, "Retry-After"), "1") << got;
  EXPECT_NE(got.find("--max-connections-per-client"), std::string::npos) << got;
  std::vector<std::unique_ptr<RawConn>> held;
  for (int i = 0; i < 5; ++i)
    if (i != refused[0]) held.push_back(std::move(conns[i]));
  // Another address is served meanwhile.
  {
    RawConn other(d.port(), "127.0.0.2");
    ASSERT_TRUE(other.ok()) << "cannot connect from 127.0.0.2";
    ASSERT_TRUE(other.send_all(kHealthz));
    EXPECT_EQ(status_of(other.read_response(seconds(5))), 200);
  }
  // One held connection finishes its request and closes: its slot is free again.
  ASSERT_TRUE(held[0]->send_all("Host: 127.0.0.1\r\nConnection: close\r\n\r\n"));
  EXPECT_EQ(status_of(held[0]->read_response(seconds(5))), 200);
  EXPECT_TRUE(held[0]->closed_within(seconds(2)));
  int status = 0;
  for (int attempt = 0; attempt < 20 && status != 200; ++attempt) {
    RawConn again(d.port());
    again.send_all(kHealthz);
    status = status_of(again.read_response(seconds(5)));
    if (status != 200) std::this_thread::sleep_for(milliseconds(50));
  }
  EXPECT_EQ(status, 200) << "the slot of a closed connection was not given back";
}

TEST(SlowClientsE2E, EventStreamsOutliveTheHeaderDeadline) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--header-timeout", "1", "--workers", "1"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, small_spec(5.0, 10.0, 60, 21));
  ASSERT_FALSE(id.empty());
  RawConn c(d.port());
  ASSERT_TRUE(c.send_all("GET /v1/jobs/" + id + "/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
  // Three times the deadline later the stream is still open and still carrying events.
  std::string got;
  EXPECT_FALSE(c.closed_within(seconds(3), &got)) << got;
  EXPECT_EQ(status_of(got), 200) << got;
  const auto before = got.size();
  EXPECT_FALSE(c.closed_within(seconds(1), &got));
  EXPECT_GT(got.size(), before) << "no event in the last second";
  EXPECT_NE(got.find("event: progress"), std::string::npos) << got;
  EXPECT_EQ(http.post("/v1/jobs/" + id + "/cancel", "").status, 200);
}

TEST(SlowClientsE2E, StopDoesNotWaitForTricklingHeaders) {
  // SIGTERM stops lfdemd once its workers have checkpointed; a connection still sending its
  // headers is closed then, not served to the end of its deadline (20 s here).
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--header-timeout", "20", "--read-timeout", "30"});
  ASSERT_TRUE(d.start()) << d.log();
  std::atomic<bool> done{false};
  std::thread slow([&, port = d.port()] {
    RawConn c(port);
    c.send_all("GET /healthz HTTP/1.1\r\n");
    for (int line = 0; !done && line < 60; ++line) {
      if (!c.send_all("X-Slow-" + std::to_string(line) + ": 1\r\n")) return;
      std::this_thread::sleep_for(milliseconds(500));
    }
  });
  std::this_thread::sleep_for(seconds(1));
  const auto t0 = Clock::now();
  const int status = d.signal_and_wait(SIGTERM);
  const double took = seconds_since(t0);
  done = true;
  slow.join();
  EXPECT_EQ(status, 0) << d.log();
  EXPECT_LT(took, 3.0);
}

TEST(SlowClientsE2E, TlsHandshakeTricklingIsCutAtTheDeadline) {
  TempDir dir;
  ASSERT_TRUE(make_certificate(dir)) << "openssl could not make a certificate";
  DaemonProcess d(dir.file("data"),
                  tls_args(dir, {"--header-timeout", "2", "--read-timeout", "30"}));
  ASSERT_TRUE(d.start()) << d.log();
  // A TLS record header announcing a 512-byte handshake message, then one byte a second: each
  // wait is far inside --read-timeout, and before, the handshake waited as long as it went on.
  const std::string bytes("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\x00\x00\x00", 14);
  RawConn c(d.port());
  const auto t0 = Clock::now();
  double closed_after = -1;
  for (size_t i = 0; i < bytes.size() && closed_after < 0; ++i)
    if (!c.send_all(bytes.substr(i, 1)) || c.closed_within(seconds(1)))
      closed_after = seconds_since(t0);
  EXPECT_GE(closed_after, 1.5) << "-1: never closed";
  EXPECT_LE(closed_after, 3.5);
  // An https client sending prompt requests on one connection is served past the deadline.
  httplib::SSLClient tls("127.0.0.1", d.port());
  tls.set_ca_cert_path(dir.file("cert.pem").c_str());
  tls.enable_server_certificate_verification(true);
  tls.set_keep_alive(true);
  for (int i = 0; i < 8; ++i) {
    auto r = tls.Get("/healthz");
    ASSERT_TRUE(r) << "request " << i << ": " << httplib::to_string(r.error());
    EXPECT_EQ(r->status, 200);
    std::this_thread::sleep_for(milliseconds(400));
  }
}

TEST(SlowClientsE2E, TlsConnectionsPastThePerClientLimitAreClosedAtOnce) {
  TempDir dir;
  ASSERT_TRUE(make_certificate(dir)) << "openssl could not make a certificate";
  DaemonProcess d(dir.file("data"),
                  tls_args(dir, {"--max-connections-per-client", "2", "--header-timeout", "20",
                                 "--read-timeout", "30"}));
  ASSERT_TRUE(d.start()) << d.log();
  RawConn a(d.port()), b(d.port());  // two handshakes not begun hold the address's slots
  ASSERT_TRUE(a.ok() && b.ok());
  std::this_thread::sleep_for(milliseconds(300));
  RawConn extra(d.port());
  std::string got;
  EXPECT_TRUE(extra.closed_within(seconds(2), &got)) << "the third connection was kept open";
  EXPECT_TRUE(got.empty()) << "no handshake, no reply";
  // Another address is admitted: its connection waits for a handshake instead of being closed.
  RawConn other(d.port(), "127.0.0.2");
  ASSERT_TRUE(other.ok()) << "cannot connect from 127.0.0.2";
  EXPECT_FALSE(other.closed_within(seconds(1)));
  // A slot given back (one holder leaves) admits an https client from the first address.
  a.close();
  std::this_thread::sleep_for(milliseconds(200));
  httplib::SSLClient tls("127.0.0.1", d.port());
  tls.enable_server_certificate_verification(false);
  auto r = tls.Get("/healthz");
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200);
}

}  // namespace
}  // namespace lfdem::testing
