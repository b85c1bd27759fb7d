// Command-line flags of lfdemd, defined with CLI11: one add_option per flag (its name, the
// member of ServerOptions it fills, whose initialiser is the default, its check and its help).
// --help, the checks and the error naming the flag all come from that definition; the rules
// between flags follow the parse.
#include "lfdem/server/options.hpp"

#include "lfdem/config.hpp"

#include <CLI/CLI.hpp>
#include <sys/stat.h>

#include <cstdio>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <thread>

#include "lfdem/bounded_file.hpp"

namespace lfdem::server {
namespace {

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE || v < -2147483647LL || v > 2147483647LL) return false;
  out = static_cast<int>(v);
  return true;
}

// Integers and seconds with a lower bound; the message gives the bound in the flag's own words.
CLI::Validator integer_at_least(long long min, const std::string& what = "an integer") {
  return CLI::Validator(
      [min, what](std::string& v) -> std::string {
        int n = 0;
        if (parse_int(v, n) && n >= min) return {};
        return "needs " + what + " >= " + std::to_string(min) + " (got '" + v + "')";
      },
      "INT>=" + std::to_string(min));
}

CLI::Validator seconds_at_least(double min) {
  return CLI::Validator(
      [min](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (!v.empty() && *end == '\0' && std::isfinite(x) && x >= min) return {};
        std::string bound = std::to_string(min);
        bound.erase(bound.find_last_not_of('0') + 1);
        if (bound.back() == '.') bound.pop_back();
        return "needs seconds >= " + bound + " (got '" + v + "')";
      },
      "SECONDS");
}

CLI::Validator non_empty(const std::string& what) {
  return CLI::Validator(
      [what](std::string& v) { return v.empty() ? "needs " + what : std::string(); }, "");
}

// The app that parses into `o`; `listen` receives --listen's text (split after the parse).
std::unique_ptr<CLI::App> build_app(ServerOptions& o, std::string& listen) {
  auto app = std::make_unique<CLI::App>(
      "lfdemd: runs LF-DEM simulation jobs and serves their rheology over HTTP.\n"
      "A non-loopback --listen address is refused unless --allow-remote is given,\n"
      "and --allow-remote is refused without --token-file. configuration.file paths are\n"
      "refused unless under --config-root DIR (default: none; clients send\n"
      "configuration.inline).",
      "lfdemd");
  // A flag given twice takes its last value, as the hand-written parser did (wrappers and the
  // test harness append to a default command line).
  app->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app->set_version_flag("--version", std::string(), "the version, git commit, build type and compiler");
  auto text = [&](const char* name, std::string& into, const char* help, const char* what) {
    return app->add_option(name, into, help)->check(non_empty(what))->capture_default_str();
  };
  text("--data-dir", o.data_dir, "jobs.db and the per-job files", "a directory")
      ->type_name("DIR");
  listen = o.host + ":" + std::to_string(o.port);
  app->add_option("--listen", listen, "bind address (port 0: a free one)")
      ->type_name("HOST:PORT")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            std::string h;
            int p = 0;
            return split_host_port(v, h, p) ? std::string()
                                            : "needs HOST:PORT, e.g. 127.0.0.1:8080 (got '" + v + "')";
          },
          ""));
  app->add_option("--workers", o.workers, "simulation worker threads (0: one per core)")
      ->type_name("W")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            int n = 0;
            return parse_int(v, n) && n >= 0 && n <= 1024
                       ? std::string()
                       : "needs an integer in [0, 1024] (0: one per core) (got '" + v + "')";
          },
          ""));
  app->add_option("--threads-per-job", o.threads_per_job,
                  "engine threads of each running job (results do not depend on it; 1 lets a "
                  "study's jobs fill the cores)")
      ->type_name("K")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxEngineThreads));
  text("--token-file", o.token_file, "bearer token for every route but /healthz", "a path")
      ->type_name("F");
  app->add_flag("--allow-remote", o.allow_remote, "allow a non-loopback --listen address");
  app->add_option("--http-threads", o.http_threads, "request threads started at once")
      ->type_name("N")->capture_default_str()->check(integer_at_least(2));
  app->add_option("--max-connections", o.max_connections, "connections served at once")
      ->type_name("N")->capture_default_str()->check(integer_at_least(2));
  app->add_option("--max-watchers", o.max_watchers, "concurrent /events streams")
      ->type_name("N")->capture_default_str()->check(integer_at_least(0));
  app->add_option("--max-body-bytes", o.max_body_bytes, "largest accepted request body")
      ->type_name("B")->capture_default_str()->check(integer_at_least(1024));
  app->add_option("--read-timeout", o.read_timeout_s, "socket read timeout per request")
      ->type_name("S")->capture_default_str()->check(integer_at_least(1, "seconds"));
  app->add_option("--write-timeout", o.write_timeout_s, "socket write timeout per request")
      ->type_name("S")->capture_default_str()->check(integer_at_least(1, "seconds"));
  app->add_option("--header-timeout", o.header_timeout_s,
                  "a request's whole header block must arrive within this")
      ->type_name("S")->capture_default_str()->check(integer_at_least(1, "seconds"));
  app->add_option("--max-connections-per-client", o.max_connections_per_client,
                  "open connections from one client address")
      ->type_name("N")->capture_default_str()->check(integer_at_least(1));
  app->add_option("--progress-interval", o.progress_interval_s,
                  "least wall time between progress writes")
      ->type_name("S")->capture_default_str()->check(seconds_at_least(0));
  app->add_option("--port-file", o.port_file, "write the bound port here")->type_name("F");
  text("--config-root", o.config_root, "directory configuration.file paths may be under",
       "a directory")
      ->type_name("DIR");
  text("--tls-cert", o.tls_cert, "PEM certificate: serve https (with --tls-key)", "a PEM file")
      ->type_name("F");
  text("--tls-key", o.tls_key, "PEM private key of --tls-cert", "a PEM file")->type_name("F");
  app->add_option("--allowed-host", o.allowed_hosts,
                  "a Host name served besides loopback and --listen (repeatable; others: 421)")
      ->type_name("NAME")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            // A DNS name or an IPv4/IPv6 address, as a Host header spells it (no brackets).
            const bool ok = !v.empty() && v.size() <= 253 &&
                            v.find_first_not_of("abcdefghijklmnopqrstuvwxyz"
                                                "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789.-_:") ==
                                std::string::npos;
            return ok ? std::string()
                      : "needs a host name or address without port (got '" + v + "')";
          },
          ""));
  app->add_option("--executor", o.executor, "where jobs run")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  text("--slurm-partition", o.slurm.partition, "Slurm partition (default: the cluster's)",
       "a partition name")
      ->type_name("P");
  app->add_option("--slurm-max-jobs", o.slurm.max_jobs, "Slurm jobs in flight at once")
      ->type_name("K")->capture_default_str()->check(integer_at_least(1));
  app->add_option("--slurm-sbatch-args", o.slurm.sbatch_args,
                  "more sbatch arguments, split on white space, after ours")
      ->type_name("\"...\"");
  app->add_option("--slurm-poll-seconds", o.slurm.poll_seconds, "one squeue per interval")
      ->type_name("S")->capture_default_str()->check(seconds_at_least(0.2));
  text("--slurm-worker", o.slurm.worker_command,
       "the lfdem binary jobs run (default: the one next to lfdemd)",
       "the path of the lfdem binary")
      ->type_name("LFDEM");
  app->add_option("--slurm-max-resubmits", o.slurm.max_lost,
                  "resubmissions of a job Slurm lost, then it fails")
      ->type_name("N")->capture_default_str()->check(integer_at_least(0));
  return app;
}

}  // namespace

std::string usage_text() {
  ServerOptions o;
  std::string listen;
  return build_app(o, listen)->help();
}

std::vector<std::string> served_host_names(const ServerOptions& o) {
  std::vector<std::string> names = o.allowed_hosts;
  if (o.host != "0.0.0.0" && o.host != "::" && !o.host.empty()) names.push_back(o.host);
  return names;
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  return host.rfind("127.", 0) == 0;
}

bool split_host_port(const std::string& listen, std::string& host, int& port) {
  std::string h, p;
  if (!listen.empty() && listen[0] == '[') {
    auto close = listen.find(']');
    if (close == std::string::npos || close + 1 >= listen.size() || listen[close + 1] != ':')
      return false;
    h = listen.substr(1, close - 1);
    p = listen.substr(close + 2);
  } else {
    auto colon = listen.rfind(':');
    if (colon == std::string::npos) return false;
    h = listen.substr(0, colon);
    p = listen.substr(colon + 1);
  }
  int v = 0;
  if (h.empty() || !parse_int(p, v) || v < 0 || v > 65535) return false;
  host = h;
  port = v;
  return true;
}

bool read_token_file(const std::string& path, std::string& token, std::string& error,
                     std::string* warning) {
  const BoundedRead file = read_bounded_regular_file(path, kMaxTokenFileBytes);
  if (!file.ok) {
    error = "cannot read token file " + path + ": it " + file.reason +
            (file.reason.rfind("is larger", 0) == 0 ? " (a token is one short line)" : "");
    return false;
  }
  const std::string line = file.content.substr(0, file.content.find('\n'));
  auto first = line.find_first_not_of(" \t\r\n");
  auto last = line.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) {
    error = "token file " + path + " is empty";
    return false;
  }
  token = line.substr(first, last - first + 1);
  struct stat st {};
  if (warning && ::stat(path.c_str(), &st) == 0 && (st.st_mode & S_IRWXO) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    *warning = "WARNING: token file " + path + " has mode " + mode +
               ": other users of this machine can read the API token; chmod 600 " + path;
  }
  return true;
}

ParseOutcome parse_flags(const std::vector<std::string>& args) {
  ParseOutcome r;
  ServerOptions& o = r.options;
  std::string listen;
  const std::unique_ptr<CLI::App> app = build_app(o, listen);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  try {
    app->parse(reversed);
  } catch (const CLI::CallForHelp&) {
    r.help = true;
    return r;
  } catch (const CLI::CallForVersion&) {
    r.version = true;
    return r;
  } catch (const CLI::ParseError& e) {
    r.error = e.what();
    return r;
  }
  auto fail = [&](const std::string& msg) {
    r.error = msg;
    return r;
  };
  split_host_port(listen, o.host, o.port);  // checked by the option
  if (o.workers == 0) {
    unsigned hc = std::thread::hardware_concurrency();
    o.workers = hc > 0 ? static_cast<int>(hc) : 1;
  }
  if (o.max_watchers >= o.http_threads)
    return fail("--max-watchers must be smaller than --http-threads");
  if (o.max_connections < o.http_threads)
    return fail("--max-connections must be at least --http-threads");
  if (o.tls_cert.empty() != o.tls_key.empty())
    return fail("--tls-cert and --tls-key go together");
  if (o.allow_remote && o.token_file.empty())
    return fail("--allow-remote needs --token-file: a remote daemon without a token is open to "
                "anyone who can reach it");
  if (!o.allow_remote && !is_loopback_host(o.host))
    return fail("refusing to listen on non-loopback address " + o.host +
                " without --allow-remote");
  return r;
}

}  // namespace lfdem::server
