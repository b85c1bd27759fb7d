// Command-line flags of lfdemd.
#include "lfdem/server/options.hpp"

#include <sstream>
#include <thread>

#include "lfdem/bounded_file.hpp"

namespace lfdem::server {
namespace {

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  std::size_t used = 0;
  try {
    long v = std::stol(s, &used);
    if (used != s.size() || v < -2147483647L || v > 2147483647L) return false;
    out = static_cast<int>(v);
    return true;
  } catch (...) {
    return false;
  }
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  std::size_t used = 0;
  try {
    out = std::stod(s, &used);
    return used == s.size();
  } catch (...) {
    return false;
  }
}

}  // namespace

std::string usage_text() {
  return "usage: lfdemd [--data-dir DIR] [--listen HOST:PORT] [--workers W] [--token-file F]\n"
         "              [--allow-remote] [--http-threads N] [--max-watchers N]\n"
         "              [--max-body-bytes B] [--read-timeout S] [--write-timeout S]\n"
         "              [--progress-interval S] [--port-file F]\n"
         "              [--executor local|slurm] [--slurm-partition P] [--slurm-max-jobs K]\n"
         "              [--slurm-sbatch-args \"...\"] [--slurm-poll-seconds S]\n"
         "              [--slurm-worker LFDEM] [--slurm-max-resubmits N]\n"
         "              [--max-connections N] [--tls-cert F --tls-key F]\n"
         "defaults: --data-dir ./lfdem-data --listen 127.0.0.1:8080 --workers <cores>\n"
         "A non-loopback --listen address is refused unless --allow-remote is given,\n"
         "and --allow-remote is refused without --token-file.\n";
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

bool read_token_file(const std::string& path, std::string& token, std::string& error) {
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
  return true;
}

ParseOutcome parse_flags(const std::vector<std::string>& args) {
  ParseOutcome r;
  ServerOptions& o = r.options;
  auto fail = [&](const std::string& msg) {
    r.error = msg;
    return r;
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= args.size()) return false;
      out = args[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      r.help = true;
      return r;
    } else if (a == "--allow-remote") {
      o.allow_remote = true;
    } else if (a == "--data-dir") {
      if (!value(o.data_dir) || o.data_dir.empty()) return fail("--data-dir needs a directory");
    } else if (a == "--listen") {
      if (!value(v) || !split_host_port(v, o.host, o.port))
        return fail("--listen needs HOST:PORT, e.g. 127.0.0.1:8080");
    } else if (a == "--workers") {
      if (!value(v) || !parse_int(v, o.workers) || o.workers < 0 || o.workers > 1024)
        return fail("--workers needs an integer in [0, 1024] (0: one per core)");
    } else if (a == "--token-file") {
      if (!value(o.token_file) || o.token_file.empty()) return fail("--token-file needs a path");
    } else if (a == "--http-threads") {
      if (!value(v) || !parse_int(v, o.http_threads) || o.http_threads < 2)
        return fail("--http-threads needs an integer >= 2");
    } else if (a == "--max-watchers") {
      if (!value(v) || !parse_int(v, o.max_watchers) || o.max_watchers < 0)
        return fail("--max-watchers needs an integer >= 0");
    } else if (a == "--max-body-bytes") {
      int b = 0;
      if (!value(v) || !parse_int(v, b) || b < 1024)
        return fail("--max-body-bytes needs an integer >= 1024");
      o.max_body_bytes = static_cast<std::size_t>(b);
    } else if (a == "--read-timeout") {
      if (!value(v) || !parse_int(v, o.read_timeout_s) || o.read_timeout_s < 1)
        return fail("--read-timeout needs seconds >= 1");
    } else if (a == "--write-timeout") {
      if (!value(v) || !parse_int(v, o.write_timeout_s) || o.write_timeout_s < 1)
        return fail("--write-timeout needs seconds >= 1");
    } else if (a == "--progress-interval") {
      if (!value(v) || !parse_double(v, o.progress_interval_s) || o.progress_interval_s < 0)
        return fail("--progress-interval needs seconds >= 0");
    } else if (a == "--config-root") {
      if (!value(o.config_root) || o.config_root.empty())
        return fail("--config-root needs a directory");
    } else if (a == "--port-file") {
      if (!value(o.port_file)) return fail("--port-file needs a path");
    } else if (a == "--executor") {
      if (!value(o.executor) || (o.executor != "local" && o.executor != "slurm"))
        return fail("--executor needs local or slurm");
    } else if (a == "--slurm-partition") {
      if (!value(o.slurm.partition) || o.slurm.partition.empty())
        return fail("--slurm-partition needs a partition name");
    } else if (a == "--slurm-max-jobs") {
      if (!value(v) || !parse_int(v, o.slurm.max_jobs) || o.slurm.max_jobs < 1)
        return fail("--slurm-max-jobs needs an integer >= 1");
    } else if (a == "--slurm-sbatch-args") {
      if (!value(o.slurm.sbatch_args)) return fail("--slurm-sbatch-args needs a value");
    } else if (a == "--slurm-poll-seconds") {
      if (!value(v) || !parse_double(v, o.slurm.poll_seconds) || !(o.slurm.poll_seconds >= 0.2))
        return fail("--slurm-poll-seconds needs seconds >= 0.2");
    } else if (a == "--slurm-worker") {
      if (!value(o.slurm.worker_command) || o.slurm.worker_command.empty())
        return fail("--slurm-worker needs the path of the lfdem binary");
    } else if (a == "--slurm-max-resubmits") {
      if (!value(v) || !parse_int(v, o.slurm.max_lost) || o.slurm.max_lost < 0)
        return fail("--slurm-max-resubmits needs an integer >= 0");
    } else if (a == "--max-connections") {
      if (!value(v) || !parse_int(v, o.max_connections) || o.max_connections < 2)
        return fail("--max-connections needs an integer >= 2");
    } else if (a == "--tls-cert") {
      if (!value(o.tls_cert) || o.tls_cert.empty()) return fail("--tls-cert needs a PEM file");
    } else if (a == "--tls-key") {
      if (!value(o.tls_key) || o.tls_key.empty()) return fail("--tls-key needs a PEM file");
    } else {
      return fail("unknown argument " + a);
    }
  }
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
