// check_head and AllowedHosts: see connection_framing.hpp.
#include "http/connection_framing.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>

namespace lfdem::server {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && lower(a) == lower(b);
}

// RFC 9110 §5.6.2 tchar.
bool is_tchar(unsigned char c) {
  return std::isalnum(c) || std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) !=
                                std::string_view::npos;
}

std::string_view trim_ows(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

FramingVerdict refuse(int status, const char* title, std::string detail, std::string field = {}) {
  FramingVerdict v;
  v.status = status;
  v.title = title;
  v.detail = std::move(detail);
  v.field = std::move(field);
  return v;
}

FramingVerdict bad(std::string detail, std::string field = {}) {
  return refuse(400, "Bad request", std::move(detail), std::move(field));
}

// The methods httplib 0.11 knows; it reads a body only for the first four.
constexpr std::string_view kBodyMethods[] = {"POST", "PUT", "PATCH", "DELETE"};
constexpr std::string_view kOtherMethods[] = {"GET", "HEAD", "OPTIONS", "TRACE", "CONNECT", "PRI"};

bool takes_body(std::string_view method) {
  return std::find(std::begin(kBodyMethods), std::end(kBodyMethods), method) !=
         std::end(kBodyMethods);
}

bool known_method(std::string_view method) {
  return takes_body(method) || std::find(std::begin(kOtherMethods), std::end(kOtherMethods),
                                         method) != std::end(kOtherMethods);
}

// "METHOD SP target SP HTTP/1.x", single spaces, a target of visible ASCII.
FramingVerdict check_request_line(std::string_view line, std::string_view& method,
                                  bool& http11) {
  const auto sp1 = line.find(' ');
  const auto sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos)
    return bad("the request line must be METHOD SP TARGET SP HTTP-VERSION");
  method = line.substr(0, sp1);
  const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (method.empty() || !std::all_of(method.begin(), method.end(),
                                     [](char c) { return is_tchar(static_cast<unsigned char>(c)); }))
    return bad("the method is not a token");
  if (target.empty() || !std::all_of(target.begin(), target.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u > 0x20 && u < 0x7f;
      }))
    return bad("the request target must be visible ASCII (percent-encode the rest)");
  if (version != "HTTP/1.1" && version != "HTTP/1.0")
    return refuse(505, "HTTP version not supported", "only HTTP/1.1 and HTTP/1.0 are served");
  if (!known_method(method))
    return refuse(501, "Not implemented", "the method is not one this server knows");
  http11 = version == "HTTP/1.1";
  return {};
}

// The Host value's name, lower case: "[::1]:8080" -> "[::1]", "Example:80" -> "example".
// Empty when the value is malformed.
std::string host_name(std::string_view host) {
  host = trim_ows(host);
  std::string_view name = host, port;
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    if (close == std::string_view::npos) return {};
    name = host.substr(0, close + 1);
    port = host.substr(close + 1);
    if (!port.empty() && port.front() != ':') return {};
  } else if (const auto colon = host.find(':'); colon != std::string_view::npos) {
    name = host.substr(0, colon);
    port = host.substr(colon);
  }
  if (!port.empty()) {
    port.remove_prefix(1);
    if (port.size() > 5 || !std::all_of(port.begin(), port.end(),
                                        [](char c) { return c >= '0' && c <= '9'; }))
      return {};
  }
  return lower(name);
}

bool is_loopback_v4(std::string_view name) {
  // 127.0.0.0/8 as a dotted quad.
  int parts = 0;
  std::size_t at = 0;
  while (at <= name.size()) {
    const auto dot = std::min(name.find('.', at), name.size());
    const std::string_view p = name.substr(at, dot - at);
    unsigned v = 256;
    const auto r = std::from_chars(p.data(), p.data() + p.size(), v);
    if (p.empty() || p.size() > 3 || r.ptr != p.data() + p.size() || v > 255) return false;
    if (parts == 0 && v != 127) return false;
    ++parts;
    at = dot + 1;
  }
  return parts == 4;
}

}  // namespace

AllowedHosts::AllowedHosts(std::vector<std::string> extra) {
  for (const std::string& e : extra) {
    std::string n = lower(e);
    // An IPv6 address as --listen or --allowed-host spell it, without brackets.
    if (n.find(':') != std::string::npos && n.front() != '[') n = "[" + n + "]";
    if (!n.empty()) names_.push_back(std::move(n));
  }
}

bool AllowedHosts::allows(std::string_view host) const {
  const std::string name = host_name(host);
  if (name.empty()) return false;
  if (name == "localhost" || name == "[::1]" || is_loopback_v4(name)) return true;
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

FramingVerdict check_head(std::string_view head, const FramingRules& rules) {
  // Line ends: CRLF only. A lone CR or LF is where two parsers disagree about where a line ends.
  for (std::size_t i = 0; i < head.size(); ++i) {
    const char c = head[i];
    if (c == '\r' && (i + 1 >= head.size() || head[i + 1] != '\n'))
      return bad("a bare CR in the request head");
    if (c == '\n' && (i == 0 || head[i - 1] != '\r'))
      return bad("a bare LF in the request head (lines end with CRLF)");
    if (c == '\0') return bad("a NUL byte in the request head");
  }
  const auto line_end = head.find("\r\n");
  if (line_end == std::string_view::npos || head.size() < 4 ||
      head.substr(head.size() - 4) != "\r\n\r\n")
    return bad("the request head is not terminated by an empty line");
  if (line_end > FramingRules::kMaxRequestLine) return oversized_head(head);
  std::string_view method;
  bool http11 = true;
  if (FramingVerdict v = check_request_line(head.substr(0, line_end), method, http11); !v.ok())
    return v;

  std::string_view block = head.substr(line_end + 2, head.size() - line_end - 4);
  if (block.size() > FramingRules::kMaxHeaderBlock)
    return refuse(431, "Request header fields too large",
                  "the header block exceeds " + std::to_string(FramingRules::kMaxHeaderBlock) +
                      " bytes");
  std::size_t count = 0, hosts = 0, lengths = 0;
  std::string_view host, length;
  while (!block.empty()) {
    const auto end = block.find("\r\n");
    const std::string_view line = block.substr(0, end);
    block = end == std::string_view::npos ? std::string_view() : block.substr(end + 2);
    if (++count > FramingRules::kMaxHeaders)
      return refuse(431, "Request header fields too large",
                    "more than " + std::to_string(FramingRules::kMaxHeaders) + " header fields");
    if (!line.empty() && (line.front() == ' ' || line.front() == '\t'))
      return bad("obs-fold (a header line starting with white space) is not accepted");
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) return bad("a header line without a colon");
    const std::string_view name = line.substr(0, colon);
    if (!name.empty() && (name.back() == ' ' || name.back() == '\t'))
      return bad("white space between a header field name and its colon");
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) {
          return is_tchar(static_cast<unsigned char>(c));
        }))
      return bad("a header field name is not a token");
    const std::string_view value = trim_ows(line.substr(colon + 1));
    if (std::any_of(value.begin(), value.end(), [](char c) {
          const auto u = static_cast<unsigned char>(c);
          return (u < 0x20 && u != '\t') || u == 0x7f;
        }))
      return bad("a control character in a header value", std::string(name));
    if (iequals(name, "Transfer-Encoding"))
      return bad("Transfer-Encoding is not accepted: send the body with one Content-Length",
                 "Transfer-Encoding");
    if (iequals(name, "Content-Length")) {
      ++lengths;
      length = value;
    }
    if (iequals(name, "Host")) {
      ++hosts;
      host = value;
    }
  }
  FramingVerdict ok;
  if (lengths > 1) return bad("more than one Content-Length", "Content-Length");
  if (lengths == 1) {
    std::size_t n = 0;
    const auto r = std::from_chars(length.data(), length.data() + length.size(), n);
    if (length.empty() || r.ec != std::errc() || r.ptr != length.data() + length.size())
      return bad("Content-Length must be one decimal number", "Content-Length");
    if (n > rules.max_body_bytes)
      return refuse(413, "Payload too large",
                    "the request body exceeds " + std::to_string(rules.max_body_bytes) +
                        " bytes (--max-body-bytes)",
                    "body");
    if (n > 0 && !takes_body(method))
      return bad(std::string(method) + " takes no body", "Content-Length");
    ok.body_bytes = n;
  }
  if (hosts > 1) return bad("more than one Host", "Host");
  if (hosts == 0 && http11) return bad("an HTTP/1.1 request needs a Host", "Host");
  if (hosts == 1 && !rules.hosts.allows(host))
    return refuse(421, "Misdirected request",
                  "this server does not serve that Host name (lfdemd --allowed-host adds one)",
                  "Host");
  return ok;
}

FramingVerdict oversized_head(std::string_view start) {
  const auto line_end = start.find("\r\n");
  if (line_end == std::string_view::npos || line_end > FramingRules::kMaxRequestLine)
    return refuse(414, "URI too long",
                  "the request line exceeds " + std::to_string(FramingRules::kMaxRequestLine) +
                      " bytes");
  return refuse(431, "Request header fields too large",
                "the header block exceeds " + std::to_string(FramingRules::kMaxHeaderBlock) +
                    " bytes");
}

const char* reason_phrase(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 414: return "URI Too Long";
    case 421: return "Misdirected Request";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    case 505: return "HTTP Version Not Supported";
    default: return "Error";
  }
}

}  // namespace lfdem::server
