#include "server/http_server.h"

#include <netdb.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace rio10 {
namespace {

// Set by EndConnectionIfClosing on the connection's thread: httplib runs the handlers of a
// request on the thread that reads it (process_request).
thread_local bool closing_answer = false;

int MillisecondsOf(time_t sec, time_t usec) { return static_cast<int>(sec * 1000 + usec / 1000); }

// True when `fd` has `events` within `timeout_ms` (EINTR retried).
bool WaitFor(int fd, short events, int timeout_ms) {
  pollfd entry{fd, events, 0};
  int ready = 0;
  do {
    ready = ::poll(&entry, 1, timeout_ms);
  } while (ready < 0 && errno == EINTR);
  return ready > 0;
}

void IpAndPort(const sockaddr_storage& addr, socklen_t length, std::string& ip, int& port) {
  if (addr.ss_family == AF_INET) {
    port = ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    port = ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port);
  }
  std::array<char, NI_MAXHOST> host{};
  if (getnameinfo(reinterpret_cast<const sockaddr*>(&addr), length, host.data(),
                  static_cast<socklen_t>(host.size()), nullptr, 0, NI_NUMERICHOST) == 0) {
    ip = host.data();
  }
}

// httplib's SocketStream (not in 0.11's public header): reads buffered, since httplib reads
// the request line and headers one byte at a time; one per connection, so bytes of a
// pipelined request that were read ahead are not lost.
class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(int fd, int read_timeout_ms, int write_timeout_ms)
      : fd_(fd), read_timeout_ms_(read_timeout_ms), write_timeout_ms_(write_timeout_ms) {}

  bool is_readable() const override {
    return begin_ < end_ || WaitFor(fd_, POLLIN, read_timeout_ms_);
  }
  bool is_writable() const override { return WaitFor(fd_, POLLOUT, write_timeout_ms_); }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == end_) {
      if (!is_readable()) return -1;
      if (size >= buffer_.size()) return Receive(ptr, size);
      const ssize_t n = Receive(buffer_.data(), buffer_.size());
      if (n <= 0) return n;
      begin_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    const std::size_t n = std::min(size, end_ - begin_);
    std::memcpy(ptr, buffer_.data() + begin_, n);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n = 0;
    do {
      n = ::send(fd_, ptr, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t length = sizeof(addr);
    if (getpeername(fd_, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
      IpAndPort(addr, length, ip, port);
    }
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t length = sizeof(addr);
    if (getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
      IpAndPort(addr, length, ip, port);
    }
  }
  socket_t socket() const override { return fd_; }

  bool HasUnreadBytes() const {
    int pending = 0;
    return begin_ < end_ || (::ioctl(fd_, FIONREAD, &pending) == 0 && pending > 0);
  }

  // Waits up to `timeout_s` for the next request of a keep-alive connection; false when none
  // comes, the client closed or `stopping()` turns true (checked every 50 ms).
  template <typename Stopping>
  bool WaitForRequest(time_t timeout_s, Stopping stopping) const {
    if (begin_ < end_) return true;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    while (!stopping() && std::chrono::steady_clock::now() < deadline) {
      if (WaitFor(fd_, POLLIN, 50)) return true;
    }
    return false;
  }

 private:
  ssize_t Receive(char* ptr, std::size_t size) {
    ssize_t n = 0;
    do {
      n = ::recv(fd_, ptr, size, 0);
    } while (n < 0 && errno == EINTR);
    return n;
  }

  int fd_;
  int read_timeout_ms_;
  int write_timeout_ms_;
  std::array<char, 4096> buffer_{};
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
};

// Ends the sending side after the answer, then reads and drops what the client still sends
// (the rest of a refused body) until it pauses for 100 ms, closes, or 1 s or 1 MiB pass:
// closing with unread bytes would send a reset, which can make the client lose the answer.
void LingeringClose(int fd) {
  ::shutdown(fd, SHUT_WR);
  constexpr std::size_t kDrainBytes = 1u << 20;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  std::array<char, 16384> sink{};
  std::size_t drained = 0;
  while (drained < kDrainBytes && std::chrono::steady_clock::now() < deadline &&
         WaitFor(fd, POLLIN, 100)) {
    const ssize_t n = ::recv(fd, sink.data(), sink.size(), 0);
    if (n <= 0) break;
    drained += static_cast<std::size_t>(n);
  }
  ::close(fd);
}

}  // namespace

HttpServer::HttpServer() {
  set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
}

bool HttpServer::RaiseListenBacklog() { return ::listen(svr_sock_, SOMAXCONN) == 0; }

void HttpServer::EndConnectionIfClosing(httplib::Response& res) {
  if (res.get_header_value("Connection") != "close") return;
  res.headers.erase("Keep-Alive");
  closing_answer = true;
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  ConnectionStream stream(sock, MillisecondsOf(read_timeout_sec_, read_timeout_usec_),
                          MillisecondsOf(write_timeout_sec_, write_timeout_usec_));
  const auto stopping = [this] { return svr_sock_ == INVALID_SOCKET; };
  bool ok = false;
  bool client_closes = false;
  closing_answer = false;
  for (std::size_t left = keep_alive_max_count_; left > 0; --left) {
    if (!stream.WaitForRequest(keep_alive_timeout_sec_, stopping)) break;
    ok = process_request(stream, /*close_connection=*/left == 1, client_closes, nullptr);
    if (!ok || client_closes || closing_answer) break;
  }
  // A client that asked to close has sent all it meant to, unless bytes are still waiting.
  if (std::exchange(closing_answer, false) && (!client_closes || stream.HasUnreadBytes())) {
    LingeringClose(sock);
  } else {
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
  }
  return ok;
}

}  // namespace rio10
