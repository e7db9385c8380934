#include "hal/net/udp_pose_sink.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace kata::net {

UdpPoseSink::UdpPoseSink(const HostPort& destination, LinkLogFn log, Refusals refusals, const char* name)
    : destination_(resolve_udp(destination, false)), name_(name), log_(log) {
  format_address(destination_.address, destination_text_, sizeof destination_text_);
  fd_ = ::socket(destination_.family, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) {
    throw std::runtime_error(std::string(name_) + " to " + destination_text_ + ": socket: " + std::strerror(errno));
  }
  if (refusals == Refusals::kCounted) {
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&destination_.address), destination_.length) != 0) {
      const int error = errno;
      ::close(fd_);
      throw std::runtime_error(std::string(name_) + " to " + destination_text_ + ": connect: " + std::strerror(error));
    }
    connected_ = true;
  }
}

UdpPoseSink::~UdpPoseSink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpPoseSink::send(std::span<const std::uint8_t> packet) noexcept {
  const ssize_t sent = connected_
                           ? ::send(fd_, packet.data(), packet.size(), MSG_DONTWAIT | MSG_NOSIGNAL)
                           : ::sendto(fd_, packet.data(), packet.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                                      reinterpret_cast<const sockaddr*>(&destination_.address), destination_.length);
  if (sent >= 0 && static_cast<std::size_t>(sent) == packet.size()) {
    counts_.bump(&SinkCounters::packets);
    return true;
  }
  const int error = sent < 0 ? errno : EMSGSIZE;  // a datagram is all or nothing
  counts_.bump(&SinkCounters::failures);
  const std::size_t kind = static_cast<std::size_t>(error) < logged_errno_.size() ? static_cast<std::size_t>(error) : 0;
  if (log_ != nullptr && !logged_errno_[kind]) {
    logged_errno_[kind] = true;
    char line[192];
    std::snprintf(line, sizeof line, "%s to %s: send of %zu bytes failed: %s (further ones counted, not logged)", name_,
                  destination_text_, packet.size(), error_text(error));
    log_(line);
  }
  return false;
}

SinkCounters UdpPoseSink::counters() const noexcept { return counts_.snapshot(); }

}  // namespace kata::net
