#pragma once
// A test's receiving end on loopback: a socket bound to 127.0.0.1 on a port the system
// picks. One binding for every test that needs one (a free port for a child to bind,
// the receiver of a sink's datagrams), where each had its own copy.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

namespace kata::test {

// Binds a new socket of `type` (SOCK_DGRAM, SOCK_STREAM) to 127.0.0.1:0; returns it
// (close-on-exec; -1 when it fails) and the port the system gave in `port`.
inline int bind_loopback(int type, std::uint16_t& port) {
  const int fd = ::socket(AF_INET, type | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof addr;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) != 0) {
    if (fd >= 0) ::close(fd);
    port = 0;
    return -1;
  }
  port = ntohs(addr.sin_port);
  return fd;
}

// A UDP receiver on such a socket: a sink's far end, read one datagram at a time.
class LoopbackUdpReceiver {
 public:
  LoopbackUdpReceiver() : fd_(bind_loopback(SOCK_DGRAM, port_)) {}
  ~LoopbackUdpReceiver() {
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackUdpReceiver(const LoopbackUdpReceiver&) = delete;
  LoopbackUdpReceiver& operator=(const LoopbackUdpReceiver&) = delete;

  std::uint16_t port() const { return port_; }
  int fd() const { return fd_; }
  // One datagram, or an empty vector after timeout_ms.
  std::vector<std::uint8_t> receive(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) != 1) return {};
    std::vector<std::uint8_t> buffer(2048);
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
    buffer.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return buffer;
  }

 private:
  std::uint16_t port_ = 0;
  int fd_ = -1;
};

}  // namespace kata::test
