// Issue 14, items 1-4, against a real lfdemd on loopback with raw sockets: an undecodable path
// does not abort the process; request framing per RFC 9112 §6.3 and §11.2 (one response, then
// the connection closed, for every head that could frame two requests); the header block's
// bounds; the Host names the daemon serves (DNS rebinding); pipelining that is well framed
// still works.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <thread>
#include <string>
#include <vector>

#include "harness.hpp"
#include "raw_socket.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using std::chrono::seconds;

const std::string kHost = "Host: 127.0.0.1\r\n";
const std::string kHealthz = "GET /healthz HTTP/1.1\r\n" + kHost + "\r\n";

// How many responses a raw byte stream holds (status lines at a response's start).
int responses_in(const std::string& got) {
  int n = 0;
  for (std::size_t at = got.find("HTTP/1.1 "); at != std::string::npos;
       at = got.find("HTTP/1.1 ", at + 1))
    if (at == 0 || got.compare(at - 4, 4, "\r\n\r\n") == 0 || got[at - 1] == '}') ++n;
  return n;
}

// Sends `bytes` on a fresh connection, ends its sending side, and returns all that comes back
// until the daemon closes (empty if it does not close within 10 s).
std::string exchange(int port, const std::string& bytes, bool* closed = nullptr) {
  RawConn c(port);
  EXPECT_TRUE(c.ok());
  c.send_all(bytes);
  std::string got;
  const bool end = c.closed_within(seconds(10), &got);
  if (closed) *closed = end;
  return got;
}

class HttpFramingE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(d_->start()) << d_->log();
    http_ = std::make_unique<Http>(d_->port());
  }
  bool alive() { return http_->get("/healthz").status == 200; }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> d_;
  std::unique_ptr<Http> http_;
};

TEST_F(HttpFramingE2E, UndecodablePathsAreAnsweredNotAnAbort) {
  // Before: the 404/405 problem put the byte 0xff into JSON, nlohmann threw "invalid UTF-8"
  // outside httplib's try, and the process aborted.
  for (const char* request : {"GET /%ff HTTP/1.1\r\n", "PUT /v1/jobs/%ff HTTP/1.1\r\n",
                              "GET /v1/sweeps/%ff HTTP/1.1\r\n", "GET /v1/jobs/%c3%28 HTTP/1.1\r\n"}) {
    RawConn c(d_->port());
    ASSERT_TRUE(c.send_all(std::string(request) + kHost + "Content-Length: 0\r\n\r\n"));
    const std::string r = c.read_response(seconds(10));
    const int status = status_of(r);
    EXPECT_TRUE(status == 404 || status == 405) << request << r;
    const std::string body = r.substr(r.find("\r\n\r\n") + 4);
    EXPECT_FALSE(json::parse(body, nullptr, false).is_discarded()) << body;
  }
  EXPECT_TRUE(alive()) << d_->log();
  EXPECT_EQ(d_->log().find("terminate"), std::string::npos) << d_->log();
}

struct Framing {
  const char* name;
  std::string bytes;
  int status;
};

// Each of these could be read as two requests by one parser and one by another (a proxy in
// front and lfdemd behind): each must get exactly one response, and the connection closed.
std::vector<Framing> bad_framings() {
  const std::string post = "POST /v1/jobs HTTP/1.1\r\n" + kHost + "Content-Type: application/json\r\n";
  const std::string smuggled = "GET /v1/jobs HTTP/1.1\r\n" + kHost + "\r\n";
  const std::string chunk0 = "0\r\n\r\n";
  return {
      {"(a) Transfer-Encoding: chunked, then a pipelined request",
       post + "Transfer-Encoding: chunked\r\n\r\n" + chunk0 + kHealthz, 400},
      {"(b) GET with a Content-Length and a request as its body",
       "GET /healthz HTTP/1.1\r\n" + kHost + "Content-Length: " + std::to_string(smuggled.size()) +
           "\r\n\r\n" + smuggled,
       400},
      {"(c) two different Content-Length values",
       post + "Content-Length: 2\r\nContent-Length: " + std::to_string(2 + kHealthz.size()) +
           "\r\n\r\n{}" + kHealthz,
       400},
      {"(c) two equal Content-Length values", post + "Content-Length: 2\r\nContent-Length: 2\r\n\r\n{}", 400},
      {"(c) a Content-Length list", post + "Content-Length: 2, 2\r\n\r\n{}", 400},
      {"(d) white space before the colon",
       post + "Transfer-Encoding : chunked\r\n\r\n" + chunk0 + kHealthz, 400},
      {"(d) obs-folded Transfer-Encoding",
       post + "X-Padding: a\r\n Transfer-Encoding: chunked\r\n\r\n" + chunk0 + kHealthz, 400},
      {"CL.TE", post + "Content-Length: 6\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\nG" + kHealthz, 400},
      {"TE.CL", post + "Transfer-Encoding: chunked\r\nContent-Length: 3\r\n\r\n8\r\nSMUGGLED\r\n0\r\n\r\n", 400},
      {"TE.TE (two codings)",
       post + "Transfer-Encoding: chunked\r\nTransfer-encoding: identity\r\n\r\n" + chunk0, 400},
      {"TE.TE (obfuscated)", post + "Transfer-Encoding: xchunked\r\n\r\n" + chunk0, 400},
      {"TE.TE (tab before the value)", post + "Transfer-Encoding:\tchunked\r\n\r\n" + chunk0, 400},
      {"CL.0 (a HEAD body)",
       "HEAD / HTTP/1.1\r\n" + kHost + "Content-Length: " + std::to_string(smuggled.size()) +
           "\r\n\r\n" + smuggled,
       400},
      {"a signed Content-Length", post + "Content-Length: +2\r\n\r\n{}", 400},
      {"a negative Content-Length", post + "Content-Length: -1\r\n\r\n{}", 400},
      {"a Content-Length beyond 64 bits", post + "Content-Length: 99999999999999999999999\r\n\r\n", 400},
      {"a body beyond --max-body-bytes", post + "Content-Length: 2000000000\r\n\r\n{}", 413},
      {"bare LF line ends", "GET /healthz HTTP/1.1\nHost: 127.0.0.1\n\n" + kHealthz, 400},
      {"a bare CR", "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\rX: y\r\n\r\n" + kHealthz, 400},
      {"a header line without a colon", "GET /healthz HTTP/1.1\r\n" + kHost + "oops\r\n\r\n" + kHealthz, 400},
      {"two Hosts", "GET /healthz HTTP/1.1\r\n" + kHost + kHost + "\r\n" + kHealthz, 400},
      {"no Host in HTTP/1.1", "GET /healthz HTTP/1.1\r\n\r\n" + kHealthz, 400},
      {"two spaces in the request line", "GET  /healthz HTTP/1.1\r\n" + kHost + "\r\n" + kHealthz, 400},
      {"an unknown version", "GET /healthz HTTP/1.2\r\n" + kHost + "\r\n" + kHealthz, 505},
      {"an unknown method", "BREW /healthz HTTP/1.1\r\n" + kHost + "\r\n" + kHealthz, 501},
      {"101 header fields",
       [] {
         std::string s = "GET /healthz HTTP/1.1\r\n" + kHost;
         for (int i = 0; i < 100; ++i) s += "X-" + std::to_string(i) + ": 1\r\n";
         return s + "\r\n" + kHealthz;
       }(),
       431},
      {"a header block over 64 KiB",
       "GET /healthz HTTP/1.1\r\n" + kHost + "X-Big: " + std::string(70 * 1024, 'a') + "\r\n\r\n" +
           kHealthz,
       431},
      {"a request line over 8 KiB",
       "GET /" + std::string(9000, 'a') + " HTTP/1.1\r\n" + kHost + "\r\n" + kHealthz, 414},
  };
}

TEST_F(HttpFramingE2E, EveryAmbiguousFramingGetsOneResponseAndTheConnectionClosed) {
  for (const Framing& f : bad_framings()) {
    bool closed = false;
    const std::string got = exchange(d_->port(), f.bytes, &closed);
    EXPECT_TRUE(closed) << f.name;
    EXPECT_EQ(status_of(got), f.status) << f.name << "\n" << got;
    EXPECT_EQ(responses_in(got), 1) << f.name << "\n" << got;
    EXPECT_NE(header_of(got, "Connection"), "") << f.name;
  }
  EXPECT_TRUE(alive());
  // Nothing smuggled ran: no job was made by any of the bodies.
  EXPECT_EQ(http_->get("/v1/jobs").json()["jobs"].size(), 0u);
}

TEST_F(HttpFramingE2E, WellFramedPipeliningStillWorks) {
  // Two pipelined GETs, and a POST whose body httplib reads (and the route ignores) followed by
  // a GET: one response each, in order; the connection stays usable.
  const std::string pause_body = kHealthz;  // a request as a body that is read, never run
  const std::string bytes =
      kHealthz + kHealthz + "POST /v1/jobs/j-000009/pause HTTP/1.1\r\n" + kHost +
      "Content-Type: application/json\r\nContent-Length: " + std::to_string(pause_body.size()) +
      "\r\n\r\n" + pause_body + "GET /healthz HTTP/1.1\r\n" + kHost + "Connection: close\r\n\r\n";
  const std::string got = exchange(d_->port(), bytes);
  EXPECT_EQ(responses_in(got), 4) << got;
  EXPECT_EQ(got.rfind("HTTP/1.1 200"), got.rfind("HTTP/1.1 ")) << got;  // the last, healthz
}

TEST(RequestThreadsE2E, ThreadsBeyondHttpThreadsEndOnceIdle) {
  // Before: threads grew to one per concurrent connection and never ended (65 after 200
  // clients). Now those beyond --http-threads end after ConnectionPool::kIdleExit (5 s) idle.
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--http-threads", "4", "--max-watchers", "2", "--max-connections", "128",
                                     "--max-connections-per-client", "128"});
  ASSERT_TRUE(d.start()) << d.log();
  auto threads = [&d] {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator("/proc/" + std::to_string(d.pid()) + "/task")) {
      (void)e;
      ++n;
    }
    return n;
  };
  auto poll_until = [](const std::function<bool()>& pred) {
    for (int i = 0; i < 300 && !pred(); ++i) std::this_thread::sleep_for(milliseconds(100));
    return pred();
  };
  const int start = threads();
  {
    std::vector<std::unique_ptr<RawConn>> held;
    for (int i = 0; i < 60; ++i) {
      held.push_back(std::make_unique<RawConn>(d.port()));
      ASSERT_TRUE(held.back()->send_all("GET /healthz HTTP/1.1\r\n"));  // a head half sent
    }
    EXPECT_TRUE(poll_until([&] { return threads() >= start + 50; })) << threads() << " from " << start;
  }
  EXPECT_TRUE(poll_until([&] { return threads() <= start + std::max(1, start / 10); }))
      << threads() << " threads, " << start << " at the start";
  Http http(d.port());
  EXPECT_EQ(http.get("/healthz").status, 200);
}

TEST_F(HttpFramingE2E, EndlessHeaderLinesAre431AndCostNoMemory) {
  // Before: 8 KB header lines for 8 s were read whole (343 MB), RSS grew by 500 MB.
  auto rss_kb = [this] {
    std::ifstream status("/proc/" + std::to_string(d_->pid()) + "/status");
    std::string line;
    while (std::getline(status, line))
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    return 0L;
  };
  const long before = rss_kb();
  std::vector<std::unique_ptr<RawConn>> conns;
  std::string got;
  for (int k = 0; k < 6; ++k) {
    conns.push_back(std::make_unique<RawConn>(d_->port()));
    RawConn& c = *conns.back();
    ASSERT_TRUE(c.send_all("GET /healthz HTTP/1.1\r\n" + kHost));
    const std::string line = "X-Flood: " + std::string(8 * 1024, 'a') + "\r\n";
    std::size_t sent = 0;
    while (sent < (64u << 20) && c.send_all(line)) sent += line.size();
    EXPECT_LT(sent, 64u << 20) << "the daemon kept reading";
    got.clear();
    c.closed_within(seconds(5), &got);
  }
  EXPECT_EQ(status_of(got), 431) << got;
  EXPECT_LT(rss_kb() - before, 32 * 1024) << "RSS grew from " << before << " kB";
  EXPECT_TRUE(alive());
}

TEST_F(HttpFramingE2E, ForeignHostNamesAre421OnEveryRoute) {
  const std::string port = std::to_string(d_->port());
  const std::string spec = small_spec(0.02).dump();
  struct Case {
    std::string request;
  } cases[] = {
      {"GET /healthz HTTP/1.1\r\nHost: evil.example:" + port + "\r\n\r\n"},
      {"GET / HTTP/1.1\r\nHost: evil.example:" + port + "\r\n\r\n"},
      {"GET /v1/jobs HTTP/1.1\r\nHost: evil.example\r\n\r\n"},
      {"GET /ui/lfdem.js HTTP/1.1\r\nHost: 127.0.0.1.evil.example\r\n\r\n"},
      {"POST /v1/jobs HTTP/1.1\r\nHost: evil.example:" + port + "\r\nOrigin: http://evil.example:" +
       port + "\r\nContent-Type: application/json\r\nContent-Length: " +
       std::to_string(spec.size()) + "\r\n\r\n" + spec},
  };
  for (const Case& k : cases) {
    const std::string got = exchange(d_->port(), k.request);
    EXPECT_EQ(status_of(got), 421) << k.request << "\n" << got;
  }
  EXPECT_EQ(http_->get("/v1/jobs").json()["jobs"].size(), 0u);
  for (const std::string& host : std::vector<std::string>{"127.0.0.1:" + port, "localhost:" + port, "LOCALHOST", "[::1]:" + port,
                                 "127.1.2.3"}) {
    const std::string got =
        exchange(d_->port(), "GET /healthz HTTP/1.1\r\nHost: " + host + "\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(status_of(got), 200) << host << "\n" << got;
  }
}

TEST(AllowedHostE2E, AllowedHostAddsANameAndOnlyThatName) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--allowed-host", "lab.example", "--allowed-host", "10.1.2.3"});
  ASSERT_TRUE(d.start()) << d.log();
  for (const char* host : {"lab.example", "LAB.example:8080", "10.1.2.3:1", "127.0.0.1"}) {
    const std::string got = exchange(
        d.port(), std::string("GET /healthz HTTP/1.1\r\nHost: ") + host + "\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(status_of(got), 200) << host << "\n" << got;
  }
  for (const char* host : {"lab.example.evil", "other.example", "10.1.2.4"}) {
    const std::string got = exchange(
        d.port(), std::string("GET /healthz HTTP/1.1\r\nHost: ") + host + "\r\n\r\n");
    EXPECT_EQ(status_of(got), 421) << host << "\n" << got;
  }
}

TEST_F(HttpFramingE2E, OutOfRangeQueryNumbersAre400NamingTheParameter) {
  // Before: cursor=c99999999999999999999 reached std::stoll, which threw: a 500.
  for (const auto& [query, field] : std::vector<std::pair<std::string, std::string>>{
           {"cursor=c99999999999999999999", "cursor"},
           {"cursor=c-1", "cursor"},
           {"limit=99999999999999999999", "limit"},
           {"limit=1e999", "limit"}}) {
    const HttpReply r = http_->get("/v1/jobs?" + query);
    EXPECT_EQ(r.status, 400) << query << " " << r.body;
    EXPECT_EQ(r.json().value("field", ""), field) << query << " " << r.body;
  }
}

TEST_F(HttpFramingE2E, OneRangeIs206AndTheRestAre416) {
  // Before: every Range got 200 (a range past the end with a Content-Length of 2^64 - 10^8),
  // and several ranges a malformed multipart body.
  const HttpReply sub = http_->post_json("/v1/jobs", small_spec(0.02));
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string id = sub.json()["id"];
  const json job = wait_for_job(*http_, id, is_terminal, seconds(60));
  ASSERT_EQ(job["state"], "completed") << job.dump();
  const std::string path = "/v1/jobs/" + id + "/files/results.h5";
  const HttpReply whole = http_->get(path);
  ASSERT_EQ(whole.status, 200);
  ASSERT_GT(whole.body.size(), 100u);
  const std::string size = std::to_string(whole.body.size());
  auto ranged = [&](const std::string& range) {
    RawConn c(d_->port());
    c.send_all("GET " + path + " HTTP/1.1\r\n" + kHost + "Range: " + range + "\r\n\r\n");
    return c.read_response(seconds(10));
  };
  const std::string first = ranged("bytes=0-9");
  EXPECT_EQ(status_of(first), 206) << first;
  EXPECT_EQ(header_of(first, "Content-Range"), "bytes 0-9/" + size);
  EXPECT_EQ(first.substr(first.find("\r\n\r\n") + 4), whole.body.substr(0, 10));
  const std::string tail = ranged("bytes=-7");
  EXPECT_EQ(status_of(tail), 206) << tail;
  EXPECT_EQ(tail.substr(tail.find("\r\n\r\n") + 4), whole.body.substr(whole.body.size() - 7));
  for (const std::string& range : std::vector<std::string>{"bytes=" + size + "-", "bytes=0-1,5-6", "bytes=-0"}) {
    const std::string r = ranged(range);
    EXPECT_EQ(status_of(r), 416) << range << "\n" << r;
    EXPECT_EQ(header_of(r, "Content-Range"), "bytes */" + size) << range;
  }
  EXPECT_EQ(status_of(ranged("bytes=abc")), 416);
}

TEST_F(HttpFramingE2E, EveryReplyForbidsFramingAndForeignScripts) {
  for (const char* path : {"/", "/healthz", "/nothing"}) {
    const std::string got = exchange(
        d_->port(), std::string("GET ") + path + " HTTP/1.1\r\n" + kHost + "Connection: close\r\n\r\n");
    EXPECT_EQ(header_of(got, "X-Frame-Options"), "DENY") << path;
    const std::string csp = header_of(got, "Content-Security-Policy");
    EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << path << " " << csp;
    EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << path << " " << csp;
  }
  // The dashboard runs no inline script (the policy would block it).
  const std::string index = exchange(d_->port(), "GET / HTTP/1.1\r\n" + kHost + "Connection: close\r\n\r\n");
  EXPECT_EQ(index.find("<script>"), std::string::npos);
}

}  // namespace
}  // namespace lfdem::testing
