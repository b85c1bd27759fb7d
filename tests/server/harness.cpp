// End-to-end harness: child-process daemon, HTTP helpers, direct engine runs.
#include "harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "lfdem/run_spec.hpp"
#include "lfdem/simulation.hpp"

namespace lfdem::testing {

namespace fs = std::filesystem;
using nlohmann::json;

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/lfdem-test-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  char* made = mkdtemp(buf.data());
  path_ = made ? made : "";
}

TempDir::~TempDir() {
  std::error_code ec;
  if (!path_.empty() && !std::getenv("LFDEM_KEEP_TEST_DIRS")) fs::remove_all(path_, ec);
}

Http::Http(int port, std::string token) : token_(std::move(token)) {
  cli_ = std::make_unique<httplib::Client>("127.0.0.1", port);
  cli_->set_connection_timeout(5, 0);
  cli_->set_read_timeout(30, 0);
}

Http::~Http() = default;

namespace {

HttpReply convert(const httplib::Result& r) {
  HttpReply out;
  if (!r) return out;
  out.status = r->status;
  out.body = r->body;
  out.content_type = r->get_header_value("Content-Type");
  out.location = r->get_header_value("Location");
  out.replayed = r->get_header_value("Idempotent-Replayed") == "true";
  return out;
}

}  // namespace

HttpReply Http::get(const std::string& path) {
  httplib::Headers h;
  if (!token_.empty()) h.emplace("Authorization", "Bearer " + token_);
  return convert(cli_->Get(path, h));
}

HttpReply Http::post(const std::string& path, const std::string& body,
                     const std::vector<std::pair<std::string, std::string>>& headers) {
  httplib::Headers h;
  if (!token_.empty()) h.emplace("Authorization", "Bearer " + token_);
  for (const auto& kv : headers) h.emplace(kv.first, kv.second);
  return convert(cli_->Post(path, h, body, "application/json"));
}

DaemonProcess::DaemonProcess(std::string data_dir, std::vector<std::string> extra_args)
    : data_dir_(std::move(data_dir)), extra_(std::move(extra_args)) {}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0) kill9();
}

std::string DaemonProcess::log() const {
  std::ifstream in(data_dir_ + ".log");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool DaemonProcess::start() {
  const std::string port_file = data_dir_ + ".port";
  std::error_code ec;
  fs::remove(port_file, ec);
  std::vector<std::string> args = {lfdemd_path(), "--data-dir", data_dir_,
                                   "--listen",    "127.0.0.1:0", "--port-file", port_file};
  // Defaults of the tests: one worker, and progress written often enough that a test can
  // act on a run at a given strain before it ends.
  auto given = [&](const char* flag) {
    for (const auto& a : extra_)
      if (a == flag) return true;
    return false;
  };
  if (!given("--workers")) args.insert(args.end(), {"--workers", "1"});
  if (!given("--progress-interval")) args.insert(args.end(), {"--progress-interval", "0.05"});
  args.insert(args.end(), extra_.begin(), extra_.end());
  const std::string log_path = data_dir_ + ".log";
  pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDERR_FILENO);
      dup2(fd, STDOUT_FILENO);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  pid_ = pid;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    std::ifstream in(port_file);
    int port = 0;
    if (in >> port && port > 0) {
      port_ = port;
      // An https daemon writes its port file after binding and listening: that is enough.
      if (given("--tls-cert")) return true;
      Http http(port_);
      if (http.get("/healthz").status == 200) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

int DaemonProcess::signal_and_wait(int sig, std::chrono::seconds timeout) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, sig);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

void DaemonProcess::kill9() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
}

json small_spec(double strain, double checkpoint_every, int particles, int seed) {
  return json{
      {"configuration",
       {{"generate",
         {{"particles", particles}, {"phi", 0.5}, {"size_ratio", 1.4}, {"large_fraction", 0.5},
          {"seed", seed}}}}},
      {"control", {{"stress", 1.0}}},
      {"strain", strain},
      {"output", {{"every_strain", 0.01}, {"checkpoint_every_strain", checkpoint_every}}},
      {"analysis", {{"discard_strain", 0.05}}}};
}

std::vector<std::string> engine_columns() {
  std::vector<std::string> names;
  for (const auto& c : lfdem::sample_columns()) names.push_back(c.name);
  return names;
}

std::vector<std::vector<double>> run_engine_directly(const json& spec) {
  std::vector<std::vector<double>> rows;
  SpecParseOptions opts;
  opts.extra_top_level_keys = {"name", "priority"};
  // A failure here fails the calling test: a short or empty reference would otherwise be
  // compared with whatever the daemon wrote and could agree with a daemon failing the same way.
  auto parsed = parse_run_spec(spec, opts);
  if (!parsed.ok()) {
    ADD_FAILURE() << "reference run: spec rejected: " << parsed.error().message();
    return rows;
  }
  auto conf = build_configuration(*parsed);
  if (!conf.ok()) {
    ADD_FAILURE() << "reference run: configuration: " << conf.error().message();
    return rows;
  }
  auto sim_owned = Simulation::create(parsed->run, *conf).value();
  Simulation& sim = *sim_owned;
  auto add = [&](const Sample& s) {
    std::vector<double> r;
    for (const auto& c : sample_columns()) r.push_back(s.*(c.member));
    rows.push_back(std::move(r));
  };
  Sample s;
  if (const lfdem::Status st = sim.sample_now(s); !st.ok()) {
    ADD_FAILURE() << "reference run: at strain 0: " << st.message();
    return rows;
  }
  add(s);
  while (!sim.finished()) {
    if (const lfdem::Status st = sim.advance(s); !st.ok()) {
      ADD_FAILURE() << "reference run: at strain " << sim.strain() << ": " << st.message();
      return rows;
    }
    add(s);
  }
  return rows;
}

bool is_terminal(const json& job) {
  const std::string s = job.value("state", std::string());
  return s == "completed" || s == "failed" || s == "cancelled";
}

json wait_for_job(Http& http, const std::string& id, const std::function<bool(const json&)>& pred,
                  std::chrono::milliseconds timeout, std::chrono::milliseconds every) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  json last;
  while (std::chrono::steady_clock::now() < deadline) {
    HttpReply r = http.get("/v1/jobs/" + id);
    if (r.status == 200) {
      last = r.json();
      if (pred(last)) return last;
    }
    std::this_thread::sleep_for(every);
  }
  return last;
}

std::string submit(Http& http, const json& spec) {
  HttpReply r = http.post_json("/v1/jobs", spec);
  if (r.status != 202) return {};
  return r.json().value("id", std::string());
}

double max_relative_difference(const std::vector<std::vector<double>>& a,
                               const std::vector<std::vector<double>>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size()) return std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < a[i].size(); ++j) {
      const double x = a[i][j], y = b[i][j];
      if (x == y) continue;
      const double scale = std::max({std::fabs(x), std::fabs(y), 1e-300});
      worst = std::max(worst, std::fabs(x - y) / scale);
    }
  }
  return worst;
}

std::vector<std::vector<double>> rows_of(const json& ts) {
  std::vector<std::vector<double>> rows;
  for (const auto& r : ts.value("rows", json::array())) {
    std::vector<double> row;
    for (const auto& v : r)
      row.push_back(v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN());
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string lfdemd_path() { return LFDEMD_PATH; }
std::string lfdemctl_path() {
#ifdef LFDEMCTL_PATH
  return LFDEMCTL_PATH;
#else
  return "lfdemctl";
#endif
}

int run_capture(const std::vector<std::string>& argv, std::string& out, std::string& err) {
  TempDir tmp;
  const std::string o = tmp.file("out"), e = tmp.file("err");
  pid_t pid = fork();
  if (pid == 0) {
    int fo = open(o.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int fe = open(e.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fo, STDOUT_FILENO);
    dup2(fe, STDERR_FILENO);
    int devnull = open("/dev/null", O_RDONLY);
    dup2(devnull, STDIN_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream fo(o), fe(e);
  std::stringstream so, se;
  so << fo.rdbuf();
  se << fe.rdbuf();
  out = so.str();
  err = se.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace lfdem::testing
