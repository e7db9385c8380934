#include "hal/net/udp_status_sender.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace kata::net {
namespace {

ResolvedAddress loopback_of(int family) {
  ResolvedAddress r;
  if (family == AF_INET6) {
    auto* v6 = reinterpret_cast<sockaddr_in6*>(&r.address);
    v6->sin6_family = AF_INET6;
    v6->sin6_addr = in6addr_loopback;
    r.length = sizeof(sockaddr_in6);
  } else {
    auto* v4 = reinterpret_cast<sockaddr_in*>(&r.address);
    v4->sin_family = AF_INET;
    v4->sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    r.length = sizeof(sockaddr_in);
  }
  r.family = family;
  return r;
}

}  // namespace

UdpStatusSender::UdpStatusSender(const HostPort& destination, const std::string& bind_address)
    : destination_(resolve_udp(destination, false)) {
  // Port 0: the system picks the local port; only the address is the installation's.
  const std::string what = "status udp:" + destination.host + ":" + std::to_string(destination.port);
  const ResolvedAddress local = [&] {
    if (bind_address.empty()) return loopback_of(destination_.family);
    try {
      return resolve_udp(HostPort{bind_address, 0}, true);
    } catch (const std::exception& e) {
      throw std::invalid_argument(what + ": bind address: " + e.what());
    }
  }();
  if (local.family != destination_.family) {
    throw std::invalid_argument(what + ": bind address '" + bind_address + "' is not of the destination's family");
  }
  fd_ = ::socket(destination_.family, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw std::runtime_error(what + ": socket: " + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local.address), local.length) != 0) {
    const int error = errno;
    ::close(fd_);
    throw std::runtime_error(what + ": bind to '" + (bind_address.empty() ? "loopback" : bind_address) +
                             "': " + std::strerror(error));
  }
  sockaddr_storage bound{};
  socklen_t length = sizeof bound;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &length) == 0) {
    format_address(bound, local_text_, sizeof local_text_);
  }
}

UdpStatusSender::~UdpStatusSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpStatusSender::send(const char* line) noexcept {
  const std::size_t size = std::strlen(line);
  const ssize_t sent = ::sendto(fd_, line, size, MSG_DONTWAIT | MSG_NOSIGNAL,
                                reinterpret_cast<const sockaddr*>(&destination_.address), destination_.length);
  if (sent >= 0 && static_cast<std::size_t>(sent) == size) return true;
  failures_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

}  // namespace kata::net
