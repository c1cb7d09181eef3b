#include "keep_alive_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace shearflow {
namespace {

// Milliseconds in a timeout given as seconds and microseconds, for poll(2).
int to_milliseconds(time_t seconds, time_t microseconds) {
  return static_cast<int>(seconds * 1000 + microseconds / 1000);
}

// poll(2) on one descriptor, retried after a signal; > 0 when ready, 0 on timeout.
int poll_one(int fd, short events, int timeout_ms) {
  pollfd entry{fd, events, 0};
  while (true) {
    const int ready = ::poll(&entry, 1, timeout_ms);
    if (ready >= 0 || errno != EINTR) return ready;
  }
}

// The numeric address and port of a socket's peer (`peer`) or its own end.
void socket_address(int sock, bool peer, std::string& ip, int& port) {
  sockaddr_storage address{};
  socklen_t length = sizeof(address);
  const int got = peer ? ::getpeername(sock, reinterpret_cast<sockaddr*>(&address), &length)
                       : ::getsockname(sock, reinterpret_cast<sockaddr*>(&address), &length);
  if (got != 0) return;
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(address);
    ::inet_ntop(AF_INET, &v4.sin_addr, text, sizeof(text));
    port = ntohs(v4.sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(address);
    ::inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof(text));
    port = ntohs(v6.sin6_port);
  }
  ip = text;
}

// One accepted connection as httplib's Stream, in as few system calls as it allows
// (each one is costly on this virtual machine): reads are buffered (httplib reads the
// request line and headers a byte at a time) and tried before waiting; writes are
// gathered and sent at once when the response is complete (flush()), before a read
// that must wait (an interim "100 Continue"), or when 64 KiB are pending. Each wait
// ends after its timeout.
class ConnectionStream : public httplib::Stream {
 public:
  ConnectionStream(int sock, int read_timeout_ms, int write_timeout_ms)
      : sock_(sock),
        read_timeout_ms_(read_timeout_ms),
        write_timeout_ms_(write_timeout_ms),
        buffer_(kBufferSize) {}

  bool is_readable() const override {
    return buffered() > 0 || poll_one(sock_, POLLIN, read_timeout_ms_) > 0;
  }
  bool is_writable() const override {
    return pending_.size() < kMaxPending || poll_one(sock_, POLLOUT, write_timeout_ms_) > 0;
  }

  ssize_t read(char* into, size_t size) override {
    if (buffered() == 0) {
      if (size >= kBufferSize) return receive(into, size);  // large bodies: no copy
      const ssize_t received = receive(buffer_.data(), kBufferSize);
      if (received <= 0) return received;
      begin_ = 0;
      end_ = static_cast<std::size_t>(received);
    }
    const std::size_t taken = std::min(size, buffered());
    std::memcpy(into, buffer_.data() + begin_, taken);
    begin_ += taken;
    return static_cast<ssize_t>(taken);
  }

  ssize_t write(const char* from, size_t size) override {
    if (failed_) return -1;
    pending_.append(from, size);
    if (pending_.size() >= kMaxPending && !flush()) return -1;
    return static_cast<ssize_t>(size);
  }

  // Sends every pending byte; false when the connection broke or the peer stopped
  // reading for longer than the write timeout.
  bool flush() {
    std::size_t sent_so_far = 0;
    while (!failed_ && sent_so_far < pending_.size()) {
      const ssize_t sent = ::send(sock_, pending_.data() + sent_so_far,
                                  pending_.size() - sent_so_far, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (sent > 0) {
        sent_so_far += static_cast<std::size_t>(sent);
      } else if (sent < 0 && errno == EINTR) {
        continue;
      } else if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) &&
                 poll_one(sock_, POLLOUT, write_timeout_ms_) > 0) {
        continue;
      } else {
        failed_ = true;
      }
    }
    pending_.clear();
    return !failed_;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    socket_address(sock_, true, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    socket_address(sock_, false, ip, port);
  }
  socket_t socket() const override { return sock_; }

  // Bytes received but not yet read (a pipelined request).
  std::size_t buffered() const { return end_ - begin_; }

 private:
  static constexpr std::size_t kBufferSize = 4096;
  static constexpr std::size_t kMaxPending = 64 * 1024;

  // recv(2) without waiting when data is there (the usual case: poll said so, or the
  // rest of a request follows its headers), else after waiting up to the read timeout.
  ssize_t receive(char* into, std::size_t size) {
    if (!pending_.empty() && !flush()) return -1;
    while (true) {
      const ssize_t received = ::recv(sock_, into, size, MSG_DONTWAIT);
      if (received >= 0) return received;
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
      if (poll_one(sock_, POLLIN, read_timeout_ms_) <= 0) return -1;  // timed out
    }
  }

  int sock_;
  int read_timeout_ms_;
  int write_timeout_ms_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::string pending_;  // written by httplib, not yet sent
  bool failed_ = false;
};

// Waits until the client sends its next request (true), or it closes the connection,
// stays idle past `timeout_ms`, or `wake_fd` is signalled (false).
bool wait_for_request(int sock, int wake_fd, int timeout_ms) {
  pollfd entries[2] = {{sock, POLLIN, 0}, {wake_fd, POLLIN, 0}};
  int ready = 0;
  do {
    ready = ::poll(entries, 2, timeout_ms);
  } while (ready < 0 && errno == EINTR);
  if (ready <= 0 || entries[1].revents != 0) return false;
  // POLLHUP or POLLERR also end here: the read that follows sees the end and stops.
  return entries[0].revents != 0;
}

}  // namespace

KeepAliveServer::KeepAliveServer() : wake_fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
  if (wake_fd_ < 0) {
    throw std::runtime_error(std::string("eventfd for the HTTP server failed: ") +
                             std::strerror(errno));
  }
}

KeepAliveServer::~KeepAliveServer() {
  ::close(wake_fd_);
}

void KeepAliveServer::close_idle_connections() {
  const std::uint64_t one = 1;
  // The counter only grows: the descriptor stays readable, so every later wait ends too.
  [[maybe_unused]] const ssize_t written = ::write(wake_fd_, &one, sizeof(one));
}

bool KeepAliveServer::process_and_close_socket(socket_t sock) {
  ConnectionStream stream(sock, to_milliseconds(read_timeout_sec_, read_timeout_usec_),
                          to_milliseconds(write_timeout_sec_, write_timeout_usec_));
  const int keep_alive_ms = to_milliseconds(keep_alive_timeout_sec_, 0);
  bool served = false;
  for (std::size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
    if (stream.buffered() == 0 && !wait_for_request(sock, wake_fd_, keep_alive_ms)) break;
    bool connection_closed = false;
    served = process_request(stream, left == 1, connection_closed, nullptr);
    if (!stream.flush()) served = false;
    if (!served || connection_closed) break;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return served;
}

}  // namespace shearflow
