// The daemon's configuration: command-line flags parsed into one plain struct, with the
// defaults at the declarations. Parsing returns errors as values; only main decides to exit.
// Plain data, no shared state: safe to copy between threads.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace lfdem::server {

struct ServerOptions {
  std::string data_dir = "./lfdem-data";  // jobs.db, per-job HDF5 files
  std::string host = "127.0.0.1";         // bind address
  int port = 8080;                        // 0 picks a free port (tests)
  int workers = 0;                        // simulation worker threads; 0 = one per core
  std::string token_file;                 // bearer token for mutating routes; empty = none
  bool allow_remote = false;              // binding a non-loopback address needs this
  int http_threads = 16;                  // bounded request thread pool
  int max_watchers = 8;                   // concurrent /events streams (must be < http_threads)
  std::size_t max_body_bytes = 1 << 20;   // largest accepted request body
  int read_timeout_s = 10;                // per-request socket read timeout
  int write_timeout_s = 10;               // per-request socket write timeout
  double progress_interval_s = 0.5;       // minimum wall time between progress writes
  double event_interval_s = 0.5;          // SSE progress period
  std::string port_file;                  // if set, the bound port is written here (tests)
  std::string config_root;                // configuration.file paths allowed under it; empty = none
};

struct ParseOutcome {
  ServerOptions options;
  std::string error;  // empty on success
  bool help = false;  // --help was given
};

// Parses argv[1..argc-1]. Never exits and never prints.
ParseOutcome parse_flags(const std::vector<std::string>& args);

// The usage text printed by --help.
std::string usage_text();

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

// Splits "HOST:PORT" (or "[v6]:PORT"); returns false on a malformed value.
bool split_host_port(const std::string& listen, std::string& host, int& port);

// Reads the token file: its first line, whitespace trimmed. Returns false with a reason.
// Reads the token: the first line of a regular file of at most kMaxTokenFileBytes (a FIFO, a
// device such as /dev/zero or a larger file is refused at once, with the reason).
constexpr std::size_t kMaxTokenFileBytes = 4096;
bool read_token_file(const std::string& path, std::string& token, std::string& error);

}  // namespace lfdem::server
