// End-to-end regression tests of issue 9's HTTP failures, against the real lfdemd on loopback
// with raw sockets where a client library would not send the request: a chunked body past
// --max-body-bytes, non-JSON POST bodies, a foreign Origin, slow headers, a body-less POST,
// wrong methods, the listen backlog, a second daemon on the same port, --allow-remote without a
// token, echoed input, and Idempotency-Key replays with another name or priority.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "raw_socket.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using std::chrono::seconds;

std::string post_head(int port, const std::string& path, const std::string& extra) {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" +
         extra + "\r\n";
}

size_t job_count(Http& http) { return http.get("/v1/jobs").json()["jobs"].size(); }

class HttpLimitsE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = std::make_unique<DaemonProcess>(dir_.file("data"),
                                         std::vector<std::string>{"--read-timeout", "30"});
    ASSERT_TRUE(d_->start()) << d_->log();
    http_ = std::make_unique<Http>(d_->port());
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> d_;
  std::unique_ptr<Http> http_;
};

TEST_F(HttpLimitsE2E, ChunkedBodyIsRefusedBeforeItIsRead) {
  // Before: the 50 MB chunked body was read and parsed whole; --max-body-bytes only saw
  // Content-Length. Now the answer (400: any Transfer-Encoding, RFC 9112 §6.3, issue 14) comes
  // after the headers, before any of the body.
  RawConn c(d_->port());
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(c.send_all(post_head(d_->port(), "/v1/jobs",
                                   "Content-Type: application/json\r\n"
                                   "Transfer-Encoding: chunked\r\n")));
  const std::string r = c.read_response(seconds(10));
  EXPECT_EQ(status_of(r), 400) << r;
  EXPECT_NE(r.find("Transfer-Encoding"), std::string::npos) << r;
  // Sending the 50 MB anyway gets nowhere: the daemon closed the connection.
  const std::string chunk(1 << 20, ' ');
  std::ostringstream frame;
  frame << std::hex << chunk.size() << "\r\n" << chunk << "\r\n";
  bool all_sent = true;
  for (int i = 0; i < 50 && all_sent; ++i) all_sent = c.send_all(frame.str());
  EXPECT_FALSE(all_sent);
  EXPECT_EQ(job_count(*http_), 0u);
}

TEST_F(HttpLimitsE2E, NonJsonPostBodiesAre415) {
  const std::string spec = small_spec(0.02).dump();
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded"}) {
    HttpReply r = http_->post("/v1/jobs", spec, {{"Content-Type", type}});
    EXPECT_EQ(r.status, 415) << type << " " << r.body;
    EXPECT_EQ(r.json()["field"], "Content-Type") << r.body;
    EXPECT_EQ(http_->post("/v1/sweeps", spec, {{"Content-Type", type}}).status, 415) << type;
  }
  EXPECT_EQ(job_count(*http_), 0u);
  HttpReply ok = http_->post("/v1/jobs", spec,
                             {{"Content-Type", "application/json; charset=utf-8"}});
  EXPECT_EQ(ok.status, 202) << ok.body;
}

TEST_F(HttpLimitsE2E, ForeignOriginOnMutatingRoutesIs403) {
  const std::string spec = small_spec(0.02).dump();
  HttpReply bad = http_->post("/v1/jobs", spec, {{"Origin", "http://evil.example"}});
  EXPECT_EQ(bad.status, 403) << bad.body;
  EXPECT_EQ(bad.json()["field"], "Origin");
  EXPECT_EQ(http_->post("/v1/jobs/j-000001/cancel", "", {{"Origin", "null"}}).status, 403);
  EXPECT_EQ(http_->post("/v1/sweeps", "{}", {{"Origin", "http://evil.example"}}).status, 403);
  EXPECT_EQ(job_count(*http_), 0u);
  // The dashboard's own page sends its own origin, which is accepted.
  const std::string self = "http://127.0.0.1:" + std::to_string(d_->port());
  EXPECT_EQ(http_->post("/v1/jobs", spec, {{"Origin", self}}).status, 202);
}

TEST_F(HttpLimitsE2E, SlowHeadersDoNotStarveHealthz) {
  // 16 connections (the default --http-threads) each send one header line a second and never
  // finish; before, they held every request thread and /healthz did not answer.
  std::atomic<bool> stop{false};
  std::vector<std::thread> slow;
  for (int i = 0; i < 16; ++i)
    slow.emplace_back([&, port = d_->port()] {
      RawConn c(port);
      c.send_all("POST /v1/jobs HTTP/1.1\r\n");
      for (int n = 0; !stop && n < 60; ++n) {
        if (!c.send_all("X-Slow-" + std::to_string(n) + ": 1\r\n")) return;
        std::this_thread::sleep_for(milliseconds(500));
      }
    });
  std::this_thread::sleep_for(seconds(1));
  int answered = 0;
  for (int i = 0; i < 5; ++i) {
    RawConn c(d_->port());
    c.send_all("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    if (status_of(c.read_response(seconds(5))) == 200) ++answered;
  }
  stop = true;
  for (auto& t : slow) t.join();
  EXPECT_EQ(answered, 5);
}

TEST_F(HttpLimitsE2E, BodylessPostIsAnsweredAtOnce) {
  // No Content-Length and no body: before, httplib read until --read-timeout (30 s here).
  RawConn c(d_->port());
  ASSERT_TRUE(c.send_all(post_head(d_->port(), "/v1/jobs/j-000009/pause", "")));
  const std::string r = c.read_response(seconds(10));
  EXPECT_EQ(status_of(r), 404) << r;
}

TEST_F(HttpLimitsE2E, WrongMethodIs405WithAllow) {
  struct Case {
    const char* request;
    const char* allow;
  } cases[] = {{"PUT /v1/jobs", "GET, POST"},
               {"DELETE /v1/jobs/j-000001", "GET"},
               {"POST /healthz", "GET"},
               {"GET /v1/jobs/j-000001/cancel", "POST"},
               {"PATCH /v1/sweeps/s-000001/table", "GET"}};
  for (const Case& k : cases) {
    RawConn c(d_->port());
    c.send_all(std::string(k.request) + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n\r\n");
    const std::string r = c.read_response(seconds(10));
    EXPECT_EQ(status_of(r), 405) << k.request << "\n" << r;
    EXPECT_EQ(header_of(r, "Allow"), k.allow) << k.request;
  }
  RawConn c(d_->port());
  c.send_all("PUT /v1/nothing HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(status_of(c.read_response(seconds(10))), 404);
}

TEST_F(HttpLimitsE2E, ListenBacklogIsAboveFive) {
  // For a listening socket, ss reports the accept backlog in Send-Q.
  const std::string cmd =
      "ss -ltnH 'sport = :" + std::to_string(d_->port()) + "' 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[512] = {};
  const bool got = fgets(line, sizeof line, p) != nullptr;
  pclose(p);
  ASSERT_TRUE(got) << "ss (iproute2) printed no listening socket for " << cmd;
  std::istringstream in(line);
  std::string state;
  long recv_q = 0, backlog = 0;
  in >> state >> recv_q >> backlog;
  EXPECT_EQ(state, "LISTEN");
  EXPECT_GT(backlog, 5) << line;
}

TEST_F(HttpLimitsE2E, SecondDaemonOnTheSamePortFailsToBind) {
  DaemonProcess second(dir_.file("other"),
                       {"--listen", "127.0.0.1:" + std::to_string(d_->port())});
  EXPECT_FALSE(second.start());
  EXPECT_NE(second.log().find("cannot bind"), std::string::npos) << second.log();
  EXPECT_EQ(http_->get("/healthz").status, 200);
}

TEST_F(HttpLimitsE2E, EchoedInputIsTruncated) {
  json spec = small_spec(0.02);
  spec[std::string(900 * 1024, 'k')] = 1;  // a 900 KB unknown key
  HttpReply r = http_->post_json("/v1/jobs", spec);
  EXPECT_EQ(r.status, 400) << r.body.substr(0, 300);
  EXPECT_LT(r.body.size(), 4096u);
  EXPECT_NE(r.body.find("more bytes"), std::string::npos) << r.body;
}

TEST_F(HttpLimitsE2E, IdempotencyKeyWithAnotherNameOrPriorityIs409) {
  json spec = small_spec(0.02);
  spec["name"] = "first";
  spec["priority"] = 1;
  const std::vector<std::pair<std::string, std::string>> key = {{"Idempotency-Key", "k-1"}};
  ASSERT_EQ(http_->post("/v1/jobs", spec.dump(), key).status, 202);
  EXPECT_EQ(http_->post("/v1/jobs", spec.dump(), key).status, 200);  // same request: replay
  json renamed = spec;
  renamed["name"] = "second";
  HttpReply a = http_->post("/v1/jobs", renamed.dump(), key);
  EXPECT_EQ(a.status, 409) << a.body;
  EXPECT_EQ(a.json()["field"], "Idempotency-Key");
  json reprioritised = spec;
  reprioritised["priority"] = 5;
  EXPECT_EQ(http_->post("/v1/jobs", reprioritised.dump(), key).status, 409);
  EXPECT_EQ(job_count(*http_), 1u);
  // Sweeps: the same key with another name is a 409 too.
  json sweep{{"name", "s-one"},
             {"base", small_spec(0.02)},
             {"axes", {{"control.stress", json::array({1, 2})}}}};
  const std::vector<std::pair<std::string, std::string>> skey = {{"Idempotency-Key", "s-1"}};
  ASSERT_EQ(http_->post("/v1/sweeps", sweep.dump(), skey).status, 202);
  sweep["name"] = "s-two";
  EXPECT_EQ(http_->post("/v1/sweeps", sweep.dump(), skey).status, 409);
  sweep["name"] = "s-one";
  sweep["base"]["priority"] = 3;
  EXPECT_EQ(http_->post("/v1/sweeps", sweep.dump(), skey).status, 409);
}

TEST(AllowRemoteE2E, WithoutATokenIsRefused) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--listen", "0.0.0.0:0", "--allow-remote"});
  EXPECT_FALSE(d.start());
  EXPECT_NE(d.log().find("--allow-remote needs --token-file"), std::string::npos) << d.log();
}

}  // namespace
}  // namespace lfdem::testing
