// The connection guard's last catch (issue 14, item 1): an exception that escapes httplib's
// request handling (its error hook and logger run outside httplib's own try) is answered 500
// with a log line and the connection closed; it never reaches std::terminate. In-process: a
// GuardedServer serving one end of a socketpair.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "http/connection_guard.hpp"
#include "http/connection_pool.hpp"

namespace lfdem::server {
namespace {

// Serves `request` on a fresh connection and returns what came back.
std::string serve(GuardedServer<httplib::Server>& http, const std::string& request) {
  int fds[2];
  EXPECT_EQ(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
  EXPECT_EQ(send(fds[0], request.data(), request.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(request.size()));
  shutdown(fds[0], SHUT_WR);
  http.serve_socket(fds[1]);
  std::string got;
  char buf[4096];
  for (ssize_t n; (n = recv(fds[0], buf, sizeof buf, 0)) > 0;) got.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  return got;
}

TEST(ConnectionGuard, AnExceptionFromTheErrorHookIsA500AndALogLine) {
  std::vector<std::string> lines;
  GuardSettings s;
  s.log = [&lines](const std::string& line) { lines.push_back(line); };
  GuardedServer<httplib::Server> http(s);
  const httplib::Server::HandlerWithResponse throwing =
      [](const httplib::Request&, httplib::Response&) -> httplib::Server::HandlerResponse {
    throw std::runtime_error("invalid UTF-8 byte at index 1");
  };
  http.set_error_handler(throwing);
  http.set_logger([](const httplib::Request&, const httplib::Response&) {
    throw std::runtime_error("the logger failed");
  });
  ASSERT_GT(http.bind_to_any_port("127.0.0.1"), 0);  // bound: the guard serves while "running"
  const std::string got =
      serve(http, "GET /nothing HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\nGET /again HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_EQ(got.rfind("HTTP/1.1 500 ", 0), 0u) << got;
  EXPECT_NE(got.find("Connection: close"), std::string::npos) << got;
  EXPECT_EQ(got.find("HTTP/1.1 ", 1), std::string::npos) << "one answer, then closed: " << got;
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("invalid UTF-8"), std::string::npos) << lines[0];
}

TEST(ConnectionGuard, AFramingRefusalNeedsNoHandler) {
  GuardedServer<httplib::Server> http(GuardSettings{});
  ASSERT_GT(http.bind_to_any_port("127.0.0.1"), 0);
  const std::string got = serve(http, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n\r\n");
  EXPECT_EQ(got.rfind("HTTP/1.1 400 ", 0), 0u) << got;
  EXPECT_NE(got.find("X-Frame-Options: DENY"), std::string::npos) << got;
}

// Anonymous read-write mappings of a thread stack's size (RLIMIT_STACK, 8 MiB by default) in
// this process: one per live thread, and one per ended thread nobody has joined yet.
int stack_sized_mappings() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  int n = 0;
  while (std::getline(maps, line)) {
    std::istringstream in(line);
    std::string range, perms, offset, dev, inode, name;
    in >> range >> perms >> offset >> dev >> inode >> name;
    if (perms != "rw-p" || !name.empty()) continue;
    const auto dash = range.find('-');
    const unsigned long lo = std::stoul(range.substr(0, dash), nullptr, 16);
    const unsigned long hi = std::stoul(range.substr(dash + 1), nullptr, 16);
    const unsigned long kib = (hi - lo) / 1024;
    if (kib >= 8000 && kib <= 8200) ++n;
  }
  return n;
}

TEST(ConnectionPool, ABurstsThreadsLeaveNoStacksBehindWhenNoRequestFollows) {
  // Threads beyond the base that end for idleness were joined only by the next enqueue: after
  // a burst and no further request, 256 ended threads kept their stacks (29 MB resident).
  const int before = stack_sized_mappings();
  {
    ConnectionPool pool(1, 64, std::chrono::milliseconds(100));
    std::mutex m;
    std::condition_variable cv;
    int running = 0;
    bool release = false;
    for (int i = 0; i < 32; ++i)
      pool.enqueue([&] {
        std::unique_lock<std::mutex> lock(m);
        ++running;
        cv.notify_all();
        cv.wait(lock, [&] { return release; });
      });
    {
      std::unique_lock<std::mutex> lock(m);
      ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(10), [&] { return running == 32; }));
      release = true;
    }
    cv.notify_all();
    const int burst = stack_sized_mappings() - before;
    EXPECT_GE(burst, 16) << "the burst did not run on its own threads";
    // Every thread beyond the base ends after 100 ms idle; no request follows.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    const int left = stack_sized_mappings() - before;
    std::printf("[figure] stack mappings: %d during the burst, %d after\n", burst, left);
    // The base thread, the last one to end (joined by the next enqueue or shutdown) and the
    // few stacks glibc caches for reuse (40 MiB of them) may stay.
    EXPECT_LE(left, 8) << "ended threads were never joined";
  }
}

}  // namespace
}  // namespace lfdem::server
