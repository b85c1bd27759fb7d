// ConnectionGuard and ClientSlots: see connection_guard.hpp.
#include "connection_guard.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "connection_stream.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

namespace {

// A whole response that closes the connection, with a problem+json body.
std::string closing_reply(int status, const char* reason, const char* title,
                          const std::string& detail, const std::string& extra_headers) {
  Problem p;
  p.status = status;
  p.title = title;
  p.detail = detail;
  const std::string body = p.to_json().dump();
  return "HTTP/1.1 " + std::to_string(status) + " " + reason +
         "\r\nContent-Type: application/problem+json\r\n" + extra_headers +
         "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

// The client's address, the key of its slots: "::ffff:10.0.0.1" and "10.0.0.1" are one client.
std::string client_key(socket_t sock) {
  std::string ip = peer_address(sock);
  const std::string mapped = "::ffff:";
  if (ip.rfind(mapped, 0) == 0 && ip.find('.') != std::string::npos) ip.erase(0, mapped.size());
  return ip;
}

void close_socket(socket_t sock) {
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
}

}  // namespace

bool ClientSlots::take(const std::string& address) {
  std::lock_guard<std::mutex> lock(m_);
  int& n = open_[address];
  if (n >= max_) return false;
  ++n;
  return true;
}

void ClientSlots::give_back(const std::string& address) {
  std::lock_guard<std::mutex> lock(m_);
  const auto it = open_.find(address);
  if (it == open_.end()) return;
  if (--it->second <= 0) open_.erase(it);
}

ConnectionGuard::ConnectionGuard(int header_timeout_s, int max_per_client)
    : header_timeout_(header_timeout_s), slots_(max_per_client) {
  timeout_reply_ = closing_reply(
      408, "Request Timeout", "Request timeout",
      "the request headers did not arrive within " + std::to_string(header_timeout_s) +
          " s (--header-timeout)",
      "");
  busy_reply_ = closing_reply(
      503, "Service Unavailable", "Service unavailable",
      "this address has " + std::to_string(max_per_client) +
          " connections open already (--max-connections-per-client)",
      "Retry-After: 1\r\n");
}

// Past the address's limit: a plain client gets the 503 in one send that does not wait (a
// fresh connection's send buffer is empty); a TLS client is closed without a handshake, which
// would cost the thread and the CPU this limit is there to save. What the client already sent
// is read away first, so closing sends an orderly end rather than a reset that could destroy
// the 503 before the client reads it.
void ConnectionGuard::refuse(socket_t sock, bool tls) {
  if (!tls) {
    [[maybe_unused]] const ssize_t n =
        ::send(sock, busy_reply_.data(), busy_reply_.size(), MSG_NOSIGNAL);
  }
  ::shutdown(sock, SHUT_WR);
  char sink[4096];
  for (int i = 0; i < 16 && ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
  }
  ::close(sock);
}

bool ConnectionGuard::serve(socket_t sock, SSL_CTX* tls, const ConnectionTimeouts& timeouts,
                            const std::function<bool()>& running, const ServeRequest& process) {
  const int flags = ::fcntl(sock, F_GETFL, 0);
  ::fcntl(sock, F_SETFL, flags | O_NONBLOCK);
  const std::string client = client_key(sock);
  if (!slots_.take(client)) {
    refuse(sock, tls != nullptr);
    return false;
  }
  SSL* ssl = tls ? SSL_new(tls) : nullptr;
  ConnectionStream strm(sock, ssl, timeouts.read_s, timeouts.write_s, timeout_reply_, running);
  strm.arm(ConnectionStream::Clock::now() + header_timeout_);
  bool ret = false;
  if (!tls || (ssl && strm.accept_tls())) {
    const std::function<void(httplib::Request&)> headers_in = [&](httplib::Request& req) {
      strm.disarm();
      req.ssl = ssl;
    };
    // httplib's keep-alive loop, with the deadline re-armed after each response.
    for (size_t left = timeouts.keep_alive_max;
         left > 0 && running() && strm.wait_for_request(timeouts.keep_alive_s);
         --left) {
      bool connection_closed = false;
      ret = process(strm, left == 1, connection_closed, headers_in);
      if (!ret || connection_closed || strm.expired()) break;
      strm.arm(ConnectionStream::Clock::now() + header_timeout_);
    }
  }
  if (ssl) {
    if (ret) SSL_shutdown(ssl);  // one try: close_notify on a clean end, as httplib does
    SSL_free(ssl);
  }
  close_socket(sock);
  slots_.give_back(client);
  return ret;
}

}  // namespace lfdem::server
