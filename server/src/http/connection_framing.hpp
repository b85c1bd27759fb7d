// The check of a request's head (request line and header block) that lfdemd makes before
// httplib parses it. httplib 0.11 reads an unbounded header block, takes the first of several
// Content-Length values, accepts whitespace before a colon and obs-fold, leaves the body of a
// GET unread and runs whatever follows a framing error as the next request: behind a proxy
// that is request smuggling (RFC 9112 §6.3, §11.2). So every head is read whole by the
// connection's stream (bounded by FramingRules), checked here, and only a head that frames one
// request unambiguously reaches httplib; any other gets the verdict's status and the
// connection is closed.
//
// The same check names the hosts the daemon serves: a Host outside `allowed_hosts` is what a
// DNS-rebinding page sends (evil.example resolved to 127.0.0.1), and gets 421.
//
// Pure functions of their arguments; thread-safe.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lfdem::server {

// The names a request's Host may carry: loopback names and addresses always, plus `extra`
// (--allowed-host, and the address the daemon is bound to). Names compare case-insensitively;
// the port is not compared (a rebinding page can use the daemon's own port).
class AllowedHosts {
 public:
  AllowedHosts() = default;
  explicit AllowedHosts(std::vector<std::string> extra);
  // `host` is a Host header's value: "name", "name:port", "[v6]" or "[v6]:port".
  bool allows(std::string_view host) const;

 private:
  std::vector<std::string> names_;  // lower case; IPv6 addresses in brackets
};

struct FramingRules {
  // RFC 9110 §5.4 leaves the bounds to the server; these hold what any client of this API sends.
  static constexpr std::size_t kMaxRequestLine = 8192;       // 414 beyond (as httplib's own)
  static constexpr std::size_t kMaxHeaderBlock = 64 * 1024;  // header lines, bytes; 431 beyond
  static constexpr std::size_t kMaxHeaders = 100;            // header lines; 431 beyond
  // Bytes a head can take in all: the stream stops reading a head at this many.
  static constexpr std::size_t kMaxHead = kMaxRequestLine + 2 + kMaxHeaderBlock + 2;

  std::size_t max_body_bytes = 1 << 20;  // --max-body-bytes; a larger Content-Length is a 413
  AllowedHosts hosts;
};

struct FramingVerdict {
  int status = 0;            // 0: the head frames one request; else the status to close with
  std::string title;         // Problem title
  std::string detail;        // Problem detail (never echoes raw request bytes)
  std::string field;         // the header at fault, if one
  std::size_t body_bytes = 0;  // the request's Content-Length (0 without one)
  bool ok() const { return status == 0; }
};

// `head`: from the request line to the blank line that ends the header block, CRLFs included.
FramingVerdict check_head(std::string_view head, const FramingRules& rules);

// The verdict on a head that did not end within FramingRules::kMaxHead bytes (`start`: what
// was read of it): 414 when the request line alone is too long, else 431.
FramingVerdict oversized_head(std::string_view start);

// The reason phrase of the statuses these verdicts and the connection guard send.
const char* reason_phrase(int status);

}  // namespace lfdem::server
