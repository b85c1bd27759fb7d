// ConnectionStream: see connection_stream.hpp.
#include "http/connection_stream.hpp"

#include "http/connection_framing.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace lfdem::server {

namespace {

using std::chrono::milliseconds;

// How often a wait for a request that is not in yet looks whether the server is stopping.
constexpr milliseconds kStopCheck(100);

// The numeric address and port of a socket's peer (or its own end), as inet_ntop spells them.
void address_of(socket_t sock, bool peer, std::string& ip, int& port) {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  ip.clear();
  port = 0;
  const int r = peer ? getpeername(sock, reinterpret_cast<sockaddr*>(&a), &len)
                     : getsockname(sock, reinterpret_cast<sockaddr*>(&a), &len);
  if (r != 0) return;
  char buf[INET6_ADDRSTRLEN] = {};
  if (a.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(a);
    inet_ntop(AF_INET, &v4.sin_addr, buf, sizeof buf);
    port = ntohs(v4.sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(a);
    inet_ntop(AF_INET6, &v6.sin6_addr, buf, sizeof buf);
    port = ntohs(v6.sin6_port);
  }
  ip = buf;
}

}  // namespace

std::string peer_address(socket_t sock) {
  std::string ip;
  int port = 0;
  address_of(sock, true, ip, port);
  return ip;
}

ConnectionStream::ConnectionStream(socket_t sock, SSL* ssl, time_t read_timeout_s,
                                   time_t write_timeout_s, const std::string& timeout_reply,
                                   std::function<bool()> running)
    : sock_(sock),
      ssl_(ssl),
      read_timeout_(std::chrono::seconds(read_timeout_s)),
      write_timeout_(std::chrono::seconds(write_timeout_s)),
      timeout_reply_(&timeout_reply),
      running_(std::move(running)) {}

void ConnectionStream::arm(Clock::time_point deadline) {
  armed_ = true;
  deadline_ = deadline;
  bytes_since_arm_ = buf_end_ - buf_begin_;  // read with the previous request, part of this one
}

void ConnectionStream::disarm() { armed_ = false; }

bool ConnectionStream::past_deadline() const { return armed_ && Clock::now() >= deadline_; }

ConnectionStream::Wait ConnectionStream::wait(short events, milliseconds timeout) const {
  auto until = Clock::now() + timeout;
  const bool cut = armed_ && deadline_ <= until;
  if (cut) until = deadline_;
  for (;;) {
    // A request not yet in is not worth waiting for once the server stops.
    if (armed_ && !running_()) return Wait::stopping;
    const auto now = Clock::now();
    if (now >= until) return cut ? Wait::deadline : Wait::timeout;
    // Rounded up, so poll never wakes just before `until` and reports a timeout too early;
    // while armed, in slices, to see a stop.
    auto left = std::chrono::ceil<milliseconds>(until - now).count();
    if (armed_) left = std::min<long long>(left, kStopCheck.count());
    pollfd p{sock_, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
    if (r > 0) return (p.revents & POLLNVAL) ? Wait::error : Wait::ready;
    if (r < 0 && errno != EINTR) return Wait::error;
  }
}

bool ConnectionStream::accept_tls() {
  SSL_set_fd(ssl_, static_cast<int>(sock_));
  for (;;) {
    const int r = SSL_accept(ssl_);
    if (r == 1) return true;
    const int err = SSL_get_error(ssl_, r);
    short want = 0;
    if (err == SSL_ERROR_WANT_READ) want = POLLIN;
    else if (err == SSL_ERROR_WANT_WRITE) want = POLLOUT;
    else return false;
    if (wait(want, read_timeout_) != Wait::ready) return false;
  }
}

bool ConnectionStream::wait_for_request(time_t keep_alive_s) {
  if (buf_begin_ < buf_end_ || (ssl_ && SSL_pending(ssl_) > 0)) return true;
  const auto until = Clock::now() + std::chrono::seconds(keep_alive_s);
  for (;;) {
    if (!running_() || past_deadline()) return false;
    const auto left = std::chrono::duration_cast<milliseconds>(until - Clock::now());
    if (left.count() <= 0) return false;
    const Wait w = wait(POLLIN, std::min(left, kStopCheck));
    if (w == Wait::ready) return true;
    if (w != Wait::timeout) return false;
  }
}

ConnectionStream::Head ConnectionStream::read_head() {
  head_.clear();
  head_pos_ = 0;
  for (;;) {
    if (buf_begin_ >= buf_end_ && fill() <= 0) return Head::ended;
    while (head_.empty() && buf_begin_ < buf_end_ &&
           (buf_[buf_begin_] == '\r' || buf_[buf_begin_] == '\n'))
      ++buf_begin_;
    const size_t room = FramingRules::kMaxHead - head_.size();
    const size_t n = std::min(room, buf_end_ - buf_begin_);
    // The end may straddle two reads: search from three bytes before the new ones.
    const size_t from = head_.size() < 3 ? 0 : head_.size() - 3;
    head_.append(buf_.data() + buf_begin_, n);
    buf_begin_ += n;
    const auto end = head_.find("\r\n\r\n", from);
    if (end != std::string::npos) {
      // What follows the head goes back to the buffer it just came from.
      buf_begin_ -= head_.size() - (end + 4);
      head_.resize(end + 4);
      return Head::ok;
    }
    if (head_.size() >= FramingRules::kMaxHead) return Head::oversized;
  }
}

bool ConnectionStream::is_readable() const {
  if (head_pos_ < head_.size()) return true;
  if (buf_begin_ < buf_end_ || (ssl_ && SSL_pending(ssl_) > 0)) return true;
  return wait(POLLIN, read_timeout_) == Wait::ready;
}

bool ConnectionStream::is_writable() const {
  if (expired_ || wait(POLLOUT, write_timeout_) != Wait::ready) return false;
  // Writable but closed by the peer: a readable socket that peeks no byte has reached its end.
  pollfd p{sock_, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0) return true;
  char c;
  const ssize_t n = ::recv(sock_, &c, 1, MSG_PEEK | MSG_DONTWAIT);
  return n > 0 || (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR));
}

ssize_t ConnectionStream::fill() {
  for (;;) {
    // Checked before each read as well as in each wait: a client sending a header block that
    // never ends, fast enough that no read waits, still meets the deadline.
    if (past_deadline()) {
      expire();
      return -1;
    }
    short want = POLLIN;
    ssize_t n = 0;
    if (ssl_) {
      n = SSL_read(ssl_, buf_.data(), static_cast<int>(buf_.size()));
      if (n <= 0) {
        const int err = SSL_get_error(ssl_, static_cast<int>(n));
        if (err == SSL_ERROR_ZERO_RETURN) return 0;
        if (err == SSL_ERROR_WANT_WRITE) want = POLLOUT;
        else if (err != SSL_ERROR_WANT_READ) return -1;
      }
    } else {
      n = ::recv(sock_, buf_.data(), buf_.size(), 0);
      if (n == 0) return 0;
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
    if (n > 0) {
      buf_begin_ = 0;
      buf_end_ = static_cast<size_t>(n);
      bytes_since_arm_ += buf_end_;
      return n;
    }
    const Wait w = wait(want, read_timeout_);
    if (w == Wait::ready) continue;
    if (w == Wait::deadline) expire();
    if (w == Wait::stopping) expired_ = true;  // closed without a reply
    return -1;
  }
}

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (expired_) return -1;
  if (head_pos_ < head_.size()) {
    const size_t n = std::min(size, head_.size() - head_pos_);
    std::memcpy(ptr, head_.data() + head_pos_, n);
    head_pos_ += n;
    consumed_ += n;
    return static_cast<ssize_t>(n);
  }
  if (buf_begin_ >= buf_end_) {
    const ssize_t n = fill();
    if (n <= 0) return n;
  }
  const size_t n = std::min(size, buf_end_ - buf_begin_);
  std::memcpy(ptr, buf_.data() + buf_begin_, n);
  buf_begin_ += n;
  consumed_ += n;
  return static_cast<ssize_t>(n);
}

void ConnectionStream::expire() {
  if (expired_) return;
  if (bytes_since_arm_ > 0) {
    // One try without waiting: the reply is small and the send buffer of a connection that has
    // been sending, not reading, is empty. A client that will not take it is closed anyway.
    const std::string& r = *timeout_reply_;
    if (ssl_) {
      SSL_write(ssl_, r.data(), static_cast<int>(r.size()));
    } else {
      [[maybe_unused]] const ssize_t n = ::send(sock_, r.data(), r.size(), MSG_NOSIGNAL);
    }
  }
  expired_ = true;
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  if (expired_) return -1;
  return write_all(ptr, size);
}

// httplib expects a write to take everything (its headers are written with one call whose
// count it does not check), so short writes are continued here.
ssize_t ConnectionStream::write_all(const char* ptr, size_t size) {
  size_t off = 0;
  while (off < size) {
    const size_t chunk = std::min<size_t>(size - off, 1 << 30);
    short want = POLLOUT;
    if (ssl_) {
      const int n = SSL_write(ssl_, ptr + off, static_cast<int>(chunk));
      if (n > 0) {
        off += static_cast<size_t>(n);
        written_ += static_cast<size_t>(n);
        continue;
      }
      const int err = SSL_get_error(ssl_, n);
      if (err == SSL_ERROR_WANT_READ) want = POLLIN;
      else if (err != SSL_ERROR_WANT_WRITE) return -1;
    } else {
      const ssize_t n = ::send(sock_, ptr + off, chunk, MSG_NOSIGNAL);
      if (n > 0) {
        off += static_cast<size_t>(n);
        written_ += static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
    if (wait(want, write_timeout_) != Wait::ready) return -1;
  }
  return static_cast<ssize_t>(size);
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  address_of(sock_, true, ip, port);
}

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const {
  address_of(sock_, false, ip, port);
}

}  // namespace lfdem::server
