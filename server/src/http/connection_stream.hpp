// The httplib::Stream lfdemd serves one connection through, plain or TLS, with the header-read
// deadline built in. httplib's own stream bounds each recv by --read-timeout, so a client that
// sends one header line every few seconds keeps a request thread forever; this one also has
// a deadline, armed when the connection's request thread starts waiting for a request (after
// accept, and again after each response) and disarmed once the request's headers are parsed.
// A read that would wait past the deadline fails instead: if part of the request had arrived
// a 408 goes out first, and the stream is then dead (writes fail, so no other answer follows).
// The socket is non-blocking; every wait is a poll(): reads by --read-timeout, writes by
// --write-timeout, either cut short by an armed deadline.
//
// Each request's head (request line and header block) is read whole by read_head before
// httplib sees a byte of it, bounded by FramingRules::kMaxHead, so the connection guard can
// check its framing first (connection_framing.hpp); httplib then reads the head from memory
// and the body from the socket. consumed() counts what httplib took, so the guard can tell
// whether it read exactly the framed request.
//
// One stream per connection, used only by the thread serving that connection. Times are
// std::chrono::steady_clock; timeouts in seconds.
#pragma once

#include <httplib.h>

#include <array>
#include <chrono>
#include <functional>
#include <string>
#include <string_view>

namespace lfdem::server {

// The numeric address of a socket's peer ("127.0.0.1", "::1"); empty if it has none.
std::string peer_address(socket_t sock);

class ConnectionStream final : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;

  // `ssl` null: plain TCP. The stream does not own sock or ssl; `timeout_reply` (the whole
  // 408 response) must outlive it. `running` turns false when the server stops: a wait for a
  // request (or for the rest of its headers) then ends within about 100 ms, without a reply.
  ConnectionStream(socket_t sock, SSL* ssl, time_t read_timeout_s, time_t write_timeout_s,
                   const std::string& timeout_reply, std::function<bool()> running);

  // The next request's headers must be in by `deadline`.
  void arm(Clock::time_point deadline);
  // The headers are in: from here only the per-read and per-write timeouts apply.
  void disarm();
  // The deadline passed while reading: the connection is to be closed.
  bool expired() const { return expired_; }

  // TLS only: the handshake, within the armed deadline and --read-timeout per wait.
  bool accept_tls();

  // Waits up to keep_alive_s (and the deadline) for the first byte of the next request.
  bool wait_for_request(time_t keep_alive_s);

  enum class Head { ok, oversized, ended };
  // Reads the next request's head up to and including the blank line that ends it (empty
  // lines before a request line are skipped, RFC 9112 §2.2). `oversized`: no end within
  // FramingRules::kMaxHead bytes; `ended`: the peer closed, the deadline passed (a 408 went
  // out) or the server is stopping. head() is what was read; read() hands it out first.
  Head read_head();
  std::string_view head() const { return head_; }
  // Bytes handed out by read() and taken by write(), since the stream was made.
  std::size_t consumed() const { return consumed_; }
  std::size_t written() const { return written_; }

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return sock_; }

 private:
  enum class Wait { ready, timeout, deadline, stopping, error };
  // poll() for `events` for up to `timeout`, cut at the deadline when armed (then `deadline`).
  Wait wait(short events, std::chrono::milliseconds timeout) const;
  bool past_deadline() const;
  // Fills the read buffer with one recv or SSL_read; >0 bytes, 0 at the end, -1 on failure.
  ssize_t fill();
  // The deadline passed: answers 408 when part of a request came in, then marks the stream dead.
  void expire();
  ssize_t write_all(const char* ptr, size_t size);

  socket_t sock_;
  SSL* ssl_;
  std::chrono::milliseconds read_timeout_;
  std::chrono::milliseconds write_timeout_;
  const std::string* timeout_reply_;
  std::function<bool()> running_;
  bool armed_ = false;
  Clock::time_point deadline_{};
  size_t bytes_since_arm_ = 0;  // of the request being waited for
  bool expired_ = false;
  std::array<char, 4096> buf_{};  // httplib reads request lines a byte at a time
  size_t buf_begin_ = 0;
  size_t buf_end_ = 0;
  std::string head_;      // the current request's head, from read_head
  size_t head_pos_ = 0;   // how much of head_ read() has handed out
  size_t consumed_ = 0;
  size_t written_ = 0;
};

}  // namespace lfdem::server
