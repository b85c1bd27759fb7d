// The daemon's configuration: command-line flags parsed into one plain struct, with the
// defaults at the declarations. Parsing returns errors as values; only main decides to exit.
// Plain data, no shared state: safe to copy between threads.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace lfdem::server {

// --executor slurm (executor.hpp, slurm_executor.cpp).
struct SlurmOptions {
  std::string partition;            // --slurm-partition; empty: the cluster's default
  int max_jobs = 100;               // --slurm-max-jobs: Slurm jobs in flight at once
  std::string sbatch_args;          // --slurm-sbatch-args, split on white space, after ours
  double poll_seconds = 10;         // --slurm-poll-seconds: one squeue per interval
  std::string worker_command;       // --slurm-worker: the lfdem binary; default next to lfdemd
  int max_lost = 3;                 // resubmissions of a job Slurm lost, then failed
  double command_timeout_s = 30;    // sbatch/squeue/scancel taking longer count as failed
};

struct ServerOptions {
  std::string data_dir = "./lfdem-data";  // jobs.db, per-job HDF5 files
  std::string host = "127.0.0.1";         // bind address
  int port = 8080;                        // 0 picks a free port (tests)
  int workers = 0;                        // simulation worker threads; 0 = one per core
  int threads_per_job = 1;                // engine threads of each running job (not the spec's)
  std::string token_file;                 // bearer token for every route but /healthz; empty = none
  bool allow_remote = false;              // binding a non-loopback address needs this and a token
  int http_threads = 16;                  // request threads started at once
  int max_connections = 256;              // connections served at once (threads grow to this)
  int max_watchers = 8;                   // concurrent /events streams (must be < http_threads)
  std::size_t max_body_bytes = 1 << 20;   // largest accepted request body
  int read_timeout_s = 10;                // per-request socket read timeout
  int write_timeout_s = 10;               // per-request socket write timeout
  int header_timeout_s = 10;              // a request's whole header block must arrive in this
  int max_connections_per_client = 32;    // open connections from one client address
  double progress_interval_s = 0.5;       // minimum wall time between progress writes
  double event_interval_s = 0.5;          // SSE progress period
  std::string port_file;                  // if set, the bound port is written here (tests)
  std::string executor = "local";         // --executor: one of executor_names()
  SlurmOptions slurm;                     // used with --executor slurm
  std::string tls_cert;                   // PEM certificate: serve https (needs tls_key)
  std::string tls_key;                    // PEM private key of tls_cert
  std::string config_root;                // configuration.file paths allowed under it; empty = none
  std::vector<std::string> allowed_hosts; // --allowed-host: Host names served besides loopback
};

struct ParseOutcome {
  ServerOptions options;
  std::string error;  // empty on success
  bool help = false;  // --help was given
  bool version = false;  // --version was given
};

// Parses argv[1..argc-1]. Never exits and never prints.
ParseOutcome parse_flags(const std::vector<std::string>& args);

// The usage text printed by --help.
std::string usage_text();

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

// The Host names a request may carry besides the loopback ones (connection_framing.hpp): the
// bound address, unless it is a wildcard, and every --allowed-host.
std::vector<std::string> served_host_names(const ServerOptions& o);

// Splits "HOST:PORT" (or "[v6]:PORT"); returns false on a malformed value.
bool split_host_port(const std::string& listen, std::string& host, int& port);

// Reads the token file: its first line, whitespace trimmed. Returns false with a reason.
// Reads the token: the first line of a regular file of at most kMaxTokenFileBytes (a FIFO, a
// device such as /dev/zero or a larger file is refused at once, with the reason).
// A token file other users may read or write is accepted (an existing deployment keeps
// working) with `warning` set: the daemon logs it as a WARNING at start; chmod 600 silences it.
constexpr std::size_t kMaxTokenFileBytes = 4096;
bool read_token_file(const std::string& path, std::string& token, std::string& error,
                     std::string* warning = nullptr);

}  // namespace lfdem::server
