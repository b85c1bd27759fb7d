// HTTP requests to lfdemd.
#include "api.hpp"

#include <httplib.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

namespace lfdemctl {
namespace {

httplib::Headers base_headers(const std::string& token) {
  httplib::Headers h{{"Accept", "application/json, application/problem+json"}};
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  return h;
}

// Why a connection to base_url failed, in words: httplib says only "Connection", so resolve the
// host and connect once more by hand to learn which (no such host, refused, timed out).
std::string connection_reason(const std::string& base_url) {
  std::string rest = base_url;
  std::string port = "80";
  if (auto s = rest.find("://"); s != std::string::npos) {
    if (rest.compare(0, s, "https") == 0) port = "443";
    rest = rest.substr(s + 3);
  }
  rest = rest.substr(0, rest.find('/'));
  std::string host = rest;
  if (!rest.empty() && rest[0] == '[') {
    const auto close = rest.find(']');
    host = rest.substr(1, close == std::string::npos ? std::string::npos : close - 1);
    if (close != std::string::npos && close + 1 < rest.size() && rest[close + 1] == ':')
      port = rest.substr(close + 2);
  } else if (auto colon = rest.rfind(':'); colon != std::string::npos) {
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
  }
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || !found)
    return "no such host (" + host + " does not resolve)";
  int err = 0;
  const int fd = ::socket(found->ai_family, found->ai_socktype | SOCK_NONBLOCK, found->ai_protocol);
  if (fd < 0) {
    err = errno;
  } else {
    if (::connect(fd, found->ai_addr, found->ai_addrlen) != 0) {
      err = errno;
      if (err == EINPROGRESS) {
        pollfd p{fd, POLLOUT, 0};
        if (::poll(&p, 1, 5000) <= 0) {
          err = ETIMEDOUT;
        } else {
          socklen_t len = sizeof err;
          getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
        }
      }
    }
    ::close(fd);
  }
  freeaddrinfo(found);
  if (err == ECONNREFUSED) return "connection refused (nothing listens on port " + port + ")";
  if (err == ETIMEDOUT) return "timed out (no answer from " + host + ":" + port + ")";
  if (err == 0) return "the connection failed, then worked on a second try: try again";
  return std::strerror(err);
}

std::string unreachable(const std::string& base_url, httplib::Error e) {
  std::string reason;
  if (e == httplib::Error::Connection) reason = connection_reason(base_url);
  else if (e == httplib::Error::ConnectionTimeout) reason = "timed out";
  else if (e == httplib::Error::Read) reason = "the connection closed before the reply";
  else reason = httplib::to_string(e);
  return "cannot reach the server at " + base_url + ": " + reason +
         ". Start lfdemd, or pass --server URL or set LFDEM_SERVER to the daemon's address";
}

ApiResponse from_result(const httplib::Result& res, const std::string& base_url) {
  ApiResponse r;
  if (!res) {
    r.transport_error = unreachable(base_url, res.error());
    return r;
  }
  r.status = res->status;
  r.body = res->body;
  r.content_type = res->get_header_value("Content-Type");
  r.location = res->get_header_value("Location");
  return r;
}

// The value of an SSE "name: value" line, one leading space dropped.
std::string field_value(const std::string& line, std::size_t name_len) {
  std::size_t s = name_len;
  if (s < line.size() && line[s] == ' ') ++s;
  return line.substr(s);
}

}  // namespace

ApiClient::ApiClient(const std::string& base_url, std::string token)
    : base_url_(base_url), token_(std::move(token)) {
  while (!base_url_.empty() && base_url_.back() == '/') base_url_.pop_back();
  http_ = std::make_unique<httplib::Client>(base_url_);
  http_->set_connection_timeout(5, 0);
  http_->set_read_timeout(60, 0);
  http_->set_write_timeout(30, 0);
}

ApiClient::~ApiClient() = default;

ApiResponse ApiClient::get(const std::string& path) {
  return from_result(http_->Get(path, base_headers(token_)), base_url_);
}

ApiResponse ApiClient::post(const std::string& path, const std::string& json_body,
                            const std::vector<std::pair<std::string, std::string>>& headers) {
  httplib::Headers h = base_headers(token_);
  for (const auto& kv : headers) h.emplace(kv.first, kv.second);
  return from_result(http_->Post(path, h, json_body, "application/json"), base_url_);
}

ApiResponse ApiClient::download(const std::string& path, std::ostream& out) {
  int status = 0;
  std::string error_body;
  auto res = http_->Get(
      path, base_headers(token_),
      [&](const httplib::Response& head) {
        status = head.status;
        return true;
      },
      [&](const char* data, size_t n) {
        if (status >= 200 && status < 300)
          out.write(data, static_cast<std::streamsize>(n));
        else
          error_body.append(data, n);
        return static_cast<bool>(out);
      });
  ApiResponse r = from_result(res, base_url_);
  if (r.transport_error.empty()) r.body = error_body;
  return r;
}

ApiResponse ApiClient::events(
    const std::string& path,
    const std::function<bool(const std::string&, const std::string&)>& on_event) {
  std::string buffer, event, data, error_body;
  int status = 0;
  bool stopped = false;
  auto res = http_->Get(
      path, base_headers(token_),
      [&](const httplib::Response& head) {
        status = head.status;
        return true;
      },
      [&](const char* chunk, size_t n) {
        if (status != 200) {
          error_body.append(chunk, n);
          return true;
        }
        buffer.append(chunk, n);
        std::size_t eol;
        while ((eol = buffer.find('\n')) != std::string::npos) {
          std::string line = buffer.substr(0, eol);
          buffer.erase(0, eol + 1);
          if (!line.empty() && line.back() == '\r') line.pop_back();
          if (line.empty()) {
            if (!data.empty() || !event.empty()) {
              if (!on_event(event.empty() ? "message" : event, data)) {
                stopped = true;
                return false;
              }
            }
            event.clear();
            data.clear();
          } else if (line.rfind("event:", 0) == 0) {
            event = field_value(line, 6);
          } else if (line.rfind("data:", 0) == 0) {
            if (!data.empty()) data += '\n';
            data += field_value(line, 5);
          }
        }
        return true;
      });
  ApiResponse r;
  if (stopped) {
    r.status = 200;
    return r;
  }
  r = from_result(res, base_url_);
  if (r.transport_error.empty()) r.body = error_body;
  return r;
}

std::string describe_failure(const ApiResponse& r) {
  if (!r.transport_error.empty()) return "error: " + r.transport_error;
  std::string msg = "error: HTTP " + std::to_string(r.status);
  auto j = nlohmann::json::parse(r.body, nullptr, false);
  if (j.is_object()) {
    std::string title = j.value("title", std::string());
    std::string detail = j.value("detail", std::string());
    std::string field = j.value("field", std::string());
    if (!title.empty()) msg += " " + title;
    if (!detail.empty()) msg += ": " + detail;
    if (!field.empty()) msg += " [field " + field + "]";
  } else if (!r.body.empty()) {
    msg += ": " + r.body.substr(0, 500);
  }
  return msg;
}

std::string url_encode(const std::string& s) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == ',') {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

}  // namespace lfdemctl
