// The connection guard's last catch (issue 14, item 1): an exception that escapes httplib's
// request handling (its error hook and logger run outside httplib's own try) is answered 500
// with a log line and the connection closed; it never reaches std::terminate. In-process: a
// GuardedServer serving one end of a socketpair.
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "http/connection_guard.hpp"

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

}  // namespace
}  // namespace lfdem::server
