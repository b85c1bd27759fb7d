// End-to-end tests that walk route_table() (lfdem/server/route_table.hpp), the one list of the
// daemon's routes: with a token every route but /healthz and the dashboard's static files
// answers 401 without it (reads too), each route answers its own method, and the whole API
// works over https with --tls-cert/--tls-key and a self-signed certificate made by `openssl`.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <thread>

#include "harness.hpp"
#include "lfdem/server/route_table.hpp"
#include "raw_socket.hpp"

namespace lfdem::testing {
namespace {

using lfdem::server::Access;
using lfdem::server::route_table;
using nlohmann::json;
using std::chrono::seconds;

// A concrete path for a row's template: {id} and {name} filled in.
std::string concrete(const std::string& path) {
  std::string out = path;
  for (const auto& [param, value] : {std::pair<std::string, std::string>{"{id}", "j-000001"},
                                     {"{name}", "lfdem.js"}}) {
    const auto at = out.find(param);
    if (at != std::string::npos) out.replace(at, param.size(), value);
  }
  return out;
}

int raw_status(int port, const std::string& method, const std::string& path,
               const std::string& auth) {
  RawConn c(port);
  // A body only where the method takes one: a GET with a body is refused before routing
  // (400, RFC 9112 request smuggling, issue 14).
  const bool body = method != "GET" && method != "HEAD";
  c.send_all(method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + auth +
             (body ? "Content-Type: application/json\r\nContent-Length: 2\r\n\r\n{}" : "\r\n"));
  return status_of(c.read_response(seconds(10)));
}

TEST(RoutesE2E, WithATokenEveryRouteButHealthAndStaticFilesNeedsIt) {
  TempDir dir;
  std::ofstream(dir.file("token")) << "r3ad-too\n";
  DaemonProcess d(dir.file("data"), {"--token-file", dir.file("token")});
  ASSERT_TRUE(d.start()) << d.log();
  ASSERT_GT(route_table().size(), 20u);
  for (const auto& row : route_table()) {
    const std::string path = concrete(row.path);
    const int anon = raw_status(d.port(), row.method, path, "");
    const int wrong = raw_status(d.port(), row.method, path, "Authorization: Bearer nope\r\n");
    const int good =
        raw_status(d.port(), row.method, path, "Authorization: Bearer r3ad-too\r\n");
    SCOPED_TRACE(std::string(row.method) + " " + path);
    if (row.access == Access::kToken) {
      EXPECT_EQ(anon, 401);
      EXPECT_EQ(wrong, 401);
    } else {
      EXPECT_NE(anon, 401);
      EXPECT_NE(anon, 0);
    }
    // With the token each row is routed: never 401, and never 405 (its method is its own).
    EXPECT_NE(good, 401);
    EXPECT_NE(good, 405);
    EXPECT_NE(good, 0);
  }
}

std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

TEST(TlsE2E, TheApiWorksOverHttpsWithASelfSignedCertificate) {
  TempDir dir;
  const std::string cert = dir.file("cert.pem"), key = dir.file("key.pem");
  const std::string make_cert =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
      "-addext subjectAltName=IP:127.0.0.1 -keyout " + shell_quote(key) + " -out " +
      shell_quote(cert) + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(make_cert.c_str()), 0) << "openssl could not make a certificate";
  std::ofstream(dir.file("token")) << "tls-token\n";
  const std::string port_file = dir.file("port");
  const std::string log = dir.file("log");
  std::vector<std::string> args = {lfdemd_path(), "--data-dir", dir.file("data"),
                                   "--listen", "127.0.0.1:0", "--port-file", port_file,
                                   "--workers", "1", "--token-file", dir.file("token"),
                                   "--tls-cert", cert, "--tls-key", key};
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) dup2(fd, STDERR_FILENO);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int port = 0;
  for (int i = 0; i < 400 && port == 0; ++i) {
    std::ifstream in(port_file);
    if (!(in >> port)) port = 0;
    if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_GT(port, 0) << "lfdemd did not start";

  httplib::SSLClient tls("127.0.0.1", port);
  tls.set_ca_cert_path(cert.c_str());
  tls.enable_server_certificate_verification(true);
  tls.set_connection_timeout(5, 0);
  tls.set_read_timeout(30, 0);
  const httplib::Headers auth = {{"Authorization", "Bearer tls-token"}};
  auto health = tls.Get("/healthz");
  ASSERT_TRUE(health) << httplib::to_string(health.error());
  EXPECT_EQ(health->status, 200);
  auto submitted = tls.Post("/v1/jobs", auth, small_spec(0.02).dump(), "application/json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string id = json::parse(submitted->body)["id"];
  std::string state;
  for (int i = 0; i < 600 && state != "completed" && state != "failed"; ++i) {
    auto job = tls.Get("/v1/jobs/" + id, auth);
    ASSERT_TRUE(job);
    state = json::parse(job->body).value("state", "");
    if (state != "completed") std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(state, "completed");
  auto result = tls.Get("/v1/jobs/" + id + "/result", auth);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_TRUE(json::parse(result->body)["quantities"].is_object()) << result->body;
  EXPECT_EQ(tls.Get("/v1/jobs/" + id)->status, 401);  // the token still applies

  // Plain http to the https port gets no HTTP answer.
  Http plain(port);
  EXPECT_EQ(plain.get("/healthz").status, 0);

  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

}  // namespace
}  // namespace lfdem::testing
