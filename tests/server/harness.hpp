// End-to-end test harness: runs the real lfdemd binary as a child process on a free loopback
// port with a temporary data directory, and talks to it over HTTP. Also runs the engine
// in-process on the same spec, for the "same numbers" checks. Used by tests/server and
// tests/client. Not thread-safe except where noted (Http may be used from one thread each).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace httplib {
class Client;
}

namespace lfdem::testing {

// A fresh directory under $TMPDIR, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct HttpReply {
  int status = 0;  // 0: no answer
  std::string body;
  std::string content_type;
  std::string location;
  bool replayed = false;  // Idempotent-Replayed: true
  nlohmann::json json() const { return nlohmann::json::parse(body, nullptr, false); }
};

class Http {
 public:
  explicit Http(int port, std::string token = {});
  ~Http();
  HttpReply get(const std::string& path);
  HttpReply post(const std::string& path, const std::string& body,
                 const std::vector<std::pair<std::string, std::string>>& headers = {});
  HttpReply post_json(const std::string& path, const nlohmann::json& body) {
    return post(path, body.dump());
  }

 private:
  std::string token_;
  std::unique_ptr<httplib::Client> cli_;
};

class DaemonProcess {
 public:
  // Does not start anything yet. Unless extra_args say otherwise, the daemon runs with
  // --workers 1 --progress-interval 0.05.
  DaemonProcess(std::string data_dir, std::vector<std::string> extra_args = {});
  ~DaemonProcess();  // SIGKILLs a daemon still running
  // Starts lfdemd and waits until /healthz answers (with --tls-cert: until the port file is
  // written, after listen); false on failure (see log()).
  bool start();
  // Sends sig; for SIGTERM/SIGINT waits for the exit and returns its status (-1 on timeout).
  int signal_and_wait(int sig, std::chrono::seconds timeout = std::chrono::seconds(30));
  void kill9();
  bool running() const { return pid_ > 0; }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::string log() const;  // the daemon's stderr so far (all runs on this data dir)
  const std::string& data_dir() const { return data_dir_; }

 private:
  std::string data_dir_;
  std::vector<std::string> extra_;
  pid_t pid_ = -1;
  int port_ = 0;
};

// A small generated run: N particles, phi 0.5, delta 1.4, zeta 0.5.
nlohmann::json small_spec(double strain, double checkpoint_every = 1.0, int particles = 60,
                          int seed = 3);

// Runs the engine in-process on the spec (uninterrupted) and returns its rows as
// {strain, eta_r, N1, N2, ...} in sample_columns() order.
std::vector<std::vector<double>> run_engine_directly(const nlohmann::json& spec);
std::vector<std::string> engine_columns();

// Polls until pred(job document) holds or the timeout passes; returns the last document.
nlohmann::json wait_for_job(Http& http, const std::string& id,
                            const std::function<bool(const nlohmann::json&)>& pred,
                            std::chrono::milliseconds timeout, std::chrono::milliseconds every =
                                                                   std::chrono::milliseconds(50));
bool is_terminal(const nlohmann::json& job);

// Submits and returns the job id (empty on failure).
std::string submit(Http& http, const nlohmann::json& spec);

// Largest relative difference |a-b|/max(|a|,|b|,tiny) over two equally shaped tables;
// +inf when shapes differ.
double max_relative_difference(const std::vector<std::vector<double>>& a,
                               const std::vector<std::vector<double>>& b);

// The rows of a {"columns","rows"} document as numbers.
std::vector<std::vector<double>> rows_of(const nlohmann::json& ts);

// The lfdemd and lfdemctl binaries, from compile definitions.
std::string lfdemd_path();
std::string lfdemctl_path();

// Runs a command (argv) with stdout/stderr captured; returns the exit status.
int run_capture(const std::vector<std::string>& argv, std::string& out, std::string& err);

}  // namespace lfdem::testing
